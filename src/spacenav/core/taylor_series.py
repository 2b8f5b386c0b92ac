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
def _horner_rows(coefficients, t0, step, t, out):
    order = coefficients.shape[0] - 1
    for r in range(t.shape[0]):
        s = step[r]
        dt = t[r] - t0[s]
        for c in range(coefficients.shape[2]):
            value = coefficients[order, s, c]
            for k in range(order - 1, -1, -1):
                value = value * dt + coefficients[k, s, c]
            out[r, c] = value


def evaluate_steps(coefficients: np.ndarray, t0: np.ndarray, step: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Values (R, n) of step polynomials at times t (R,).

    Parameters
    ----------
    coefficients : (order + 1, S, n) Taylor coefficients of S steps and n components, lowest order first.
    t0 : (S,) each step's expansion time.
    step : (R,) the step that holds each time (an index into S).
    t : (R,) the times.
    """
    t = np.ascontiguousarray(t, dtype=np.float64)
    out = np.empty((t.size, coefficients.shape[2]))
    _horner_rows(coefficients, np.ascontiguousarray(t0, dtype=np.float64),
                 np.ascontiguousarray(step, dtype=np.int64), t, out)
    return out
