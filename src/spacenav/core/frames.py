"""Local orbital frames (RTN) and conversions of vectors and covariances.

RTN (Vallado's RSW, CCSDS "RTN"): R along the position, N along the angular
momentum r x v, T = N x R completes the right-handed triad.
"""

from __future__ import annotations

import numba
import numpy as np

from ..constants import SECONDS_PER_DAY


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


@numba.njit(cache=True)
def _rtn_rows(s: np.ndarray, q: np.ndarray) -> None:
    """Rows R, T, N of the RTN frame of state s (6,) into q (3, 3)."""
    r0, r1, r2 = s[0], s[1], s[2]
    h0 = r1 * s[5] - r2 * s[4]
    h1 = r2 * s[3] - r0 * s[5]
    h2 = r0 * s[4] - r1 * s[3]
    rn = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    hn = np.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
    q[0, 0], q[0, 1], q[0, 2] = r0 / rn, r1 / rn, r2 / rn
    q[2, 0], q[2, 1], q[2, 2] = h0 / hn, h1 / hn, h2 / hn
    q[1, 0] = q[2, 1] * q[0, 2] - q[2, 2] * q[0, 1]
    q[1, 1] = q[2, 2] * q[0, 0] - q[2, 0] * q[0, 2]
    q[1, 2] = q[2, 0] * q[0, 1] - q[2, 1] * q[0, 0]


@numba.njit(cache=True, inline="always")
def rtn_difference(twin, moved, q, out) -> None:
    """``Q_twin (moved - twin)`` into out (6,): the difference of states (6,) ``moved`` and ``twin`` in
    the twin's RTN axes, position and velocity each; q (3, 3) a work array."""
    _rtn_rows(twin, q)
    for block in (0, 3):
        for i in range(3):
            out[block + i] = (q[i, 0] * (moved[block] - twin[block]) + q[i, 1] * (moved[block + 1] - twin[block + 1])
                              + q[i, 2] * (moved[block + 2] - twin[block + 2]))


@numba.njit(cache=True, inline="always")
def to_rtn(reference, vector, q, out) -> None:
    """``Q_ref vector`` into out (6,): a difference (6,) given in ECI in the RTN axes of state
    ``reference`` (6,) (position and velocity components each); q (3, 3) a work array."""
    _rtn_rows(reference, q)
    for block in (0, 3):
        for i in range(3):
            out[block + i] = q[i, 0] * vector[block] + q[i, 1] * vector[block + 1] + q[i, 2] * vector[block + 2]


@numba.njit(cache=True, inline="always")
def from_rtn(reference, local, q, out) -> None:
    """``Q_ref^T local`` into out (6,): a difference given in the RTN axes of state ``reference`` (6,)
    (position and velocity components each) back in ECI; q (3, 3) a work array."""
    _rtn_rows(reference, q)
    for block in (0, 3):
        for i in range(3):
            out[block + i] = q[0, i] * local[block] + q[1, i] * local[block + 1] + q[2, i] * local[block + 2]


@numba.njit(cache=True)
def _carry_deviation(reference: np.ndarray, twin: np.ndarray, moved: np.ndarray, out: np.ndarray) -> None:
    q = np.empty((3, 3))
    local = np.empty(6)
    carried = np.empty(6)
    for k in range(reference.shape[0]):
        rtn_difference(twin[k], moved[k], q, local)
        from_rtn(reference[k], local, q, carried)
        for i in range(6):
            out[k, i] = reference[k, i] + carried[i]


def carry_deviation(reference: np.ndarray, twin: np.ndarray, moved: np.ndarray) -> np.ndarray:
    """``reference + Q_ref^T Q_twin (moved - twin)`` for states (..., 6) (m, m/s): the deviation of
    ``moved`` from ``twin``, taken in the twin's RTN axes, put on ``reference`` in its own RTN axes
    (position and velocity each rotated; NaN rows stay NaN)."""
    shape = np.broadcast_shapes(np.shape(reference), np.shape(twin), np.shape(moved))
    flat = [np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), shape)).reshape(-1, 6)
            for x in (reference, twin, moved)]
    out = np.empty_like(flat[0])
    _carry_deviation(flat[0], flat[1], flat[2], out)
    return out.reshape(shape)


@numba.njit(cache=True)
def _rtn_to_eci_rows(vec: np.ndarray, r: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    q = np.empty((3, 3))
    s = np.empty(6)
    for k in range(vec.shape[0]):
        s[:3] = r[k]
        s[3:] = v[k]
        _rtn_rows(s, q)
        for i in range(3):
            out[k, i] = q[0, i] * vec[k, 0] + q[1, i] * vec[k, 1] + q[2, i] * vec[k, 2]


def rtn_to_eci(vec_rtn: np.ndarray, r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors (..., 3) from the RTN frame of state (r, v) to ECI: ``Q^T x`` with Q the
    rows of :func:`rtn_basis`."""
    vec, r, v = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (vec_rtn, r, v)))
    flat = [np.ascontiguousarray(x.reshape(-1, 3)) for x in (vec, r, v)]
    out = np.empty_like(flat[0])
    _rtn_to_eci_rows(flat[0], flat[1], flat[2], out)
    return out.reshape(vec.shape)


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


@numba.njit(cache=True)
def _position_covariance_rows(cov, r, v, out):
    """Q^T C Q for rows cov (B, 3, 3), r, v (B, 3) into out (B, 3, 3)."""
    s = np.empty(6)
    q = np.empty((3, 3))
    cq = np.empty((3, 3))
    out[:] = 0.0
    for b in range(cov.shape[0]):
        for i in range(3):
            s[i] = r[b, i]
            s[3 + i] = v[b, i]
        _rotated_into(cov[b], True, s, q, cq, out, b)


def covariance_rtn_to_eci(cov_rtn: np.ndarray, r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate a position covariance (..., 3, 3) in m^2 from RTN to ECI: ``Q^T C Q`` (one compiled
    loop).

    A (..., 6, 6) state covariance is rotated block-wise with the same rotation
    (the frame's rotation rate is neglected, as CARA does for Pc at TCA).
    """
    c = np.asarray(cov_rtn, dtype=float)
    if c.shape[-1] == 3:
        r, v = np.asarray(r, dtype=float), np.asarray(v, dtype=float)
        shape = np.broadcast_shapes(c.shape[:-2], r.shape[:-1], v.shape[:-1])
        n = int(np.prod(shape))
        out = np.empty((n, 3, 3))
        _position_covariance_rows(*(np.ascontiguousarray(np.broadcast_to(x, (*shape, *tail))).reshape(n, *tail)
                                    for x, tail in ((c, (3, 3)), (r, (3,)), (v, (3,)))), out)
        return out.reshape(*shape, 3, 3)
    q = _block_rotation(rtn_basis(r, v), c.shape[-1])
    return np.swapaxes(q, -1, -2) @ c @ q


@numba.njit(cache=True)
def _rotated_into(cov, rotate, state, q, cq, out, c):
    """out[c] += cov (3, 3), rotated RTN -> ECI with the state (6,) when ``rotate``."""
    if not rotate:
        for i in range(3):
            for j in range(3):
                out[c, i, j] += cov[i, j]
        return
    _rtn_rows(state, q)
    for i in range(3):
        for j in range(3):
            cq[i, j] = cov[i, 0] * q[0, j] + cov[i, 1] * q[1, j] + cov[i, 2] * q[2, j]
    for i in range(3):
        for j in range(3):
            out[c, i, j] += q[0, i] * cq[0, j] + q[1, i] * cq[1, j] + q[2, i] * cq[2, j]


@numba.njit(cache=True)
def combined_position_covariance(cov, rotate, first, second, state_first, state_second):
    """Covariance (C, 3, 3) of the relative position of pairs of objects, in ECI (m^2): the sum of
    their position covariances, each rotated RTN -> ECI (``Q^T C Q``, as
    :func:`covariance_rtn_to_eci`) with its own state.

    cov (K, 3, 3) : the objects' position covariances (m^2); rotate (K,) : whether each is given in
    RTN (else it is used as it is: given in ECI, or isotropic); first, second (C,) int64 : the
    pair's objects (indices into cov); state_first, state_second (C, 6) : their states (m, m/s).
    """
    out = np.zeros((first.shape[0], 3, 3))
    q = np.empty((3, 3))
    cq = np.empty((3, 3))
    for c in range(first.shape[0]):
        _rotated_into(cov[first[c]], rotate[first[c]], state_first[c], q, cq, out, c)
        _rotated_into(cov[second[c]], rotate[second[c]], state_second[c], q, cq, out, c)
    return out


def covariance_eci_to_rtn(cov_eci: np.ndarray, r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Inverse of :func:`covariance_rtn_to_eci`: ``Q C Q^T`` for (..., 3, 3) or (..., 6, 6)."""
    c = np.asarray(cov_eci, dtype=float)
    q = _block_rotation(rtn_basis(r, v), c.shape[-1])
    return q @ c @ np.swapaxes(q, -1, -2)


# ----------------------------------------------------------------------------- inertial frames
#
# EME2000 (J2000 mean equator and equinox) from the frames SGP4 and Earth-fixed
# data use, with the IAU-76/FK5 theory (IAU-76 precession, IAU-80 nutation,
# GMST-82), as in Vallado et al., "Revisiting Spacetrack Report #3" (AIAA 2006-6753)
# and Vallado's teme2eci / ecef2eci, through pyerfa (no data files, no network).
# EME2000 and GCRF differ by the frame bias (~23 mas, ~0.8 m at 7000 km), which
# docs/design.md (Frames) lets us ignore ("EME2000/J2000/GCRF treated alike").

TT_MINUS_UTC_S = 69.184
"""TT - UTC (s): 37 leap seconds + 32.184 s, valid from 2017-01-01 until the next leap second.

Only the slowly varying precession and nutation depend on TT: an error of a
minute in TT moves positions by well under a millimetre."""

OMEGA_EARTH = 7.292115146706979e-5
"""Earth's rotation rate (rad/s) used for Earth-fixed velocities (IERS conventional value)."""

_JD2000 = 2451545.0


def _split_jd(jd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two-part Julian date (J2000.0, remainder) for erfa's precision."""
    return np.full(jd.shape, _JD2000), jd - _JD2000


def _rot3(angle: np.ndarray) -> np.ndarray:
    """Frame rotation R3(angle) (..., 3, 3): coordinates in a frame turned by +angle about z."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros((*np.shape(angle), 3, 3))
    out[..., 0, 0] = c
    out[..., 0, 1] = s
    out[..., 1, 0] = -s
    out[..., 1, 1] = c
    out[..., 2, 2] = 1.0
    return out


def _tod_to_eme2000(jd_tt: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, dpsi, epsa): M (..., 3, 3) rotates true-of-date coordinates to EME2000,
    ``M = P76^T N80^T``; dpsi nutation in longitude and epsa mean obliquity (rad)."""
    import erfa

    d1, d2 = _split_jd(jd_tt)
    prec = erfa.pmat76(d1, d2)  # EME2000 -> mean of date
    dpsi, deps = erfa.nut80(d1, d2)
    epsa = erfa.obl80(d1, d2)
    nut = erfa.numat(epsa, dpsi, deps)  # mean of date -> true of date
    return np.swapaxes(prec, -1, -2) @ np.swapaxes(nut, -1, -2), dpsi, epsa


def _apply(m: np.ndarray, x: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", m, x)


def tod_to_eme2000_matrix(jd_tt: np.ndarray | float) -> np.ndarray:
    """Rotation (..., 3, 3) from the true-of-date frame (the true equator and equinox: its z axis is
    the Earth's rotation axis, the CIP, to the IAU-1980 nutation) to EME2000 at TT Julian dates (...,):
    ``M = P76^T N80^T`` (Vallado 2013, section 3.7)."""
    return _tod_to_eme2000(np.asarray(jd_tt, dtype=float))[0]


def teme_to_eme2000_matrix(jd_tt: np.ndarray | float) -> np.ndarray:
    """Rotation (..., 3, 3) from TEME (SGP4's frame) to EME2000 at TT Julian dates (...,).

    ``M = P76^T N80^T R3(-eqe)`` with the equation of the equinoxes
    ``eqe = dpsi cos(eps_mean)`` without the kinematic terms, as TEME is defined
    (Vallado et al. 2006, teme2eci with no EOP nutation corrections).
    """
    jd = np.asarray(jd_tt, dtype=float)
    tod, dpsi, epsa = _tod_to_eme2000(jd)
    return tod @ _rot3(-dpsi * np.cos(epsa))


def teme_to_eme2000(r: np.ndarray, v: np.ndarray, jd_tt: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """TEME states (SGP4's output frame) to EME2000.

    Parameters
    ----------
    r, v : (..., 3) position (m) and velocity (m/s) in TEME of date.
    jd_tt : Julian date(s) in TT, broadcastable to ``r.shape[:-1]``. From UTC use
        ``jd_utc + TT_MINUS_UTC_S / SECONDS_PER_DAY``; precession and nutation change so slowly
        that a TT error of a minute moves positions by less than a millimetre.

    Returns
    -------
    (r, v) : (..., 3) each, EME2000, m and m/s. The rotation rate of TEME with respect
    to EME2000 (precession-nutation, ~1e-11 rad/s) is neglected in v (< 1e-7 m/s).

    Notes
    -----
    IAU-76 precession, IAU-80 nutation (106 terms) and the IAU-82 equation of the
    equinoxes without kinematic terms (Vallado et al., AIAA 2006-6753, teme2eci).
    Reproduces Vallado's example (2004-04-06 07:51:28.386009 UTC) to his printed
    0.1 m. The rotation is ~0.37 deg in 2026 (mostly precession since J2000), i.e.
    ~44 km at LEO radius: never skip it when comparing with inertial data. Distances
    and relative speeds between objects at the same instant do not change.
    """
    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    jd = np.broadcast_to(np.asarray(jd_tt, dtype=float), np.broadcast_shapes(r.shape[:-1], v.shape[:-1]))
    m = teme_to_eme2000_matrix(jd)
    return _apply(m, r), _apply(m, v)


def itrf_to_eme2000(r: np.ndarray, v: np.ndarray, jd_utc: np.ndarray | float, *,
                    ut1_minus_utc_s: float = 0.0,
                    tt_minus_utc_s: float = TT_MINUS_UTC_S) -> tuple[np.ndarray, np.ndarray]:
    """Earth-fixed (ITRF) states to EME2000 (IAU-76/FK5 reduction without EOP data).

    Parameters
    ----------
    r, v : (..., 3) position (m) and velocity (m/s) in ITRF (velocity relative to the
        rotating Earth).
    jd_utc : UTC Julian date(s), broadcastable to ``r.shape[:-1]``.
    ut1_minus_utc_s : UT1 - UTC (s). Default 0: no Earth-orientation data ships
        offline.
    tt_minus_utc_s : TT - UTC (s), default :data:`TT_MINUS_UTC_S`.

    Returns
    -------
    (r, v) : (..., 3) each, EME2000, m and m/s; ``v`` is the inertial velocity
    ``v_itrf + omega x r`` (omega = :data:`OMEGA_EARTH` about the pole) rotated along.

    Notes
    -----
    ``r_eme = P76^T N80^T R3(-GAST) W r_itrf`` with GAST = GMST-82 + the IAU-94
    equation of the equinoxes (erfa ``gst94``, with kinematic terms) and polar motion
    ``W`` taken as identity. Errors this implies with the defaults: |UT1 - UTC| is
    kept below 0.9 s, so the Earth-rotation angle may be off by up to 6.6e-5 rad,
    i.e. ~0.4 km worst case at LEO radius (0.26 km for Vallado's example, where
    UT1 - UTC = -0.44 s), plus ~15 m for the neglected polar motion (~0.3"). This
    is a rotation of everything about the pole at the same instant: relative
    geometry between objects converted at the same epoch (miss vector, relative
    speed, encounter plane) is preserved. Pass ``ut1_minus_utc_s`` when it is known.
    """
    import erfa

    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    jd = np.broadcast_to(np.asarray(jd_utc, dtype=float), np.broadcast_shapes(r.shape[:-1], v.shape[:-1]))
    jd_tt = jd + tt_minus_utc_s / SECONDS_PER_DAY
    gast = erfa.gst94(*_split_jd(jd + ut1_minus_utc_s / SECONDS_PER_DAY))  # GMST-82 + eqeq94 (rad)
    tod, _, _ = _tod_to_eme2000(jd_tt)
    m = tod @ _rot3(-np.asarray(gast))
    v_inertial = v + np.cross(np.array([0.0, 0.0, OMEGA_EARTH]), r)
    return _apply(m, r), _apply(m, v_inertial)
