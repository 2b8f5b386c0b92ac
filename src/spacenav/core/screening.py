"""Close-approach screening on a coarse grid: bracket every local distance minimum.

Unit-free kernel (s, m, m/s). The distance rho(t) between two objects has a
local minimum where the range rate changes sign from negative to positive, i.e.
where f(t) = dr . dv crosses zero upwards. On a grid fine enough that two minima
never share a step (the engine uses a fraction of the shortest orbital period),
every minimum lies in exactly one step whose end values of f have signs (-, +).
Steps whose minimum is certainly beyond the screening distance are pruned:

1. a speed bound: rho(t) >= (rho_a + rho_b - V h) / 2 inside a step of length h
   when the relative speed stays below V;
2. a cubic Hermite interpolation of the relative position (from positions and
   velocities at both ends), whose minimum over 17 samples plus a
   linear-motion correction gives the first guess of the TCA; the step is kept
   when that minimum is within the screening distance plus a margin covering
   the interpolation error.

Impulses split a step at their epoch: the protected object's velocity jumps
there, so the two sides are screened separately and a kink minimum at the burn
itself (f < 0 before, f > 0 after) is reported as an exact candidate.

The boundaries of the interval are minima too when the distance is increasing at
the start or decreasing at the end: those are exact candidates, flagged.
"""

from __future__ import annotations

import numba
import numpy as np

KIND_BRACKET = 0  #: a bracket [a, b] to refine
KIND_START = 1  #: distance increasing at the start: minimum at t = 0
KIND_END = 2  #: distance decreasing at the end: minimum at t = end
KIND_IMPULSE = 3  #: kink minimum at an impulse epoch


@numba.njit(cache=True, inline="always")
def _rel(p, o):
    dx0 = o[0] - p[0]
    dx1 = o[1] - p[1]
    dx2 = o[2] - p[2]
    dv0 = o[3] - p[3]
    dv1 = o[4] - p[4]
    dv2 = o[5] - p[5]
    return dx0, dx1, dx2, dv0, dv1, dv2


@numba.njit(cache=True)
def _hermite_min(pa, oa, pb, ob, h):
    """Minimum distance and its time offset (s from a) of the Hermite cubic of the
    relative motion over a step of length h."""
    ax0, ax1, ax2, av0, av1, av2 = _rel(pa, oa)
    bx0, bx1, bx2, bv0, bv1, bv2 = _rel(pb, ob)
    best_d2 = 1e300
    best_s = 0.0
    for j in range(17):
        s = j / 16.0
        s2 = s * s
        s3 = s2 * s
        h00 = 2 * s3 - 3 * s2 + 1
        h10 = (s3 - 2 * s2 + s) * h
        h01 = -2 * s3 + 3 * s2
        h11 = (s3 - s2) * h
        x0 = h00 * ax0 + h10 * av0 + h01 * bx0 + h11 * bv0
        x1 = h00 * ax1 + h10 * av1 + h01 * bx1 + h11 * bv1
        x2 = h00 * ax2 + h10 * av2 + h01 * bx2 + h11 * bv2
        d2 = x0 * x0 + x1 * x1 + x2 * x2
        if d2 < best_d2:
            best_d2 = d2
            best_s = s
    # Linear-motion correction around the best sample (Hermite derivative).
    s = best_s
    s2 = s * s
    g00 = (6 * s2 - 6 * s) / h
    g10 = 3 * s2 - 4 * s + 1
    g01 = (-6 * s2 + 6 * s) / h
    g11 = 3 * s2 - 2 * s
    s3 = s2 * s
    h00 = 2 * s3 - 3 * s2 + 1
    h10 = (s3 - 2 * s2 + s) * h
    h01 = -2 * s3 + 3 * s2
    h11 = (s3 - s2) * h
    x0 = h00 * ax0 + h10 * av0 + h01 * bx0 + h11 * bv0
    x1 = h00 * ax1 + h10 * av1 + h01 * bx1 + h11 * bv1
    x2 = h00 * ax2 + h10 * av2 + h01 * bx2 + h11 * bv2
    w0 = g00 * ax0 + g10 * av0 + g01 * bx0 + g11 * bv0
    w1 = g00 * ax1 + g10 * av1 + g01 * bx1 + g11 * bv1
    w2 = g00 * ax2 + g10 * av2 + g01 * bx2 + g11 * bv2
    ww = w0 * w0 + w1 * w1 + w2 * w2
    tau = s * h
    dmin2 = best_d2
    if ww > 0:
        shift = -(x0 * w0 + x1 * w1 + x2 * w2) / ww
        tau_new = min(max(tau + shift, 0.0), h)
        d0 = x0 + w0 * (tau_new - tau)
        d1 = x1 + w1 * (tau_new - tau)
        d2_ = x2 + w2 * (tau_new - tau)
        lin2 = d0 * d0 + d1 * d1 + d2_ * d2_
        if lin2 < dmin2:
            dmin2 = lin2
        tau = tau_new
    return np.sqrt(dmin2), tau


@numba.njit(cache=True)
def _screen_step(p_idx, n_idx, a, b, pa, oa, pb, ob, seg, is_first, is_last,
                 gate, margin, out_i, out_f, count):
    """Screen one (sub-)step [a, b]; append candidates; return the new count."""
    ax0, ax1, ax2, av0, av1, av2 = _rel(pa, oa)
    bx0, bx1, bx2, bv0, bv1, bv2 = _rel(pb, ob)
    fa = ax0 * av0 + ax1 * av1 + ax2 * av2
    fb = bx0 * bv0 + bx1 * bv1 + bx2 * bv2
    da = np.sqrt(ax0 * ax0 + ax1 * ax1 + ax2 * ax2)
    db = np.sqrt(bx0 * bx0 + bx1 * bx1 + bx2 * bx2)
    cap = out_i.shape[0]
    if is_first and fa > 0.0 and da <= gate:
        if count < cap:
            out_i[count, 0] = p_idx
            out_i[count, 1] = n_idx
            out_i[count, 2] = seg
            out_i[count, 3] = KIND_START
            out_f[count, 0] = a
            out_f[count, 1] = a
            out_f[count, 2] = a
            out_f[count, 3] = da
        count += 1
    if is_last and fb < 0.0 and db <= gate:
        if count < cap:
            out_i[count, 0] = p_idx
            out_i[count, 1] = n_idx
            out_i[count, 2] = seg
            out_i[count, 3] = KIND_END
            out_f[count, 0] = b
            out_f[count, 1] = b
            out_f[count, 2] = b
            out_f[count, 3] = db
        count += 1
    if fa < 0.0 and fb >= 0.0 and b > a:
        h = b - a
        va = np.sqrt(av0 * av0 + av1 * av1 + av2 * av2)
        vb = np.sqrt(bv0 * bv0 + bv1 * bv1 + bv2 * bv2)
        vmax = 1.25 * max(va, vb) + 1.0
        if 0.5 * (da + db - vmax * h) <= gate + margin:
            dmin, tau = _hermite_min(pa, oa, pb, ob, h)
            if dmin <= gate + margin:
                if count < cap:
                    out_i[count, 0] = p_idx
                    out_i[count, 1] = n_idx
                    out_i[count, 2] = seg
                    out_i[count, 3] = KIND_BRACKET
                    out_f[count, 0] = a
                    out_f[count, 1] = b
                    out_f[count, 2] = a + tau
                    out_f[count, 3] = dmin
                count += 1
    return count


@numba.njit(cache=True)
def screen(t, prot, obj, imp_t, prot_pre, prot_post, obj_imp, gate, margin, out_i, out_f):
    """Find every candidate close approach of each plan with each object.

    Parameters
    ----------
    t : (K,) grid times, s from the start; t[0] = 0, t[-1] = end.
    prot : (P, K, 6) protected states on the grid (after the impulses at or before t).
    obj : (N, K, 6) other objects on the grid.
    imp_t : (P, M) impulse times (s), ascending per plan; NaN = no impulse.
    prot_pre, prot_post : (P, M, 6) protected states just before / after each impulse.
    obj_imp : (P, M, N, 6) other objects at the impulse times.
    gate : screening distance (m); margin : extra distance (m) covering the
        Hermite interpolation error.
    out_i : (C, 4) int64 output rows (plan, object, segment, kind).
    out_f : (C, 4) float64 output rows (a, b, t_guess, d_guess).

    Returns
    -------
    Number of candidates found. When it exceeds C, only the first C rows are
    written: call again with larger outputs.
    """
    n_plans = prot.shape[0]
    n_obj = obj.shape[0]
    n_grid = t.shape[0]
    n_imp = imp_t.shape[1]
    count = 0
    for p in range(n_plans):
        for n in range(n_obj):
            j = 0  # next impulse index
            seg = 0
            while j < n_imp and np.isnan(imp_t[p, j]):
                j += 1
            # impulses at exactly t = 0 count as already applied
            while j < n_imp and imp_t[p, j] <= t[0]:
                j += 1
                seg += 1
            for k in range(n_grid - 1):
                a = t[k]
                pa = prot[p, k]
                oa = obj[n, k]
                first = k == 0
                while j < n_imp and imp_t[p, j] <= t[k + 1]:
                    tau = imp_t[p, j]
                    count = _screen_step(p, n, a, tau, pa, oa, prot_pre[p, j], obj_imp[p, j, n], seg,
                                         first, False, gate, margin, out_i, out_f, count)
                    # kink minimum at the burn
                    bx0, bx1, bx2, bv0, bv1, bv2 = _rel(prot_pre[p, j], obj_imp[p, j, n])
                    f_before = bx0 * bv0 + bx1 * bv1 + bx2 * bv2
                    cx0, cx1, cx2, cv0, cv1, cv2 = _rel(prot_post[p, j], obj_imp[p, j, n])
                    f_after = cx0 * cv0 + cx1 * cv1 + cx2 * cv2
                    dist = np.sqrt(bx0 * bx0 + bx1 * bx1 + bx2 * bx2)
                    if f_before < 0.0 and f_after > 0.0 and dist <= gate:
                        if count < out_i.shape[0]:
                            out_i[count, 0] = p
                            out_i[count, 1] = n
                            out_i[count, 2] = seg + 1
                            out_i[count, 3] = KIND_IMPULSE
                            out_f[count, 0] = tau
                            out_f[count, 1] = tau
                            out_f[count, 2] = tau
                            out_f[count, 3] = dist
                        count += 1
                    a = tau
                    pa = prot_post[p, j]
                    oa = obj_imp[p, j, n]
                    first = False
                    seg += 1
                    j += 1
                count = _screen_step(p, n, a, t[k + 1], pa, oa, prot[p, k + 1], obj[n, k + 1], seg,
                                     first, k + 1 == n_grid - 1, gate, margin, out_i, out_f, count)
    return count
