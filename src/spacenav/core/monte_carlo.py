"""Two-body Monte Carlo kernel: closest approach of sampled state pairs over a time window.

Unit-free numeric core (m, m/s, s, float64 ndarrays, no I/O). For each trial the
two sampled states (given at TCA, t = 0) are propagated in two-body motion with
:func:`spacenav.core.kepler._propagate_one` (Lagrange f and g), and the minimum
distance over the grid's span ``[times[0], times[-1]]`` is found as follows.

The distance rho(t) between the objects has a local minimum where the range-rate
function f(t) = dr . dv (rho times rho') crosses zero upwards. On the grid f and
f' = |dv|^2 + dr . da are exact (da from point-mass gravity):

1. a step whose ends have f < 0 then f > 0 brackets a minimum;
2. a step whose ends have the same sign of f can still hide a minimum-maximum
   pair; the cubic Hermite interpolant of f (values and slopes at both ends)
   shows it, and its extremum, checked with the exact f, splits off a bracket;
3. each bracket is refined by safeguarded Newton on f (bisection whenever a
   Newton step would leave the bracket) with exact two-body states, to
   ``TIME_TOL``;
4. the result is the smallest of the refined minima and of the distances at the
   grid points (the window's ends included, where the minimum can lie).

The grid must be fine enough that f changes sign at most once per step away from
near-tangencies (the caller spaces it by the orbits' angular motion). This is
the closest-approach search of CARA's two-body Monte Carlo (Hall et al.,
``Pc_MC_Kep2body_parallel.m`` in NASA CARA_Analysis_Tools, which brackets the
extrema of rho^2 on bins and refines them), written independently.
"""

from __future__ import annotations

import numba
import numpy as np

from .kepler import _propagate_one

TIME_TOL = 1e-7  #: s, convergence of the time of a refined minimum
MAX_ITER = 100  #: safeguarded-Newton iterations per bracket (bisection alone needs < 80)
CHUNK = 256  #: trials per parallel work item (each item allocates its own buffers)


@numba.njit(cache=True, inline="always")
def _range_terms(x1, x2, mu):
    """Squared distance (m^2), f = dr . dv (m^2/s) and f' = |dv|^2 + dr . da (m^2/s^2).

    x1, x2 : (6,) states (m, m/s); dr = r2 - r1 and so on.
    """
    r1 = np.sqrt(x1[0] * x1[0] + x1[1] * x1[1] + x1[2] * x1[2])
    r2 = np.sqrt(x2[0] * x2[0] + x2[1] * x2[1] + x2[2] * x2[2])
    k1 = mu / (r1 * r1 * r1)
    k2 = mu / (r2 * r2 * r2)
    d2 = 0.0
    f = 0.0
    fp = 0.0
    for j in range(3):
        dr = x2[j] - x1[j]
        dv = x2[3 + j] - x1[3 + j]
        da = -k2 * x2[j] + k1 * x1[j]
        d2 += dr * dr
        f += dr * dv
        fp += dv * dv + dr * da
    return d2, f, fp


@numba.njit(cache=True)
def _hermite_extremum(fa, fb, sa, sb):
    """Interior extremum s in (0, 1) of the cubic Hermite p(s) with p(0) = fa, p(1) = fb,
    p'(0) = sa, p'(1) = sb (slopes per unit s), where p takes the sign opposite to fa
    (fa and fb having the same sign); -1 when there is none."""
    # p'(s) = a s^2 + b s + c
    a = 6.0 * (fa - fb) + 3.0 * (sa + sb)
    b = -6.0 * (fa - fb) - 4.0 * sa - 2.0 * sb
    c = sa
    best_s = -1.0
    best_v = 0.0
    for k in range(2):
        if a == 0.0:
            if k == 1 or b == 0.0:
                break
            s = -c / b
        else:
            disc = b * b - 4.0 * a * c
            if disc < 0.0:
                break
            root = np.sqrt(disc)
            s = (-b - root) / (2.0 * a) if k == 0 else (-b + root) / (2.0 * a)
        if 0.0 < s < 1.0:
            s2 = s * s
            s3 = s2 * s
            v = ((2.0 * s3 - 3.0 * s2 + 1.0) * fa + (s3 - 2.0 * s2 + s) * sa
                 + (-2.0 * s3 + 3.0 * s2) * fb + (s3 - s2) * sb)
            if v * fa < 0.0 and abs(v) > best_v:
                best_s = s
                best_v = abs(v)
    return best_s


@numba.njit(cache=True)
def _state_at(x, t, mu, one_t, one_out):
    """Two-body state (6,) at time t (s) from state x (6,) at t = 0, in one_out[0]."""
    one_t[0] = t
    _propagate_one(x[:3], x[3:], one_t, mu, one_out)
    return one_out[0]


@numba.njit(cache=True)
def _refine(x1, x2, lo, hi, f_lo, f_hi, mu, one_t, one1, one2):
    """Minimum of the distance in a bracket [lo, hi] with f(lo) < 0 < f(hi).

    Safeguarded Newton on f with exact states; returns (time, squared distance)."""
    t = lo - f_lo * (hi - lo) / (f_hi - f_lo)  # regula falsi start
    d2 = np.inf
    for _ in range(MAX_ITER):
        s1 = _state_at(x1, t, mu, one_t, one1)
        s2 = _state_at(x2, t, mu, one_t, one2)
        d2, f, fp = _range_terms(s1, s2, mu)
        if f < 0.0:
            lo = t
        else:
            hi = t
        t_new = t - f / fp if fp > 0.0 else 0.5 * (lo + hi)
        if not lo < t_new < hi:
            t_new = 0.5 * (lo + hi)
        if abs(t_new - t) < TIME_TOL or f == 0.0:
            break
        t = t_new
    return t, d2


@numba.njit(cache=True)
def _closest_one(x1, x2, times, mu, grid1, grid2, one_t, one1, one2):
    """(minimum distance, its time, distance at times[0]) for one pair of states at TCA."""
    _propagate_one(x1[:3], x1[3:], times, mu, grid1)
    _propagate_one(x2[:3], x2[3:], times, mu, grid2)
    if np.isnan(grid1[0, 0]) or np.isnan(grid2[0, 0]):
        return np.nan, np.nan, np.nan  # a non-elliptic state
    d2_a, f_a, fp_a = _range_terms(grid1[0], grid2[0], mu)
    d_start = np.sqrt(d2_a)
    best_d2 = d2_a
    best_t = times[0]
    for k in range(1, times.shape[0]):
        d2_b, f_b, fp_b = _range_terms(grid1[k], grid2[k], mu)
        if d2_b < best_d2:
            best_d2 = d2_b
            best_t = times[k]
        t_a = times[k - 1]
        t_b = times[k]
        lo = hi = 0.0
        f_lo = f_hi = 0.0
        bracket = False
        if f_a < 0.0 < f_b:
            lo, hi, f_lo, f_hi = t_a, t_b, f_a, f_b
            bracket = True
        elif f_a * f_b > 0.0:
            h = t_b - t_a
            s = _hermite_extremum(f_a, f_b, fp_a * h, fp_b * h)
            if s > 0.0:
                t_e = t_a + s * h
                f_e = _range_terms(_state_at(x1, t_e, mu, one_t, one1), _state_at(x2, t_e, mu, one_t, one2),
                                   mu)[1]
                if f_a > 0.0 and f_e < 0.0:  # dip: minimum where f comes back up
                    lo, hi, f_lo, f_hi = t_e, t_b, f_e, f_b
                    bracket = True
                elif f_a < 0.0 and f_e > 0.0:  # hump: minimum where f first goes up
                    lo, hi, f_lo, f_hi = t_a, t_e, f_a, f_e
                    bracket = True
        if bracket:
            t_min, d2_min = _refine(x1, x2, lo, hi, f_lo, f_hi, mu, one_t, one1, one2)
            if d2_min < best_d2:
                best_d2 = d2_min
                best_t = t_min
        d2_a, f_a, fp_a = d2_b, f_b, fp_b
    return np.sqrt(best_d2), best_t, d_start


@numba.njit(cache=True, parallel=True)
def closest_approach(states1, states2, times, mu, d_min, t_min, d_start):
    """Minimum distance over a window for many pairs of two-body trajectories.

    Parameters
    ----------
    states1, states2 : (N, 6) arrays
        Sampled states of the two objects at TCA (t = 0), m and m/s, inertial.
    times : (G,) array, G >= 2
        Increasing grid times (s from TCA); the window is [times[0], times[-1]].
    mu : float
        Gravitational parameter (m^3/s^2).
    d_min, t_min, d_start : (N,) arrays, filled
        Minimum distance (m) over the window, its time (s), and the distance at
        the window's start (m). NaN for a pair with a non-elliptic state.

    Trials are independent (parallel over chunks of ``CHUNK``), so the result does
    not depend on the thread count.
    """
    n = states1.shape[0]
    g = times.shape[0]
    n_chunks = (n + CHUNK - 1) // CHUNK
    for c in numba.prange(n_chunks):
        grid1 = np.empty((g, 6))
        grid2 = np.empty((g, 6))
        one_t = np.empty(1)
        one1 = np.empty((1, 6))
        one2 = np.empty((1, 6))
        for i in range(c * CHUNK, min(n, (c + 1) * CHUNK)):
            d, t, d0 = _closest_one(states1[i], states2[i], times, mu, grid1, grid2, one_t, one1, one2)
            d_min[i] = d
            t_min[i] = t
            d_start[i] = d0
