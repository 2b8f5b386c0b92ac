"""Evaluation of piecewise Taylor polynomials: a numerical trajectory's continuous output.

Unit-free. A trajectory integrated by a Taylor method is kept as one polynomial per step,
``x(t) = sum_k c_k (t - t0)^k`` in each component; this module evaluates them at many times by
Horner's rule (Knuth, *The Art of Computer Programming* vol. 2, 4.6.4), compiled: one pass per
time and component without temporary arrays.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def _value_at(coefficients, t0, lo, a, b, start, end, x, row):
    """One trajectory's value at time x into row (n,), by Horner's rule on the step of a..b (its
    steps in coefficients, t0, lo) that holds x; left as given outside [start, end] (or without
    steps). Returns 1 for a finite x outside, else 0."""
    if not (x >= start and x <= end):
        return 1 if np.isfinite(x) else 0
    if b == a:
        return 0
    s = a + np.searchsorted(lo[a:b], x, side="right") - 1
    if s < a:
        s = a
    dt = x - t0[s]
    order = coefficients.shape[0] - 1
    for c in range(row.shape[0]):
        value = coefficients[order, s, c]
        for i in range(order - 1, -1, -1):
            value = value * dt + coefficients[i, s, c]
        row[c] = value
    return 0


@numba.njit(cache=True)
def evaluate_covered(coefficients, t0, lo, t, start, end, out):
    """Values of piecewise step polynomials at times t (R,) into out (R, n), for the times within
    [start, end] that the steps cover (step k from lo[k] (S,) ascending, expanded at t0[k]); the
    others are left as given. Returns how many finite times fall outside [start, end]."""
    outside = 0
    for r in range(t.shape[0]):
        outside += _value_at(coefficients, t0, lo, 0, lo.shape[0], start, end, t[r], out[r])
    return outside


@numba.njit(cache=True)
def evaluate_many(coefficients, t0, lo, first, start, end, epoch, state0, which, t, out):
    """:func:`evaluate_covered` for several trajectories kept side by side: row r of t (R,) on
    trajectory which[r], whose steps are first[k]..first[k + 1] of coefficients (order + 1, S, n),
    t0 (S,) and lo (S,), covering [start[k], end[k]]; at its epoch[k] the state state0[k] (n,)
    exactly. Times outside their trajectory's cover are left as given; returns how many (finite)."""
    outside = 0
    for r in range(t.shape[0]):
        k = which[r]
        if t[r] == epoch[k]:
            for c in range(out.shape[1]):
                out[r, c] = state0[k, c]
        else:
            outside += _value_at(coefficients, t0, lo, first[k], first[k + 1], start[k], end[k], t[r], out[r])
    return outside
