"""Two-body (Kepler) kernels: Kepler's equation, elements <-> Cartesian, propagation.

Unit-free numeric core: float64 ndarrays in SI units (m, m/s, s, rad), batch axes
first, no domain objects and no I/O.

References
----------
- Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed. (2013):
  Algorithm 2 (KepEqtnE), Algorithm 9 (RV2COE), Algorithm 10 (COE2RV).
- Battin, *An Introduction to the Mathematics and Methods of Astrodynamics* (1999),
  §4.5: Lagrange f and g coefficients written with the eccentric-anomaly
  difference, which stay regular for circular orbits.
"""

from __future__ import annotations

import math

import numba
import numpy as np

TWO_PI = 2.0 * np.pi


def wrap_angle(angle: np.ndarray | float) -> np.ndarray:
    """Wrap angles (rad) to the interval (-pi, pi]."""
    wrapped = np.mod(np.asarray(angle, dtype=float) + np.pi, TWO_PI) - np.pi
    return np.where(wrapped == -np.pi, np.pi, wrapped)


def solve_kepler(mean_anomaly: np.ndarray, eccentricity: np.ndarray) -> np.ndarray:
    """Eccentric anomaly E (rad) solving ``M = E - e sin E`` for elliptic orbits.

    Newton iteration from Vallado's starting value (Algorithm 2), run to
    machine precision. ``mean_anomaly`` and ``eccentricity`` broadcast; 0 <= e < 1.
    """
    m = np.asarray(mean_anomaly, dtype=float)
    e = np.asarray(eccentricity, dtype=float)
    m_wrapped = wrap_angle(m)
    ecc_anomaly = np.where(e < 0.8, m_wrapped, np.pi * np.sign(m_wrapped) + (m_wrapped == 0))
    ecc_anomaly = np.broadcast_to(ecc_anomaly, np.broadcast(m, e).shape).copy()
    for _ in range(50):
        f = ecc_anomaly - e * np.sin(ecc_anomaly) - m_wrapped
        step = f / (1.0 - e * np.cos(ecc_anomaly))
        ecc_anomaly -= step
        if np.all(np.abs(step) < 1e-15):
            break
    return ecc_anomaly + (m - m_wrapped)


def elements_to_rv(elements: np.ndarray, mu: float) -> tuple[np.ndarray, np.ndarray]:
    """Cartesian state from classical Keplerian elements (Vallado Algorithm 10).

    Parameters
    ----------
    elements : (..., 6) array
        ``a`` (m), ``e``, ``i``, ``raan``, ``argp``, ``M`` (rad). Any inclination
        is accepted (values above pi describe a valid, unusually written orbit).
    mu : float
        Gravitational parameter (m^3/s^2).

    Returns
    -------
    r, v : (..., 3) arrays in m and m/s.
    """
    el = np.asarray(elements, dtype=float)
    a, e, inc, raan, argp, mean = (el[..., k] for k in range(6))
    ecc_anomaly = solve_kepler(mean, e)
    cos_e, sin_e = np.cos(ecc_anomaly), np.sin(ecc_anomaly)
    b_over_a = np.sqrt(1.0 - e * e)
    # Perifocal position and velocity.
    x_pf = a * (cos_e - e)
    y_pf = a * b_over_a * sin_e
    r_norm = a * (1.0 - e * cos_e)
    vfac = np.sqrt(mu * a) / r_norm
    vx_pf = -vfac * sin_e
    vy_pf = vfac * b_over_a * cos_e
    p_vec, q_vec = _perifocal_axes(inc, raan, argp)
    r = x_pf[..., None] * p_vec + y_pf[..., None] * q_vec
    v = vx_pf[..., None] * p_vec + vy_pf[..., None] * q_vec
    return r, v


def _perifocal_axes(inc, raan, argp):
    """Unit vectors P (to periapsis) and Q (90 deg ahead in the orbit plane), (..., 3)."""
    co, so = np.cos(raan), np.sin(raan)
    cw, sw = np.cos(argp), np.sin(argp)
    ci, si = np.cos(inc), np.sin(inc)
    p_vec = np.stack([co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si], axis=-1)
    q_vec = np.stack([-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si], axis=-1)
    return p_vec, q_vec


@numba.njit(cache=True, error_model="numpy")
def _rv_to_elements_rows(r, v, mu, out):
    """Elements of each row of r, v (N, 3) into out (N, 6): see :func:`rv_to_elements`."""
    for k in range(r.shape[0]):
        rx, ry, rz = r[k, 0], r[k, 1], r[k, 2]
        vx, vy, vz = v[k, 0], v[k, 1], v[k, 2]
        r_norm = math.sqrt(rx * rx + ry * ry + rz * rz)
        v2 = vx * vx + vy * vy + vz * vz
        hx, hy, hz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
        h_norm = math.sqrt(hx * hx + hy * hy + hz * hz)
        node_norm = math.sqrt(hy * hy + hx * hx)  # node = z x h = (-hy, hx, 0)
        rdotv = rx * vx + ry * vy + rz * vz
        c = v2 - mu / r_norm
        ex, ey, ez = (c * rx - rdotv * vx) / mu, (c * ry - rdotv * vy) / mu, (c * rz - rdotv * vz) / mu
        ecc = math.sqrt(ex * ex + ey * ey + ez * ez)
        energy = 0.5 * v2 - mu / r_norm
        a = -mu / (2.0 * energy) if ecc < 1.0 else np.nan
        inc = math.acos(min(max(hz / h_norm, -1.0), 1.0))
        equatorial = node_norm < 1e-11 * h_norm
        circular = ecc < 1e-11
        # orthonormal in-plane basis: n_hat (the node, or the x axis), m_hat = w_hat x n_hat
        if equatorial:
            nx, ny, nz = 1.0, 0.0, 0.0
            raan = 0.0
        else:
            nx, ny, nz = -hy / node_norm, hx / node_norm, 0.0
            raan = np.mod(math.atan2(hx, -hy), TWO_PI)
        wx, wy, wz = hx / h_norm, hy / h_norm, hz / h_norm
        mx, my, mz = wy * nz - wz * ny, wz * nx - wx * nz, wx * ny - wy * nx
        if circular:
            argp = 0.0
            px, py, pz = nx, ny, nz
        else:
            argp = np.mod(math.atan2(ex * mx + ey * my + ez * mz, ex * nx + ey * ny + ez * nz), TWO_PI)
            px, py, pz = ex / ecc, ey / ecc, ez / ecc
        qx, qy, qz = wy * pz - wz * py, wz * px - wx * pz, wx * py - wy * px
        true_anomaly = math.atan2(rx * qx + ry * qy + rz * qz, rx * px + ry * py + rz * pz)
        if ecc < 1.0:
            ecc_anomaly = math.atan2(math.sqrt(1.0 - ecc * ecc) * math.sin(true_anomaly), ecc + math.cos(true_anomaly))
            mean = np.mod(ecc_anomaly - ecc * math.sin(ecc_anomaly), TWO_PI)
        else:
            mean = np.nan
        out[k, 0], out[k, 1], out[k, 2] = a, ecc, inc
        out[k, 3], out[k, 4], out[k, 5] = raan, argp, mean


def rv_to_elements(r: np.ndarray, v: np.ndarray, mu: float) -> np.ndarray:
    """Classical osculating elements from a Cartesian state (Vallado Algorithm 9).

    Parameters
    ----------
    r, v : (..., 3) arrays, m and m/s.
    mu : float, m^3/s^2.

    Returns
    -------
    (..., 6) array ``a`` (m), ``e``, ``i`` in [0, pi], ``raan``, ``argp``, ``M`` in
    [0, 2 pi). Hyperbolic or degenerate states give NaN ``a`` and ``M``. For an
    equatorial orbit the node is taken on the x axis (raan = 0); for a circular
    orbit periapsis is taken at the node (argp = 0), as Vallado's special cases.
    """
    r, v = np.broadcast_arrays(np.asarray(r, dtype=float), np.asarray(v, dtype=float))
    shape = r.shape[:-1]
    out = np.empty((int(np.prod(shape)), 6))
    _rv_to_elements_rows(np.ascontiguousarray(r.reshape(-1, 3)), np.ascontiguousarray(v.reshape(-1, 3)),
                         float(mu), out)
    return out.reshape(*shape, 6)


@numba.njit(cache=True, inline="always")
def _wrap(angle):
    """:func:`wrap_angle` of one angle (rad), in compiled loops."""
    d = (angle + np.pi) % TWO_PI - np.pi
    return np.pi if d == -np.pi else d


@numba.njit(cache=True, error_model="numpy")
def _deviations_rows(states, reference, mu, out):
    _rv_to_elements_rows(states[:, :3], states[:, 3:], mu, out)
    for k in range(out.shape[0]):
        for j in range(6):
            d = out[k, j] - reference[j]
            out[k, j] = _wrap(d) if j >= 3 else d


def element_deviations(states: np.ndarray, reference: np.ndarray, mu: float) -> np.ndarray:
    """Osculating elements (:func:`rv_to_elements`) of states (P, 6) (m, m/s) minus reference
    elements (6,), the angles wrapped to (-pi, pi] (:func:`wrap_angle`): (P, 6)."""
    states = np.ascontiguousarray(states, dtype=np.float64).reshape(-1, 6)
    out = np.empty((states.shape[0], 6))
    _deviations_rows(states, np.ascontiguousarray(reference, dtype=np.float64), float(mu), out)
    return out


def nonsingular_deviations(reference: np.ndarray, deviation: np.ndarray) -> np.ndarray:
    """Deviations in non-singular elements (..., 2): the change of the eccentricity vector
    |(e cos w, e sin w) - (e0 cos w0, e0 sin w0)| and of the mean argument of latitude
    w + M (rad, wrapped), from reference elements (..., 6) and their deviations (..., 6), both
    in the order a, e, i, raan, argp, M.

    For a near-circular orbit w and M are ill-defined (a change of 1e-5 in e moves w by
    radians); the eccentricity vector and the argument of latitude are not (Vallado,
    *Fundamentals of Astrodynamics*, 4th ed., sec. 2.4.2; Montenbruck & Gill 2000, sec. 2.2.3).
    """
    reference, deviation = np.asarray(reference, dtype=float), np.asarray(deviation, dtype=float)
    shape = np.broadcast_shapes(reference.shape, deviation.shape)[:-1]
    rows = [np.ascontiguousarray(np.broadcast_to(x, (*shape, 6))).reshape(-1, 6) for x in (reference, deviation)]
    out = np.empty((rows[0].shape[0], 2))
    _nonsingular_rows(*rows, out)
    return out.reshape(*shape, 2)


@numba.njit(cache=True)
def _nonsingular_rows(reference, deviation, out):
    for k in range(reference.shape[0]):
        e0, w0 = reference[k, 1], reference[k, 4]
        e1, w1 = e0 + deviation[k, 1], w0 + deviation[k, 4]
        out[k, 0] = math.hypot(e1 * math.cos(w1) - e0 * math.cos(w0), e1 * math.sin(w1) - e0 * math.sin(w0))
        out[k, 1] = _wrap(deviation[k, 4] + deviation[k, 5])


def orbital_period(semi_major_axis: np.ndarray | float, mu: float) -> np.ndarray:
    """Keplerian period (s) of an elliptic orbit with semi-major axis in m."""
    return TWO_PI * np.sqrt(np.asarray(semi_major_axis, dtype=float) ** 3 / mu)


@numba.njit(cache=True, inline="always")
def _orbit_constants(r0, v0, mu):
    """Whether the state (r0, v0) is elliptic, and the constants of its Lagrange f, g solution:
    (|r0|, a, sqrt(a), n, sigma0 = r0 . v0 / sqrt(mu), e cos E0, e sin E0, Newton's error factor
    e / (2 (1 - e))) (NaN for a non-elliptic state)."""
    r0n = np.sqrt(r0[0] ** 2 + r0[1] ** 2 + r0[2] ** 2)
    v2 = v0[0] ** 2 + v0[1] ** 2 + v0[2] ** 2
    alpha = 2.0 / r0n - v2 / mu  # 1/a
    if not alpha > 0.0:
        return False, (np.nan, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan)
    a = 1.0 / alpha
    sqrt_a = np.sqrt(a)
    n = np.sqrt(mu * alpha * alpha * alpha)
    sigma0 = (r0[0] * v0[0] + r0[1] * v0[1] + r0[2] * v0[2]) / np.sqrt(mu)
    c1 = 1.0 - r0n / a  # e cos E0
    c2 = sigma0 / sqrt_a  # e sin E0
    ecc = np.sqrt(c1 * c1 + c2 * c2)
    # Newton's next error is below quad * step^2 (|F''| <= e, F' >= 1 - e).
    quad = ecc / (2.0 * (1.0 - ecc))
    return True, (r0n, a, sqrt_a, n, sigma0, c1, c2, quad)


@numba.njit(cache=True, inline="always")
def _state_at(r0, v0, k, dt, mu, de, out, row):
    """State dt (s) after (r0, v0) into out[row] (6,), k the constants of ``_orbit_constants``; de the
    first guess of E - E0 (rad). Returns (E - E0, dF/dE there)."""
    r0n, a, sqrt_a, n, sigma0, c1, c2, quad = k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7]
    m = n * dt
    s = np.sin(de)
    c = np.cos(de)
    for _ in range(60):
        f = de - c1 * s + c2 * (1.0 - c) - m
        fp = 1.0 - c1 * c + c2 * s
        step = f / fp
        de -= step
        if abs(step) < 1e-2:
            # rotate sin/cos by the step instead of calling sin and cos again: their Taylor
            # series to step^5 and step^6, error below step^7 / 5040 < 2e-18 (products with the
            # reciprocals, not divisions: a chain of divisions costs more than sin and cos)
            d2 = step * step
            sin_step = step * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0)))
            cos_step = 1.0 - 0.5 * d2 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0)))
            s, c = s * cos_step - c * sin_step, c * cos_step + s * sin_step
            if abs(step) < 1e-5 and quad * step * step < 1e-13 * max(1.0, abs(de)):
                break  # converged
        else:
            s = np.sin(de)
            c = np.cos(de)
    rn = a + (r0n - a) * c + sigma0 * sqrt_a * s
    f_lag = 1.0 - a / r0n * (1.0 - c)
    g_lag = dt + (s - de) / n
    fdot = -np.sqrt(mu * a) / (rn * r0n) * s
    gdot = 1.0 - a / rn * (1.0 - c)
    for j in range(3):
        out[row, j] = f_lag * r0[j] + g_lag * v0[j]
        out[row, 3 + j] = fdot * r0[j] + gdot * v0[j]
    return de, 1.0 - c1 * c + c2 * s


@numba.njit(cache=True, inline="always")
def _state_near(r0, v0, k, dt, mu, out, row):
    """:func:`_state_at` for a short dt (a fraction of an orbit), from the first guess of E - E0 to
    first order, n dt / (1 - e cos E0) = n dt a / |r0|."""
    _state_at(r0, v0, k, dt, mu, k[3] * dt * k[1] / k[0], out, row)


@numba.njit(cache=True, fastmath=False)
def _propagate_one(r0, v0, dt, mu, out):
    """Propagate one state to several times with Lagrange f, g (Battin §4.5).

    r0, v0: (3,) initial state; dt: (T,) seconds from the state's epoch (any sign);
    out: (T, 6) filled with r (m) and v (m/s). Elliptic orbits only: a
    non-elliptic state fills NaN.
    """
    ok, k = _orbit_constants(r0, v0, mu)
    if not ok:
        out[:, :] = np.nan
        return
    n = k[3]
    de = 0.0
    prev_m = 0.0
    fp_prev = 1.0
    started = False
    for i in range(dt.shape[0]):
        if np.isnan(dt[i]):
            out[i, :] = np.nan
            continue
        m = n * dt[i]
        if started:
            de = de + (m - prev_m) / fp_prev  # first-order step along E(M) from the last time
        else:
            de = m
            started = True
        de, fp_prev = _state_at(r0, v0, k, dt[i], mu, de, out, i)
        prev_m = m


@numba.njit(cache=True)
def _propagate_batch(states, dt, mu, out):
    for b in range(states.shape[0]):
        _propagate_one(states[b, :3], states[b, 3:], dt[b], mu, out[b])


def propagate(states: np.ndarray, dt: np.ndarray, mu: float) -> np.ndarray:
    """Two-body propagation of a batch of states.

    Parameters
    ----------
    states : (B, 6) array
        Initial position (m) and velocity (m/s), ECI.
    dt : (B, T) array
        Times (s) from each state's epoch at which to evaluate; any sign, any order
        (monotonic order is fastest); NaN entries are skipped and give NaN.
    mu : float
        Gravitational parameter (m^3/s^2).

    Returns
    -------
    (B, T, 6) array of states; rows of a non-elliptic initial state are NaN.
    """
    states = np.ascontiguousarray(states, dtype=np.float64)
    dt = np.ascontiguousarray(dt, dtype=np.float64)
    if states.ndim != 2 or states.shape[1] != 6:
        raise ValueError(f"states must have shape (B, 6), got {states.shape}")
    if dt.ndim != 2 or dt.shape[0] != states.shape[0]:
        raise ValueError(f"dt must have shape (B, T) with B={states.shape[0]}, got {dt.shape}")
    out = np.empty((states.shape[0], dt.shape[1], 6))
    _propagate_batch(states, dt, float(mu), out)
    return out


def two_body_acceleration(r: np.ndarray, mu: float) -> np.ndarray:
    """Point-mass gravity acceleration (m/s^2) at positions r (..., 3) in m."""
    r = np.asarray(r, dtype=float)
    rn = np.linalg.norm(r, axis=-1, keepdims=True)
    return -mu * r / rn**3


#: relative sizes of the central differences of :func:`transition_matrices`, of |r| and of |v|
_TRANSITION_STEP = 1e-6


def transition_matrices(states: np.ndarray, dt: np.ndarray, mu: float) -> np.ndarray:
    """Two-body state transition matrices ``d s(t0 + dt) / d s(t0)``, (B, 6, 6), of states (B, 6)
    (m, m/s, ECI) over dt (B,) s.

    By central differences of :func:`propagate`, steps 1e-6 of |r| in position and of |v| in
    velocity: the truncation error is of order step^2 (~1e-12 relative) and the rounding error
    ~1e-10 relative. Against the covariances that Alfano (2009, AAS 09-233) propagated from epoch
    to TCA: within 0.2 % per element (``tests/test_covariance_propagation.py``).
    """
    states = np.asarray(states, dtype=np.float64).reshape(-1, 6)
    dt = np.asarray(dt, dtype=np.float64).reshape(-1)
    step = _TRANSITION_STEP * np.concatenate([np.repeat(np.linalg.norm(states[:, :3], axis=1)[:, None], 3, 1),
                                              np.repeat(np.linalg.norm(states[:, 3:], axis=1)[:, None], 3, 1)],
                                             axis=1)  # (B, 6)
    kicks = step[:, :, None] * np.eye(6)  # (B, 6 columns, 6)
    shifted = np.concatenate([states[:, None] + kicks, states[:, None] - kicks], axis=1)  # (B, 12, 6)
    moved = propagate(shifted.reshape(-1, 6), np.repeat(dt, 12)[:, None], mu).reshape(-1, 2, 6, 6)
    columns = (moved[:, 0] - moved[:, 1]) / (2.0 * step[:, :, None])  # (B, column, row)
    return np.ascontiguousarray(columns.transpose(0, 2, 1))
