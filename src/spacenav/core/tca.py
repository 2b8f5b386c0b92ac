"""Exact times of closest approach, one compiled loop (unit-free: s, m, m/s).

The engine's TCA refinement (``Environment._refine``: safeguarded Newton on the range-rate function
f = dr . dv, f' = |dv|^2 + dr . da, from the screening kernel's bracket), candidate by candidate,
for two kinds of trajectories:

- :func:`refine_two_body`: the protected object and every other object on Kepler orbits; each state
  propagated from one close to the TCA (the protected one from its segment's start to the first
  guess, the other object from its grid state before it) instead of from the segment's start at
  every step, so each Newton step costs two short Kepler solves;
- :func:`refine_expanded`: numerically integrated trajectories (the numerical propagator): the
  other object's state by Horner's rule on its Taylor steps, the protected one by the expansion of
  :mod:`spacenav.core.expansion` around its reference (Horner's rule for the reference and its
  transition matrix, four Kepler solves for the higher-order terms).

Both run the same Newton steps: the helpers take a candidate's ``source`` of states, a tuple that
:func:`_states_at` reads one way or the other. The accelerations in f' are two-body (f' only steers
Newton's steps; the TCA is the root of f of the states themselves).
"""

from __future__ import annotations

import contextlib
import warnings

import numba
import numpy as np
from numba.core import types
from numba.core.errors import NumbaIRAssumptionWarning
from numba.extending import overload

from .distance_minima import KIND_BRACKET
from .expansion import expand_times, expansion_scratch
from .kepler import _orbit_constants, _propagate_one, _state_near
from .taylor_series import evaluate_many


@contextlib.contextmanager
def quiet_compilation(kernel):
    """A context for calling ``kernel`` (:func:`refine_two_body` or :func:`refine_expanded`): until it
    has been compiled in this process, numba's NumbaIRAssumptionWarning is ignored. Compiling their
    inlined state sources (without numba's cache) raises it, numba's "internal pedantic check" on its
    inliner's variable scopes; the compiled code is not affected (the same results, bit for bit, as
    the code before the sources were inlined). Only that warning, only then."""
    if kernel.signatures:
        yield
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumbaIRAssumptionWarning)
        yield


#: samples of the true f across a grid step when the bracket does not hold a zero of it
BRACKET_SAMPLES = 65
#: Newton steps at most
MAX_STEPS = 60
#: free Newton steps from the first guess (none outside the bracket, f' > 0) before the safeguarded
#: search takes over
FREE_STEPS = 8


@numba.njit(cache=True, inline="always")
def _state_or_copy(s0, k, dt, mu, out):
    if dt == 0.0:
        for i in range(6):
            out[0, i] = s0[i]
    else:
        _state_near(s0[:3], s0[3:], k, dt, mu, out, 0)


def _states_at(source, t, mu, p, o):
    """The protected state into p[0] and the other object's into o[0] (6,) at time t (s) from a
    candidate's ``source``: compiled only (:func:`_kepler_states` or :func:`_expanded_states`,
    chosen by the source's kind)."""
    raise NotImplementedError("compiled only")


def _kepler_states(source, t, mu, p, o):
    """``source`` = (p0, kp, tp, o0, ko, to): the protected state propagated from p0 (6,) given at
    tp s (its Kepler constants kp), the other from o0 at to (constants ko); a state given at t
    itself is copied (what the propagation over dt = 0 gives, bit for bit)."""
    p0, kp, tp, o0, ko, to = source
    _state_or_copy(p0, kp, t - tp, mu, p)
    _state_or_copy(o0, ko, t - to, mu, o)


@numba.njit(cache=True)
def _expanded_states(source, t, mu, p, o):
    """``source`` = (reference, segment, others, k, scratch): reference = the protected reference's
    Taylor steps with its transition matrices (42 components) and others the other objects', each as
    :func:`spacenav.core.taylor_series.evaluate_many` takes them, k the object's number; segment =
    (y, linear, starts, t0) of the candidate's segment as :func:`spacenav.core.expansion.expand_times`
    takes them (higher-order terms wherever there is a deviation, at every time); scratch = (table
    (1, 42), index (1,), times (1,), expansion scratch, difference step, which (1,))."""
    reference, segment, others, k, scratch = source
    table, index, times, work, step, which = scratch
    times[0] = t
    which[0] = 0
    if evaluate_many(reference[0], reference[1], reference[2], reference[3], reference[4], reference[5],
                     reference[6], reference[7], which, times, table):
        table[0, :] = np.nan  # outside the integrated interval (the engine checks before)
    y, linear, starts, seg_t0 = segment
    expand_times(table, index, times, index, 1, y, linear, linear, starts, seg_t0, mu, step, 0.0, work, p)
    which[0] = k
    if evaluate_many(others[0], others[1], others[2], others[3], others[4], others[5], others[6], others[7], which,
                     times, o):
        o[0, :] = np.nan


def _call_expanded_states(source, t, mu, p, o):
    _expanded_states(source, t, mu, p, o)


@overload(_states_at, inline="always", jit_options={"cache": True})
def _states_at_overload(source, t, mu, p, o):
    """Inlined where it is called: two-body's few lines in the Newton loop itself (as fast as before
    the split), the expansion's longer body as a call. (numba's IR inliner then warns, once per
    compilation, NumbaIRAssumptionWarning, "an internal pedantic check", about the inlined
    variables' scopes: :func:`quiet_compilation`.)"""
    if isinstance(source.types[0], types.BaseTuple):  # (reference, segment, other, scratch)
        return _call_expanded_states
    return _kepler_states


@numba.njit(cache=True, inline="always")
def _range_rate(source, t, mu, p, o):
    """f = dr . dv and f' = |dv|^2 + dr . da at time t (s), the states from ``source``
    (:func:`_states_at`) into p[0] and o[0], the accelerations two-body."""
    _states_at(source, t, mu, p, o)
    rp = np.sqrt(p[0, 0] ** 2 + p[0, 1] ** 2 + p[0, 2] ** 2)
    ro = np.sqrt(o[0, 0] ** 2 + o[0, 1] ** 2 + o[0, 2] ** 2)
    gp = mu / (rp * rp * rp)
    go = mu / (ro * ro * ro)
    f = 0.0
    fp = 0.0
    for i in range(3):
        dr = o[0, i] - p[0, i]
        dv = o[0, 3 + i] - p[0, 3 + i]
        f += dr * dv
        fp += dv * dv + dr * (gp * p[0, i] - go * o[0, i])
    return f, fp


@numba.njit(cache=True)
def _free_newton(source, lo, hi, t, mu, tolerance, p, o, t_out, c):
    """Newton steps on f from t while they stay in [lo, hi] with f' > 0 (at most ``FREE_STEPS``).
    Converged (a step below the tolerance): t_out[c] = the last t, its states in p, o, True."""
    for _ in range(FREE_STEPS):
        f, fp = _range_rate(source, t, mu, p, o)
        if not fp > 0.0:
            return False
        step = f / fp
        if abs(step) < tolerance:
            t_out[c] = t
            return True
        t -= step
        if not lo <= t <= hi:
            return False
    return False


@numba.njit(cache=True)
def _states_near_guess(plan_c, obj_c, seg_c, t, seg_state, seg_t, t_grid, obj_grid, h, mu, dt1, p, p0, o0):
    """The states every Newton step of one candidate propagates from: the protected one (plan_c,
    segment seg_c of seg_state (P, S, 6), seg_t (P, S) s) at the first guess t (s) into p0 (6,)
    (p (1, 6) and dt1 (1,) are scratch), and the other object's grid state (obj_grid (N, K, 6),
    grid t_grid (K,) of step h s) at or before t into o0 (6,). Returns (both elliptic, the Kepler
    constants of p0 and of o0, the time of o0 in s)."""
    dt1[0] = t - seg_t[plan_c, seg_c]
    _propagate_one(seg_state[plan_c, seg_c, :3], seg_state[plan_c, seg_c, 3:], dt1, mu, p)
    for i in range(6):
        p0[i] = p[0, i]
    last = t_grid.shape[0] - 1
    k = min(max(int(t / h), 0), last)
    while k > 0 and t_grid[k] > t:
        k -= 1
    while k < last and t_grid[k + 1] <= t:
        k += 1
    for i in range(6):
        o0[i] = obj_grid[obj_c, k, i]
    ok_p, kp = _orbit_constants(p0[:3], p0[3:], mu)
    ok_o, ko = _orbit_constants(o0[:3], o0[3:], mu)
    return ok_p and ok_o, kp, ko, t_grid[k]


@numba.njit(cache=True)
def _sampled_bracket(source, sa, sb, guess, a, b, t, mu, p, o):
    """The true f sampled at BRACKET_SAMPLES points across the (sub-)step [sa, sb] (s): the
    bracket of its upward zero nearest the guess (s) and that bracket's centre as the new guess.
    Returns (found, lo, hi, guess) in s; a, b, t unchanged when there is none. States as
    :func:`_range_rate` takes them."""
    best = np.inf
    t_prev = sa
    f_prev, _ = _range_rate(source, sa, mu, p, o)
    for j in range(1, BRACKET_SAMPLES):
        t_next = sa + (sb - sa) * (j / (BRACKET_SAMPLES - 1))
        f_next, _ = _range_rate(source, t_next, mu, p, o)
        if f_prev < 0.0 and f_next >= 0.0:
            centre = 0.5 * (t_prev + t_next)
            if abs(centre - guess) < best:
                best = abs(centre - guess)
                a, b, t = t_prev, t_next, centre
        t_prev, f_prev = t_next, f_next
    return best != np.inf, a, b, t


@numba.njit(cache=True)
def _bracketed_newton(source, a, b, t, mu, tolerance, p, o):
    """Newton steps on f from t (s) kept inside the bracket [a, b] (s), which shrinks as f's sign
    is seen, bisection when one leaves (at most MAX_STEPS). Returns (converged, t): converged at t
    when a Newton step is below the tolerance (s), f is zero or the bracket is narrower than the
    tolerance; the states at t are then in p, o."""
    done = False
    for _ in range(MAX_STEPS):
        f, fp = _range_rate(source, t, mu, p, o)
        if f < 0.0:
            a = t
        if f > 0.0:
            b = t
        newton = t - f / fp if fp != 0.0 else np.nan
        inside = fp > 0.0 and a <= newton <= b
        # converged at t: a Newton step below the tolerance, or a bracket narrower than it
        done = (inside and abs(newton - t) < tolerance) or f == 0.0 or b - a < tolerance
        if done:
            break
        t = newton if inside else 0.5 * (a + b)  # bisection when Newton leaves
    return done, t


@numba.njit(cache=True)
def _safeguarded_search(source, a, b, t, guess, sa, sb, mu, tolerance, p, o):
    """The TCA (s) of one candidate by the safeguarded search from t (s): the bracket [a, b] (s)
    checked (when it holds no zero of the true f, the upward zero across the (sub-)step [sa, sb]
    nearest the screening's guess, s, is bracketed), then :func:`_bracketed_newton`. Returns (a
    true minimum was bracketed, TCA); the states at the TCA are in p, o."""
    valid = True
    f_a, _ = _range_rate(source, a, mu, p, o)
    f_b, _ = _range_rate(source, b, mu, p, o)
    if not (f_a < 0.0 and f_b >= 0.0):
        valid, a, b, t = _sampled_bracket(source, sa, sb, guess, a, b, t, mu, p, o)
    t = min(max(t, a), b)
    done = False
    if valid:
        done, t = _bracketed_newton(source, a, b, t, mu, tolerance, p, o)
    if not done:
        _range_rate(source, t, mu, p, o)
    return valid, t


@numba.njit(cache=True, inline="always")
def _refine_one(source, kind, a, b, t, guess, sa, sb, mu, tolerance, p, o, t_out, c):
    """One candidate's TCA (s) from its bracket [a, b], first guess t (clipped into the bracket for
    a bracket) and the screening's guess (s), its (sub-)step [sa, sb] (s) and its states' source:
    an exact minimum (start, end, impulse) taken as given, else free Newton steps
    (:func:`_free_newton`), else the safeguarded search (:func:`_safeguarded_search`). Returns
    (a true minimum, the TCA); the states there in p, o; t_out (C,) scratch at c."""
    if kind != KIND_BRACKET:
        _range_rate(source, t, mu, p, o)
        return True, t
    if _free_newton(source, a, b, t, mu, tolerance, p, o, t_out, c):
        return True, t_out[c]
    return _safeguarded_search(source, a, b, t, guess, sa, sb, mu, tolerance, p, o)


@numba.njit(cache=True)
def refine_two_body(plan, obj, seg, kind, lo, hi, guess, step_a, step_b, seg_state, seg_t, t_grid, obj_grid, mu,
                    tolerance, t_out, p_out, o_out, valid):
    """TCA of each candidate (C,) and both states there; see ``Environment._refine``.

    plan, obj, seg, kind : (C,) int64 candidate rows as the screening kernel writes them.
    lo, hi, guess, step_a, step_b : (C,) the bracket, first guess and (sub-)step (s).
    seg_state (P, S, 6), seg_t (P, S) : the protected segments' start states and times.
    t_grid (K,), obj_grid (N, K, 6) : the other objects on the grid (two-body).
    Writes t_out (C,), p_out and o_out (C, 6), valid (C,) (False: no true minimum in the step).
    """
    dt1 = np.empty(1)
    p = np.empty((1, 6))
    o = np.empty((1, 6))
    p0 = np.empty(6)
    o0 = np.empty(6)
    h = t_grid[1] - t_grid[0] if t_grid.shape[0] > 1 else 1.0
    for c in range(plan.shape[0]):
        a, b, t = lo[c], hi[c], guess[c]
        if kind[c] == KIND_BRACKET:
            t = min(max(t, a), b)
        valid[c], kp, ko, to = _states_near_guess(plan[c], obj[c], seg[c], t, seg_state, seg_t, t_grid, obj_grid, h,
                                                  mu, dt1, p, p0, o0)
        if not valid[c]:  # not elliptic (an escape burn): NaN states, as the propagator gives
            t_out[c] = t
            p_out[c, :] = np.nan
            o_out[c, :] = np.nan
            continue
        valid[c], t_out[c] = _refine_one((p0, kp, t, o0, ko, to), kind[c], a, b, t, guess[c], step_a[c], step_b[c],
                                         mu, tolerance, p, o, t_out, c)
        for i in range(6):
            p_out[c, i] = p[0, i]
            o_out[c, i] = o[0, i]


@numba.njit(cache=True)
def refine_expanded(plan, obj, seg, kind, lo, hi, guess, step_a, step_b, n_seg, reference, segments, others, mu,
                    step, tolerance, t_out, p_out, o_out, valid):
    """:func:`refine_two_body` for numerically integrated trajectories (the module text).

    plan, obj, seg, kind, lo, hi, guess, step_a, step_b : (C,) as :func:`refine_two_body` takes them.
    n_seg : segments per plan S; segment ``plan * S + seg`` of ``segments``.
    reference : the protected reference's Taylor steps with its transition matrices (42 components),
        as :func:`spacenav.core.taylor_series.evaluate_many` takes them (one trajectory).
    segments : (y, linear, starts, t0) (P S, ...) as :func:`spacenav.core.expansion.expand_times`
        takes them per segment.
    others : the other objects' Taylor steps side by side, as
        :func:`spacenav.core.taylor_series.evaluate_many` takes them (coefficients, t0, lo, first,
        start, end, epoch, state0).
    mu (m^3/s^2), step : the central difference's relative step
        (:data:`spacenav.core.expansion.DIFFERENCE_STEP`), tolerance (s).
    Writes t_out (C,), p_out and o_out (C, 6), valid (C,) (False: no true minimum in the step). A
    time outside an integrated interval gives NaN states (the caller keeps candidates inside).
    """
    p = np.empty((1, 6))
    o = np.empty((1, 6))
    scratch = (np.empty((1, 42)), np.zeros(1, dtype=np.int64), np.empty(1), expansion_scratch(1), step,
               np.zeros(1, dtype=np.int64))
    y, linear, starts, seg_t0 = segments
    for c in range(plan.shape[0]):
        a, b, t = lo[c], hi[c], guess[c]
        if kind[c] == KIND_BRACKET:
            t = min(max(t, a), b)
        r = plan[c] * n_seg + seg[c]
        source = (reference, (y[r], linear[r], starts[r], seg_t0[r]), others, obj[c], scratch)
        valid[c], t_out[c] = _refine_one(source, kind[c], a, b, t, guess[c], step_a[c], step_b[c], mu, tolerance, p,
                                         o, t_out, c)
        for i in range(6):
            p_out[c, i] = p[0, i]
            o_out[c, i] = o[0, i]


@numba.njit(cache=True)
def plan_time_order(plan, tca, n_plans):
    """The permutation (C,) that sorts approaches by plan (C,) int64 in [0, n_plans), then TCA (C,),
    stably: ``np.lexsort((tca, plan))``, in linear time when each plan has a few (a counting sort
    by plan, then an insertion sort by TCA within each plan)."""
    start = np.zeros(n_plans + 1, dtype=np.int64)
    for c in range(plan.shape[0]):
        start[plan[c] + 1] += 1
    for p in range(n_plans):
        start[p + 1] += start[p]
    fill = start[:-1].copy()
    order = np.empty(plan.shape[0], dtype=np.int64)
    for c in range(plan.shape[0]):
        order[fill[plan[c]]] = c
        fill[plan[c]] += 1
    for p in range(n_plans):
        for i in range(start[p] + 1, start[p + 1]):
            c = order[i]
            j = i - 1
            while j >= start[p] and tca[order[j]] > tca[c]:
                order[j + 1] = order[j]
                j -= 1
            order[j + 1] = c
    return order
