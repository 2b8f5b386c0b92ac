"""The encounter (conjunction) plane: the plane perpendicular to the relative velocity.

For a short, fast encounter the relative motion is a straight line during the
hours-long uncertainty; the collision probability reduces to a 2D integral in the
plane perpendicular to the relative velocity (Foster & Estes 1992; Chan 2008,
ch. 3; NASA CARA's Pc2D). Both the miss vector and the combined covariance are
projected on that plane.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def _basis_rows(dr, dv, out):
    """encounter_basis for rows dr, dv (C, 3) into out (C, 2, 3)."""
    for c in range(dr.shape[0]):
        vn = np.sqrt(dv[c, 0] ** 2 + dv[c, 1] ** 2 + dv[c, 2] ** 2)
        z0, z1, z2 = dv[c, 0] / vn, dv[c, 1] / vn, dv[c, 2] / vn
        along = dr[c, 0] * z0 + dr[c, 1] * z1 + dr[c, 2] * z2
        x0, x1, x2 = dr[c, 0] - along * z0, dr[c, 1] - along * z1, dr[c, 2] - along * z2
        xn = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        scale = np.sqrt(dr[c, 0] ** 2 + dr[c, 1] ** 2 + dr[c, 2] ** 2)
        if xn <= 1e-12 * max(scale, 1e-300):
            # a zero perpendicular miss: z x (the ECI axis least aligned with z)
            a0, a1, a2 = abs(z0), abs(z1), abs(z2)
            if a0 <= a1 and a0 <= a2:
                x0, x1, x2 = 0.0, z2, -z1
            elif a1 <= a2:
                x0, x1, x2 = -z2, 0.0, z0
            else:
                x0, x1, x2 = z1, -z0, 0.0
            xn = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        x0, x1, x2 = x0 / xn, x1 / xn, x2 / xn
        out[c, 0, 0], out[c, 0, 1], out[c, 0, 2] = x0, x1, x2
        out[c, 1, 0], out[c, 1, 1], out[c, 1, 2] = z1 * x2 - z2 * x1, z2 * x0 - z0 * x2, z0 * x1 - z1 * x0


@numba.njit(cache=True)
def _project_rows(dr, dv, cov, basis, miss, cov2):
    """project_to_encounter_plane for rows dr, dv (C, 3), cov (C, 3, 3) into miss (C, 2) and
    cov2 (C, 2, 2) (basis (C, 2, 3) scratch)."""
    _basis_rows(dr, dv, basis)
    for c in range(dr.shape[0]):
        for i in range(2):
            miss[c, i] = basis[c, i, 0] * dr[c, 0] + basis[c, i, 1] * dr[c, 1] + basis[c, i, 2] * dr[c, 2]
        for i in range(2):
            for j in range(i, 2):
                acc = 0.0
                for k in range(3):
                    row = cov[c, k, 0] * basis[c, j, 0] + cov[c, k, 1] * basis[c, j, 1] + cov[c, k, 2] * basis[c, j, 2]
                    acc += basis[c, i, k] * row
                cov2[c, i, j] = acc
        cov2[c, 1, 0] = cov2[c, 0, 1]


def _rows(x: np.ndarray, shape: tuple[int, ...], tail: tuple[int, ...]) -> np.ndarray:
    return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), (*shape, *tail))).reshape(-1, *tail)


def encounter_basis(dr: np.ndarray, dv: np.ndarray) -> np.ndarray:
    """Orthonormal basis (..., 2, 3) of the encounter plane.

    Row 0 (x) is the direction of the miss vector's component perpendicular to the
    relative velocity (any perpendicular direction when that component is zero: z x the ECI
    axis least aligned with z), row 1 (y) = z x x with z = dv / |dv|.
    dr, dv: (..., 3) relative position (m) and velocity (m/s), object minus protected.
    """
    shape = np.broadcast_shapes(np.shape(dr)[:-1], np.shape(dv)[:-1])
    out = np.empty((int(np.prod(shape)), 2, 3))
    _basis_rows(_rows(dr, shape, (3,)), _rows(dv, shape, (3,)), out)
    return out.reshape(*shape, 2, 3)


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
    """Miss vector (..., 2) in m and covariance (..., 2, 2) in m^2 in the encounter plane
    (:func:`encounter_basis`), in one compiled loop.

    dr, dv: (..., 3) relative state at TCA; cov: (..., 3, 3) combined position
    covariance (m^2), same inertial frame.
    """
    shape = np.broadcast_shapes(np.shape(dr)[:-1], np.shape(dv)[:-1], np.shape(cov)[:-2])
    n = int(np.prod(shape))
    miss, cov2 = np.empty((n, 2)), np.empty((n, 2, 2))
    _project_rows(_rows(dr, shape, (3,)), _rows(dv, shape, (3,)), _rows(cov, shape, (3, 3)), np.empty((n, 2, 3)),
                  miss, cov2)
    return miss.reshape(*shape, 2), cov2.reshape(*shape, 2, 2)


@numba.njit(cache=True)
def _principal_rows(miss, cov, u1, u2, s1, s2):
    """principal_axes for rows miss (C, 2), cov (C, 2, 2) into u1, u2, s1, s2 (C,)."""
    for c in range(miss.shape[0]):
        a = cov[c, 0, 0]
        b = 0.5 * (cov[c, 0, 1] + cov[c, 1, 0])
        d = cov[c, 1, 1]
        rad = np.sqrt((0.5 * (a - d)) ** 2 + b * b)
        lam1 = 0.5 * (a + d) + rad
        # the minor eigenvalue from the determinant: half the trace less rad would cancel
        # catastrophically for a thin ellipse (relative error ~1e-16 * aspect^2)
        lam2 = max(a * d - b * b, 0.0) / lam1 if lam1 > 0.0 else 0.0
        # the major axis at theta = atan2(2 b, a - d) / 2 in (-pi/2, pi/2]: cos and sin of theta
        # from those of 2 theta by the half-angle formulas, each from the better-conditioned one
        if rad > 0.0:
            cos2 = min(max((a - d) / (2.0 * rad), -1.0), 1.0)
            sin2 = b / rad
            if cos2 >= 0.0:
                ct = np.sqrt(0.5 * (1.0 + cos2))
                st = sin2 / (2.0 * ct)
            else:
                st = np.copysign(np.sqrt(0.5 * (1.0 - cos2)), sin2)
                ct = sin2 / (2.0 * st)
        elif rad == 0.0:  # isotropic: any axes
            ct, st = 1.0, 0.0
        else:  # NaN
            ct = st = np.nan
        u1[c] = ct * miss[c, 0] + st * miss[c, 1]
        u2[c] = -st * miss[c, 0] + ct * miss[c, 1]
        s1[c] = np.sqrt(lam1)
        s2[c] = np.sqrt(lam2)


def principal_axes(miss: np.ndarray, cov: np.ndarray) -> tuple[np.ndarray, ...]:
    """Rotate a 2D miss (..., 2) and covariance (..., 2, 2) to the covariance's axes.

    Returns (u1, u2, s1, s2): miss components along the major and minor axes (m)
    and the standard deviations along them (m), s1 >= s2 >= 0.
    """
    shape = np.broadcast_shapes(np.shape(miss)[:-1], np.shape(cov)[:-2])
    n = int(np.prod(shape))
    out = np.empty((4, n))
    _principal_rows(_rows(miss, shape, (2,)), _rows(cov, shape, (2, 2)), *out)
    u1, u2, s1, s2 = (x.reshape(shape) for x in out)
    return u1, u2, s1, s2
