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

from .frames import _rtn_rows, from_rtn, rtn_difference
from .kepler import _propagate_one

#: relative size of the central difference that gives two-body dynamics' first-order deviation
DIFFERENCE_STEP = 1e-2


@numba.njit(cache=True)
def expansion_scratch(n_times):
    """Work arrays of :func:`expand_times` for up to n_times times: (node times (2T + 2,), node
    numbers (2T + 2,), two-body states (4, 2T + 2, 6), higher-order terms (2T + 2, 6))."""
    size = 2 * n_times + 2
    return (np.empty(size), np.empty(size, dtype=np.int64), np.empty((4, size, 6)), np.empty((size, 6)))


@numba.njit(cache=True)
def expand_times(table, index, t, rows, n, y, linear, beyond, reference0, d0, t0, mu, step, lattice, scratch, out):
    """One trajectory's states by the model of the module text at its n times t[:n] s (finite,
    ascending) into out[rows[:n]] (6,) each.

    table (U, 42): the reference's states and row-major transition matrices from its epoch ``te``
    (U, 6 without ``linear``: the states alone); index (n,): each time's row in the table; y (6,):
    ``Phi(t0, te)^-1 d``; linear, beyond: whether the transition matrix's term is added (False: the
    reference) and the terms beyond first order;
    reference0, d0 (6,): the reference's state at t0 (s) and the deviation there; mu (m^3/s^2); step:
    the central difference's relative step (:data:`DIFFERENCE_STEP`); scratch: :func:`expansion_scratch`.

    lattice (s): 0 computes the higher-order terms at every time; else at the nodes ``t0 + i
    lattice`` around the times, and interpolates them linearly in time between the two around
    each time, in the RTN axes (where they are smooth: a secular part growing as the square of the
    time and a small orbital-period part).
    """
    node_dt, node, kepler, local = scratch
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
    n_nodes = 0
    for p in range(n):
        if lattice <= 0.0:
            node_dt[n_nodes] = t[p] - t0
            n_nodes += 1
            continue
        first = int(np.floor((t[p] - t0) / lattice))
        for j in (first, first + 1):  # the times ascend: so do their nodes
            if n_nodes == 0 or node[n_nodes - 1] < j:
                node[n_nodes] = j
                node_dt[n_nodes] = j * lattice
                n_nodes += 1
    starts = np.empty((4, 6))
    for i in range(6):
        starts[0, i] = reference0[i] + d0[i]
        starts[1, i] = reference0[i]
        starts[2, i] = reference0[i] + step * d0[i]
        starts[3, i] = reference0[i] - step * d0[i]
    for s in range(4):
        _propagate_one(starts[s, :3], starts[s, 3:], node_dt[:n_nodes], mu, kepler[s])
    moved = np.empty(6)
    between = np.empty(6)
    carried = np.empty(6)
    q = np.empty((3, 3))
    half = 0.5 / step
    for a in range(n_nodes):
        for i in range(6):  # moved less the first-order deviation: the twin plus the higher terms
            moved[i] = kepler[0, a, i] - (kepler[2, a, i] - kepler[3, a, i]) * half
        rtn_difference(kepler[1, a], moved, q, local[a])
    a = 0
    for p in range(n):
        if lattice <= 0.0:
            for i in range(6):
                between[i] = local[p, i]
        else:
            first = int(np.floor((t[p] - t0) / lattice))
            while node[a] < first:
                a += 1
            w = (t[p] - t0 - first * lattice) / lattice
            for i in range(6):
                between[i] = local[a, i] + w * (local[a + 1, i] - local[a, i])
        from_rtn(table[index[p]], between, q, carried)
        r = rows[p]
        for i in range(6):
            out[r, i] += carried[i]


@numba.njit(cache=True)
def expanded_states(table, index, t, y, linear, beyond, reference0, d0, t0, mu, step, lattice, out):
    """:func:`expand_times` for B trajectories at times t (B, T) s, each row's finite ones ascending
    (NaN: no time, a NaN row), into out (B, T, 6): index (B, T) the times' rows in the table; y,
    reference0, d0 (B, 6), t0 (B,), linear, beyond (B,) bool and lattice (B,) s per trajectory."""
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
                     mu, step, lattice[b], scratch, out[b])


def beyond_first_order(reference0: np.ndarray, d0: np.ndarray, t0: np.ndarray, t: np.ndarray,
                       reference: np.ndarray, mu: float) -> np.ndarray:
    """Two-body dynamics' deviation beyond first order alone, (B, T, 6), in the axes of the reference
    states ``reference`` (B, T, 6) at times t (B, T) s, for deviations d0 (B, 6) from reference0
    (B, 6) at t0 (B,) (the last term of the module text)."""
    t = np.ascontiguousarray(t, dtype=float)
    n_rows, n_times = t.shape
    table = np.ascontiguousarray(reference, dtype=float).reshape(-1, 6)  # (no transition matrices: none read)
    index = np.arange(n_rows * n_times).reshape(n_rows, n_times)
    out = np.empty((n_rows, n_times, 6))
    expanded_states(table, index, t, np.zeros((n_rows, 6)), np.zeros(n_rows, dtype=np.bool_),
                    np.ones(n_rows, dtype=np.bool_), np.ascontiguousarray(reference0, dtype=float),
                    np.ascontiguousarray(d0, dtype=float), np.ascontiguousarray(t0, dtype=float), float(mu),
                    DIFFERENCE_STEP, np.zeros(n_rows), out)
    return out - table.reshape(n_rows, n_times, 6)


@numba.njit(cache=True)
def higher_order_extent(beyond, reference, t):
    """How large higher-order terms beyond (B, T, 6) are at times t (B, T) s, ``reference`` (B, T, 6)
    the reference states there, and how large their orbital-period part is over t[:, 1:] (an
    orbit's samples): (size (B, 2), the largest |position| (m) and |velocity| (m/s) over all T;
    periodic (B, 2), the largest departure of their RTN components (the reference's axes) from a
    least-squares line in time over t[:, 1:], position and velocity)."""
    n_rows, n_times = t.shape
    size = np.zeros((n_rows, 2))
    periodic = np.zeros((n_rows, 2))
    q = np.empty((3, 3))
    f = np.empty((n_times, 6))
    for b in range(n_rows):
        for j in range(n_times):
            for part in range(2):
                c = 3 * part
                norm = np.sqrt(beyond[b, j, c] ** 2 + beyond[b, j, c + 1] ** 2 + beyond[b, j, c + 2] ** 2)
                size[b, part] = max(size[b, part], norm)
        mean_t = 0.0
        for j in range(1, n_times):
            mean_t += t[b, j]
            _rtn_rows(reference[b, j], q)
            for part in range(2):
                c = 3 * part
                for i in range(3):
                    f[j, c + i] = (q[i, 0] * beyond[b, j, c] + q[i, 1] * beyond[b, j, c + 1]
                                   + q[i, 2] * beyond[b, j, c + 2])
        mean_t /= n_times - 1
        spread = 0.0
        for j in range(1, n_times):
            spread += (t[b, j] - mean_t) ** 2
        for c in range(6):
            mean_f = 0.0
            moment = 0.0
            for j in range(1, n_times):
                mean_f += f[j, c]
                moment += (t[b, j] - mean_t) * f[j, c]
            mean_f /= n_times - 1
            slope = moment / spread if spread > 0.0 else 0.0
            for j in range(1, n_times):
                departure = abs(f[j, c] - mean_f - (t[b, j] - mean_t) * slope)
                periodic[b, c // 3] = max(periodic[b, c // 3], departure)
    return size, periodic


@numba.njit(cache=True)
def lattice_steps(mean_motion, size, periodic, span, budget, shortest, coarse_nodes):
    """The lattice steps of the numerical propagator's screening (the rule is in
    ``NumericalPropagator._lattice``) for B rows: mean motion (B,) rad/s, the higher-order terms'
    size and orbital-period amplitude (B, 2) (position m, velocity m/s), their span (B,) s, the
    position error allowed (m), the shortest useful step (s) and the coarse lattice's nodes. Returns
    (the step (B,) s, 0 for every time; the first look's coarse step (B,) s; its error (B, 2), m and
    m/s, 0 where the two lattices are the same)."""
    n_rows = mean_motion.shape[0]
    step = np.empty(n_rows)
    coarse_step = np.empty(n_rows)
    error = np.zeros((n_rows, 2))
    for b in range(n_rows):
        span_b = max(span[b], 0.0)
        coarse = span_b / coarse_nodes
        bound_r = 2.0 * periodic[b, 0] + 0.75 * size[b, 0] / coarse_nodes**2
        bound_v = 2.0 * periodic[b, 1] + 0.75 * size[b, 1] / coarse_nodes**2
        coarse_ok = bound_r <= budget
        fine = min(np.sqrt(8.0 * budget / max(periodic[b, 0], 1e-300)) / 2.0, 0.5) / mean_motion[b]
        fine = min(fine, span_b * np.sqrt(budget / (0.75 * max(size[b, 0], 1e-300))))
        own = max(coarse, fine) if coarse_ok else fine
        step[b] = own if own >= shortest else 0.0
        coarse_step[b] = step[b]
        if not coarse_ok and coarse >= shortest:  # the first look's lattice differs
            coarse_step[b] = coarse
            error[b, 0] = bound_r + budget
            error[b, 1] = 2.0 * bound_v
    return step, coarse_step, error
