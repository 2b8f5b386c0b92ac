"""Encounter-plane (2D, short-encounter) collision-probability methods.

Every function here takes the miss vector ``miss`` (..., 2) in m, the combined
covariance ``cov`` (..., 2, 2) in m^2 and the hard-body radius ``hbr`` (...) in m,
all in the encounter plane (perpendicular to the relative velocity; see
:mod:`spacenav.collision.encounter`), broadcasts them, and returns Pc (...).

The short-encounter model (Foster & Estes 1992; Chan 2008, ch. 3): the relative
motion is a straight line at constant velocity during the encounter, the
position uncertainty is constant and Gaussian, and the velocity uncertainty is
neglected; then Pc is the mass of the projected 2D Gaussian inside the disc of
radius HBR. It fails for slow encounters (see :mod:`spacenav.collision.validity`).
"""

from __future__ import annotations

import numba
import numpy as np

from ..core.gaussian_disc import disc_probability_batch, normal_interval_array
from .encounter import principal_axes
from .inputs import scalar_or_array
from .registry import register_pc_method

_SQRT2 = np.sqrt(2.0)


def _principal(miss, cov, hbr):
    miss = np.asarray(miss, dtype=float)
    cov = np.asarray(cov, dtype=float)
    hbr = np.asarray(hbr, dtype=float)
    u1, u2, s1, s2 = principal_axes(miss, cov)
    return np.broadcast_arrays(u1, u2, s1, s2, hbr)


def pc_foster(miss: np.ndarray, cov: np.ndarray, hbr: np.ndarray, *, rtol: float = 1e-10) -> np.ndarray:
    """Foster's Pc: the exact integral of the 2D Gaussian over the hard-body disc.

    Foster & Estes 1992 (NASA JSC-25898); CARA's Pc2D_Foster. Written in the
    covariance's principal axes as a 1D integral of error functions and computed
    by adaptive Gauss-Kronrod quadrature to ``rtol`` relative
    (:mod:`spacenav.core.gaussian_disc`); degenerate covariances (a line or a
    point: exactly known positions) in closed form. HBR = inf gives 1, HBR = 0
    gives 0, a NaN covariance NaN. The reference every other 2D method is
    checked against.
    """
    u1, u2, s1, s2, r = _principal(miss, cov, hbr)
    shape = u1.shape
    out = np.empty(u1.size)
    disc_probability_batch(*(np.ascontiguousarray(a, dtype=float).ravel() for a in (u1, u2, s1, s2, r)),
                           float(rtol), out)
    return out.reshape(shape)


def pc_elrod(miss: np.ndarray, cov: np.ndarray, hbr: np.ndarray, *, order: int = 64) -> np.ndarray:
    """Error-function form with fixed-order quadrature (Elrod 2019, CARA's PcElrod / PcCircle).

        Pc = int_{-R}^{R} N(x; u1, s1) * P(|Y| <= sqrt(R^2 - x^2)) dx

    along the major axis, with x = R sin(theta) and ``order``-point Gauss-Legendre
    quadrature in theta over the part of the disc within u1 +- 12 s1. Pure numpy,
    no adaptivity: fast and accurate while the hard-body radius is not large
    against the minor-axis sigma (see ``validity``).
    """
    u1, u2, s1, s2, r = _principal(miss, cov, hbr)
    nodes, weights = np.polynomial.legendre.leggauss(int(order))
    s1 = np.maximum(s1, 1e-300)
    s2 = np.maximum(s2, 1e-300)
    rr = np.maximum(r, 1e-300)
    lo = np.clip((u1 - 12.0 * s1) / rr, -1.0, 1.0)
    hi = np.clip((u1 + 12.0 * s1) / rr, -1.0, 1.0)
    th_lo, th_hi = np.arcsin(lo), np.arcsin(hi)
    half = 0.5 * (th_hi - th_lo)
    theta = (0.5 * (th_hi + th_lo))[..., None] + half[..., None] * nodes
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        x = rr[..., None] * np.sin(theta)
        chord = rr[..., None] * np.cos(theta)
        gauss = np.exp(-0.5 * ((x - u1[..., None]) / s1[..., None]) ** 2) / (np.sqrt(2 * np.pi) * s1[..., None])
        inner = normal_interval_array(-np.abs(u2)[..., None] / s2[..., None], chord / s2[..., None])
        pc = half * np.sum(weights * np.nan_to_num(gauss * inner) * chord, axis=-1)
    return _exact_limits(np.clip(pc, 0.0, 1.0), miss, cov, hbr, u1, s1, s2, r)


def _exact_limits(pc, miss, cov, hbr, u1, s1, s2, r):
    """Shared edge cases of the approximations: degenerate covariances (s2 <= 1e-12 HBR), HBR 0 or
    infinite and NaN inputs exactly (Foster, computed on those rows only)."""
    special = (s2 <= 1e-12 * r) | ~np.isfinite(r) | (r <= 0) | np.isnan(u1 + s1)
    if not np.any(special):
        return pc
    shape = special.shape
    rows = np.nonzero(special.ravel())[0]
    pc = np.array(pc, dtype=float).reshape(-1)
    miss, cov, hbr = (np.broadcast_to(np.asarray(x, dtype=float), (*shape, *tail)).reshape(-1, *tail)[rows]
                      for x, tail in ((miss, (2,)), (cov, (2, 2)), (hbr, ())))
    pc[rows] = pc_foster(miss, cov, hbr)
    return pc.reshape(shape)


def pc_chan(miss: np.ndarray, cov: np.ndarray, hbr: np.ndarray, *, terms: int = 10) -> np.ndarray:
    """Chan's series (F. K. Chan, *Spacecraft Collision Probability*, Aerospace Press 2008, ch. 4-5).

    The ellipse is replaced by the circle of equal area (sigma^2 = s1 s2); then
    with u = R^2 / (s1 s2) and v = (u1/s1)^2 + (u2/s2)^2,

        Pc = sum_{m=0}^{terms-1} exp(-v/2) (v/2)^m / m! * [1 - exp(-u/2) sum_{k=0}^{m} (u/2)^k / k!]

    (Chan 2008, eq. 5.37). The bracket is the regularized incomplete gamma function
    P(m + 1, u/2), the weights Poisson probabilities: both evaluated without
    overflow. With enough terms it is the exact Pc of the equal-area isotropic
    Gaussian; its error against Foster comes from that equivalence (aspect ratio,
    HBR against sigma) and from truncation when v is large.
    """
    from scipy.special import gammainc, gammaln  # here: scipy.special costs ~0.1 s at every start-up otherwise

    terms = int(terms)
    if terms < 1:
        raise ValueError(f"terms must be >= 1, got {terms}")
    u1, u2, s1, s2, r = _principal(miss, cov, hbr)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        prod = np.maximum(s1 * s2, 1e-300)
        half_u = 0.5 * r * r / prod
        half_v = 0.5 * ((u1 / np.maximum(s1, 1e-300)) ** 2 + (u2 / np.maximum(s2, 1e-300)) ** 2)
        m = np.arange(terms)
        log_weight = m * np.log(half_v[..., None]) - half_v[..., None] - gammaln(m + 1.0)
        log_weight = np.where((half_v[..., None] == 0) & (m == 0), 0.0, log_weight)
        pc = np.sum(np.exp(log_weight) * gammainc(m + 1.0, half_u[..., None]), axis=-1)
    return _exact_limits(np.clip(np.nan_to_num(pc), 0.0, 1.0), miss, cov, hbr, u1, s1, s2, r)


def pc_chen_bai(miss: np.ndarray, cov: np.ndarray, hbr: np.ndarray) -> np.ndarray:
    """Chen & Bai's closed form, the paper's method (Chen, Bai, Liang, Li,
    *Orbital Data Applications for Space Objects*, Springer 2017, ch. 4):

        Pc = exp(-(u1^2/s1^2 + u2^2/s2^2)/2) * (1 - exp(-R^2 / (2 s1 s2)))

    in the covariance's principal axes: the first term of Chan's series. With the
    original project's isotropic sigmas this is exactly its ``ChenBai_approach``
    (for the book's own per-object N/T/W formulation see :func:`pc_chen_bai_ntw`). The same
    number as ``pc_chan(..., terms=1)``, written out (1 - exp(-x) as -expm1(-x)).
    """
    u1, u2, s1, s2, r = _principal(miss, cov, hbr)
    pc = np.empty(u1.size)
    _chen_bai_rows(*(np.ascontiguousarray(x, dtype=float).ravel() for x in (u1, u2, s1, s2, r)), pc)
    return _exact_limits(pc.reshape(u1.shape), miss, cov, hbr, u1, s1, s2, r)


@numba.njit(cache=True)
def _chen_bai_rows(u1, u2, s1, s2, r, pc):
    """Chen-Bai Pc (C,) of rows in principal axes (C,), clipped to [0, 1] (NaN as 0)."""
    for c in range(u1.shape[0]):
        half_u = 0.5 * r[c] * r[c] / max(s1[c] * s2[c], 1e-300)
        x1 = u1[c] / max(s1[c], 1e-300)
        x2 = u2[c] / max(s2[c], 1e-300)
        value = np.exp(-0.5 * (x1 * x1 + x2 * x2)) * -np.expm1(-half_u)
        pc[c] = 0.0 if np.isnan(value) else min(max(value, 0.0), 1.0)


def pc_chen_bai_ntw(r1, v1, r2, v2, sigma1_ntw, sigma2_ntw, hbr):
    """Chen-Bai Pc from two states and per-object N, T, W sigmas (the book's formulation).

    Chen, Bai et al. 2017, pp. 171-177 (the worked example on p. 177 is a test
    vector): the two paths are straight lines near TCA, crossing at the angle psi
    between the velocities; x is the distance between the lines (their common
    perpendicular, along which both objects' N sigmas act), y the in-plane offset
    produced by the difference of their crossing times; the T and W sigmas project
    on y through psi and the speed ratio nu = |v2|/|v1|. Pc is then the Chen-Bai
    closed form with sigma_x^2 = s1N^2 + s2N^2 and

        sigma_y^2 = [(s1T nu sin psi)^2 + ((1 - nu cos psi) s1W)^2 + (s2T sin psi)^2
                     + ((nu - cos psi) s2W)^2] / (1 + nu^2 - 2 nu cos psi).

    r, v: (..., 3) m, m/s at (or near) TCA; sigma*_ntw: (..., 3) m; hbr (...) m.
    Parallel velocities have no crossing geometry: NaN.
    """
    r1, v1, r2, v2 = (np.asarray(a, dtype=float) for a in (r1, v1, r2, v2))
    s1, s2 = np.asarray(sigma1_ntw, dtype=float), np.asarray(sigma2_ntw, dtype=float)
    hbr = np.asarray(hbr, dtype=float)
    dr = r2 - r1
    speed1, speed2 = np.linalg.norm(v1, axis=-1), np.linalg.norm(v2, axis=-1)
    nu = speed2 / speed1
    cos_psi = np.clip(np.sum(v1 * v2, axis=-1) / (speed1 * speed2), -1.0, 1.0)
    sin2_psi = 1.0 - cos_psi**2
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = speed1 * speed2 * sin2_psi
        d1, d2 = np.sum(dr * v1, axis=-1), np.sum(dr * v2, axis=-1)
        # times at which each object reaches the common perpendicular of the two lines
        t1 = (nu * d1 - cos_psi * d2) / denom
        t2 = (cos_psi * d1 - d2 / nu) / denom
        closest = dr + v2 * t2[..., None] - v1 * t1[..., None]
        mu_x = np.linalg.norm(closest, axis=-1)
        geometry = 1.0 + nu**2 - 2.0 * nu * cos_psi
        mu_y = speed2 * np.sqrt(sin2_psi) * np.abs(t2 - t1) / np.sqrt(geometry)
        var_x = s1[..., 0] ** 2 + s2[..., 0] ** 2
        var_y = ((s1[..., 1] * nu) ** 2 * sin2_psi + ((1 - nu * cos_psi) * s1[..., 2]) ** 2
                 + s2[..., 1] ** 2 * sin2_psi + ((nu - cos_psi) * s2[..., 2]) ** 2) / geometry
        pc = np.exp(-0.5 * (mu_x**2 / var_x + mu_y**2 / var_y)) * -np.expm1(-(hbr**2) / (2 * np.sqrt(var_x * var_y)))
    pc = np.where(sin2_psi > 0, pc, np.nan)
    return scalar_or_array(pc)


def domain_small_disc(max_hbr_over_s2: float, max_aspect: float, max_sigmas: float):
    """Domain predicate: HBR <= max_hbr_over_s2 * s2, s1/s2 <= max_aspect, and the miss
    within max_sigmas standard deviations along each principal axis."""

    def inside(u1, u2, s1, s2, hbr):
        with np.errstate(divide="ignore", invalid="ignore"):
            return ((hbr <= max_hbr_over_s2 * s2) & (s1 <= max_aspect * s2)
                    & (np.abs(u1) <= max_sigmas * s1) & (np.abs(u2) <= max_sigmas * s2))

    return inside


# Domains and accuracies measured on random geometries against foster
# (tools/pc_accuracy.py; table in docs/collision-probability.md).
register_pc_method(
    "foster", pc_foster,
    "exact 2D integral over the hard-body disc (adaptive quadrature; the reference)",
    "Foster & Estes 1992, NASA JSC-25898; error-function form as Elrod 2019",
    validity="short (fast) encounters: straight-line relative motion, constant covariance, no velocity "
             "uncertainty during the encounter (check with spacenav.collision.check_2d_validity)",
)
register_pc_method(
    "elrod", pc_elrod,
    "error-function integral with fixed 64-point quadrature (fast, vectorized)",
    "Elrod 2019, AAS 19-632; NASA CARA PcElrod / PcCircle",
    validity="as foster, and HBR <= 10 x the encounter-plane minor-axis sigma (aspect ratio up to 1000)",
    accuracy=1e-8,
    domain=domain_small_disc(10.0, 1000.0, 6.0),
)
register_pc_method(
    "chan", pc_chan,
    "Chan's series, equal-area isotropic approximation (terms=10 by default)",
    "Chan 2008, Spacecraft Collision Probability, eq. 5.37",
    validity="as foster, and HBR <= 0.1 x minor-axis sigma, aspect ratio <= 10, miss within 5 sigma per axis",
    accuracy=0.03,
    domain=domain_small_disc(0.1, 10.0, 5.0),
)
register_pc_method(
    "chen-bai", pc_chen_bai,
    "closed form, first term of Chan's series (the paper's method)",
    "Chen, Bai et al. 2017, Orbital Data Applications for Space Objects, ch. 4",
    validity="as foster, and HBR <= 0.1 x minor-axis sigma, miss within 5 sigma per axis (any aspect ratio)",
    accuracy=0.05,
    domain=domain_small_disc(0.1, 1000.0, 5.0),
)
