"""Two-body flight of impulsive maneuver plans, one compiled loop per batch (unit-free: m, m/s, s).

A plan is M impulses at times tau (ascending), each an RTN dv applied to the state just before
it (R along the position, N along r x v, T = N x R; :func:`spacenav.core.frames.rtn_basis`).
Between impulses the motion is Keplerian (:func:`spacenav.core.kepler.propagate`'s Lagrange
f and g solver: ``fly`` solves several times per call from one state, warm-started, and agrees with
it to the solver's tolerance, 1e-4 m in the tests); ``deviation_bound`` bounds how far a burn moves
the orbit, which the engine's screening uses to skip the grid steps no burn can reach. The auto
agent's known-conjunction model flies hundreds of thousands of plans per situation through ``fly``:
its reward costs ~2.5 us per plan against ~5 us with the NumPy form of
the same steps (2 impulses, 12 passes: the flight itself ~1.7 us, ~100 ns per Kepler solve).
"""

from __future__ import annotations

import numba
import numpy as np

from .frames import _rtn_rows
from .kepler import _orbit_constants, _propagate_one

#: Factor C of the periodic term of :func:`deviation_bound` (in |dv| / n (1 + e) / (1 - e)). The
#: largest measured ratio of (deviation - secular term) to |dv| / n is 4.8 for e < 0.2 and 6.3 at
#: e = 0.46 (3,000 random orbits, a 6,600-43,000 km, burns 1 mm/s-50 m/s, 3 days at 13 s steps).
DEVIATION_PERIODIC_FACTOR = 6.0
#: Factor on the secular term of :func:`deviation_bound` (the phase drift's bound is exact to first
#: order: the margin covers the higher orders).
DEVIATION_SECULAR_FACTOR = 1.1
#: Above this eccentricity (of either orbit) :func:`deviation_bound` gives no bound (infinity).
DEVIATION_MAX_ECCENTRICITY = 0.6


@numba.njit(cache=True)
def _fly(state0, tau, dv_rtn, t_pass, t_end, mu, r_unmaneuvered, r_pass, final, escape):
    n_plans, n_imp = tau.shape
    n_pass = t_pass.shape[0]
    r = np.empty(3)
    v = np.empty(3)
    q = np.empty((3, 3))
    dt = np.empty(n_pass + 1)
    out = np.empty((n_pass + 1, 6))
    for p in range(n_plans):
        r[:] = state0[:3]
        v[:] = state0[3:]
        t = 0.0
        k = 0
        escape[p] = False
        for j in range(n_imp + 1):
            # one propagation per segment (its set-up costs more than a time): the passes after
            # the previous impulse and at or before the next one, then the next impulse's epoch
            # (or the end)
            t_next = tau[p, j] if j < n_imp else t_end
            if j == 0 and n_imp and r_unmaneuvered.shape[0]:  # before the first impulse: known
                while k < n_pass and t_pass[k] <= t_next:
                    r_pass[p, k] = r_unmaneuvered[k]
                    k += 1
            n = 0
            while k + n < n_pass and (t_pass[k + n] <= t_next or j == n_imp):
                dt[n] = t_pass[k + n] - t
                n += 1
            dt[n] = t_next - t
            _propagate_one(r, v, dt[:n + 1], mu, out)
            for i in range(n):
                r_pass[p, k + i, 0], r_pass[p, k + i, 1], r_pass[p, k + i, 2] = out[i, 0], out[i, 1], out[i, 2]
            k += n
            if j == n_imp:
                final[p] = out[n]
                break
            _rtn_rows(out[n], q)
            for i in range(3):
                r[i] = out[n, i]
                v[i] = out[n, 3 + i] + (q[0, i] * dv_rtn[p, j, 0] + q[1, i] * dv_rtn[p, j, 1]
                                        + q[2, i] * dv_rtn[p, j, 2])
            t = t_next
            energy = 0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) - mu / np.sqrt(r[0] * r[0] + r[1] * r[1]
                                                                                     + r[2] * r[2])
            if not energy < 0.0:
                escape[p] = True


@numba.njit(cache=True, inline="always")
def _orbit_numbers(s, mu):
    """Mean motion (rad/s), perigee speed (m/s), apogee radius (m) and eccentricity of state s (6,);
    NaN mean motion when the orbit is not elliptic."""
    ok, k = _orbit_constants(s[:3], s[3:], mu)
    if not ok:
        return np.nan, np.nan, np.nan, np.nan
    a, ecc = k[1], np.sqrt(k[5] * k[5] + k[6] * k[6])  # e cos E0, e sin E0
    return k[3], np.sqrt(mu / a * (1.0 + ecc) / (1.0 - ecc)), a * (1.0 + ecc), ecc


@numba.njit(cache=True)
def _deviation_coefficients(pre, post, mu, out):
    """(rate, cap, constant) of the deviation bound of one burn into out (3,); see deviation_bound."""
    n0, vp0, ra0, e0 = _orbit_numbers(pre, mu)
    n1, vp1, ra1, e1 = _orbit_numbers(post, mu)
    dv = np.sqrt((post[3] - pre[3]) ** 2 + (post[4] - pre[4]) ** 2 + (post[5] - pre[5]) ** 2)
    e_max = max(e0, e1)
    if not (n0 > 0.0 and n1 > 0.0 and e_max < DEVIATION_MAX_ECCENTRICITY):  # NaN: an escape orbit
        out[0], out[1], out[2] = 0.0, 0.0, np.inf
        return
    n_min = min(n0, n1)
    out[0] = DEVIATION_SECULAR_FACTOR * abs(n1 - n0) * max(vp0, vp1) / n_min
    out[1] = DEVIATION_SECULAR_FACTOR * 2.0 * max(ra0, ra1)
    out[2] = DEVIATION_PERIODIC_FACTOR * (1.0 + e_max) / (1.0 - e_max) * dv / n_min + 1.0


def deviation_bound(pre: np.ndarray, post: np.ndarray, dt_s: np.ndarray, mu: float) -> np.ndarray:
    """Upper bound (m) on how far a burn moves a two-body orbit's position, dt_s after it.

    Parameters
    ----------
    pre, post : (B, 6) states just before and just after the burn (m, m/s), ECI.
    dt_s : (B, T) times after the burn (s), >= 0.
    mu : gravitational parameter (m^3/s^2).

    Returns
    -------
    (B, T) bound on |r_post(dt) - r_pre(dt)|: min(F |n1 - n0| v_p / n dt, 2 F r_a) + C (1 + e) /
    (1 - e) |dv| / n + 1 m, with n the smaller mean motion, v_p the larger perigee speed, r_a the
    larger apogee radius and e the larger eccentricity of the two orbits, F =
    ``DEVIATION_SECULAR_FACTOR``, C = ``DEVIATION_PERIODIC_FACTOR``; infinite when either orbit is
    not elliptic or e >= ``DEVIATION_MAX_ECCENTRICITY``.

    Why: the two orbits' mean anomalies drift apart at |n1 - n0| (exactly), and a phase difference
    dM moves a point of an orbit by at most |dr/dM| dM <= v_p / n dM (and never more than the
    orbit's diameter); what is left is periodic, of the order of |dv| / n to first order (the
    Clohessy-Wiltshire solution's periodic terms reach 4.7 |dv| / n on a circular orbit; Vallado,
    *Fundamentals of Astrodynamics*, 4th ed., eq. 6-66), and C is set above every measured case.
    The brute-force tests check the bound against exact two-body deviations.
    """
    pre = np.ascontiguousarray(pre, dtype=np.float64).reshape(-1, 6)
    post = np.ascontiguousarray(post, dtype=np.float64).reshape(-1, 6)
    dt = np.asarray(dt_s, dtype=float).reshape(pre.shape[0], -1)
    coef = np.empty((pre.shape[0], 3))
    for b in range(pre.shape[0]):
        _deviation_coefficients(pre[b], post[b], float(mu), coef[b])
    return np.minimum(coef[:, :1] * dt, coef[:, 1:2]) + coef[:, 2:3]


def fly(state0: np.ndarray, tau_s: np.ndarray, dv_rtn_mps: np.ndarray, t_pass_s: np.ndarray, t_end_s: float,
        mu: float, r_unmaneuvered: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fly P plans of M impulses from one initial state under two-body motion.

    Parameters
    ----------
    state0 : (6,) ECI state at t = 0 (m, m/s).
    tau_s : (P, M) impulse times (s), ascending per plan, in [0, t_end_s].
    dv_rtn_mps : (P, M, 3) impulses in the RTN frame of the state just before each (m/s).
    t_pass_s : (K,) ascending times (s) at which positions are wanted (an impulse at the same
        time as a pass acts after it).
    t_end_s : time (s) of the final state.
    mu : gravitational parameter (m^3/s^2).
    r_unmaneuvered : optional (K, 3) positions at the pass times without impulses: the passes
        before a plan's first impulse take them instead of being propagated.

    Returns
    -------
    r_pass (P, K, 3) positions at the pass times (m), final (P, 6) state at t_end_s, escape (P,)
    True where an impulse leaves a non-elliptic orbit (that plan's later states are NaN).
    """
    tau = np.ascontiguousarray(tau_s, dtype=np.float64)
    dv = np.ascontiguousarray(dv_rtn_mps, dtype=np.float64)
    t_pass = np.ascontiguousarray(t_pass_s, dtype=np.float64)
    if tau.ndim != 2 or dv.shape != (*tau.shape, 3):
        raise ValueError(f"tau must be (P, M) and dv (P, M, 3), got {tau.shape} and {dv.shape}")
    if t_pass.size > 1 and np.any(np.diff(t_pass) < 0):
        raise ValueError("t_pass_s must be ascending")
    n_plans = tau.shape[0]
    r_pass = np.empty((n_plans, t_pass.size, 3))
    final = np.empty((n_plans, 6))
    escape = np.empty(n_plans, dtype=np.bool_)
    known = np.zeros((0, 3)) if r_unmaneuvered is None else np.ascontiguousarray(r_unmaneuvered, dtype=np.float64)
    if known.shape not in ((0, 3), (t_pass.size, 3)):
        raise ValueError(f"r_unmaneuvered must be (K, 3) with K={t_pass.size}, got {known.shape}")
    _fly(np.ascontiguousarray(state0, dtype=np.float64), tau, dv, t_pass, float(t_end_s), float(mu), known, r_pass,
         final, escape)
    return r_pass, final, escape


__all__ = ["deviation_bound", "fly"]
