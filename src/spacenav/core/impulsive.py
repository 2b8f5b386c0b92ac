"""Two-body flight of impulsive maneuver plans, one compiled loop per batch (unit-free: m, m/s, s).

A plan is M impulses at times tau (ascending), each an RTN dv applied to the state just before
it (R along the position, N along r x v, T = N x R; :func:`spacenav.core.frames.rtn_basis`).
Between impulses the motion is Keplerian (:func:`spacenav.core.kepler.propagate`'s Lagrange
f and g solver: ``segment_grid`` gives its states bit for bit; ``fly`` solves several times per
call from one state, warm-started, and agrees with it to the solver's tolerance, 1e-4 m in the
tests). The auto agent's known-conjunction model flies hundreds of thousands of plans per
situation through ``fly``: its reward costs ~2.5 us per plan against ~5 us with the NumPy form of
the same steps (2 impulses, 12 passes: the flight itself ~1.7 us, ~100 ns per Kepler solve).
"""

from __future__ import annotations

import numba
import numpy as np

from .frames import _rtn_rows
from .kepler import _propagate_one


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


@numba.njit(cache=True)
def _segment_grid(seg_state, seg_t, t, k_start, nominal, mu, out):
    n_plans, n_seg = seg_t.shape
    n_grid = t.shape[0]
    dt = np.empty(n_grid)
    for p in range(n_plans):
        k = k_start[p]
        out[p, :k] = np.nan
        while k < n_grid and t[k] < seg_t[p, 1]:  # before the first impulse: the unmaneuvered state
            out[p, k] = nominal[k]
            k += 1
        for j in range(1, n_seg):
            end = seg_t[p, j + 1] if j + 1 < n_seg else np.inf
            n = 0
            while k + n < n_grid and t[k + n] < end:
                dt[n] = t[k + n] - seg_t[p, j]
                n += 1
            if n:
                _propagate_one(seg_state[p, j, :3], seg_state[p, j, 3:], dt[:n], mu, out[p, k:k + n])
            k += n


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


def segment_grid(seg_state: np.ndarray, seg_t_s: np.ndarray, t_grid_s: np.ndarray, k_start: np.ndarray,
                 nominal: np.ndarray, mu: float) -> np.ndarray:
    """States (P, K, 6) of P piecewise-Keplerian trajectories on a time grid (m, m/s).

    Parameters
    ----------
    seg_state : (P, S, 6) state at the start of each segment: the initial state, then the state
        just after each impulse.
    seg_t_s : (P, S) segment start times (s), ascending, seg_t_s[:, 0] = 0.
    t_grid_s : (K,) ascending grid times (s).
    k_start : (P,) first grid point wanted per plan (earlier rows are NaN).
    nominal : (K, 6) the states without impulses on the grid (used before the first impulse).
    mu : gravitational parameter (m^3/s^2).

    A grid point at an impulse time takes the post-impulse state. The same states as
    ``Environment`` builds segment by segment with a two-body propagator.
    """
    seg_state = np.ascontiguousarray(seg_state, dtype=np.float64)
    seg_t = np.ascontiguousarray(seg_t_s, dtype=np.float64)
    t_grid = np.ascontiguousarray(t_grid_s, dtype=np.float64)
    if seg_t.ndim != 2 or seg_t.shape[1] < 2 or seg_state.shape != (*seg_t.shape, 6):
        raise ValueError(f"seg_state must be (P, S, 6) and seg_t (P, S) with S >= 2, got {seg_state.shape} "
                         f"and {seg_t.shape}")
    out = np.empty((seg_t.shape[0], t_grid.size, 6))
    _segment_grid(seg_state, seg_t, t_grid, np.ascontiguousarray(k_start, dtype=np.int64),
                  np.ascontiguousarray(nominal, dtype=np.float64), float(mu), out)
    return out


__all__ = ["fly", "segment_grid"]
