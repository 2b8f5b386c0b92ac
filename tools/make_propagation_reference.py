"""Reference trajectories for the numerical propagator (``spacenav.propagation.numerical``), made
with an independent integrator: scipy's DOP853 on a force model written here in plain numpy.

    .venv/bin/python tools/make_propagation_reference.py            # writes tests/data/propagation/*.npz
                                        # (all of them: same arrays, but new zip timestamps, so new bytes)
    .venv/bin/python tools/make_propagation_reference.py --check    # also the convergence runs (slower)
    .venv/bin/python tools/make_propagation_reference.py --check --only f_sso800_j6_srp \
        g_meo20000_j2_srp h_leo500_j6_drag_srp                     # only these cases (the SRP ones)
    .venv/bin/python tools/make_propagation_reference.py --verify-existing   # writes nothing, see main()
    .venv/bin/python tools/make_propagation_reference.py --check --only i_iss450_j6_msis \
        j_sso500_j6_msis                                          # the NRLMSISE-00 cases (pymsis needed)

The force model is the one ``spacenav.propagation.numerical`` documents, re-implemented from its
definition (nothing of heyoka's or spacenav's integrator is called):

- zonal gravity to degree N: the gradient of ``U = mu/r (1 - sum_n J_n (a/r)^n P_n(z/r))`` in the
  true-of-date (TOD) frame of the situation start, ``J_n = -sqrt(2n+1) Cbar_n0`` (EGM2008
  tide-free normalized zonal coefficients), Legendre polynomials and their derivatives by
  recurrence; ``mu`` = ``spacenav.constants.MU_EARTH`` (the situation's default), ``a`` = EGM2008's
  reference radius 6378136.3 m;
- drag ``a = -1/2 B rho |v_r| v_r`` with ``v_r = v - omega z x r`` (TOD, omega = 7.292115e-5 rad/s)
  and ``rho`` the piecewise-exponential atmosphere (Vallado 2013 Table 8-4, the bands from 100 km
  up; below 100 km the 100 km band goes on) at the altitude ``h = |r| - R_e (1 - f (z/r)^2)``
  (WGS-84 R_e, f);
- the TOD frame: ``M = tod_to_eme2000_matrix(jd_tt)`` at the start's TT Julian date, frozen;
  the acceleration computed in TOD from ``M^T r``, ``M^T v`` and rotated back with ``M``;
- solar radiation pressure (the cases with ``C = Cr A / m``), computed in EME2000:
  ``a = nu P (AU/d)^2 C (r - r_sun)/d``, ``d = |r - r_sun|``, ``P = 4.56e-6 N/m^2``,
  ``AU = 149597870700 m``; ``r_sun`` the low-precision Sun of Montenbruck & Gill (*Satellite Orbits*,
  2000, eq. 3.38, mean equator and equinox of J2000, without the precession term) at
  ``T = (jd_tt - 2451545)/36525``; ``nu`` = 0 in the cylindrical shadow (``r.s < 0`` and
  ``|r - (r.s) s| < R``, ``s = r_sun/|r_sun|``, ``R = 6378137 m``), 1 otherwise.

NRLMSISE-00 cases (``density="nrlmsise00"``, i and j): the drag's density is heyoka's thermoNET
fit of NRLMSISE-00 (``heyoka.model.nrlmsise00_tn``, the network the propagator integrates; here
compiled alone as a ``heyoka.cfunc`` and called by the right-hand side, as data) at the geodetic
coordinates of the position, found here independently of the propagator:
``r_ITRF = R3(GAST(t)) r_TOD`` with GAST from ``erfa.gst94`` at every evaluation's UTC time
(UT1 = UTC; the propagator uses GAST at the start plus omega t), then ``erfa.gc2gd`` (WGS-84,
exact; the propagator heyoka's ``cart2geo``); the day of the year from the calendar; the space
weather looked up here in heyoka's builtin table (``heyoka.sw_data()``: F10.7 a day before the
start, the 81-day centred average and the 24-hour Ap at the start, linear between its daily rows),
held constant. No band events (one smooth density). The same trajectory is also integrated with
NRLMSISE-00 itself (pymsis 0.13, ``version=0``, with those three indices given: nothing is
downloaded; float32 inside, so rtol 1e-11) for the model's effect on the drag displacement, and
both densities are stored along the reference trajectory.

The shadow function switches ``nu`` exactly at the cylinder's surface: the integration stops there
(terminal events on ``g = |r|^2 - min(r.s, 0)^2 - R^2``, which is ``|r - (r.s)s|^2 - R^2`` on the
night side and ``|r|^2 - R^2 > 0`` on the day side, so continuous with a continuous derivative and
zero only at the cylinder) and restarts with the other ``nu``, as for the density bands below.

The density's scale height changes from band to band (its derivative jumps, and the 4-digit table
leaves jumps of <1e-4 in the density itself), so the integration stops at every band crossing
(terminal scipy events on the altitude) and restarts in the new band; it also restarts at every
output time (every 10 minutes and the end), so every stored state is an integrator step's end,
not an interpolation.

Data taken from elsewhere (data only): ``heyoka.model.get_egm2008_CS()`` (rows ``[C, S]`` from
degree 2, by degree then order: ``Cbar_n0`` is row ``n(n+1)/2 - 3``) and
``heyoka.model.get_egm2008_a()``; ``spacenav.propagation.atmosphere.EXPONENTIAL_TABLE``;
``spacenav.core.frames.tod_to_eme2000_matrix``; ``spacenav.constants`` (MU_EARTH,
EARTH_EQUATORIAL_RADIUS_M, EARTH_FLATTENING, EARTH_ROTATION_RATE_RAD_S). Defined here: the JD of
MJD2000 0 (2451544.5) and TT - UTC = 69.184 s (37 leap seconds + 32.184 s, since 2017); the
SRP constants (P = 4.56e-6 N/m^2 at 1 AU, AU = 149597870700 m, the shadow radius 6378137 m) and the
Sun's series (M&G eq. 3.38, obliquity 23.43929111 deg).
"""

from __future__ import annotations

import argparse
import functools
import sys
import time
from datetime import datetime, timedelta
from pathlib import Path

import erfa
import heyoka
import numpy as np
import scipy
from scipy.integrate import solve_ivp

from spacenav.constants import (
    EARTH_EQUATORIAL_RADIUS_M,
    EARTH_FLATTENING,
    EARTH_ROTATION_RATE_RAD_S,
    MU_EARTH,
)
from spacenav.core.frames import tod_to_eme2000_matrix
from spacenav.propagation.atmosphere import EXPONENTIAL_TABLE

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "tests" / "data" / "propagation"

DAY = 86400.0
JD_OF_MJD2000_0 = 2451544.5  #: Julian date of 2000-01-01 00:00 (MJD2000 = 0)
TT_MINUS_UTC = 69.184  #: s, 37 leap seconds + 32.184 s (valid since 2017-01-01)
STEP_OUT = 600.0  #: output spacing (s)

#: solar radiation pressure: pressure at 1 AU (N/m^2), the astronomical unit (m, IAU 2012), the
#: radius of the shadow cylinder (m, WGS-84 equatorial), the obliquity of J2000 (deg, M&G eq. 3.38)
SRP_P = 4.56e-6
AU = 149597870700.0
SHADOW_R = 6378137.0
OBLIQUITY_J2000_DEG = 23.43929111

#: the reference's tolerances: rtol on every component, atol in m and m/s
RTOL = 1e-13
ATOL = np.array([1e-8] * 3 + [1e-11] * 3)
#: rtol of the run with pymsis's density (computed in float32: steps would shrink to its noise)
RTOL_PYMSIS = 1e-11

EGM_A = float(heyoka.model.get_egm2008_a())
_CS = np.asarray(heyoka.model.get_egm2008_CS())
#: unnormalized zonal harmonics J_n (index n; J_0 = J_1 = 0)
J = np.zeros(21)
for _n in range(2, 21):
    J[_n] = -np.sqrt(2 * _n + 1) * _CS[_n * (_n + 1) // 2 - 3, 0]
#: the bands the integrator holds (base km, rho0 kg/m^3, scale height km), from 100 km up
BANDS = np.array([row for row in EXPONENTIAL_TABLE if row[0] >= 100.0])
BASE_M = BANDS[:, 0] * 1e3

R_E = EARTH_EQUATORIAL_RADIUS_M


def _sun_synchronous_inclination(a: float, e: float) -> float:
    """Inclination (deg) whose J2 node rate is the Sun's mean motion (360 deg per 365.2422 days)."""
    rate = 2 * np.pi / (365.2422 * DAY)
    n = np.sqrt(MU_EARTH / a**3)
    cos_i = -rate * 2 * (a * (1 - e**2)) ** 2 / (3 * n * J[2] * EGM_A**2)
    return float(np.degrees(np.arccos(cos_i)))


_A_ECC = R_E + (400e3 + 2000e3) / 2
_E_ECC = (2000e3 - 400e3) / (2 * _A_ECC)
#: name -> the case: epoch (MJD2000 UTC) and its date, TOD elements (a m, e, i, raan, argp,
#: true anomaly; angles deg), gravity degree, B (m^2/kg; None: no drag), duration (days) and
#: C = Cr A / m (m^2/kg; absent: no solar radiation pressure)
CASES = {
    "a_leo500_j2": dict(epoch=8187.0, date="2022-06-01T00:00Z", elements=(R_E + 500e3, 0.0, 53.0, 30.0, 0.0, 10.0),
                        degree=2, B=None, days=1.0),
    "b_leo500_j6": dict(epoch=8187.0, date="2022-06-01T00:00Z", elements=(R_E + 500e3, 0.0, 53.0, 30.0, 0.0, 10.0),
                        degree=6, B=None, days=1.0),
    "c_iss450_j6_drag": dict(epoch=8780.5, date="2024-01-15T12:00Z",
                             elements=(R_E + 450e3, 0.0005, 51.6, 120.0, 0.0, 200.0), degree=6, B=0.022, days=1.0),
    "d_sso700_j6_drag": dict(epoch=9375.25, date="2025-09-01T06:00Z",
                             elements=(R_E + 700e3, 0.001, _sun_synchronous_inclination(R_E + 700e3, 0.001),
                                       250.0, 0.0, 0.0), degree=6, B=0.01, days=3.0),
    "e_ecc400x2000_j6_drag": dict(epoch=9537.75, date="2026-02-10T18:00Z",
                                  elements=(_A_ECC, _E_ECC, 63.0, 300.0, 270.0, 0.0), degree=6, B=0.02, days=1.0),
    # solar radiation pressure. f: node at 22:30 local time (the Sun's right ascension 46.3 deg),
    # beta 17.6 deg: in the Earth's shadow 34.3 min of every 101 min orbit
    "f_sso800_j6_srp": dict(epoch=8530.0, date="2023-05-10T00:00Z",
                            elements=(R_E + 800e3, 0.001, 98.6, 205.0, 0.0, 0.0), degree=6, B=None, days=3.0, C=0.1),
    # g: GNSS-like, in eclipse season (beta -0.5 deg: 55 min of shadow every 11.9 h orbit)
    "g_meo20000_j2_srp": dict(epoch=9054.0, date="2024-10-15T00:00Z",
                              elements=(R_E + 20000e3, 0.0, 55.0, 15.0, 0.0, 0.0), degree=2, B=None, days=3.0,
                              C=0.02),
    # h: ISS-like, beta 32.5 deg
    "h_leo500_j6_drag_srp": dict(epoch=9662.5, date="2026-06-15T12:00Z",
                                 elements=(R_E + 500e3, 0.0003, 51.6, 240.0, 90.0, 0.0), degree=6, B=0.02, days=1.0,
                                 C=0.015),
    # NRLMSISE-00 (thermoNET). i: c's orbit and epoch (solar maximum: F10.7 186, 81-day 163, Ap 5),
    # three days; j: sun-synchronous 500 km (every latitude and both sides of the terminator) at a
    # moderate activity (2022-06-01: F10.7 100, 81-day 127, Ap 6)
    "i_iss450_j6_msis": dict(epoch=8780.5, date="2024-01-15T12:00Z",
                             elements=(R_E + 450e3, 0.0005, 51.6, 120.0, 0.0, 200.0), degree=6, B=0.022, days=3.0,
                             density="nrlmsise00"),
    "j_sso500_j6_msis": dict(epoch=8187.0, date="2022-06-01T00:00Z",
                             elements=(R_E + 500e3, 0.001, _sun_synchronous_inclination(R_E + 500e3, 0.001), 70.0,
                                       0.0, 30.0), degree=6, B=0.02, days=1.0, density="nrlmsise00"),
}


def elements_to_state(a, e, i, raan, argp, nu):
    """Cartesian state (6,) from elements (angles in deg), in the frame the elements refer to."""
    i, raan, argp, nu = np.radians([i, raan, argp, nu])
    p = a * (1 - e**2)
    r_pf = p / (1 + e * np.cos(nu)) * np.array([np.cos(nu), np.sin(nu), 0.0])
    v_pf = np.sqrt(MU_EARTH / p) * np.array([-np.sin(nu), e + np.cos(nu), 0.0])

    def rot3(x):
        c, s = np.cos(x), np.sin(x)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    c, s = np.cos(i), np.sin(i)
    q = rot3(raan) @ np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]) @ rot3(argp)
    return np.concatenate([q @ r_pf, q @ v_pf])


def tod_matrix(epoch_mjd2000: float) -> np.ndarray:
    """TOD -> EME2000 rotation at the epoch (UTC MJD2000), TT = UTC + 69.184 s."""
    return np.asarray(tod_to_eme2000_matrix(JD_OF_MJD2000_0 + epoch_mjd2000 + TT_MINUS_UTC / DAY))


def zonal_acceleration(r: np.ndarray, degree: int) -> np.ndarray:
    """Acceleration (3,) of the point mass and J2..J_degree at the TOD position r (3,)."""
    rn = np.sqrt(r @ r)
    rhat = r / rn
    s = rhat[2]
    acc = -MU_EARTH / rn**2 * rhat
    p_prev, p = 1.0, s  # P_0, P_1
    dp_prev, dp = 0.0, 1.0  # P_0', P_1'
    for n in range(1, degree):  # make P_{n+1}, P'_{n+1}
        p_next = ((2 * n + 1) * s * p - n * p_prev) / (n + 1)
        dp_next = dp_prev + (2 * n + 1) * p
        p_prev, p, dp_prev, dp = p, p_next, dp, dp_next
        m = n + 1
        k = MU_EARTH * J[m] * (EGM_A / rn) ** m / rn**2
        acc = acc + k * (((m + 1) * p + s * dp) * rhat - dp * np.array([0.0, 0.0, 1.0]))
    return acc


def sun_position_eme2000(mjd2000_utc):
    """The Sun's geocentric position (m) in EME2000 at the UTC MJD2000 date(s): (3,) or (..., 3).

    Montenbruck & Gill (2000) eq. 3.38, low precision, without the precession term (so w.r.t. the
    mean equator and equinox of J2000): ``M = 357.5256 + 35999.049 T`` deg,
    ``lambda = 282.94 deg + M + 6892" sin M + 72" sin 2M``,
    ``r = (149.619 - 2.499 cos M - 0.021 cos 2M) 1e9 m``, ecliptic latitude 0, rotated to the equator
    by the obliquity 23.43929111 deg; ``T`` Julian centuries of TT from J2000.0 (TT = UTC + 69.184 s).
    """
    # T = (jd_tt - 2451545)/36525 with jd_tt = 2451544.5 + mjd + 69.184/86400, summed without the
    # large Julian date (the same number to ~1e-16 centuries)
    T = (np.asarray(mjd2000_utc, float) + (JD_OF_MJD2000_0 - 2451545.0) + TT_MINUS_UTC / DAY) / 36525.0
    M = np.radians(357.5256 + 35999.049 * T)
    lam = np.radians(282.9400 + np.degrees(M) + (6892.0 * np.sin(M) + 72.0 * np.sin(2.0 * M)) / 3600.0)
    dist = (149.619 - 2.499 * np.cos(M) - 0.021 * np.cos(2.0 * M)) * 1e9
    eps = np.radians(OBLIQUITY_J2000_DEG)
    return np.stack([dist * np.cos(lam), dist * np.sin(lam) * np.cos(eps), dist * np.sin(lam) * np.sin(eps)], axis=-1)


def shadow_function(r: np.ndarray, r_sun: np.ndarray) -> float:
    """``|r|^2 - min(r.s, 0)^2 - R^2`` (m^2), ``s = r_sun/|r_sun|``: negative exactly in the cylindrical
    shadow (``r.s < 0`` and ``|r - (r.s)s| < R``), ``|r - (r.s)s|^2 - R^2`` on the night side."""
    along = min(float(r @ r_sun) / np.sqrt(r_sun @ r_sun), 0.0)
    return float(r @ r) - along * along - SHADOW_R * SHADOW_R


def srp_acceleration(r: np.ndarray, r_sun: np.ndarray, C: float) -> np.ndarray:
    """The cannonball acceleration (3,) in sunlight: ``P (AU/d)^2 C (r - r_sun)/d``, away from the Sun."""
    rel = r - r_sun
    d = np.sqrt(rel @ rel)
    return SRP_P * (AU / d) ** 2 * C * rel / d


def altitude(r_tod: np.ndarray) -> float:
    rn = np.sqrt(r_tod @ r_tod)
    return rn - R_E * (1.0 - EARTH_FLATTENING * (r_tod[2] / rn) ** 2)


def band_of(h: float) -> int:
    return int(np.clip(np.searchsorted(BASE_M, h, side="right") - 1, 0, len(BASE_M) - 1))


def density(h: float, band: int) -> float:
    h0, rho0, scale = BANDS[band]
    return rho0 * np.exp(-(h - h0 * 1e3) / (scale * 1e3))


MJD_OF_MJD2000_0 = JD_OF_MJD2000_0 - 2400000.5  #: the modified Julian date of MJD2000 = 0


def space_weather_at(epoch: float) -> tuple[float, float, float]:
    """(F10.7 a day before the epoch, the 81-day centred average of F10.7 at it, the 24-hour average
    of Ap at it), linear between the daily rows of heyoka's builtin table (``heyoka.sw_data()``,
    the rows at 00:00 UTC of their modified Julian date)."""
    table = heyoka.sw_data().table
    days = table["mjd"] - MJD_OF_MJD2000_0
    assert days[0] + 1.0 <= epoch <= days[-1], epoch
    return (float(np.interp(epoch - 1.0, days, table["f107"])),
            float(np.interp(epoch, days, table["f107a_center81"])), float(np.interp(epoch, days, table["Ap_avg"])))


@functools.cache
def _thermonet():
    """heyoka's thermoNET of NRLMSISE-00 as a compiled function of (h km, lat, lon rad, F10.7,
    its 81-day average, Ap, fractional days since January 1st 00:00 UTC)."""
    args = heyoka.make_vars("h", "lat", "lon", "f107", "f107a", "ap", "day")
    return heyoka.cfunc([heyoka.model.nrlmsise00_tn(list(args[:3]), *args[3:])], list(args))


def geodetic_wgs84(r_tod: np.ndarray, mjd2000_utc: float) -> tuple[float, float, float]:
    """(height m, geodetic latitude rad, longitude rad) on WGS-84 of a TOD position (3,) at the UTC
    date: ``r_ITRF = R3(GAST) r_TOD``, GAST = erfa.gst94 (UT1 = UTC), then erfa.gc2gd."""
    gast = erfa.gst94(JD_OF_MJD2000_0, mjd2000_utc)
    c, s = np.cos(gast), np.sin(gast)
    r_itrf = np.array([c * r_tod[0] + s * r_tod[1], -s * r_tod[0] + c * r_tod[1], r_tod[2]])
    lon, lat, height = erfa.gc2gd(1, r_itrf)
    return float(height), float(lat), float(lon)


def day_of_year(mjd2000_utc: float) -> float:
    """Fractional UTC days since January 1st 00:00 of the date's year."""
    origin = datetime(2000, 1, 1)
    year = (origin + timedelta(days=float(mjd2000_utc))).year
    return float(mjd2000_utc) - (datetime(year, 1, 1) - origin).days


def density_thermonet(r_tod: np.ndarray, mjd2000_utc: float, weather) -> float:
    h, lat, lon = geodetic_wgs84(r_tod, mjd2000_utc)
    return float(_thermonet()([h / 1e3, lat, lon, *weather, day_of_year(mjd2000_utc)])[0])


def density_pymsis(r_tod: np.ndarray, mjd2000_utc: float, weather) -> float:
    """NRLMSISE-00's total mass density (kg/m^3, with anomalous oxygen: pymsis's version 0) with the
    indices ``weather`` given (daily Ap mode): pymsis downloads nothing then."""
    from pymsis import msis

    h, lat, lon = geodetic_wgs84(r_tod, mjd2000_utc)
    date = np.datetime64("2000-01-01T00:00:00") + np.timedelta64(round(float(mjd2000_utc) * DAY * 1e6), "us")
    f107, f107a, ap = weather
    return float(msis.calculate(np.array([date]), [np.degrees(lon)], [np.degrees(lat)], [h / 1e3], [f107], [f107a],
                                [[ap] * 7], version=0, geomagnetic_activity=1)[0, 0])


def make_rhs(m_t2e: np.ndarray, degree: int, B: float | None, band_box: list[int], C: float | None = None,
             epoch: float = 0.0, light_box: list[float] | None = None, density_model: str = "exponential",
             weather=None):
    """The ODE right-hand side in EME2000; ``band_box[0]``: the density band of the segment;
    ``light_box[0]``: nu (1 sunlight, 0 shadow) of the segment, or None: nu from the position at
    every evaluation (the check without shadow events); ``density_model`` "exponential" (the
    bands), "nrlmsise00" (the thermoNET) or "pymsis" (NRLMSISE-00 itself) with ``weather``
    (F10.7, its 81-day average, Ap)."""
    m_e2t = m_t2e.T
    w = EARTH_ROTATION_RATE_RAD_S
    rho_of = {"nrlmsise00": density_thermonet, "pymsis": density_pymsis}.get(density_model)

    if C is not None:
        base = make_rhs(m_t2e, degree, B, band_box, density_model=density_model, weather=weather)

        def rhs_srp(t, y):
            out = base(t, y)
            r_sun = sun_position_eme2000(epoch + t / DAY)
            if light_box is None:
                nu = 0.0 if shadow_function(y[:3], r_sun) < 0.0 else 1.0
            else:
                nu = light_box[0]
            if nu:
                out[3:] += nu * srp_acceleration(y[:3], r_sun, C)
            return out

        return rhs_srp

    def rhs(t, y):
        r = m_e2t @ y[:3]
        acc = zonal_acceleration(r, degree)
        if B is not None:
            v = m_e2t @ y[3:]
            v_rel = np.array([v[0] + w * r[1], v[1] - w * r[0], v[2]])
            rho = density(altitude(r), band_box[0]) if rho_of is None else rho_of(r, epoch + t / DAY, weather)
            acc = acc - 0.5 * B * rho * np.sqrt(v_rel @ v_rel) * v_rel
        return np.concatenate([y[3:], m_t2e @ acc])

    return rhs


def integrate(state0, epoch, degree, B, t_out, rtol=RTOL, atol=ATOL, C=None, shadow_events=True, max_step=None,
              density_model="exponential", weather=None):
    """States (T, 6) EME2000 at the times t_out (T,) s (increasing, t_out[0] = 0) from state0 at 0,
    the number of band crossings, of function evaluations, and the shadow crossings: a list of
    (t s, -1 entry / +1 exit). ``C``: SRP on (``C = Cr A/m``, m^2/kg); ``shadow_events=False``: nu
    evaluated inside the right-hand side, no stops at the cylinder (a check of the events);
    ``max_step`` (s): solve_ivp's, when given; ``density_model`` and ``weather``: see make_rhs
    (no band events but for "exponential")."""
    m_t2e = tod_matrix(epoch)
    m_e2t = m_t2e.T
    band_box = [band_of(altitude(m_e2t @ state0[:3]))]
    light_box = None
    if C is not None and shadow_events:
        light_box = [0.0 if shadow_function(np.asarray(state0[:3], float), sun_position_eme2000(epoch)) < 0.0 else 1.0]
    if C is None and density_model == "exponential":
        rhs = make_rhs(m_t2e, degree, B, band_box)
    else:
        rhs = make_rhs(m_t2e, degree, B, band_box, C, epoch, light_box, density_model, weather)

    def crossing(level: float, direction: float):
        def event(_t, y):
            return altitude(m_e2t @ y[:3]) - level

        event.terminal, event.direction = True, direction
        return event

    def shadow(direction: float):
        def event(t, y):
            return shadow_function(y[:3], sun_position_eme2000(epoch + t / DAY))

        event.terminal, event.direction, event.shadow = True, direction, True
        return event

    out = [np.array(state0, float)]
    y, t, n_events, n_fev = np.array(state0, float), 0.0, 0, 0
    shadow_log: list[tuple[float, int]] = []
    for t_next in t_out[1:]:
        while t < t_next:
            band = band_box[0]
            events = []
            if B is not None and density_model == "exponential":
                if band > 0:
                    events.append(crossing(BASE_M[band], -1.0))
                if band < len(BASE_M) - 1:
                    events.append(crossing(BASE_M[band + 1], 1.0))
            if light_box is not None:  # sunlit: look for the entry (g falls through 0), else the exit
                events.append(shadow(-1.0 if light_box[0] else 1.0))
            extra = {} if max_step is None else {"max_step": max_step}
            sol = solve_ivp(rhs, (t, t_next), y, method="DOP853", rtol=rtol, atol=atol, events=events or None,
                            **extra)
            if not sol.success:
                raise RuntimeError(sol.message)
            n_fev += sol.nfev
            t, y = float(sol.t[-1]), sol.y[:, -1].copy()
            if sol.status == 1:  # a band crossing: continue in the next band
                hit = next(k for k, te in enumerate(sol.t_events) if te.size)
                up = events[hit].direction > 0
                if getattr(events[hit], "shadow", False):  # a shadow crossing: continue with the other nu
                    light_box[0] = 1.0 if up else 0.0
                    shadow_log.append((float(sol.t_events[hit][0]), 1 if up else -1))
                else:
                    band_box[0] = band + (1 if up else -1)
                    n_events += 1
                t, y = float(sol.t_events[hit][0]), sol.y_events[hit][0].copy()
        out.append(y)
    return np.array(out), n_events, n_fev, shadow_log


def output_times(days: float) -> np.ndarray:
    end = days * DAY
    return np.append(np.arange(0.0, end, STEP_OUT), end)


def make_case(name: str, case: dict, check: bool) -> dict:
    m_t2e = tod_matrix(case["epoch"])
    s_tod = elements_to_state(*case["elements"])
    state0 = np.concatenate([m_t2e @ s_tod[:3], m_t2e @ s_tod[3:]])
    t_out = output_times(case["days"])
    C = case.get("C")
    tic = time.perf_counter()
    states, n_events, n_fev, shadow_log = integrate(state0, case["epoch"], case["degree"], case["B"], t_out, C=C)
    elapsed = time.perf_counter() - tic
    result = dict(
        t_s=t_out, states=states, state0=state0, epoch_mjd2000=np.float64(case["epoch"]),
        epoch_utc=np.array(case["date"]), elements_tod=np.array(case["elements"], float),
        gravity_degree=np.int64(case["degree"]),
        ballistic_coefficient_m2_kg=np.float64(np.nan if case["B"] is None else case["B"]),
        density_model=np.array("none" if case["B"] is None else "exponential"),
        mu=np.float64(MU_EARTH), egm2008_a=np.float64(EGM_A), rtol=np.float64(RTOL), atol=ATOL,
        scipy_version=np.array(scipy.__version__), band_crossings=np.int64(n_events),
    )
    info = f"{name}: {t_out.size} states, {n_fev} evaluations, {n_events} band crossings, {elapsed:.1f} s"
    if case["B"] is not None:
        free, *_ = integrate(state0, case["epoch"], case["degree"], None, t_out[[0, -1]], C=C)
        result["nodrag_final_state"] = free[-1]  # (with SRP where the case has it)
        info += f"; drag displacement {np.linalg.norm(free[-1, :3] - states[-1, :3]):.1f} m"
    if C is not None:
        # the same force model without SRP, restarted at the same output times
        nosrp, *_ = integrate(state0, case["epoch"], case["degree"], case["B"], t_out)
        kinds = np.array([k for _, k in shadow_log], np.int64)
        disp = np.linalg.norm(states[:, :3] - nosrp[:, :3], axis=1)
        result.update(
            srp_coefficient_m2_kg=np.float64(C), srp_pressure_n_m2=np.float64(SRP_P), au_m=np.float64(AU),
            shadow_radius_m=np.float64(SHADOW_R), sun_eme2000_m=sun_position_eme2000(case["epoch"] + t_out / DAY),
            shadow_crossings=np.int64(len(shadow_log)),
            shadow_event_t_s=np.array([t for t, _ in shadow_log], float), shadow_event_kind=kinds,
            in_shadow_at_start=np.bool_(shadow_function(state0[:3], sun_position_eme2000(case["epoch"])) < 0.0),
            nosrp_states=nosrp, nosrp_final_state=nosrp[-1],
        )
        n_entries = int(np.sum(kinds < 0))
        day1 = int(np.searchsorted(t_out, DAY))
        info += (f"; {len(shadow_log)} shadow crossings ({n_entries} entries), SRP displacement "
                 f"{disp[day1]:.2f} m at 1 d, {disp[-1]:.2f} m at the end, max {disp.max():.2f} m")
        if n_entries:  # eclipse lengths
            times = np.array([t for t, _ in shadow_log])
            starts = times[kinds < 0]
            ends = np.array([times[(times > t0) & (kinds > 0)][0] if np.any((times > t0) & (kinds > 0)) else np.nan
                             for t0 in starts])
            lengths = (ends - starts)[np.isfinite(ends)] / 60.0
            if lengths.size:
                info += f", eclipses {lengths.min():.1f}-{lengths.max():.1f} min"
    if check:  # the reference's own convergence: a looser and a tighter run
        for label, rtol, atol in (("loose", 1e-12, ATOL * 10), ("tight", 3e-14, ATOL / 10)):
            other, *_ = integrate(state0, case["epoch"], case["degree"], case["B"], t_out, rtol, atol, C=C)
            diff = float(np.max(np.linalg.norm(other[:, :3] - states[:, :3], axis=1)))
            result[f"convergence_{label}_m"] = np.float64(diff)
            info += f"; {label} (rtol {rtol:g}) max |dr| {diff * 1e3:.3f} mm"
        if C is not None:
            # the SRP code with C = 0 (shadow events and restarts, no force) against the no-SRP run
            zero, *_ = integrate(state0, case["epoch"], case["degree"], case["B"], t_out, C=0.0)
            diff = float(np.max(np.linalg.norm(zero[:, :3] - result["nosrp_states"][:, :3], axis=1)))
            result["check_c0_vs_nosrp_m"] = np.float64(diff)
            info += f"; C = 0 vs no SRP max |dr| {diff * 1e3:.3f} mm"
            # nu from the position at every evaluation, no stops at the cylinder: a check of the
            # events (their times and the nu they set) that does not use them. A jump inside a step
            # costs first order in the step, so the steps are held to 1 s (the first day only: 1e6
            # evaluations). Without that limit the difference is 131 / 3.9 / 210 mm for f / g / h;
            # for h, one solve_ivp over the day (no output restarts): 395 mm, steps <= 20 s 17.8 mm,
            # 5 s 8.3 mm, 1 s 1.9 mm (measured during development): converging to the events' run
            first = t_out <= DAY
            direct, *_ = integrate(state0, case["epoch"], case["degree"], case["B"], t_out[first], C=C,
                                   shadow_events=False, max_step=1.0)
            diff = float(np.max(np.linalg.norm(direct[:, :3] - states[first, :3], axis=1)))
            result["check_nu_in_rhs_1d_m"] = np.float64(diff)
            info += f"; nu in the rhs (no events, steps <= 1 s, 1 d) max |dr| {diff * 1e3:.3f} mm"
    print(info, flush=True)
    return result


def make_msis_case(name: str, case: dict, check: bool) -> dict:
    """A case with the NRLMSISE-00 drag (``density="nrlmsise00"``): the reference with the thermoNET,
    the drag-free run, the run with pymsis's NRLMSISE-00, and both densities along the reference."""
    from pymsis import __version__ as pymsis_version

    epoch, degree, B = case["epoch"], case["degree"], case["B"]
    m_t2e = tod_matrix(epoch)
    s_tod = elements_to_state(*case["elements"])
    state0 = np.concatenate([m_t2e @ s_tod[:3], m_t2e @ s_tod[3:]])
    t_out = output_times(case["days"])
    weather = space_weather_at(epoch)
    tic = time.perf_counter()
    states, _, n_fev, _ = integrate(state0, epoch, degree, B, t_out, density_model="nrlmsise00", weather=weather)
    elapsed = time.perf_counter() - tic
    nodrag, *_ = integrate(state0, epoch, degree, None, t_out)
    tic = time.perf_counter()
    msis_states, _, n_fev_msis, _ = integrate(state0, epoch, degree, B, t_out, RTOL_PYMSIS, density_model="pymsis",
                                              weather=weather)
    elapsed_msis = time.perf_counter() - tic
    dates = epoch + t_out / DAY
    r_tod = states[:, :3] @ m_t2e  # (M^T r) for every row
    geodetic = np.array([geodetic_wgs84(r, d) for r, d in zip(r_tod, dates, strict=True)])
    rho_tn = np.array([density_thermonet(r, d, weather) for r, d in zip(r_tod, dates, strict=True)])
    rho_msis = np.array([density_pymsis(r, d, weather) for r, d in zip(r_tod, dates, strict=True)])
    result = dict(
        t_s=t_out, states=states, state0=state0, epoch_mjd2000=np.float64(epoch), epoch_utc=np.array(case["date"]),
        elements_tod=np.array(case["elements"], float), gravity_degree=np.int64(degree),
        ballistic_coefficient_m2_kg=np.float64(B), density_model=np.array("nrlmsise00"), mu=np.float64(MU_EARTH),
        egm2008_a=np.float64(EGM_A), rtol=np.float64(RTOL), atol=ATOL, scipy_version=np.array(scipy.__version__),
        heyoka_version=np.array(heyoka.__version__), pymsis_version=np.array(pymsis_version),
        band_crossings=np.int64(0), space_weather=np.array(weather), nodrag_states=nodrag,
        nodrag_final_state=nodrag[-1], pymsis_states=msis_states, rtol_pymsis=np.float64(RTOL_PYMSIS),
        geodetic=geodetic, day_of_year=np.array([day_of_year(d) for d in dates]), density_thermonet=rho_tn,
        density_pymsis=rho_msis,
    )
    drag = np.linalg.norm(states[:, :3] - nodrag[:, :3], axis=1)
    model = np.linalg.norm(states[:, :3] - msis_states[:, :3], axis=1)
    ratio = rho_tn / rho_msis
    day1 = int(np.searchsorted(t_out, DAY))
    info = (f"{name}: F10.7 {weather[0]:.1f}, 81-day {weather[1]:.1f}, Ap {weather[2]:.2f}; {t_out.size} states, "
            f"{n_fev} evaluations, {elapsed:.1f} s (pymsis run: {n_fev_msis}, {elapsed_msis:.1f} s); drag displacement "
            f"{drag[day1]:.1f} m at 1 d, {drag[-1]:.1f} m at the end; thermoNET - pymsis run {model[day1]:.1f} m "
            f"({100 * model[day1] / drag[day1]:.2f} %) at 1 d, {model[-1]:.1f} m ({100 * model[-1] / drag[-1]:.2f} %) "
            f"at the end; density thermoNET / NRLMSISE-00 along the orbit: mean {ratio.mean():.4f}, min "
            f"{ratio.min():.4f}, max {ratio.max():.4f}; heights {geodetic[:, 0].min() / 1e3:.1f}-"
            f"{geodetic[:, 0].max() / 1e3:.1f} km")
    if check:
        for label, rtol, atol in (("loose", 1e-12, ATOL * 10), ("tight", 3e-14, ATOL / 10)):
            other, *_ = integrate(state0, epoch, degree, B, t_out, rtol, atol, density_model="nrlmsise00",
                                  weather=weather)
            diff = float(np.max(np.linalg.norm(other[:, :3] - states[:, :3], axis=1)))
            result[f"convergence_{label}_m"] = np.float64(diff)
            info += f"; {label} (rtol {rtol:g}) max |dr| {diff * 1e3:.3f} mm"
        other, *_ = integrate(state0, epoch, degree, B, t_out, 10 * RTOL_PYMSIS, density_model="pymsis",
                              weather=weather)
        diff = float(np.max(np.linalg.norm(other[:, :3] - msis_states[:, :3], axis=1)))
        result["convergence_pymsis_m"] = np.float64(diff)
        info += f"; pymsis run at rtol {10 * RTOL_PYMSIS:g} max |dr| {diff * 1e3:.3f} mm"
    print(info, flush=True)
    return result


def verify_existing(out: Path) -> int:
    """Re-integrate the stored cases without SRP and compare (nothing written): with ``C=None``
    the states must be bit-identical to the stored ones; with ``C=0`` (the SRP code path: shadow
    events and restarts, no force) they must agree to the reference's tolerance."""
    bad = 0
    for name, case in CASES.items():
        if case.get("C") is not None or case.get("density") or not (out / f"{name}.npz").exists():
            continue
        with np.load(out / f"{name}.npz", allow_pickle=False) as data:
            stored, state0, t_out = data["states"], data["state0"], data["t_s"]
        same, *_ = integrate(state0, case["epoch"], case["degree"], case["B"], t_out)
        zero, _, _, log = integrate(state0, case["epoch"], case["degree"], case["B"], t_out, C=0.0)
        identical = bool(np.array_equal(same, stored))
        diff = float(np.max(np.linalg.norm(zero[:, :3] - stored[:, :3], axis=1)))
        bad += (not identical) or diff > 5e-3
        print(f"{name}: C=None bit-identical to the stored states: {identical}; C=0 ({len(log)} shadow "
              f"crossings) max |dr| {diff * 1e3:.3f} mm", flush=True)
    return int(bad > 0)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="also run rtol 1e-12 and 3e-14 and store the spread")
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--only", nargs="+", choices=list(CASES), metavar="CASE",
                        help="write only these cases (default: all)")
    parser.add_argument("--verify-existing", action="store_true",
                        help="write nothing: re-integrate the stored no-SRP cases with C=None and C=0 and compare")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, heyoka {heyoka.__version__} (data only); "
          f"rtol {RTOL:g}, atol {ATOL[0]:g} m / {ATOL[3]:g} m/s", flush=True)
    if args.verify_existing:
        return verify_existing(args.out)
    for name, case in CASES.items():
        if args.only and name not in args.only:
            continue
        make = make_msis_case if case.get("density") == "nrlmsise00" else make_case
        np.savez_compressed(args.out / f"{name}.npz", **make(name, case, args.check))
    return 0


if __name__ == "__main__":
    sys.exit(main())
