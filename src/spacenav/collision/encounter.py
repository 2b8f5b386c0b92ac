"""The encounter (conjunction) plane: the plane perpendicular to the relative velocity.

For a short, fast encounter the relative motion is a straight line during the
hours-long uncertainty; the collision probability reduces to a 2D integral in the
plane perpendicular to the relative velocity (Foster & Estes 1992; Chan 2008,
ch. 3; NASA CARA's Pc2D). Both the miss vector and the combined covariance are
projected on that plane.
"""

from __future__ import annotations

import numpy as np


def encounter_basis(dr: np.ndarray, dv: np.ndarray) -> np.ndarray:
    """Orthonormal basis (..., 2, 3) of the encounter plane.

    Row 0 (x) is the direction of the miss vector's component perpendicular to the
    relative velocity (any perpendicular direction when that component is zero),
    row 1 (y) = z x x with z = dv / |dv|.
    dr, dv: (..., 3) relative position (m) and velocity (m/s), object minus protected.
    """
    dr = np.asarray(dr, dtype=float)
    dv = np.asarray(dv, dtype=float)
    z = dv / np.linalg.norm(dv, axis=-1, keepdims=True)
    x = dr - np.einsum("...i,...i->...", dr, z)[..., None] * z
    xn = np.linalg.norm(x, axis=-1, keepdims=True)
    # Fallback axis for a zero perpendicular miss: z x (the ECI axis least aligned with z).
    axis = np.eye(3)[np.argmin(np.abs(z), axis=-1)]
    fallback = np.cross(z, axis)
    fallback /= np.linalg.norm(fallback, axis=-1, keepdims=True)
    scale = np.linalg.norm(dr, axis=-1, keepdims=True)
    use_fallback = xn <= 1e-12 * np.maximum(scale, 1e-300)
    x = np.where(use_fallback, fallback, x / np.where(use_fallback, 1.0, xn))
    y = np.cross(z, x)
    return np.stack([x, y], axis=-2)


def radial_encounter_basis(dr: np.ndarray, dv: np.ndarray, r_protected: np.ndarray) -> np.ndarray:
    """Basis (..., 2, 3) of the encounter plane with axes that do not depend on the miss: x along
    the protected object's radial direction projected on the plane, y = z x x (z = dv / |dv|).

    For plots: the miss points of one conjunction before and after a maneuver share these axes
    (the relative velocity barely changes), as in NASA CARA's encounter-plane figures.
    """
    dv = np.asarray(dv, dtype=float)
    r = np.asarray(r_protected, dtype=float)
    z = dv / np.linalg.norm(dv, axis=-1, keepdims=True)
    x = r - np.einsum("...i,...i->...", r, z)[..., None] * z
    x = x / np.linalg.norm(x, axis=-1, keepdims=True)
    return np.stack([x, np.cross(z, x)], axis=-2)


def project_to_encounter_plane(dr: np.ndarray, dv: np.ndarray, cov: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Miss vector (..., 2) in m and covariance (..., 2, 2) in m^2 in the encounter plane.

    dr, dv: (..., 3) relative state at TCA; cov: (..., 3, 3) combined position
    covariance (m^2), same inertial frame.
    """
    basis = encounter_basis(dr, dv)
    miss = np.einsum("...ij,...j->...i", basis, dr)
    cov2 = basis @ np.asarray(cov, dtype=float) @ np.swapaxes(basis, -1, -2)
    return miss, cov2


def principal_axes(miss: np.ndarray, cov: np.ndarray) -> tuple[np.ndarray, ...]:
    """Rotate a 2D miss (..., 2) and covariance (..., 2, 2) to the covariance's axes.

    Returns (u1, u2, s1, s2): miss components along the major and minor axes (m)
    and the standard deviations along them (m), s1 >= s2 >= 0.
    """
    a = cov[..., 0, 0]
    b = 0.5 * (cov[..., 0, 1] + cov[..., 1, 0])
    c = cov[..., 1, 1]
    half_tr = 0.5 * (a + c)
    rad = np.sqrt((0.5 * (a - c)) ** 2 + b * b)
    lam1 = half_tr + rad
    # the minor eigenvalue from the determinant: half_tr - rad would cancel catastrophically
    # for a thin ellipse (relative error ~1e-16 * aspect^2)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam2 = np.where(lam1 > 0, np.maximum(a * c - b * b, 0.0) / lam1, 0.0)
    theta = 0.5 * np.arctan2(2.0 * b, a - c)
    ct, st = np.cos(theta), np.sin(theta)
    u1 = ct * miss[..., 0] + st * miss[..., 1]
    u2 = -st * miss[..., 0] + ct * miss[..., 1]
    return u1, u2, np.sqrt(lam1), np.sqrt(lam2)
