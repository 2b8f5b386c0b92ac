"""Evaluation of piecewise Taylor polynomials: a numerical trajectory's continuous output.

Unit-free. A trajectory integrated by a Taylor method is kept as one polynomial per step,
``x(t) = sum_k c_k (t - t0)^k`` in each component; this module evaluates them at many times by
Horner's rule (Knuth, *The Art of Computer Programming* vol. 2, 4.6.4), compiled: one pass per
time and component without temporary arrays.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def evaluate_covered(coefficients, t0, lo, t, start, end, out):
    """Values of piecewise step polynomials at times t (R,) into out (R, n), for the times within
    [start, end] that the steps cover (step k from lo[k] (S,) ascending, expanded at t0[k]); the
    others are left as given. Returns how many finite times fall outside [start, end]."""
    n_steps = lo.shape[0]
    outside = 0
    for r in range(t.shape[0]):
        x = t[r]
        if not (x >= start and x <= end):
            if np.isfinite(x):
                outside += 1
            continue
        if n_steps == 0:
            continue
        k = np.searchsorted(lo, x, side="right") - 1
        if k < 0:
            k = 0
        dt = x - t0[k]
        order = coefficients.shape[0] - 1
        for c in range(out.shape[1]):
            value = coefficients[order, k, c]
            for i in range(order - 1, -1, -1):
                value = value * dt + coefficients[i, k, c]
            out[r, c] = value
    return outside


@numba.njit(cache=True)
def evaluate_many(coefficients, t0, lo, first, start, end, epoch, state0, which, t, out):
    """:func:`evaluate_covered` for several trajectories kept side by side: row r of t (R,) on
    trajectory which[r], whose steps are first[k]..first[k + 1] of coefficients (order + 1, S, n),
    t0 (S,) and lo (S,), covering [start[k], end[k]]; at its epoch[k] the state state0[k] (n,)
    exactly. Times outside their trajectory's cover are left as given; returns how many (finite)."""
    outside = 0
    order = coefficients.shape[0] - 1
    for r in range(t.shape[0]):
        k = which[r]
        x = t[r]
        if x == epoch[k]:
            for c in range(out.shape[1]):
                out[r, c] = state0[k, c]
            continue
        if not (x >= start[k] and x <= end[k]):
            if np.isfinite(x):
                outside += 1
            continue
        a, b = first[k], first[k + 1]
        if b == a:
            continue
        s = a + np.searchsorted(lo[a:b], x, side="right") - 1
        if s < a:
            s = a
        dt = x - t0[s]
        for c in range(out.shape[1]):
            value = coefficients[order, s, c]
            for i in range(order - 1, -1, -1):
                value = value * dt + coefficients[i, s, c]
            out[r, c] = value
    return outside
