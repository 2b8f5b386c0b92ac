"""Reference tools for the Pc tests and benchmarks: an independent integral of the 2D
Gaussian over the disc, and random encounter-plane geometries."""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy import integrate

SQRT2 = math.sqrt(2.0)
SQRT_2PI = math.sqrt(2.0 * math.pi)


def reference_pc(miss, cov, hbr) -> float:
    """Mass of N(miss, cov) in the disc |x| <= hbr, from the definition: the outer integral
    along the minor axis (scipy.integrate.quad, epsrel 1e-12, breakpoints at the density's
    centre, +-3 and +-8 sigma and the chord ends), the inner interval probability from
    complementary error functions, or by quadrature of the density when the interval is narrow."""
    lam, vec = np.linalg.eigh(np.asarray(cov, dtype=float))
    s_minor, s_major = np.sqrt(np.maximum(lam, 0.0))
    u_minor, u_major = vec.T @ np.asarray(miss, dtype=float)
    r = float(hbr)
    a_major = abs(u_major)

    def outer(y):
        half = math.sqrt(max(r * r - y * y, 0.0))
        centre, width = -a_major / s_major, half / s_major
        a, b = centre - width, centre + width  # a <= b, a <= 0
        if width < 0.05:  # narrow: integrate the density itself (no difference of close numbers)
            p = width * integrate.quad(lambda t: math.exp(-0.5 * (centre + width * t) ** 2) / SQRT_2PI,
                                       -1.0, 1.0, epsabs=0.0, epsrel=1e-13)[0]
        elif b < 0:
            p = 0.5 * (math.erfc(-b / SQRT2) - math.erfc(-a / SQRT2))
        else:
            p = 1.0 - 0.5 * (math.erfc(-a / SQRT2) + math.erfc(b / SQRT2))
        z = (y - u_minor) / s_minor
        return math.exp(-0.5 * z * z) / (SQRT_2PI * s_minor) * p

    points = [u_minor + k * s_minor for k in (-8, -3, 0, 3, 8)]
    if a_major < r:
        points += [-math.sqrt(r * r - a_major**2), math.sqrt(r * r - a_major**2)]
    points = sorted(p for p in points if -r < p < r)
    with warnings.catch_warnings():  # QUADPACK flags round-off where 1e-12 is out of reach; 1e-10 is not
        warnings.simplefilter("ignore", integrate.IntegrationWarning)
        value, _ = integrate.quad(outer, -r, r, points=points or None, epsabs=0.0, epsrel=1e-12, limit=500)
    return value


def random_geometries(n: int, seed: int, max_aspect_decades: float = 4.0, axis_aligned: bool = False):
    """n encounter-plane cases (miss (n, 2), cov (n, 2, 2), hbr (n,)): log-uniform major sigma
    1 m-10 km, aspect ratio 1-10^max_aspect_decades, HBR 1e-3-1e3 minor sigmas, miss up to
    8 sigma per principal axis, random orientation (or the major axis along x or y exactly,
    so that the principal axes carry no rounding: a rotated covariance of aspect ratio A
    fixes its minor sigma only to ~1e-16 A^2 relative, which alone moves a tail Pc by more
    than 1e-8 at A = 1e4)."""
    rng = np.random.default_rng(seed)
    s1 = 10 ** rng.uniform(0, 4, n)
    s2 = s1 / 10 ** rng.uniform(0, max_aspect_decades, n)
    hbr = s2 * 10 ** rng.uniform(-3, 3, n)
    z = rng.uniform(-8, 8, (n, 2))
    angle = rng.choice([0.0, 0.5 * np.pi], n) if axis_aligned else rng.uniform(0, np.pi, n)
    c, s = np.round(np.cos(angle), 15), np.round(np.sin(angle), 15)
    rot = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
    cov = rot @ (np.eye(2) * np.stack([s1**2, s2**2], -1)[:, None, :]) @ np.swapaxes(rot, -1, -2)
    cov = 0.5 * (cov + np.swapaxes(cov, -1, -2))
    miss = np.einsum("nij,nj->ni", rot, z * np.stack([s1, s2], -1))
    return miss, cov, hbr


def random_encounters(n: int, seed: int, mu: float = 3.986004418e14):
    """n fast LEO conjunctions at TCA, as states: (r1, v1, cov1, r2, v2, cov2, hbr) arrays.

    Object 1 on a random near-circular orbit (a 6,800-7,800 km, e < 0.01, any
    inclination including retrograde and near 180 deg); object 2 at object 1's
    position plus a miss perpendicular to the relative velocity (within ~2 sigma),
    with a velocity turned 20-160 deg about the local vertical (relative speed
    > 2.5 km/s): a short encounter, where the 2D model holds. Covariances: random
    RTN sigmas 5-200 m (object 1) and 20-500 m (object 2), random correlations,
    velocity sigmas 0.01-1 m/s; HBR 5-20 m.
    """
    from spacenav.core import kepler
    from spacenav.core.frames import covariance_rtn_to_eci

    rng = np.random.default_rng(seed)
    elements = np.stack([rng.uniform(6.8e6, 7.8e6, n), rng.uniform(0, 0.01, n), np.arccos(rng.uniform(-1, 1, n)),
                         rng.uniform(0, 2 * np.pi, n), rng.uniform(0, 2 * np.pi, n), rng.uniform(0, 2 * np.pi, n)], -1)
    elements[: n // 10, 2] = np.pi - rng.uniform(0, 0.02, n // 10)  # near-retrograde equatorial
    r1, v1 = kepler.elements_to_rv(elements, mu)
    r_hat = r1 / np.linalg.norm(r1, axis=-1, keepdims=True)
    angle = rng.uniform(np.radians(20), np.radians(160), n) * rng.choice([-1, 1], n)
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    v_h = v1 - np.sum(v1 * r_hat, -1, keepdims=True) * r_hat
    v2 = v_h * c + np.cross(r_hat, v_h) * s + np.sum(v1 * r_hat, -1, keepdims=True) * r_hat
    v2 *= rng.uniform(0.97, 1.03, (n, 1))

    def covariance(lo, hi):
        sig = np.concatenate([10 ** rng.uniform(np.log10(lo), np.log10(hi), (n, 3)),
                              10 ** rng.uniform(-2, 0, (n, 3))], -1)
        corr = np.eye(6) + np.zeros((n, 6, 6))
        rho = rng.uniform(-0.5, 0.5, n)
        corr[:, 0, 1] = corr[:, 1, 0] = rho
        return corr * sig[:, :, None] * sig[:, None, :]

    cov1_rtn, cov2_rtn = covariance(5, 200), covariance(20, 500)
    cov1 = covariance_rtn_to_eci(cov1_rtn, r1, v1)
    cov2 = covariance_rtn_to_eci(cov2_rtn, r1, v2)
    dv = v2 - v1
    u = np.cross(dv, r_hat)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    w = np.cross(dv / np.linalg.norm(dv, axis=-1, keepdims=True), u)
    sigma = np.sqrt(np.einsum("ni,nij,nj->n", u, cov1[:, :3, :3] + cov2[:, :3, :3], u))
    miss = (rng.uniform(-2, 2, (n, 1)) * u + rng.uniform(-1, 1, (n, 1)) * w) * sigma[:, None]
    r2 = r1 + miss
    hbr = rng.uniform(5, 20, n)
    return r1, v1, cov1, r2, v2, cov2, hbr
