"""Covariance tools for conjunction assessment.

Frames: RTN <-> ECI rotations (block-wise for 6x6 state covariances, the frame's
rotation rate neglected as CARA's RIC2ECI does), with the Earth-fixed case where
the RTN frame must be built from the *inertial* velocity v + w x r (docs/design.md, Frames;
otherwise the frame is tilted by the Earth's rotation and Pc is off by ~16 % on
real cases). Combining two objects' covariances, per-axis sigmas, and the
remediation of non-positive-definite covariances by eigenvalue clipping as NASA
CARA does (Hall et al. 2017, "Methods for remediating non-positive-definite
state covariances for collision probability estimation"; CARA's
CovRemEigValClip / RemediateCovariance2x2).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..core.frames import OMEGA_EARTH as EARTH_ROTATION_RATE  # Earth's rotation rate (rad/s, IERS)
from ..core.frames import covariance_eci_to_rtn, covariance_rtn_to_eci

CLIP_FACTORS = (1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2)
"""Eigenvalue floors tried for a 2x2 encounter-plane covariance, as fractions of
the hard-body radius (CARA: clip to (F * HBR)^2, the smallest F that works)."""


class PcWarning(UserWarning):
    """A Pc could not be computed as asked (the value is NaN, or an input was adjusted)."""


class CovarianceWarning(PcWarning):
    """A covariance was not positive definite and has been remediated, or could not be (Pc NaN)."""


def inertial_velocity(r_fixed: np.ndarray, v_fixed: np.ndarray, omega: float = EARTH_ROTATION_RATE) -> np.ndarray:
    """Velocity relative to inertial space, in Earth-fixed axes: v + w x r (m/s), (..., 3)."""
    r = np.asarray(r_fixed, dtype=float)
    w_cross_r = omega * np.stack([-r[..., 1], r[..., 0], np.zeros_like(r[..., 0])], axis=-1)
    return np.asarray(v_fixed, dtype=float) + w_cross_r


def rtn_to_frame(cov_rtn: np.ndarray, r: np.ndarray, v: np.ndarray, *, earth_fixed: bool = False) -> np.ndarray:
    """Rotate a covariance (..., 3, 3) or (..., 6, 6) from the RTN frame of (r, v) to the axes of r, v.

    r, v: (..., 3) position (m) and velocity (m/s) in an inertial frame, or in an
    Earth-fixed frame (ITRF) with ``earth_fixed=True``: the RTN axes are then
    built from the inertial velocity v + w x r. Returns the covariance in the
    frame of r (m^2, m^2/s, m^2/s^2).
    """
    v_axes = inertial_velocity(r, v) if earth_fixed else v
    return covariance_rtn_to_eci(cov_rtn, r, v_axes)


def frame_to_rtn(cov: np.ndarray, r: np.ndarray, v: np.ndarray, *, earth_fixed: bool = False) -> np.ndarray:
    """Inverse of :func:`rtn_to_frame`: covariance (..., 3, 3) or (..., 6, 6) in the RTN frame of (r, v)."""
    v_axes = inertial_velocity(r, v) if earth_fixed else v
    return covariance_eci_to_rtn(cov, r, v_axes)


def combined_covariance(cov1: np.ndarray, cov2: np.ndarray) -> np.ndarray:
    """Relative-position covariance of two uncorrelated objects: C1 + C2 (position blocks), (..., 3, 3)."""
    return np.asarray(cov1, dtype=float)[..., :3, :3] + np.asarray(cov2, dtype=float)[..., :3, :3]


def sigmas(cov: np.ndarray) -> np.ndarray:
    """Per-axis standard deviations sqrt(diag(C)) (..., n) of covariances (..., n, n)."""
    return np.sqrt(np.diagonal(np.asarray(cov, dtype=float), axis1=-2, axis2=-1))


def rtn_sigmas(cov: np.ndarray, r: np.ndarray, v: np.ndarray, *, earth_fixed: bool = False) -> np.ndarray:
    """Radial, transverse, normal position sigmas (..., 3) in m of a covariance given in the frame of r, v."""
    return sigmas(frame_to_rtn(np.asarray(cov, dtype=float)[..., :3, :3], r, v, earth_fixed=earth_fixed))


def clip_eigenvalues(cov: np.ndarray, floor: np.ndarray | float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Raise every eigenvalue of symmetric matrices (..., n, n) to at least ``floor`` (...).

    Returns (remediated matrices, mask of the matrices that changed). CARA's
    CovRemEigValClip: the eigenvectors are kept, so the covariance changes as
    little as possible in the Frobenius sense.
    """
    c = np.asarray(cov, dtype=float)
    sym = 0.5 * (c + np.swapaxes(c, -1, -2))
    lam, vec = np.linalg.eigh(sym)
    floor = np.asarray(floor, dtype=float)[..., None]
    changed = np.any(lam < floor, axis=-1)
    lam = np.maximum(lam, floor)
    fixed = (vec * lam[..., None, :]) @ np.swapaxes(vec, -1, -2)
    return np.where(changed[..., None, None], fixed, sym), changed


def _positive_definite_2x2(c: np.ndarray) -> np.ndarray:
    """Both Cholesky pivots of symmetric 2x2 matrices (..., 2, 2) positive (as CARA's PosDef2x2)."""
    a = c[..., 0, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        second = c[..., 1, 1] - c[..., 0, 1] ** 2 / a
    return (a > 0) & (second > 0)


def remediate_2x2(cov: np.ndarray, hbr: np.ndarray, *, warn: bool = True) -> np.ndarray:
    """Make encounter-plane covariances (..., 2, 2) positive definite as CARA does, or NaN.

    A covariance with a negative eigenvalue gets its eigenvalues clipped to
    (F * HBR)^2 for the smallest F of :data:`CLIP_FACTORS` after which it passes
    the Cholesky pivot test; when
    none does (e.g. a hopelessly ill-conditioned matrix) it becomes NaN, so the
    Pc is NaN rather than a wrong number. Emits a :class:`CovarianceWarning`
    naming how many were remediated or given up.
    """
    c = np.array(cov, dtype=float)
    hbr = np.broadcast_to(np.asarray(hbr, dtype=float), c.shape[:-2])
    # Negative eigenvalue = not a covariance. Singular but semi-definite ones (a known position, a
    # line) are valid and integrated exactly by the methods, so they are left alone.
    a, b, d = c[..., 0, 0], 0.5 * (c[..., 0, 1] + c[..., 1, 0]), c[..., 1, 1]
    with np.errstate(invalid="ignore"):
        lam_min = 0.5 * (a + d) - np.sqrt((0.5 * (a - d)) ** 2 + b * b)
    bad = lam_min < 0
    if not np.any(bad):
        return c
    shape = c.shape
    c = c.reshape(-1, 2, 2)
    flat_hbr = np.where(np.isfinite(hbr), hbr, 0.0).reshape(-1)
    todo = np.nonzero(bad.reshape(-1))[0]
    n_fixed = 0
    for factor in CLIP_FACTORS:
        fixed, _ = clip_eigenvalues(c[todo], (factor * flat_hbr[todo]) ** 2)
        ok = _positive_definite_2x2(fixed)
        c[todo[ok]] = fixed[ok]
        n_fixed += int(ok.sum())
        todo = todo[~ok]
        if todo.size == 0:
            break
    n_failed = int(todo.size)
    c[todo] = np.nan
    c = c.reshape(shape)
    if warn:
        message = f"{n_fixed} non-positive-definite encounter-plane covariance(s) remediated by eigenvalue clipping"
        if n_failed:
            message += f"; {n_failed} could not be remediated (Pc is NaN)"
        warnings.warn(message, CovarianceWarning, stacklevel=3)
    return c


def execution_covariance(dv_eci: np.ndarray, magnitude_sigma: float, pointing_sigma_rad: float) -> np.ndarray:
    """Velocity covariance (..., 3, 3) in m^2/s^2 that executing burns ``dv_eci`` (..., 3) m/s adds.

    A 1-sigma magnitude error ``magnitude_sigma`` (a fraction of |dv|) along the burn and a
    pointing error ``pointing_sigma_rad`` per axis perpendicular to it (small angles: the
    perpendicular error is |dv| times the angle): ``(s_m |dv|)^2 u u^T + (s_p |dv|)^2 (I - u u^T)``
    with ``u = dv / |dv|`` (the linearised execution-error model of e.g. Gates (1963), "A simplified
    model of midcourse maneuver execution errors", JPL TR 32-504, without its fixed parts). Zero for
    a zero burn.
    """
    dv = np.asarray(dv_eci, dtype=float)
    size = np.linalg.norm(dv, axis=-1, keepdims=True)
    u = np.divide(dv, size, out=np.zeros_like(dv), where=size > 0.0)
    along = u[..., :, None] * u[..., None, :]
    across = np.eye(3) * (size[..., None] > 0.0) - along
    size2 = size[..., None] ** 2
    return size2 * (magnitude_sigma**2 * along + pointing_sigma_rad**2 * across)


def propagate_covariance(cov: np.ndarray, transition: np.ndarray) -> np.ndarray:
    """Covariances (..., n, n) carried by state transition matrices (..., m, n): ``Phi C Phi^T``
    (..., m, m), symmetrised (linear propagation of a Gaussian state error, e.g. Vallado (2013)
    10.6); e.g. a velocity covariance (3, 3) by the velocity columns (6, 3) of a transition matrix."""
    out = transition @ cov @ np.swapaxes(transition, -1, -2)
    return 0.5 * (out + np.swapaxes(out, -1, -2))
