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
