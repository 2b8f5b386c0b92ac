"""How far two-body motion strays from a J2 propagation of the same state.

SpaceNav's default propagator (``kepler``) moves objects on Kepler orbits. Written into a CCSDS
OPM or OEM, such states are only as good as that model, and over a day in LEO the J2 term of the
geopotential alone moves an object hundreds to thousands of kilometres from its Kepler orbit
(mostly along track). :func:`two_body_departure_m` measures it for a given state, so the files can
say how far to trust them until a numerical propagator exists (issue 17).

The J2 acceleration is the zonal degree-2 term of the geopotential in Cartesian form
(Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed., 2013, sec. 8.6.1;
Montenbruck & Gill, *Satellite Orbits*, 2000, sec. 3.2), integrated with scipy's DOP853.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..constants import EARTH_EQUATORIAL_RADIUS_M, J2_EGM2008
from ..core import kepler


def j2_acceleration(r_m: np.ndarray, mu: float) -> np.ndarray:
    """Two-body plus J2 acceleration (3,) in m/s^2 at the inertial position ``r_m`` (3,) in m
    (the z axis is Earth's rotation axis; EME2000's, to the precision this serves)."""
    x, y, z = r_m
    r2 = x * x + y * y + z * z
    r = np.sqrt(r2)
    k = 1.5 * J2_EGM2008 * EARTH_EQUATORIAL_RADIUS_M**2 / r2
    zz = 5.0 * z * z / r2
    return -mu / (r2 * r) * np.array([x * (1.0 + k * (1.0 - zz)), y * (1.0 + k * (1.0 - zz)),
                                      z * (1.0 + k * (3.0 - zz))])


def j2_states(state_m: np.ndarray, t_s: np.ndarray, mu: float) -> np.ndarray:
    """States (T, 6) in m and m/s at times ``t_s`` (T,) in s from the epoch of ``state_m`` (6,),
    under two-body + J2 (DOP853, relative tolerance 1e-11: ~1 m after a day in LEO); times may
    lie on both sides of the epoch."""
    state_m = np.asarray(state_m, dtype=float)
    t_s = np.asarray(t_s, dtype=float)
    out = np.empty((t_s.size, 6))

    def rhs(_t, y):
        return np.concatenate([y[3:], j2_acceleration(y[:3], mu)])

    for side in (t_s < 0.0, t_s > 0.0):  # backwards and forwards from the epoch
        if not side.any():
            continue
        times, where = np.unique(np.abs(t_s[side]), return_inverse=True)  # strictly increasing |t|
        sign = np.sign(t_s[side][0])
        solution = solve_ivp(rhs, (0.0, sign * times[-1]), state_m, method="DOP853", t_eval=sign * times,
                             rtol=1e-11, atol=1e-6)
        out[side] = solution.y.T[where]
    out[t_s == 0.0] = state_m
    return out


def two_body_departure_m(state_m: np.ndarray, t_s: np.ndarray, mu: float) -> np.ndarray:
    """Distance (T,) in m between the two-body and the two-body + J2 propagations of one state
    ``state_m`` (6,) (m, m/s) at times ``t_s`` (T,) in s from its epoch: what the J2 term alone
    changes (drag, higher harmonics and third bodies add to it)."""
    t_s = np.asarray(t_s, dtype=float)
    kepler_states = kepler.propagate(np.asarray(state_m, dtype=float)[None], t_s[None], mu)[0]
    return np.linalg.norm(kepler_states[:, :3] - j2_states(state_m, t_s, mu)[:, :3], axis=1)
