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

The four two-body trajectories of the last term (the moved one, the twin, and the two of the
central difference) are given by their states at ``t0``, ``starts`` (4, 6). For one deviation
they start from ``s0 + d``, ``s0``, ``s0 + step d`` and ``s0 - step d`` (:func:`deviation_starts`).
For a plan's later segments they are the same four trajectories flown on through the plan's
later burns (:func:`chain_segments`): a segment's deviation then stays the sum of its burns'
(``y`` adds up), and its higher-order terms are those of the whole plan since its first burn.
Started afresh at a later burn instead, from that segment's whole deviation, they were 20 times
larger in error (3.2 m a week after two burns of 1.2 and 0.12 cm/s, against 0.15 m for the
first alone): the along-track drift since the first burn is, in Cartesian terms, a large
deviation whose second-order terms the two-body twin does not carry right.
"""

from __future__ import annotations

import numba
import numpy as np

from .frames import _rtn_rows, from_rtn, rtn_difference, to_rtn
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
def expand_times(table, index, t, rows, n, y, linear, beyond, starts, t0, mu, step, lattice, scratch, out):
    """One trajectory's states by the model of the module text at its n times t[:n] s (finite,
    ascending) into out[rows[:n]] (6,) each.

    table (U, 42): the reference's states and row-major transition matrices from its epoch ``te``
    (U, 6 without ``linear``: the states alone); index (n,): each time's row in the table; y (6,):
    ``Phi(t0, te)^-1 d``; linear, beyond: whether the transition matrix's term is added (False: the
    reference) and the terms beyond first order;
    starts (4, 6): the states at t0 (s) of the four two-body trajectories of the module text; mu
    (m^3/s^2); step: the central difference's relative step (:data:`DIFFERENCE_STEP`); scratch:
    :func:`expansion_scratch`.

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
def expanded_states(table, index, t, y, linear, beyond, starts, t0, mu, step, lattice, out):
    """:func:`expand_times` for B trajectories at times t (B, T) s, each row's finite ones ascending
    (NaN: no time, a NaN row), into out (B, T, 6): index (B, T) the times' rows in the table; y,
    starts (B, 4, 6), t0 (B,), linear, beyond (B,) bool and lattice (B,) s per trajectory."""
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
        expand_times(table, table_rows, times, rows_of, n, y[b], linear[b], beyond[b], starts[b], t0[b],
                     mu, step, lattice[b], scratch, out[b])


def beyond_first_order(starts: np.ndarray, t0: np.ndarray, t: np.ndarray, reference: np.ndarray,
                       mu: float) -> np.ndarray:
    """Two-body dynamics' deviation beyond first order alone, (B, T, 6), in the axes of the reference
    states ``reference`` (B, T, 6) at times t (B, T) s, for the four two-body trajectories starting
    from ``starts`` (B, 4, 6) at t0 (B,) s (the last term of the module text)."""
    t = np.ascontiguousarray(t, dtype=float)
    n_rows, n_times = t.shape
    table = np.ascontiguousarray(reference, dtype=float).reshape(-1, 6)  # (no transition matrices: none read)
    index = np.arange(n_rows * n_times).reshape(n_rows, n_times)
    out = np.empty((n_rows, n_times, 6))
    expanded_states(table, index, t, np.zeros((n_rows, 6)), np.zeros(n_rows, dtype=np.bool_),
                    np.ones(n_rows, dtype=np.bool_), np.ascontiguousarray(starts, dtype=float),
                    np.ascontiguousarray(t0, dtype=float), float(mu), DIFFERENCE_STEP, np.zeros(n_rows), out)
    return out - table.reshape(n_rows, n_times, 6)


@numba.njit(cache=True)
def deviation_starts(reference0, d0, step, out):
    """The four two-body trajectories' starts (B, 4, 6) for deviations d0 (B, 6) from the reference
    states reference0 (B, 6): ``s0 + d, s0, s0 + step d, s0 - step d`` into out."""
    for b in range(reference0.shape[0]):
        for i in range(6):
            out[b, 0, i] = reference0[b, i] + d0[b, i]
            out[b, 1, i] = reference0[b, i]
            out[b, 2, i] = reference0[b, i] + step * d0[b, i]
            out[b, 3, i] = reference0[b, i] - step * d0[b, i]


@numba.njit(cache=True)
def chain_segments(table0, seg_state, seg_t, mu, step, y, linear, starts):
    """The expansion's terms of plans' segments, each later segment carried on from the one before
    it (the module text): seg_state (P, S, 6) the segments' start states at seg_t (P, S) s, table0
    (P, S, 42) the reference's state and row-major transition matrix from its epoch te at each
    start. Writes y (P, S, 6), linear (P, S) bool and starts (P, S, 4, 6).

    Segments before a plan's first deviation are the reference's (linear False). The first
    deviating one (after the first burn) gets ``y = Phi(t0, te)^-1 d`` and :func:`deviation_starts`.
    Each later one, starting at t0 from s0: its burn ``b = s0 - m(t0)``, ``m`` the segment before's
    model; ``y`` adds ``Phi(t0, te)^-1 b``; the four two-body trajectories are flown on from the
    segment before's starts to t0, and the moved one and the two of the central difference get
    ``b`` (times 1, +step and -step), turned from the reference's RTN axes into the twin's."""
    n_plans, n_seg = seg_t.shape
    table1 = np.empty((1, 42))
    index1 = np.zeros(1, dtype=np.int64)
    time1 = np.empty(1)
    scratch = expansion_scratch(1)
    model = np.empty((1, 6))
    flown = np.empty((4, 1, 6))
    dt1 = np.empty(1)
    burn = np.empty(6)
    local = np.empty(6)
    turned = np.empty(6)
    q = np.empty((3, 3))
    for p in range(n_plans):
        deviating = False
        for s in range(n_seg):
            reference = table0[p, s, :6]
            phi = np.ascontiguousarray(table0[p, s, 6:]).reshape(6, 6)
            if not deviating:
                for i in range(6):
                    burn[i] = seg_state[p, s, i] - reference[i]
                deviating = False
                for i in range(6):
                    deviating = deviating or burn[i] != 0.0
                linear[p, s] = deviating
                if not deviating:
                    y[p, s, :] = 0.0
                    for k in range(4):
                        starts[p, s, k, :] = reference
                    continue
                y[p, s, :] = np.linalg.solve(phi, burn)
                deviation_starts(table0[p, s:s + 1, :6], burn.reshape(1, 6), step, starts[p, s:s + 1])
                continue
            # the segment before's model at t0, then this segment's burn
            table1[0, :] = table0[p, s, :]
            time1[0] = seg_t[p, s]
            expand_times(table1, index1, time1, index1, 1, y[p, s - 1], True, True, starts[p, s - 1],
                         seg_t[p, s - 1], mu, step, 0.0, scratch, model)
            for i in range(6):
                burn[i] = seg_state[p, s, i] - model[0, i]
            y[p, s, :] = y[p, s - 1] + np.linalg.solve(phi, burn)
            linear[p, s] = True
            dt1[0] = seg_t[p, s] - seg_t[p, s - 1]
            for k in range(4):
                _propagate_one(starts[p, s - 1, k, :3], starts[p, s - 1, k, 3:], dt1, mu, flown[k])
            to_rtn(reference, burn, q, local)  # the burn in the reference's RTN axes
            from_rtn(flown[1, 0], local, q, turned)  # ... put in the twin's
            for i in range(6):
                starts[p, s, 0, i] = flown[0, 0, i] + turned[i]
                starts[p, s, 1, i] = flown[1, 0, i]
                starts[p, s, 2, i] = flown[2, 0, i] + step * turned[i]
                starts[p, s, 3, i] = flown[3, 0, i] - step * turned[i]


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
