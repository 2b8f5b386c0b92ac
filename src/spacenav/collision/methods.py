"""Collision-probability methods in the encounter plane.

Each method takes the miss vector ``miss`` (..., 2) in m, the combined covariance
``cov`` (..., 2, 2) in m^2 and the hard-body radius ``hbr`` (...) in m, all in the
encounter plane, and returns Pc (...). Register new methods with
:func:`register_pc_method`; the full validated suite is its own work item.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.special import erf

from .encounter import principal_axes

PcFunction = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class PcMethod:
    """A registered method: its function, a one-line summary and its source."""

    name: str
    function: PcFunction
    summary: str
    source: str


PC_METHODS: dict[str, PcMethod] = {}


def register_pc_method(name: str, function: PcFunction, summary: str = "", source: str = "") -> None:
    """Add a Pc method to the registry under ``name`` (replaces an existing one)."""
    PC_METHODS[name] = PcMethod(name, function, summary, source)


_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(64)
_SQRT2 = np.sqrt(2.0)


def pc_foster(miss: np.ndarray, cov: np.ndarray, hbr: np.ndarray) -> np.ndarray:
    """Integral of the 2D Gaussian over the hard-body disc (Foster & Estes 1992).

    Written in the covariance's principal axes as a 1D integral of error
    functions (Elrod 2019; CARA's Pc2D_Foster does the 2D integral directly):

        Pc = int_{-R}^{R} N(x; u1, s1) * P(|y - u2| <= sqrt(R^2 - x^2); s2) dx

    with x = R sin(theta) so the integrand stays smooth at the disc's edge, the
    outer range clipped to u1 +- 12 s1, and 64-point Gauss-Legendre quadrature.
    """
    miss = np.asarray(miss, dtype=float)
    cov = np.asarray(cov, dtype=float)
    hbr = np.asarray(hbr, dtype=float)
    u1, u2, s1, s2 = principal_axes(miss, cov)
    u1, u2, s1, s2, hbr = np.broadcast_arrays(u1, u2, s1, s2, hbr)
    s1 = np.maximum(s1, 1e-300)
    s2 = np.maximum(s2, 1e-300)
    r = np.maximum(hbr, 1e-300)
    lo = np.clip((u1 - 12.0 * s1) / r, -1.0, 1.0)
    hi = np.clip((u1 + 12.0 * s1) / r, -1.0, 1.0)
    th_lo, th_hi = np.arcsin(lo), np.arcsin(hi)
    half = 0.5 * (th_hi - th_lo)
    mid = 0.5 * (th_hi + th_lo)
    theta = mid[..., None] + half[..., None] * _GL_NODES
    x = r[..., None] * np.sin(theta)
    s = r[..., None] * np.cos(theta)
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        gauss = np.exp(-0.5 * ((x - u1[..., None]) / s1[..., None]) ** 2) / (np.sqrt(2 * np.pi) * s1[..., None])
        inner = 0.5 * (erf((u2[..., None] + s) / (_SQRT2 * s2[..., None]))
                       - erf((u2[..., None] - s) / (_SQRT2 * s2[..., None])))
        pc = half * np.sum(_GL_WEIGHTS * np.nan_to_num(gauss * inner) * s, axis=-1)
    # Degenerate densities, in closed form: exact along the minor axis (a line
    # density: the chord of the disc at y = u2), or along both (a point).
    line = s2 <= 1e-12 * r
    if np.any(line):
        chord = np.sqrt(np.maximum(r * r - u2 * u2, 0.0))
        on_chord = 0.5 * (erf((chord - u1) / (_SQRT2 * s1)) + erf((chord + u1) / (_SQRT2 * s1)))
        point = (u1 * u1 + u2 * u2 < r * r).astype(float)
        pc = np.where(line, np.where(s1 <= 1e-12 * r, point, np.where(np.abs(u2) < r, on_chord, 0.0)), pc)
    pc = np.where(hbr > 0, pc, 0.0)
    return np.clip(pc, 0.0, 1.0)


def pc_chen_bai(miss: np.ndarray, cov: np.ndarray, hbr: np.ndarray) -> np.ndarray:
    """Chen & Bai's closed form (Chen, Bai et al., *Orbital Data Applications for
    Space Objects*, Springer 2017, ch. 4), the paper's method:

        Pc = exp(-(u1^2/s1^2 + u2^2/s2^2)/2) * (1 - exp(-R^2 / (2 s1 s2)))

    in the covariance's principal axes: the first term of Chan's series. Accurate
    when the hard-body radius is small against the standard deviations. With the
    original project's isotropic sigmas this is exactly its ``ChenBai_approach``.
    """
    miss = np.asarray(miss, dtype=float)
    cov = np.asarray(cov, dtype=float)
    hbr = np.asarray(hbr, dtype=float)
    u1, u2, s1, s2 = principal_axes(miss, cov)
    s1 = np.maximum(s1, 1e-300)
    s2 = np.maximum(s2, 1e-300)
    with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
        expo = np.exp(-0.5 * ((u1 / s1) ** 2 + (u2 / s2) ** 2))
        disc = -np.expm1(-(hbr**2) / (2.0 * s1 * s2))
    pc = expo * disc
    degenerate = s2 <= 1e-12 * np.maximum(hbr, 1e-300)  # an exactly known position: no approximation needed
    if np.any(degenerate):
        pc = np.where(degenerate, pc_foster(miss, cov, hbr), pc)
    return np.clip(pc, 0.0, 1.0)


register_pc_method(
    "foster", pc_foster,
    "exact 2D integral over the hard-body disc (operational standard)",
    "Foster & Estes 1992, JSC-25898; Elrod 2019 error-function form",
)
register_pc_method(
    "chen-bai", pc_chen_bai,
    "closed form, first term of Chan's series (the paper's method)",
    "Chen, Bai et al. 2017, Orbital Data Applications for Space Objects",
)
