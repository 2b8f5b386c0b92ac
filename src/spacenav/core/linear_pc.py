"""Total collision probability of conjunctions whose miss vectors move: the kernel of the auto
agent's models (unit-free: lengths in any one unit, dv in any one speed unit).

Each conjunction k has an unmaneuvered miss m0_k in its encounter plane, the inverse C_k^-1 of
its combined covariance there and the log of its unmaneuvered Pc, log P0_k. A moved miss m
scales the Pc as the Gaussian density at the miss does (the small-disc form of Foster's
integral, Alfano 2005 / Chan 2008: Pc ~ R^2 / (2 sqrt(det C)) exp(-q/2), q = m^T C^-1 m):

    log P_k(m) = min(log P0_k - (q_k(m) - q_k(m0_k)) / 2, 0)                          (1)

and the conjunctions combine as independent events, P = 1 - prod_k (1 - P_k). A burn dv moves
the miss linearly, m_k = m0_k - G_k dv, G_k (2, 3) the encounter-plane gain of the burn
(``burn_total_pc``), with the gains of a burn epoch between two tabulated ones interpolated
linearly; or the miss follows from the protected object's position at the TCA,
m_k = basis_k (r_other_k - r_k) (``positions_total_pc``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: the largest single Pc combined (keeps log(1 - P) finite)
_PC_CAP = 1.0 - 1e-16
#: below this log Pc (p < 2^-53) log(1 - p) is -p in double precision
_LOG_TINY = -53.0 * math.log(2.0)


@numba.njit(cache=True)
def _combine(miss, cov_inv, log_pc0, q0, k):
    """log(1 - P_k) of one conjunction k with miss (2,)."""
    q = (miss[0] * (cov_inv[k, 0, 0] * miss[0] + cov_inv[k, 0, 1] * miss[1])
         + miss[1] * (cov_inv[k, 1, 0] * miss[0] + cov_inv[k, 1, 1] * miss[1]))
    log_pc = min(log_pc0[k] - 0.5 * (q - q0[k]), 0.0)
    if log_pc < _LOG_TINY:  # log1p(-p) rounds to -p (and exp to 0 below -746): the same number, cheaper
        return -math.exp(log_pc) if log_pc > -746.0 else 0.0
    return math.log1p(-min(math.exp(log_pc), _PC_CAP))


@numba.njit(cache=True)
def _burns_total_pc(miss0, gain, b, other, frac, dv, cov_inv, log_pc0, q0, out):
    m = np.empty(2)
    for n in range(b.shape[0]):
        s = 0.0
        for k in range(miss0.shape[0]):
            for p in range(2):
                g = 0.0
                for j in range(3):
                    lo = gain[b[n], k, p, j]
                    g += (lo + frac[n] * (gain[other[n], k, p, j] - lo)) * dv[n, j]
                m[p] = miss0[k, p] - g
            s += _combine(m, cov_inv, log_pc0, q0, k)
        out[n] = -math.expm1(s)


@numba.njit(cache=True)
def _positions_total_pc(r_protected, r_other, basis, cov_inv, log_pc0, q0, out):
    m = np.empty(2)
    for n in range(r_protected.shape[0]):
        s = 0.0
        for k in range(r_protected.shape[1]):
            for p in range(2):
                m[p] = (basis[k, p, 0] * (r_other[k, 0] - r_protected[n, k, 0])
                        + basis[k, p, 1] * (r_other[k, 1] - r_protected[n, k, 1])
                        + basis[k, p, 2] * (r_other[k, 2] - r_protected[n, k, 2]))
            s += _combine(m, cov_inv, log_pc0, q0, k)
        out[n] = -math.expm1(s)


def quadratic_forms(miss: np.ndarray, cov_inv: np.ndarray) -> np.ndarray:
    """q = m^T C^-1 m (K,) of misses (K, 2) and inverse covariances (K, 2, 2)."""
    return np.einsum("kp,kpq,kq->k", miss, cov_inv, miss)


def positions_total_pc(r_protected: np.ndarray, r_other: np.ndarray, basis: np.ndarray, cov_inv: np.ndarray,
                       log_pc0: np.ndarray, q0: np.ndarray) -> np.ndarray:
    """Total Pc (N,) of eq. (1) with the misses m_k = basis_k (r_other_k - r_k): the protected
    object at positions r_protected (N, K, 3) at each conjunction's TCA, the other object at
    r_other (K, 3), basis (K, 2, 3) each encounter plane's axes (rows); cov_inv (K, 2, 2) the inverse
    plane covariances, log_pc0 (K,) the logs of the unmaneuvered Pc and q0 (K,) =
    :func:`quadratic_forms` of the unmaneuvered misses."""
    out = np.empty(r_protected.shape[0])
    _positions_total_pc(*(np.ascontiguousarray(x, dtype=np.float64)
                          for x in (r_protected, r_other, basis, cov_inv, log_pc0, q0)), out)
    return out


def burn_total_pc(miss0: np.ndarray, gain: np.ndarray, b: np.ndarray, dv: np.ndarray, cov_inv: np.ndarray,
                  log_pc0: np.ndarray, q0: np.ndarray, other: np.ndarray | None = None,
                  frac: np.ndarray | None = None) -> np.ndarray:
    """Total Pc (N,) of eq. (1) after burns dv (N, 3) at tabulated epochs b (N,) of the gain
    table ``gain`` (B, K, 2, 3): m_k = m0_k - G dv with G = (1 - frac) gain[b] + frac gain[other]
    (frac (N,) in [0, 1]; default: the tabulated gain). miss0 (K, 2); cov_inv, log_pc0, q0 as in
    :func:`positions_total_pc`."""
    b = np.ascontiguousarray(b, dtype=np.int64)
    other = b if other is None else np.ascontiguousarray(other, dtype=np.int64)
    frac = np.zeros(b.shape[0]) if frac is None else np.ascontiguousarray(frac, dtype=np.float64)
    out = np.empty(b.shape[0])
    _burns_total_pc(np.ascontiguousarray(miss0, dtype=np.float64), np.ascontiguousarray(gain, dtype=np.float64),
                    b, other, frac, np.ascontiguousarray(dv, dtype=np.float64),
                    np.ascontiguousarray(cov_inv, dtype=np.float64), np.asarray(log_pc0, dtype=np.float64),
                    np.asarray(q0, dtype=np.float64), out)
    return out


__all__ = ["burn_total_pc", "positions_total_pc", "quadratic_forms"]
