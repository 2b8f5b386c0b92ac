"""Close-approach screening on a coarse grid: bracket every local distance minimum.

Unit-free kernel (s, m, m/s). The distance rho(t) between two objects has a
local minimum where f(t) = dr . dv crosses zero upwards (range rate from
negative to positive). The grid is coarse (a fraction of the shortest orbital
period); each grid step is examined as follows.

- **Fast steps.** When the relative speed is high, f' = |dv|^2 + dr . da > 0
  near any approach within the gate, so f has at most one zero there and a
  minimum shows as a sign change (-, +) of f at the step's ends. Such a step is
  pruned when a speed bound proves it stays beyond the gate,
  rho >= (rho_a + rho_b - V h) / 2, or a chord bound does (the distance to the
  chord between the end points, less A h^2 / 8 for accelerations below A);
  otherwise the relative motion is
  interpolated by a cubic Hermite polynomial (positions and velocities at both
  ends) and the interpolant's minimum (safeguarded Newton on x . x') gives the
  first guess of the TCA and a distance estimate, compared with the gate plus a
  margin covering the interpolation error.
- **Slow steps.** A minimum-maximum pair can hide inside one step (both ends
  then have the same sign of f) only where f' < 0 somewhere, i.e.
  |dv|^2 < rho |da|. With the tidal bound |da| <= 2.5 n^2 rho (n the highest mean
  motion) and the distance within the gate G, this needs a relative speed
  below ``slow_speed`` ~ 2 (2.5 n G + 4 n^2 G h) (about 20 m/s in LEO for a
  2 km gate). Steps that slow are sampled at 64 sub-steps on the interpolant;
  every upward zero of f between samples is a candidate.

Impulses split a step at their epoch: the protected object's velocity jumps
there, so the sides are screened separately, several impulses at one epoch act
as one burn, and a kink minimum at the burn (f < 0 before, f > 0 after) is an
exact candidate. The boundaries of the interval are minima too when the
distance increases at the start or decreases at the end: exact candidates,
flagged.
"""

from __future__ import annotations

import numba
import numpy as np

from .expansion import expand_times, expansion_scratch
from .impulsive import _deviation_coefficients
from .kepler import _orbit_constants, _propagate_one, _state_near

KIND_BRACKET = 0  #: a bracket [lo, hi] to refine
KIND_START = 1  #: distance increasing at the start: minimum at t = 0
KIND_END = 2  #: distance decreasing at the end: minimum at t = end
KIND_IMPULSE = 3  #: kink minimum at an impulse epoch

N_SAMPLES = 64  #: interpolant samples per slow step


@numba.njit(cache=True, inline="always")
def _emit(out_i, out_f, count, p, n, seg, kind, lo, hi, t_guess, d_guess, step_a, step_b):
    if count < out_i.shape[0]:
        out_i[count, 0] = p
        out_i[count, 1] = n
        out_i[count, 2] = seg
        out_i[count, 3] = kind
        out_f[count, 0] = lo
        out_f[count, 1] = hi
        out_f[count, 2] = t_guess
        out_f[count, 3] = d_guess
        out_f[count, 4] = step_a
        out_f[count, 5] = step_b
    return count + 1


@numba.njit(cache=True, inline="always")
def _cubic(ax, av, bx, bv, h):
    """Coefficients of x(s) = c0 + c1 s + c2 s^2 + c3 s^3 (s in [0, 1]) per axis."""
    c1 = h * av
    c2 = 3.0 * (bx - ax) - h * (2.0 * av + bv)
    c3 = 2.0 * (ax - bx) + h * (av + bv)
    return c1, c2, c3


@numba.njit(cache=True)
def _hermite_f(cf, s):
    """x(s) . x'(s) (in m^2 per unit s) and |x(s)| of the interpolant; cf is (3, 4)."""
    g = 0.0
    d2 = 0.0
    for i in range(3):
        x = cf[i, 0] + s * (cf[i, 1] + s * (cf[i, 2] + s * cf[i, 3]))
        dx = cf[i, 1] + s * (2.0 * cf[i, 2] + 3.0 * s * cf[i, 3])
        g += x * dx
        d2 += x * x
    return g, np.sqrt(d2)


@numba.njit(cache=True)
def _hermite_min(cf, lo, hi):
    """Zero of x . x' in [lo, hi] (where it goes from - to +) by safeguarded Newton;
    returns (s, distance there)."""
    g_lo, _ = _hermite_f(cf, lo)
    g_hi, _ = _hermite_f(cf, hi)
    s = lo + (hi - lo) * (g_lo / (g_lo - g_hi) if g_lo < g_hi else 0.5)
    for _ in range(30):
        g = 0.0
        gp = 0.0
        for i in range(3):
            x = cf[i, 0] + s * (cf[i, 1] + s * (cf[i, 2] + s * cf[i, 3]))
            dx = cf[i, 1] + s * (2.0 * cf[i, 2] + 3.0 * s * cf[i, 3])
            ddx = 2.0 * cf[i, 2] + 6.0 * s * cf[i, 3]
            g += x * dx
            gp += dx * dx + x * ddx
        if g < 0.0:
            lo = s
        else:
            hi = s
        s_new = s - g / gp if gp > 0.0 else -1.0
        if not lo < s_new < hi:
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) < 1e-10 or hi - lo < 1e-10:
            s = s_new
            break
        s = s_new
    _, d = _hermite_f(cf, s)
    return s, d


@numba.njit(cache=True, inline="always")
def _speed_bound(da, db, va, vb, h):
    """Lower bound (m) of the distance over a step of h s whose ends are da, db (m) apart, at
    relative speeds va, vb (m/s): ``(da + db - V h) / 2`` with ``V = 1.25 max(va, vb) + 1 m/s``
    (the speed is allowed to grow by a quarter within the step)."""
    return 0.5 * (da + db - (1.25 * max(va, vb) + 1.0) * h)


@numba.njit(cache=True, inline="always")
def _chord_bound(rel_a, rel_b, h):
    """Lower bound (m) of the distance over a step: the distance from the origin to
    the chord between the end points, less the largest departure of a path whose
    acceleration stays below A from its chord, A h^2 / 8. A is 1.5 times the larger
    end-point acceleration of the Hermite interpolant plus 1e-3 m/s^2."""
    cx = rel_b[0] - rel_a[0]
    cy = rel_b[1] - rel_a[1]
    cz = rel_b[2] - rel_a[2]
    c2 = cx * cx + cy * cy + cz * cz
    s = -(rel_a[0] * cx + rel_a[1] * cy + rel_a[2] * cz) / c2 if c2 > 0.0 else 0.0
    s = min(max(s, 0.0), 1.0)
    px = rel_a[0] + s * cx
    py = rel_a[1] + s * cy
    pz = rel_a[2] + s * cz
    h2 = h * h
    acc0 = 0.0
    acc1 = 0.0
    for i in range(3):
        d = rel_b[i] - rel_a[i]
        x0 = (6.0 * d - h * (4.0 * rel_a[3 + i] + 2.0 * rel_b[3 + i])) / h2
        x1 = (-6.0 * d + h * (2.0 * rel_a[3 + i] + 4.0 * rel_b[3 + i])) / h2
        acc0 += x0 * x0
        acc1 += x1 * x1
    accel = 1.5 * np.sqrt(max(acc0, acc1)) + 1e-3
    return np.sqrt(px * px + py * py + pz * pz) - accel * h2 / 8.0


@numba.njit(cache=True)
def _step(p, n, seg, a, b, rel_a, rel_b, is_first, is_last, gate, margin, slow_speed, cf,
          out_i, out_f, count):
    """Screen one (sub-)step [a, b]; rel_a, rel_b are (6,) relative states; append
    candidates and return the new count. cf is (3, 4) scratch."""
    fa = rel_a[0] * rel_a[3] + rel_a[1] * rel_a[4] + rel_a[2] * rel_a[5]
    fb = rel_b[0] * rel_b[3] + rel_b[1] * rel_b[4] + rel_b[2] * rel_b[5]
    da = np.sqrt(rel_a[0] ** 2 + rel_a[1] ** 2 + rel_a[2] ** 2)
    db = np.sqrt(rel_b[0] ** 2 + rel_b[1] ** 2 + rel_b[2] ** 2)
    if is_first and fa > 0.0 and da <= gate:
        count = _emit(out_i, out_f, count, p, n, seg, KIND_START, a, a, a, da, a, b)
    if is_last and fb < 0.0 and db <= gate:
        count = _emit(out_i, out_f, count, p, n, seg, KIND_END, b, b, b, db, a, b)
    if b <= a:
        return count
    h = b - a
    va = np.sqrt(rel_a[3] ** 2 + rel_a[4] ** 2 + rel_a[5] ** 2)
    vb = np.sqrt(rel_b[3] ** 2 + rel_b[4] ** 2 + rel_b[5] ** 2)
    slow = min(va, vb) < slow_speed
    if not slow and not (fa < 0.0 and fb >= 0.0):
        return count
    if _speed_bound(da, db, va, vb, h) > gate + margin:
        return count  # the distance cannot come within the gate in this step
    if not slow and _chord_bound(rel_a, rel_b, h) > gate + margin:
        return count
    for i in range(3):
        c1, c2, c3 = _cubic(rel_a[i], rel_a[3 + i], rel_b[i], rel_b[3 + i], h)
        cf[i, 0] = rel_a[i]
        cf[i, 1] = c1
        cf[i, 2] = c2
        cf[i, 3] = c3
    if not slow:
        s, d = _hermite_min(cf, 0.0, 1.0)
        if d <= gate + margin:
            count = _emit(out_i, out_f, count, p, n, seg, KIND_BRACKET, a, b, a + s * h, d, a, b)
        return count
    g_prev = fa * h
    for j in range(1, N_SAMPLES + 1):
        s1 = j / N_SAMPLES
        g_next = fb * h if j == N_SAMPLES else _hermite_f(cf, s1)[0]
        if g_prev < 0.0 and g_next >= 0.0:
            s0 = (j - 1) / N_SAMPLES
            s, d = _hermite_min(cf, s0, s1)
            if d <= gate + margin:
                count = _emit(out_i, out_f, count, p, n, seg, KIND_BRACKET, a + s0 * h, a + s1 * h,
                              a + s * h, d, a, b)
        g_prev = g_next
    return count


@numba.njit(cache=True, inline="always")
def _impulse_steps(t, imp_t, step_of):
    """The grid step holding each impulse of one plan (imp_t (M,) s, ascending) into step_of (M,);
    returns the number of impulses at t <= t[0], which count as already applied."""
    n_grid = t.shape[0]
    j0 = 0
    while j0 < imp_t.shape[0] and imp_t[j0] <= t[0]:
        j0 += 1
    k = 0
    for jj in range(j0, imp_t.shape[0]):
        while k < n_grid - 1 and not imp_t[jj] <= t[k + 1]:
            k += 1
        step_of[jj] = k
    return j0


@numba.njit(cache=True)
def _examine_steps(p, n, flags, j0, seg0, step_of, t, prot_p, obj, imp_t, prot_pre, prot_post, obj_imp,
                   gate, margin, slow_speed, rel_a, rel_b, cf, out_i, out_f, count):
    """Screen the flagged grid steps (ascending) of plan p (its protected grid states prot_p
    (K, 6)) against object n."""
    n_grid = t.shape[0]
    n_imp = imp_t.shape[1]
    last_step = n_grid - 2
    j = j0
    seg = seg0
    for idx in range(flags.shape[0]):
        k = flags[idx]
        # impulses in skipped steps before k still advance the segment count
        while j < n_imp and step_of[j] < k:
            j += 1
            seg += 1
        for i in range(6):
            rel_a[i] = obj[n, k, i] - prot_p[k, i]
        a = t[k]
        first = k == 0
        while j < n_imp and step_of[j] == k:
            tau = imp_t[p, j]
            last = j  # impulses sharing an epoch act as one burn
            while last + 1 < n_imp and imp_t[p, last + 1] == tau:
                last += 1
            for i in range(6):
                rel_b[i] = obj_imp[p, j, n, i] - prot_pre[p, j, i]
            count = _step(p, n, seg, a, tau, rel_a, rel_b, first, False, gate, margin, slow_speed, cf,
                          out_i, out_f, count)
            f_before = rel_b[0] * rel_b[3] + rel_b[1] * rel_b[4] + rel_b[2] * rel_b[5]
            for i in range(6):
                rel_a[i] = obj_imp[p, last, n, i] - prot_post[p, last, i]
            f_after = rel_a[0] * rel_a[3] + rel_a[1] * rel_a[4] + rel_a[2] * rel_a[5]
            dist = np.sqrt(rel_b[0] ** 2 + rel_b[1] ** 2 + rel_b[2] ** 2)
            seg += last - j + 1
            if f_before < 0.0 and f_after > 0.0 and dist <= gate:
                count = _emit(out_i, out_f, count, p, n, seg, KIND_IMPULSE, tau, tau, tau, dist, tau, tau)
            a = tau
            first = False
            j = last + 1
        for i in range(6):
            rel_b[i] = obj[n, k + 1, i] - prot_p[k + 1, i]
        count = _step(p, n, seg, a, t[k + 1], rel_a, rel_b, first, k == last_step, gate, margin,
                      slow_speed, cf, out_i, out_f, count)
    return count


@numba.njit(cache=True)
def _flag_grid_steps(t, prot, obj, p, n, k0, reach, slow_speed, cand):
    """Pass 1 of :func:`screen` (a tight loop over the grid t (K,) s from step k0 on): the grid
    steps where plan p (prot (P, K, 6)) may hold a minimum within ``reach`` (m) of object n (obj
    (N, K, 6)), ascending into cand (K,): a sign change of the range-rate function f = dr . dv
    not excluded by the speed bound, or a step slower than ``slow_speed`` (m/s). Returns (number
    of steps flagged, f at grid point k0, f at the last grid point), f in m^2/s."""
    n_grid = t.shape[0]
    slow2 = slow_speed * slow_speed
    reach2 = reach * reach
    n_cand = 0
    f_prev = d2_prev = v2_prev = f_first = 0.0
    for k in range(k0, n_grid):
        dx0 = obj[n, k, 0] - prot[p, k, 0]
        dx1 = obj[n, k, 1] - prot[p, k, 1]
        dx2 = obj[n, k, 2] - prot[p, k, 2]
        dv0 = obj[n, k, 3] - prot[p, k, 3]
        dv1 = obj[n, k, 4] - prot[p, k, 4]
        dv2 = obj[n, k, 5] - prot[p, k, 5]
        f = dx0 * dv0 + dx1 * dv1 + dx2 * dv2
        d2 = dx0 * dx0 + dx1 * dx1 + dx2 * dx2
        v2 = dv0 * dv0 + dv1 * dv1 + dv2 * dv2
        if k == k0:
            f_first = f
        else:
            keep = f_prev < 0.0 and f >= 0.0
            if keep:
                # speed bound rho >= (rho_a + rho_b - V h) / 2, first without square
                # roots: rho_a + rho_b >= sqrt(rho_a^2 + rho_b^2), (2G + X)^2 <= 8 G^2 + 2 X^2
                v2max = max(v2_prev, v2)
                h = t[k] - t[k - 1]
                x2 = (2.8125 * v2max + 2.25) * h * h  # >= (1.25 |v|max + 1)^2 h^2
                if d2_prev + d2 > 8.0 * reach2 + 2.0 * x2:
                    keep = False
                else:
                    v_bound = 1.25 * np.sqrt(v2max) + 1.0
                    keep = np.sqrt(d2_prev) + np.sqrt(d2) - v_bound * h <= 2.0 * reach
            if keep or v2_prev < slow2 or v2 < slow2:
                cand[n_cand] = k - 1
                n_cand += 1
        f_prev = f
        d2_prev = d2
        v2_prev = v2
    return n_cand, f_first, f_prev


@numba.njit(cache=True)
def _merge_special_steps(cand, n_cand, k0, f_first, f_last, j0, step_of, last_step, special, flagged):
    """Pass 2 of :func:`screen`: the steps cand[:n_cand] (ascending) merged, in time order and
    without repeats, into flagged with the few "special" ones: a minimum at the start (f_first > 0
    at grid point k0 = 0) or at the end (f_last < 0), and the steps split by the burns j0.. of
    step_of (M,). special (M + 3,) is scratch. Returns the number of steps flagged."""
    n_imp = step_of.shape[0]
    n_special = 0
    if k0 == 0 and f_first > 0.0:
        special[n_special] = 0
        n_special += 1
    for jj in range(j0, n_imp):
        special[n_special] = step_of[jj]
        n_special += 1
    if f_last < 0.0 and k0 <= last_step:
        special[n_special] = last_step
        n_special += 1
    n_flag = 0
    i = 0
    jx = 0
    while i < n_cand or jx < n_special:
        if jx >= n_special or (i < n_cand and cand[i] <= special[jx]):
            k = cand[i]
            i += 1
        else:
            k = special[jx]
            jx += 1
        if n_flag == 0 or flagged[n_flag - 1] != k:
            flagged[n_flag] = k
            n_flag += 1
    return n_flag


@numba.njit(cache=True)
def screen(t, prot, obj, imp_t, prot_pre, prot_post, obj_imp, gate, margin, slow_speed, k_start, out_i, out_f):
    """Find every candidate close approach of each plan with each object.

    Parameters
    ----------
    t : (K,) grid times, s from the start; t[0] = 0, t[-1] = end.
    prot : (P, K, 6) protected states on the grid (after the impulses at or before t).
    obj : (N, K, 6) other objects on the grid.
    imp_t : (P, M) impulse times (s), finite, ascending per plan, within [t[0], t[-1]].
    prot_pre, prot_post : (P, M, 6) protected states just before / after each impulse.
    obj_imp : (P, M, N, 6) other objects at the impulse times.
    gate : screening distance (m).
    margin : extra distance (m) covering the interpolation error.
    slow_speed : relative speed (m/s) below which a step is sampled for hidden minima.
    k_start : (P,) first grid step to screen per plan (earlier steps are skipped: the
        engine reuses the unmaneuvered approaches there); at most the step of the
        plan's first impulse.
    out_i : (C, 4) int64 output rows (plan, object, segment, kind).
    out_f : (C, 6) float64 output rows (lo, hi, t_guess, d_guess, step_a, step_b):
        [lo, hi] brackets the minimum on the interpolant, [step_a, step_b] is the
        (sub-)step it lies in.

    Returns
    -------
    Number of candidates found. When it exceeds C only the first C rows are
    written: call again with larger outputs.
    """
    n_plans = prot.shape[0]
    n_obj = obj.shape[0]
    n_grid = t.shape[0]
    n_imp = imp_t.shape[1]
    reach = gate + margin
    count = 0
    cand = np.empty(n_grid, dtype=np.int64)
    flagged = np.empty(n_grid + n_imp + 2, dtype=np.int64)
    special = np.empty(n_imp + 3, dtype=np.int64)
    rel_a = np.empty(6)
    rel_b = np.empty(6)
    cf = np.empty((3, 4))
    step_of = np.empty(n_imp, dtype=np.int64)
    for p in range(n_plans):
        j0 = _impulse_steps(t, imp_t[p], step_of)
        for n in range(n_obj):
            # the steps that may hold a minimum within reach, then the special ones, then each examined
            k0 = k_start[p]
            n_cand, f_first, f_last = _flag_grid_steps(t, prot, obj, p, n, k0, reach, slow_speed, cand)
            n_flag = _merge_special_steps(cand, n_cand, k0, f_first, f_last, j0, step_of, n_grid - 2, special,
                                          flagged)
            count = _examine_steps(p, n, flagged[:n_flag], j0, j0, step_of, t, prot[p], obj, imp_t, prot_pre,
                                   prot_post, obj_imp, gate, margin, slow_speed, rel_a, rel_b, cf, out_i, out_f,
                                   count)
    return count


@numba.njit(cache=True)
def step_distance_bounds(t, prot, obj, slow_speed):
    """Lower bounds (N, K - 1) of the distance (m) over each grid step of one trajectory prot (K, 6)
    to each object obj (N, K, 6): the larger of the speed bound and, on fast steps, the chord bound
    (the ones :func:`screen` prunes with); 0 where neither holds."""
    n_obj = obj.shape[0]
    n_grid = t.shape[0]
    out = np.empty((n_obj, n_grid - 1))
    rel_a = np.empty(6)
    rel_b = np.empty(6)
    for n in range(n_obj):
        for i in range(6):
            rel_b[i] = obj[n, 0, i] - prot[0, i]
        for k in range(n_grid - 1):
            for i in range(6):
                rel_a[i] = rel_b[i]
                rel_b[i] = obj[n, k + 1, i] - prot[k + 1, i]
            h = t[k + 1] - t[k]
            da = np.sqrt(rel_a[0] ** 2 + rel_a[1] ** 2 + rel_a[2] ** 2)
            db = np.sqrt(rel_b[0] ** 2 + rel_b[1] ** 2 + rel_b[2] ** 2)
            va = np.sqrt(rel_a[3] ** 2 + rel_a[4] ** 2 + rel_a[5] ** 2)
            vb = np.sqrt(rel_b[3] ** 2 + rel_b[4] ** 2 + rel_b[5] ** 2)
            bound = _speed_bound(da, db, va, vb, h)
            if min(va, vb) >= slow_speed:
                bound = max(bound, _chord_bound(rel_a, rel_b, h))
            out[n, k] = max(bound, 0.0)
    return out


@numba.njit(cache=True, inline="always")
def _burns_reach(coef, imp_t, t_at):
    """How far (m) the burns at imp_t (M,) s before t_at s can have moved the protected object by
    then: the sum of their :func:`spacenav.core.impulsive.deviation_bound` (coefficients coef
    (M, 3) as ``_deviation_coefficients`` writes them)."""
    bound = 0.0
    for j in range(imp_t.shape[0]):
        dt_b = t_at - imp_t[j]
        if dt_b > 0.0:
            bound += min(coef[j, 0] * dt_b, coef[j, 1]) + coef[j, 2]
    return bound


#: up to this many steps near the objects are put in time order by insertion, more by a pass over the grid
_INSERTION_LIMIT = 32


@numba.njit(cache=True)
def _steps_near_at_end(coef, imp_t_p, t, lower_min, step_order, reach, near):
    """The grid steps that may be within ``reach`` (m) of an object by the end of the interval t
    (K,) s (the burns' reach grows with time: burns at imp_t_p (M,) s, coefficients coef (M, 3)),
    in time order into near (K,); lower_min (K - 1,) and step_order (K - 1,) as
    :func:`screen_reachable` takes them. Returns their number."""
    bound_end = _burns_reach(coef, imp_t_p, t[t.shape[0] - 1])
    n_near = 0
    while n_near < step_order.shape[0] and lower_min[step_order[n_near]] - bound_end <= reach:
        n_near += 1
    if n_near <= _INSERTION_LIMIT:  # few (the usual case): put in time order by insertion
        for m in range(n_near):
            k = step_order[m]
            i = m - 1
            while i >= 0 and near[i] > k:
                near[i + 1] = near[i]
                i -= 1
            near[i + 1] = k
    else:  # many (a large burn's reach): the same steps, found in time order by a pass over the grid
        m = 0
        for k in range(lower_min.shape[0]):
            if lower_min[k] - bound_end <= reach:
                near[m] = k
                m += 1
    return n_near


@numba.njit(cache=True)
def _reachable_steps(near, n_near, k0, coef, imp_t_p, t, lower, lower_min, reach, flags, n_flags, points):
    """Which (object, step) pairs among the steps near[:n_near] (ascending, from k0 on) the burns
    (imp_t_p (M,) s, coefficients coef (M, 3)) can bring within ``reach`` (m) by the step's end:
    appended per object n to flags[n] (N, K) and counted in n_flags (N,); lower (K - 1, N) and
    lower_min (K - 1,) as :func:`screen_reachable` takes them. The grid points those steps need go
    into points (K,) in order; returns their number."""
    n_obj = lower.shape[1]
    n_points = 0
    for i in range(n_near):
        k = near[i]
        if k < k0:
            continue
        bound = _burns_reach(coef, imp_t_p, t[k + 1])
        if lower_min[k] - bound > reach:
            continue
        for n in range(n_obj):
            if lower[k, n] - bound <= reach:
                flags[n, n_flags[n]] = k
                n_flags[n] += 1
        if n_points == 0 or points[n_points - 1] < k:
            points[n_points] = k
            n_points += 1
        points[n_points] = k + 1
        n_points += 1
    return n_points


@numba.njit(cache=True, inline="always")
def _segment_bounds(p, points, n_points, t, seg_t, nominal, prot, bounds):
    """Where plan p's grid points points[:n_points] (ascending) change segment: bounds (S + 1,) gets
    each segment's first position in them (segment 0: before the first burn, whose points take the
    unmaneuvered grid states nominal (K, 6) into prot (K, 6); the last entry n_points)."""
    n_seg = seg_t.shape[1]
    for s in range(n_seg + 1):
        bounds[s] = n_points
    bounds[0] = 0
    s = 0
    for i in range(n_points):
        while s + 1 < n_seg and t[points[i]] >= seg_t[p, s + 1]:
            s += 1
            bounds[s] = i
    for i in range(bounds[1]):
        k = points[i]
        for c in range(6):
            prot[k, c] = nominal[k, c]


@numba.njit(cache=True)
def _protected_at_points(p, points, n_points, t, seg_state, seg_t, nominal, mu, dt, rows, states, bounds, prot):
    """The protected states of plan p at the grid points points[:n_points] (ascending) into the
    rows of prot (K, 6), one two-body propagation per segment (seg_state (P, S, 6), seg_t (P, S)
    s) and the unmaneuvered grid states nominal (K, 6) in the first; dt (K,), rows (K,) and
    states (K, 6) and bounds (S + 1,) are scratch."""
    _segment_bounds(p, points, n_points, t, seg_t, nominal, prot, bounds)
    for s in range(1, seg_t.shape[1]):
        m = 0
        for i in range(bounds[s], bounds[s + 1]):
            dt[m] = t[points[i]] - seg_t[p, s]
            rows[m] = points[i]
            m += 1
        if m:
            _propagate_one(seg_state[p, s, :3], seg_state[p, s, 3:], dt[:m], mu, states[:m])
            for r in range(m):
                for c in range(6):
                    prot[rows[r], c] = states[r, c]


@numba.njit(cache=True)
def _expanded_at_points(p, points, n_points, t, seg_t, nominal, expansion, lattice, mu, scratch, rows, times, bounds,
                        prot):
    """:func:`_protected_at_points` by the expansion of :mod:`spacenav.core.expansion`: ``expansion`` =
    (table (K, 42), and per plan and segment (P, S) y, linear, beyond, starts, lattice, then the
    difference step, the coarse lattice and its error (P, S, 2)), as the numerical propagator's
    ``screening_expansion`` gives it, the table's rows the grid's; the higher-order terms on the
    lattice (P, S) s given (``expansion``'s own, or its coarse one); scratch from
    :func:`spacenav.core.expansion.expansion_scratch`, rows (K,), times (K,) and bounds (S + 1,) too."""
    table, y, linear, beyond, starts = expansion[:5]
    step = expansion[6]
    _segment_bounds(p, points, n_points, t, seg_t, nominal, prot, bounds)
    for s in range(1, seg_t.shape[1]):
        m = 0
        for i in range(bounds[s], bounds[s + 1]):
            times[m] = t[points[i]]
            rows[m] = points[i]
            m += 1
        if m:
            expand_times(table, rows, times, rows, m, y[p, s], linear[p, s], beyond[p, s], starts[p, s], seg_t[p, s],
                         mu, step, lattice[p, s], scratch, prot)


@numba.njit(cache=True, inline="always")
def _prunable(rel_a, rel_b, h, error, error_v, reach, slow_speed):
    """Whether :func:`_step` surely prunes a step (by its speed bound, or its chord bound on a step
    that is surely fast) whose relative end states rel_a, rel_b (6,) are known within error (m) in
    position and error_v (m/s) in velocity: each bound less the most those errors can change it
    (speed bound: error + 0.625 h error_v; chord bound: error for the chord's distance, 2.25 error +
    1.125 h error_v for its acceleration term), beyond ``reach`` (m)."""
    da = np.sqrt(rel_a[0] ** 2 + rel_a[1] ** 2 + rel_a[2] ** 2)
    db = np.sqrt(rel_b[0] ** 2 + rel_b[1] ** 2 + rel_b[2] ** 2)
    va = np.sqrt(rel_a[3] ** 2 + rel_a[4] ** 2 + rel_a[5] ** 2)
    vb = np.sqrt(rel_b[3] ** 2 + rel_b[4] ** 2 + rel_b[5] ** 2)
    if _speed_bound(da, db, va, vb, h) - (error + 0.625 * h * error_v) > reach:
        return True
    return (min(va, vb) - error_v >= slow_speed
            and _chord_bound(rel_a, rel_b, h) - (3.25 * error + 1.125 * h * error_v) > reach)


@numba.njit(cache=True, inline="always")
def _coarse_differs(p, coarse_error):
    """Whether any maneuvered segment of plan p has a coarse lattice that differs from its own
    (coarse_error (P, S, 2) nonzero)."""
    differs = False
    for s in range(1, coarse_error.shape[1]):
        differs = differs or coarse_error[p, s, 0] > 0.0
    return differs


@numba.njit(cache=True)
def _first_look(p, points, n_points, t, seg_t, nominal, expansion, mu, scratch, rows, times, bounds, prot, errors,
                obj, flags, n_flags, step_of, j0, reach, slow_speed, rel_a, rel_b, mark):
    """Drop the (object, step) pairs flags (N, K) / n_flags (N,) of plan p that :func:`_step` would
    prune anyway, judged on the coarse lattice's states (cheap: a few nodes a segment) within that
    lattice's error (``expansion``'s last entry, per segment, position and velocity), and return the
    number of grid points points[:n_points] (ascending; kept in order) the remaining pairs need. The
    steps that hold a burn and the grid's first and last are kept. prot (K, 6) gets the coarse states
    and errors (K, 2) each point's error; mark (K,) is zero on entry and on return."""
    coarse, coarse_error = expansion[7], expansion[8]
    _expanded_at_points(p, points, n_points, t, seg_t, nominal, expansion, coarse, mu, scratch, rows, times, bounds,
                        prot)
    for s in range(seg_t.shape[1]):
        for i in range(bounds[s], bounds[s + 1]):
            errors[points[i], 0] = coarse_error[p, s, 0] if s else 0.0
            errors[points[i], 1] = coarse_error[p, s, 1] if s else 0.0
    last_step = t.shape[0] - 2
    for n in range(n_flags.shape[0]):
        kept = 0
        for idx in range(n_flags[n]):
            k = flags[n, idx]
            keep = k == 0 or k == last_step
            for j in range(j0, step_of.shape[0]):
                keep = keep or step_of[j] == k
            if not keep:
                for i in range(6):
                    rel_a[i] = obj[n, k, i] - prot[k, i]
                    rel_b[i] = obj[n, k + 1, i] - prot[k + 1, i]
                keep = not _prunable(rel_a, rel_b, t[k + 1] - t[k], max(errors[k, 0], errors[k + 1, 0]),
                                     max(errors[k, 1], errors[k + 1, 1]), reach, slow_speed)
            if keep:
                flags[n, kept] = k
                kept += 1
                mark[k] = 1
                mark[k + 1] = 1
        n_flags[n] = kept
    m = 0
    for i in range(n_points):
        k = points[i]
        if mark[k]:
            points[m] = k
            m += 1
            mark[k] = 0
    return m


@numba.njit(cache=True)
def _objects_at_burns(p, n, steps, j0, step_of, t, obj, imp_t, mu, states, obj_imp):
    """Object n (obj (N, K, 6), on Kepler orbits) at the burns j0.. of plan p (imp_t (P, M) s,
    grid steps step_of (M,)) that fall in the grid steps ``steps``, from its grid state at the
    step's start, into obj_imp (P, M, N, 6) (NaN when not elliptic); states (K, 6) is scratch (its
    first row used)."""
    n_imp = imp_t.shape[1]
    for idx in range(steps.shape[0]):
        k = steps[idx]
        for j in range(j0, n_imp):
            if step_of[j] == k:
                ok, kk = _orbit_constants(obj[n, k, :3], obj[n, k, 3:], mu)
                _state_near(obj[n, k, :3], obj[n, k, 3:], kk, imp_t[p, j] - t[k], mu, states, 0)
                for c in range(6):
                    obj_imp[p, j, n, c] = states[0, c] if ok else np.nan


@numba.njit(cache=True)
def _plan_reach(p, t, imp_t, prot_pre, prot_post, mu, bound_scale, k_start, lower, lower_min, step_order, reach,
                coef, near, flags, n_flags, points):
    """The first stage of :func:`screen_reachable` for plan p: its burns' deviation coefficients into
    coef (M, 3) (scaled by ``bound_scale``), the (object, step) pairs to examine into flags (N, K)
    and n_flags (N,), and the grid points they need into points (K,); returns their number."""
    n_imp = imp_t.shape[1]
    for j in range(n_imp):
        _deviation_coefficients(prot_pre[p, j], prot_post[p, j], mu, coef[j])
        for c in range(3):
            coef[j, c] *= bound_scale
    for n in range(n_flags.shape[0]):
        n_flags[n] = 0
    n_near = _steps_near_at_end(coef, imp_t[p], t, lower_min, step_order, reach, near)
    return _reachable_steps(near, n_near, k_start[p], coef, imp_t[p], t, lower, lower_min, reach, flags, n_flags,
                            points)


@numba.njit(cache=True)
def _reach_scratch(n_imp, n_grid, n_obj):
    """Work arrays of :func:`_plan_reach`: coef (M, 3), near (K,), points (K,), flags (N, K), n_flags (N,)."""
    return (np.empty((n_imp, 3)), np.empty(n_grid, dtype=np.int64), np.empty(n_grid, dtype=np.int64),
            np.empty((n_obj, n_grid), dtype=np.int64), np.empty(n_obj, dtype=np.int64))


@numba.njit(cache=True)
def reachable_points(t, imp_t, prot_pre, prot_post, mu, bound_scale, gate, margin, k_start, lower, lower_min,
                     step_order, mask):
    """The grid points (P, K) of each plan that :func:`screen_reachable` reads, set True in ``mask``
    (the rest left as given): for protected trajectories whose states the caller computes (a
    propagator that is not two-body), then passes as ``prot`` with ``protected_given``. Parameters
    as :func:`screen_reachable`."""
    coef, near, points, flags, n_flags = _reach_scratch(imp_t.shape[1], t.shape[0], lower.shape[1])
    for p in range(imp_t.shape[0]):
        n_points = _plan_reach(p, t, imp_t, prot_pre, prot_post, mu, bound_scale, k_start, lower, lower_min,
                               step_order, gate + margin, coef, near, flags, n_flags, points)
        for i in range(n_points):
            mask[p, points[i]] = True


@numba.njit(cache=True)
def screen_reachable(t, seg_state, seg_t, nominal, obj, imp_t, prot_pre, prot_post, obj_imp, objects_at_burns,
                     gate, margin, slow_speed, k_start, lower, lower_min, step_order, mu, prot, out_i, out_f,
                     protected_given=False, bound_scale=1.0, expansion=None):
    """:func:`screen` for two-body protected trajectories, examining only the grid steps a burn can
    bring within reach.

    A step k of object n is examined only when ``lower[k, n]``, a lower bound of the unmaneuvered
    distance over the step (:func:`step_distance_bounds`), less the bound on how far the plan's
    burns move the protected object by the step's end
    (:func:`spacenav.core.impulsive.deviation_bound`, summed over the burns before it), is within
    the gate plus margin: elsewhere no minimum within the gate exists (triangle inequality). The
    protected states are computed at the grid points those steps need only (two-body from the
    segment's start state), into the scratch ``prot`` (1, K, 6) (other rows left unset); the steps
    found are examined as :func:`screen` does, so the candidates are the same.

    With ``protected_given`` the protected states come from the caller instead: ``prot`` (P, K, 6)
    holds them at the points :func:`reachable_points` marks (another propagator's trajectories,
    whose deviation from the unmaneuvered one the two-body bound times ``bound_scale`` covers). With
    ``expansion`` (the numerical propagator's ``screening_expansion``) they are computed here by
    that expansion (:func:`_expanded_at_points`), into the scratch ``prot`` (1, K, 6); where a
    segment's lattice is finer than its coarse one, a first look on the coarse lattice drops the
    pairs the screening would prune anyway (:func:`_first_look`), so the candidates are the same.

    Parameters as :func:`screen`, and: seg_state (P, M + 1, 6) and seg_t (P, M + 1) the segment
    start states and times (s); nominal (K, 6) the unmaneuvered protected grid states; lower
    (K - 1, N) (the transpose of :func:`step_distance_bounds`: a step's objects side by side) and
    lower_min (K - 1,) its minimum over objects, step_order (K - 1,) the steps in
    ascending lower_min (only the steps whose lower_min is within the bound at the end are looked
    at); mu (m^3/s^2). With ``objects_at_burns`` False the other objects move on Kepler orbits and
    obj_imp is filled here, where a burn's step is examined (from the object's grid state);
    otherwise it holds them all.
    """
    n_plans = seg_t.shape[0]
    n_obj = obj.shape[0]
    n_grid = t.shape[0]
    n_imp = imp_t.shape[1]
    count = 0
    coef, near, points, flags, n_flags = _reach_scratch(n_imp, n_grid, n_obj)
    scratch = expansion_scratch(n_grid if expansion is not None else 0)
    bounds = np.empty(seg_t.shape[1] + 1, dtype=np.int64)
    dt = np.empty(n_grid)
    rows = np.empty(n_grid, dtype=np.int64)
    states = np.empty((n_grid, 6))
    rel_a = np.empty(6)
    rel_b = np.empty(6)
    cf = np.empty((3, 4))
    step_of = np.empty(n_imp, dtype=np.int64)
    errors = np.empty((n_grid if expansion is not None else 0, 2))
    mark = np.zeros(n_grid, dtype=np.int8)
    for p in range(n_plans):
        j0 = _impulse_steps(t, imp_t[p], step_of)
        n_points = _plan_reach(p, t, imp_t, prot_pre, prot_post, mu, bound_scale, k_start, lower, lower_min,
                               step_order, gate + margin, coef, near, flags, n_flags, points)
        row = p if protected_given else 0
        if expansion is not None:
            if _coarse_differs(p, expansion[8]):  # a first look on the coarse lattice, then the lattice's own
                n_points = _first_look(p, points, n_points, t, seg_t, nominal, expansion, mu, scratch, rows, dt,
                                       bounds, prot[0], errors, obj, flags, n_flags, step_of, j0, gate + margin,
                                       slow_speed, rel_a, rel_b, mark)
            _expanded_at_points(p, points, n_points, t, seg_t, nominal, expansion, expansion[5], mu, scratch, rows,
                                dt, bounds, prot[0])
        elif not protected_given:
            _protected_at_points(p, points, n_points, t, seg_state, seg_t, nominal, mu, dt, rows, states, bounds,
                                 prot[0])
        for n in range(n_obj):
            steps = flags[n, :n_flags[n]]
            if not objects_at_burns:  # the objects at the burns whose steps are examined
                _objects_at_burns(p, n, steps, j0, step_of, t, obj, imp_t, mu, states, obj_imp)
            if n_flags[n]:
                count = _examine_steps(p, n, steps, j0, j0, step_of, t, prot[row], obj, imp_t, prot_pre, prot_post,
                                       obj_imp, gate, margin, slow_speed, rel_a, rel_b, cf, out_i, out_f, count)
    return count


@numba.njit(cache=True)
def same_passes(a_plan, a_obj, a_t, b_plan, b_obj, b_t, tolerance):
    """Which candidates of set a (plan (A,), object (A,), time (A,) s; plans ascending) have one of
    set b (the same, plans ascending) with the same plan and object within ``tolerance`` s, and
    which of b have one of a: (found (A,), matched (B,)) booleans. A merge over the plans."""
    found = np.zeros(a_plan.shape[0], dtype=np.bool_)
    matched = np.zeros(b_plan.shape[0], dtype=np.bool_)
    i = 0
    j = 0
    while i < a_plan.shape[0] and j < b_plan.shape[0]:
        p = min(a_plan[i], b_plan[j])
        i_end = i
        while i_end < a_plan.shape[0] and a_plan[i_end] == p:
            i_end += 1
        j_end = j
        while j_end < b_plan.shape[0] and b_plan[j_end] == p:
            j_end += 1
        for ia in range(i, i_end):
            for jb in range(j, j_end):
                if a_obj[ia] == b_obj[jb] and abs(a_t[ia] - b_t[jb]) < tolerance:
                    found[ia] = True
                    matched[jb] = True
        i, j = i_end, j_end
    return found, matched


@numba.njit(cache=True)
def followed_passes(tca, obj, miss, step, k_start, imp_t, seg_t, t_end, half_width):
    """Candidates that follow known passes on maneuvered trajectories, as :func:`screen` writes them.

    tca, obj, miss, step : (R,) the known passes' TCA (s), object, miss (m) and grid step.
    k_start (P,) : each plan's first grid step screened again; only passes from it on are followed.
    imp_t (P, M), seg_t (P, M + 1) : the burn times and segment start times (s).
    t_end : the interval's end (s); half_width : the bracket's half width (s).

    Returns out_i (C, 4) (plan, object, segment, KIND_BRACKET) and out_f (C, 6) (lo, hi, tca,
    miss, lo, hi): per plan and pass, the bracket tca +- half_width cut to the segment that holds
    the TCA (a burn at the TCA acts after it).
    """
    n_plans, n_imp = imp_t.shape
    count = 0
    for p in range(n_plans):
        for r in range(tca.shape[0]):
            if step[r] >= k_start[p]:
                count += 1
    out_i = np.empty((count, 4), dtype=np.int64)
    out_f = np.empty((count, 6))
    c = 0
    for p in range(n_plans):
        for r in range(tca.shape[0]):
            if step[r] < k_start[p]:
                continue
            t0 = tca[r]
            seg = 0
            for j in range(n_imp):
                if imp_t[p, j] <= t0:
                    seg += 1
            seg_end = imp_t[p, seg] if seg < n_imp else t_end
            lo = max(t0 - half_width, seg_t[p, seg])
            hi = min(t0 + half_width, seg_end)
            out_i[c, 0], out_i[c, 1], out_i[c, 2], out_i[c, 3] = p, obj[r], seg, KIND_BRACKET
            out_f[c, 0], out_f[c, 1], out_f[c, 2], out_f[c, 3], out_f[c, 4], out_f[c, 5] = lo, hi, t0, miss[r], lo, hi
            c += 1
    return out_i, out_f
