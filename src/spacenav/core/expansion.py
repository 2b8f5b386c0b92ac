"""States off a reference trajectory: the reference, plus the deviation carried by its state
transition matrix, plus two-body dynamics' terms beyond first order. Compiled, unit-free (m, m/s,
s, m^3/s^2).

This is the numerical propagator's model of a maneuvered trajectory
(:meth:`spacenav.propagation.numerical.NumericalPropagator.propagate`)::

    s(t) = s_ref(t) + Phi(t, te) y + C(t) [K(s0 + d, t) - K(s0, t) - Phi_K(t, t0) d]

with ``d = s(t0) - s0`` the deviation from the reference state ``s0`` at ``t0``, ``y = Phi(t0,
te)^-1 d``, ``K`` two-body propagation (Lagrange f and g, :mod:`spacenav.core.kepler`), ``Phi_K d``
the central difference of ``K`` along ``d`` (steps ``+- step d``; its error is of third order in
the deviation) and ``C(t)`` the change of axes from the two-body twin ``K(s0, t)``'s RTN frame to the
reference's (:func:`spacenav.core.frames.rtn_difference` and :func:`~spacenav.core.frames.from_rtn`:
the twin's plane does not regress).
The higher-order term is mostly geometric: a drift of s along the track is, in Cartesian
coordinates, also ``-s^2 / 2a`` along the radius (1.3 km a week after a 0.14 m/s burn at 500 km).
"""

from __future__ import annotations

import numba
import numpy as np

from .frames import from_rtn, rtn_difference
from .kepler import _propagate_one

#: relative size of the central difference that gives two-body dynamics' first-order deviation
DIFFERENCE_STEP = 1e-2


@numba.njit(cache=True)
def expansion_scratch(n_times):
    """Work arrays of :func:`expand_times` for up to n_times times: (dt (T,), anchors (T,), two-body
    states (4, T, 6), higher-order terms (T, 6))."""
    return (np.empty(n_times), np.empty(n_times, dtype=np.int64), np.empty((4, n_times, 6)),
            np.empty((n_times, 6)))


@numba.njit(cache=True)
def expand_times(table, index, t, rows, n, y, linear, beyond, reference0, d0, t0, mu, step, spacing, max_gap,
                 scratch, out):
    """One trajectory's states by the model of the module text at its n times t[:n] s (finite,
    ascending) into out[rows[:n]] (6,) each.

    table (U, 42): the reference's states and row-major transition matrices from its epoch ``te``;
    index (n,): each time's row in the table; y (6,): ``Phi(t0, te)^-1 d``; linear, beyond: whether
    the transition matrix's term is added (False: the reference) and the terms beyond first order;
    reference0, d0 (6,): the reference's state at t0 (s) and the deviation there; mu (m^3/s^2); step:
    the central difference's relative step (:data:`DIFFERENCE_STEP`); scratch: :func:`expansion_scratch`.

    spacing and max_gap (s): the higher-order terms are computed at every ``spacing``-th time and at
    both ends of each run of times no more than max_gap apart, and interpolated linearly in time
    between them in the RTN axes (where they are smooth: a secular part and a small orbital-period
    one); spacing 1 computes them at every time.
    """
    dt, anchors, kepler, local = scratch
    for p in range(n):
        k = index[p]
        r = rows[p]
        for i in range(6):
            value = table[k, i]
            if linear:
                for m in range(6):
                    value += table[k, 6 + 6 * i + m] * y[m]
            out[r, i] = value
    if not beyond or n == 0:
        return
    n_anchors = 0
    for p in range(n):
        if p % spacing == 0 or p == n - 1 or t[p] - t[p - 1] > max_gap or t[p + 1] - t[p] > max_gap:
            anchors[n_anchors] = p
            dt[n_anchors] = t[p] - t0
            n_anchors += 1
    starts = np.empty((4, 6))
    for i in range(6):
        starts[0, i] = reference0[i] + d0[i]
        starts[1, i] = reference0[i]
        starts[2, i] = reference0[i] + step * d0[i]
        starts[3, i] = reference0[i] - step * d0[i]
    for s in range(4):
        _propagate_one(starts[s, :3], starts[s, 3:], dt[:n_anchors], mu, kepler[s])
    moved = np.empty(6)
    between = np.empty(6)
    carried = np.empty(6)
    q = np.empty((3, 3))
    half = 0.5 / step
    for a in range(n_anchors):
        for i in range(6):  # moved less the first-order deviation: the twin plus the higher terms
            moved[i] = kepler[0, a, i] - (kepler[2, a, i] - kepler[3, a, i]) * half
        rtn_difference(kepler[1, a], moved, q, local[a])
    a = 0
    for p in range(n):
        while anchors[a] < p:
            a += 1
        if anchors[a] == p:
            for i in range(6):
                between[i] = local[a, i]
        else:  # between anchors a - 1 and a, in one run of close times
            w = (t[p] - t[anchors[a - 1]]) / (t[anchors[a]] - t[anchors[a - 1]])
            for i in range(6):
                between[i] = local[a - 1, i] + w * (local[a, i] - local[a - 1, i])
        from_rtn(table[index[p]], between, q, carried)
        r = rows[p]
        for i in range(6):
            out[r, i] += carried[i]


@numba.njit(cache=True)
def expanded_states(table, index, t, y, linear, beyond, reference0, d0, t0, mu, step, spacing, max_gap, out):
    """:func:`expand_times` for B trajectories at times t (B, T) s, each row's finite ones ascending
    (NaN: no time, a NaN row), into out (B, T, 6): index (B, T) the times' rows in the table; y,
    reference0, d0 (B, 6), t0 (B,), linear, beyond (B,) bool and spacing (B,) int per trajectory."""
    n_rows, n_times = t.shape
    scratch = expansion_scratch(n_times)
    times = np.empty(n_times)
    rows_of = np.empty(n_times, dtype=np.int64)
    table_rows = np.empty(n_times, dtype=np.int64)
    for b in range(n_rows):
        n = 0
        for j in range(n_times):
            if np.isfinite(t[b, j]):
                times[n], rows_of[n], table_rows[n] = t[b, j], j, index[b, j]
                n += 1
            else:
                out[b, j, :] = np.nan
        expand_times(table, table_rows, times, rows_of, n, y[b], linear[b], beyond[b], reference0[b], d0[b], t0[b],
                     mu, step, spacing[b], max_gap, scratch, out[b])


def beyond_first_order(reference0: np.ndarray, d0: np.ndarray, t0: np.ndarray, t: np.ndarray,
                       reference: np.ndarray, mu: float) -> np.ndarray:
    """Two-body dynamics' deviation beyond first order alone, (B, T, 6), in the axes of the reference
    states ``reference`` (B, T, 6) at times t (B, T) s, for deviations d0 (B, 6) from reference0
    (B, 6) at t0 (B,) (the last term of the module text)."""
    t = np.ascontiguousarray(t, dtype=float)
    n_rows, n_times = t.shape
    table = np.zeros((n_rows * n_times, 42))
    table[:, :6] = np.asarray(reference, dtype=float).reshape(-1, 6)
    index = np.arange(n_rows * n_times).reshape(n_rows, n_times)
    out = np.empty((n_rows, n_times, 6))
    expanded_states(table, index, t, np.zeros((n_rows, 6)), np.zeros(n_rows, dtype=np.bool_),
                    np.ones(n_rows, dtype=np.bool_), np.ascontiguousarray(reference0, dtype=float),
                    np.ascontiguousarray(d0, dtype=float), np.ascontiguousarray(t0, dtype=float), float(mu),
                    DIFFERENCE_STEP, np.ones(n_rows, dtype=np.int64), np.inf, out)
    return out - table[:, :6].reshape(n_rows, n_times, 6)
