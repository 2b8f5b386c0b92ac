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
