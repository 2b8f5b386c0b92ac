"""Probability mass of a 2D Gaussian inside a disc: the numeric kernel of Foster's Pc.

Unit-free: lengths in any one unit. The density is written in its principal axes,
X ~ N(u1, s1^2) along the major axis and Y ~ N(u2, s2^2) along the minor axis
(s1 >= s2), and the disc of radius R is centred on the origin:

    P = int_{-R}^{R} N(y; u2, s2) * P(|X| <= sqrt(R^2 - y^2)) dy          (1)

(Foster & Estes 1992, JSC-25898; the error-function form of the inner integral
as in Elrod 2019). The outer variable runs along the *minor* axis, where the
density is narrowest, and is substituted y = R sin(theta), which removes the
square-root singularity of the chord at the disc's edge. The integral is computed
by globally adaptive Gauss-Kronrod (7-15) quadrature with breakpoints at the
density's centre and +-8 sigma and at the chord where the inner probability steps
(sqrt(R^2 - y^2) = |u1|), until QUADPACK's error estimate is below ``rtol`` times
the integral. The inner interval probability is evaluated without
cancellation (complementary error functions, a Taylor form for narrow
intervals), so tiny probabilities keep their relative accuracy.
"""

from __future__ import annotations

import math

import numba
import numpy as np

# Gauss-Kronrod 7-15 nodes (positive half, descending, last is 0) and weights
# (Piessens et al. 1983, QUADPACK); the Gauss nodes are the odd-indexed ones.
_XGK = np.array([
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0,
])
_WGK = np.array([
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714,
])
_WG = np.array([
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327,
])

_SQRT_HALF = math.sqrt(0.5)
_INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)
MAX_INTERVALS = 200


def _normal_interval(center: float, half_width: float) -> float:
    """P(|Z - center| <= half_width) for a standard normal Z, half_width >= 0, without cancellation.

    Narrow intervals use the Taylor series of the integral about the midpoint
    (exact to ~1e-14 when half_width * max(1, |center|) < 0.025); wide ones
    complementary error functions on the side of the tail.
    """
    h = 2.0 * half_width
    m = center
    if h * max(1.0, abs(m)) < 0.05:
        m2 = m * m
        return h * _INV_SQRT_2PI * math.exp(-0.5 * m2) * (
            1.0 + (m2 - 1.0) * h * h / 24.0 + (m2 * m2 - 6.0 * m2 + 3.0) * h ** 4 / 1920.0)
    lo = center - half_width
    hi = center + half_width
    if lo < -8.5 and hi > 8.5:
        return 1.0  # both tails below 1e-17
    if lo >= 0.0:
        return 0.5 * (math.erfc(lo * _SQRT_HALF) - math.erfc(hi * _SQRT_HALF))
    if hi <= 0.0:
        return 0.5 * (math.erfc(-hi * _SQRT_HALF) - math.erfc(-lo * _SQRT_HALF))
    return 1.0 - 0.5 * (math.erfc(-lo * _SQRT_HALF) + math.erfc(hi * _SQRT_HALF))


normal_interval = numba.njit(cache=True)(_normal_interval)


@numba.njit(cache=True)
def _normal_interval_many(center, half_width, out):
    for i in range(center.shape[0]):
        out[i] = normal_interval(center[i], half_width[i])


def normal_interval_array(center: np.ndarray, half_width: np.ndarray) -> np.ndarray:
    """``normal_interval`` over broadcasting arrays (compiled on first use, not at import)."""
    center, half_width = np.broadcast_arrays(np.asarray(center, dtype=float), np.asarray(half_width, dtype=float))
    out = np.empty(center.size)
    _normal_interval_many(np.ascontiguousarray(center).ravel(), np.ascontiguousarray(half_width).ravel(), out)
    return out.reshape(center.shape)


@numba.njit(cache=True)
def _integrand(theta, a1, u2, s1, s2, r):
    """Integrand of (1) in theta (y = R sin theta), a1 = |u1|."""
    y = r * math.sin(theta)
    c = r * math.cos(theta)
    z = (y - u2) / s2
    if abs(z) > 40.0:
        return 0.0
    density = _INV_SQRT_2PI / s2 * math.exp(-0.5 * z * z)
    return density * normal_interval(-a1 / s1, c / s1) * c


@numba.njit(cache=True)
def _kronrod(a, b, a1, u2, s1, s2, r):
    """Gauss-Kronrod 7-15 on [a, b]: (Kronrod estimate, error estimate).

    The error estimate is QUADPACK's (QK15): resasc * min(1, (200 |K - G| / resasc)^1.5)
    with resasc the integral of |f - mean f|; it tracks the true error of the Kronrod
    rule far more closely than |K - G| itself.
    """
    half = 0.5 * (b - a)
    mid = 0.5 * (a + b)
    f = np.empty(15)
    f[7] = _integrand(mid, a1, u2, s1, s2, r)
    for j in range(7):
        dx = half * _XGK[j]
        f[j] = _integrand(mid - dx, a1, u2, s1, s2, r)
        f[14 - j] = _integrand(mid + dx, a1, u2, s1, s2, r)
    res_k = _WGK[7] * f[7]
    res_g = _WG[3] * f[7]
    for j in range(7):
        res_k += _WGK[j] * (f[j] + f[14 - j])
        if j % 2 == 1:
            res_g += _WG[j // 2] * (f[j] + f[14 - j])
    mean = 0.5 * res_k
    resasc = _WGK[7] * abs(f[7] - mean)
    for j in range(7):
        resasc += _WGK[j] * (abs(f[j] - mean) + abs(f[14 - j] - mean))
    err = abs(res_k - res_g) * half
    resasc *= abs(half)
    if resasc != 0.0 and err != 0.0:
        err = resasc * min(1.0, (200.0 * err / resasc) ** 1.5)
    return res_k * half, err


@numba.njit(cache=True)
def disc_probability(u1: float, u2: float, s1: float, s2: float, r: float, rtol: float) -> float:
    """Mass of N((u1, u2), diag(s1^2, s2^2)) inside the disc |x| <= r; s1 >= s2 > 0, r > 0."""
    a1 = abs(u1)
    # breakpoints in theta, sorted, inside (-pi/2, pi/2)
    cuts = np.empty(8)
    n_cuts = 0
    for y in (u2 - 8.0 * s2, u2 + 8.0 * s2):
        if -r < y < r:
            cuts[n_cuts] = math.asin(y / r)
            n_cuts += 1
    if a1 < r:
        step = math.acos(a1 / r)
        cuts[n_cuts] = -step
        cuts[n_cuts + 1] = step
        n_cuts += 2
    edges = np.empty(n_cuts + 2)
    edges[0] = -0.5 * math.pi
    edges[1:n_cuts + 1] = np.sort(cuts[:n_cuts])
    edges[n_cuts + 1] = 0.5 * math.pi

    lo = np.empty(MAX_INTERVALS)
    hi = np.empty(MAX_INTERVALS)
    val = np.empty(MAX_INTERVALS)
    err = np.empty(MAX_INTERVALS)
    # Intervals entirely beyond 8 sigma of the density's centre hold at most 6.2e-16 of
    # probability: computed only when the rest is too small for that to be negligible.
    y_lo = math.asin(max(-1.0, min(1.0, (u2 - 8.0 * s2) / r)))
    y_hi = math.asin(max(-1.0, min(1.0, (u2 + 8.0 * s2) / r)))
    n = 0
    core = 0.0
    for k in range(n_cuts + 1):
        a, b = edges[k], edges[k + 1]
        if b > a and not (b <= y_lo or a >= y_hi):
            lo[n], hi[n] = a, b
            val[n], err[n] = _kronrod(a, b, a1, u2, s1, s2, r)
            core += val[n]
            n += 1
    for k in range(n_cuts + 1):
        a, b = edges[k], edges[k + 1]
        if b > a and (b <= y_lo or a >= y_hi) and 0.1 * rtol * core < 6.2e-16:
            lo[n], hi[n] = a, b
            val[n], err[n] = _kronrod(a, b, a1, u2, s1, s2, r)
            n += 1
    while True:
        total = 0.0
        total_err = 0.0
        worst = 0
        for k in range(n):
            total += val[k]
            total_err += err[k]
            if err[k] > err[worst]:
                worst = k
        if total_err <= rtol * abs(total) or total_err < 1e-300 or n + 1 > MAX_INTERVALS:
            return total
        mid = 0.5 * (lo[worst] + hi[worst])
        if not (lo[worst] < mid < hi[worst]):  # interval at machine resolution
            return total
        lo[n] = mid
        hi[n] = hi[worst]
        hi[worst] = mid
        val[worst], err[worst] = _kronrod(lo[worst], hi[worst], a1, u2, s1, s2, r)
        val[n], err[n] = _kronrod(lo[n], hi[n], a1, u2, s1, s2, r)
        n += 1


@numba.njit(cache=True)
def disc_probability_batch(u1, u2, s1, s2, r, rtol, out):
    """``disc_probability`` over 1D arrays (same length); degenerate densities in closed form.

    s2 <= 1e-12 r: the density is a line (or a point when s1 is that small too),
    integrated exactly along the chord y = u2. r = inf gives 1.
    """
    for i in range(u1.shape[0]):
        ri = r[i]
        if not (ri > 0.0):
            out[i] = 0.0 if ri == 0.0 else np.nan
        elif math.isnan(u1[i] + u2[i] + s1[i] + s2[i]):
            out[i] = np.nan
        elif math.isinf(ri):
            out[i] = 1.0
        elif s2[i] <= 1e-12 * ri:
            if s1[i] <= 1e-12 * ri:
                out[i] = 1.0 if u1[i] * u1[i] + u2[i] * u2[i] < ri * ri else 0.0
            elif abs(u2[i]) >= ri:
                out[i] = 0.0
            else:
                chord = math.sqrt(ri * ri - u2[i] * u2[i])
                out[i] = normal_interval(-abs(u1[i]) / s1[i], chord / s1[i])
        else:
            out[i] = min(1.0, disc_probability(u1[i], u2[i], s1[i], s2[i], ri, rtol))
