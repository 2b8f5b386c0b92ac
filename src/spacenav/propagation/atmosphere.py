"""Atmospheric density models of the numerical propagator (and their numpy twins for checks).

``exponential``: the piecewise-exponential atmosphere of Vallado (2013), *Fundamentals of
Astrodynamics and Applications*, 4th ed., Table 8-4 (built from CIRA-72): from the base altitude
``h0`` of the band an altitude falls in, ``rho = rho0 exp(-(h - h0) / H)``. The bands join
continuously from 25 km up (each band's density at the next base altitude is the next band's ``rho0``
within 0.1 %; the sea-level band meets the 25 km one 0.14 % low, as printed in the book:
``tests/test_numerical_propagator.py`` checks it). Above 1000 km the last band goes on. It is a mean
atmosphere: no solar or geomagnetic activity, no day/night bulge; the density at 450 km of
1.585e-12 kg/m^3 lies between solar-minimum and solar-maximum values of NRLMSISE-00
(~5e-13 .. ~6e-12), so a drag displacement computed with it can be off by a factor of 3 either way.

The altitude is geodetic to first order in the flattening, ``h = |r| - R_e (1 - f sin^2 phi)``
with ``sin phi = z / |r|`` in a frame whose z axis is the Earth's rotation axis (within ~70 m of the
exact geodetic altitude for LEO).
"""

from __future__ import annotations

import numpy as np

from ..constants import DENSITY_MODELS, EARTH_EQUATORIAL_RADIUS_M, EARTH_FLATTENING

__all__ = ["DENSITY_MODELS", "EXPONENTIAL_TABLE", "exponential_density", "geodetic_altitude_m"]

#: (base altitude km, density at it kg/m^3, scale height km): Vallado (2013) Table 8-4
EXPONENTIAL_TABLE = (
    (0.0, 1.225, 7.249), (25.0, 3.899e-2, 6.349), (30.0, 1.774e-2, 6.682), (40.0, 3.972e-3, 7.554),
    (50.0, 1.057e-3, 8.382), (60.0, 3.206e-4, 7.714), (70.0, 8.770e-5, 6.549), (80.0, 1.905e-5, 5.799),
    (90.0, 3.396e-6, 5.382), (100.0, 5.297e-7, 5.877), (110.0, 9.661e-8, 7.263), (120.0, 2.438e-8, 9.473),
    (130.0, 8.484e-9, 12.636), (140.0, 3.845e-9, 16.149), (150.0, 2.070e-9, 22.523), (180.0, 5.464e-10, 29.740),
    (200.0, 2.789e-10, 37.105), (250.0, 7.248e-11, 45.546), (300.0, 2.418e-11, 53.628), (350.0, 9.518e-12, 53.298),
    (400.0, 3.725e-12, 58.515), (450.0, 1.585e-12, 60.828), (500.0, 6.967e-13, 63.822), (600.0, 1.454e-13, 71.835),
    (700.0, 3.614e-14, 88.667), (800.0, 1.170e-14, 124.64), (900.0, 5.245e-15, 181.05), (1000.0, 3.019e-15, 268.00),
)



def geodetic_altitude_m(r_tod: np.ndarray) -> np.ndarray:
    """Altitude (...,) m above the WGS-84 ellipsoid, to first order in the flattening, of positions
    (..., 3) m in a frame whose z axis is the Earth's rotation axis."""
    r = np.linalg.norm(r_tod, axis=-1)
    sin_lat = r_tod[..., 2] / r
    return r - EARTH_EQUATORIAL_RADIUS_M * (1.0 - EARTH_FLATTENING * sin_lat**2)


def exponential_density(h_m: np.ndarray) -> np.ndarray:
    """Density (...,) kg/m^3 of :data:`EXPONENTIAL_TABLE` at altitudes (...,) m (below 0: the sea-level band)."""
    h_km = np.asarray(h_m, dtype=float) / 1e3
    base = np.array([row[0] for row in EXPONENTIAL_TABLE])
    k = np.clip(np.searchsorted(base, h_km, side="right") - 1, 0, len(base) - 1)
    h0, rho0, scale = (np.array([row[i] for row in EXPONENTIAL_TABLE])[k] for i in range(3))
    return rho0 * np.exp(-(h_km - h0) / scale)
