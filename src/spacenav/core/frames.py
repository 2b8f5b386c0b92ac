"""Local orbital frames (RTN) and conversions of vectors and covariances.

RTN (Vallado's RSW, CCSDS "RTN"): R along the position, N along the angular
momentum r x v, T = N x R completes the right-handed triad.
"""

from __future__ import annotations

import numpy as np


def rtn_basis(r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotation matrices whose rows are the R, T, N unit vectors in ECI.

    Parameters
    ----------
    r, v : (..., 3) arrays (m, m/s), inertial.

    Returns
    -------
    (..., 3, 3) array ``Q`` with ``x_rtn = Q @ x_eci`` and ``x_eci = Q.T @ x_rtn``.
    """
    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    r_hat = r / np.linalg.norm(r, axis=-1, keepdims=True)
    h = np.cross(r, v)
    n_hat = h / np.linalg.norm(h, axis=-1, keepdims=True)
    t_hat = np.cross(n_hat, r_hat)
    return np.stack([r_hat, t_hat, n_hat], axis=-2)


def rtn_to_eci(vec_rtn: np.ndarray, r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors (..., 3) from the RTN frame of state (r, v) to ECI."""
    q = rtn_basis(r, v)
    return np.einsum("...ji,...j->...i", q, np.asarray(vec_rtn, dtype=float))


def eci_to_rtn(vec_eci: np.ndarray, r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors (..., 3) from ECI to the RTN frame of state (r, v)."""
    q = rtn_basis(r, v)
    return np.einsum("...ij,...j->...i", q, np.asarray(vec_eci, dtype=float))


def _block_rotation(q: np.ndarray, size: int) -> np.ndarray:
    """The rotation (..., 3, 3) for a covariance of ``size`` 3 or 6 (block-diagonal for states)."""
    if size != 6:
        return q
    big = np.zeros((*q.shape[:-2], 6, 6))
    big[..., :3, :3] = q
    big[..., 3:, 3:] = q
    return big


def covariance_rtn_to_eci(cov_rtn: np.ndarray, r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate a position covariance (..., 3, 3) in m^2 from RTN to ECI: ``Q^T C Q``.

    A (..., 6, 6) state covariance is rotated block-wise with the same rotation
    (the frame's rotation rate is neglected, as CARA does for Pc at TCA).
    """
    c = np.asarray(cov_rtn, dtype=float)
    q = _block_rotation(rtn_basis(r, v), c.shape[-1])
    return np.swapaxes(q, -1, -2) @ c @ q


def covariance_eci_to_rtn(cov_eci: np.ndarray, r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Inverse of :func:`covariance_rtn_to_eci`: ``Q C Q^T`` for (..., 3, 3) or (..., 6, 6)."""
    c = np.asarray(cov_eci, dtype=float)
    q = _block_rotation(rtn_basis(r, v), c.shape[-1])
    return q @ c @ np.swapaxes(q, -1, -2)


#: Earth's rotation rate (rad/s), IERS conventions (nominal, no length-of-day variation).
EARTH_ROTATION_RATE = 7.292115146706979e-5
JD_MJD2000 = 2451544.5  #: Julian date of MJD2000 = 0
TT_MINUS_UTC_S = 69.184  #: TT - UTC since 2017-01-01 (37 leap seconds + 32.184 s)


def itrf_to_eme2000(r: np.ndarray, v: np.ndarray, mjd2000_utc: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Earth-fixed (ITRF) position and velocity to EME2000 (J2000), (..., 3) m and m/s.

    r_J2000 = P76^T N80^T R3(-GAST) r_ITRF, v_J2000 = the same rotation of v_ITRF + w x r_ITRF
    (Vallado, *Fundamentals of Astrodynamics*, 4th ed., §3.7: IAU-76 precession, IAU-80
    nutation, GAST = GMST82 + equation of the equinoxes), through pyerfa. No Earth-orientation
    data ships offline, so UT1 = UTC and the polar motion is zero: the absolute position can be
    off by up to ~0.4 km (|UT1 - UTC| <= 0.9 s of Earth rotation) and ~15 m (polar motion), but
    every object at the same instant is rotated alike, so the relative geometry of a conjunction
    (what its Pc depends on) is exact. TT = UTC + 69.184 s (leap seconds as of 2017-2026).
    """
    import erfa  # pyerfa: imported here so the engine does not pay for it

    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    mjd = np.asarray(mjd2000_utc, dtype=float)
    tt = mjd + TT_MINUS_UTC_S / 86400.0
    gast = erfa.gmst82(JD_MJD2000, mjd) + erfa.eqeq94(JD_MJD2000, tt)
    precession = erfa.pmat76(JD_MJD2000, tt)  # J2000 -> mean of date
    dpsi, deps = erfa.nut80(JD_MJD2000, tt)
    nutation = erfa.numat(erfa.obl80(JD_MJD2000, tt), dpsi, deps)  # mean -> true of date
    c, s = np.cos(gast), np.sin(gast)
    zero, one = np.zeros_like(c), np.ones_like(c)
    earth = np.stack([np.stack([c, -s, zero], -1), np.stack([s, c, zero], -1), np.stack([zero, zero, one], -1)], -2)
    # earth: pseudo-Earth-fixed -> true of date; (N P)^T: true of date -> J2000
    to_j2000 = np.swapaxes(nutation @ precession, -1, -2) @ earth
    w_cross_r = EARTH_ROTATION_RATE * np.stack([-r[..., 1], r[..., 0], np.zeros_like(r[..., 0])], axis=-1)
    return (np.einsum("...ij,...j->...i", to_j2000, r),
            np.einsum("...ij,...j->...i", to_j2000, v + w_cross_r))
