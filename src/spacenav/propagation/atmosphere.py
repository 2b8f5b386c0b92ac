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

``nrlmsise00``: NRLMSISE-00 (Picone et al. 2002, *J. Geophys. Res.* 107(A12), 1468) as heyoka's
thermoNET, ``heyoka.model.nrlmsise00_tn``: a small neural network fitted to NRLMSISE-00's total
mass density (Izzo, Acciarini & Biscani 2024, "NeuralODEs for VLEO simulations: introducing
thermoNET for thermosphere modeling", arXiv:2405.19384), one smooth expression the Taylor integrator
differentiates. Its inputs: the geodetic altitude (km), latitude and longitude (rad, WGS-84), the
day of the year and the UTC time of day (:func:`day_of_year`), and the space-weather indices
(:func:`space_weather`). The fit holds from 180 to 1000 km (:data:`THERMONET_RANGE_M`): against
NRLMSISE-00 itself (pymsis, version 0) within 3 % on average from 200 to 600 km, -21..+19 % at
single points (-9..+8 % along the validation orbits at 450-520 km; ``tests/test_nrlmsise.py``,
``docs/engine.md``), low above 700 km at solar minimum (0.86 on average at 1000 km); below 180 km it falls away from
NRLMSISE-00 (0.77 of it at 140 km, 0.03 at 100 km), so the propagator stops there with an error.
Past the ranges the network scales its indices over (F10.7 60-266, its 81-day average 60-170, Ap
0-110) it extrapolates: with F10.7 331 and an average of 221 (2024-08-10) 1.09 times NRLMSISE-00
on average.

Space weather: heyoka's builtin snapshot of CelesTrak's ``SW-All.csv`` (``heyoka.sw_data()``, read
from the installed package: nothing is downloaded), one row per day at 00:00 UTC from 1957-10-02
to the snapshot's end (heyoka 7.13.2: observed to 2026-09-22, CelesTrak's daily predictions to
2026-11-05), so a situation may start from 1957-10-03 (F10.7 is the day before's) to 2026-11-05;
outside that it is an error naming the epoch and the coverage.
"""

from __future__ import annotations

import functools
from datetime import UTC, datetime

import numpy as np

from ..constants import DENSITY_MODELS, EARTH_EQUATORIAL_RADIUS_M, EARTH_FLATTENING
from ..epochs import JD_MJD2000, datetime_to_mjd2000, mjd2000_to_datetime, mjd2000_to_iso
from ..errors import ScenarioError

__all__ = ["DENSITY_MODELS", "EXPONENTIAL_TABLE", "THERMONET_RANGE_M", "day_of_year", "exponential_density",
           "geodetic_altitude_m", "space_weather", "space_weather_coverage", "thermonet_density",
           "thermonet_density_expression"]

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
#: geodetic altitudes (m) between which the thermoNET fit of NRLMSISE-00 holds (Izzo et al. 2024)
THERMONET_RANGE_M = (180e3, 1000e3)
#: the modified Julian date (JD - 2400000.5) of MJD2000 = 0
_MJD_OF_MJD2000 = JD_MJD2000 - 2400000.5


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


def day_of_year(mjd2000: float) -> float:
    """Days (fractional, UTC) since January 1st 00:00 UTC of the epoch's year: the thermoNET's time
    input (its fractional part is the UTC time of day)."""
    year = mjd2000_to_datetime(mjd2000).year
    return float(mjd2000) - datetime_to_mjd2000(datetime(year, 1, 1, tzinfo=UTC))


@functools.cache
def _space_weather_table() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, str]:
    """heyoka's builtin space-weather table: (MJD2000 of the rows (N,), F10.7 (N,), its 81-day
    average centred on the row (N,), the 24-hour average of Ap centred on the row (N,), the
    snapshot's time stamp). ``heyoka.sw_data()`` reads the copy in the installed package."""
    import heyoka as hy

    data = hy.sw_data()
    table = data.table
    return (table["mjd"] - _MJD_OF_MJD2000, table["f107"], table["f107a_center81"], table["Ap_avg"],
            str(data.timestamp))


def space_weather_coverage() -> tuple[float, float, str]:
    """(first, last) MJD2000 at which :func:`space_weather` has its indices, and the table's time
    stamp (``YYYY_MM_DD_hh_mm_ss`` UTC: observed indices up to it, CelesTrak's predictions after)."""
    days, *_, stamp = _space_weather_table()
    return float(days[0]) + 1.0, float(days[-1]), stamp


def space_weather(mjd2000: float) -> tuple[float, float, float]:
    """NRLMSISE-00's space-weather inputs at an epoch (MJD2000 UTC), from heyoka's builtin copy of
    CelesTrak's ``SW-All.csv``: (F10.7 of the day before, the 81-day average of F10.7 centred on
    the epoch, the daily Ap: the 24-hour average centred on the epoch) in solar flux units
    (1e-22 W m^-2 Hz^-1) and Ap's units, each linear between the table's daily rows (as heyoka's
    ``model.f107``, ``f107a_center81`` and ``Ap_avg``; its ``eo_dynamics`` takes F10.7 a day back
    the same way). ScenarioError naming the epoch and the table's coverage outside it."""
    days, f107, f107a, ap, _ = _space_weather_table()
    first, last, stamp = space_weather_coverage()
    if not first <= mjd2000 <= last:
        raise ScenarioError(
            f"density_model 'nrlmsise00': the situation starts at {mjd2000_to_iso(mjd2000)}, outside the "
            f"space-weather table (heyoka {stamp[:10].replace('_', '-')} snapshot of CelesTrak's SW-All: "
            f"{mjd2000_to_iso(first, 0)} to {mjd2000_to_iso(last, 0)}, predictions after "
            f"{stamp[:10].replace('_', '-')}); use density_model 'exponential'", field="start_mjd2000",
            value=mjd2000)
    return (float(np.interp(mjd2000 - 1.0, days, f107)), float(np.interp(mjd2000, days, f107a)),
            float(np.interp(mjd2000, days, ap)))


def thermonet_density_expression(hy, h_m, lat, lon, f107, f107a, ap, day):
    """NRLMSISE-00's total mass density (kg/m^3) as heyoka's thermoNET expression of heyoka
    expressions (or numbers): geodetic altitude ``h_m`` (m) above WGS-84, geodetic latitude and
    longitude (rad), F10.7 of the day before, its 81-day centred average, the daily Ap, and
    :func:`day_of_year` ``day``. ``hy`` is the heyoka module."""
    return hy.model.nrlmsise00_tn([h_m / 1e3, lat, lon], f107, f107a, ap, day)


@functools.cache
def _thermonet_cfunc():
    import heyoka as hy

    args = hy.make_vars("h", "lat", "lon", "f107", "f107a", "ap", "day")
    return hy.cfunc([thermonet_density_expression(hy, *args)], list(args))


def thermonet_density(h_m, lat_rad, lon_rad, f107, f107a, ap, day) -> np.ndarray:
    """Density (...,) kg/m^3 of :func:`thermonet_density_expression` (compiled once) at broadcastable
    arrays of its inputs: geodetic altitude (m), latitude and longitude (rad), the indices of
    :func:`space_weather`, :func:`day_of_year`."""
    inputs = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (h_m, lat_rad, lon_rad, f107, f107a, ap, day)))
    flat = np.ascontiguousarray(np.stack([a.ravel() for a in inputs]))
    return _thermonet_cfunc()(flat)[0].reshape(inputs[0].shape)
