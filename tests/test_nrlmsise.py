"""The numerical propagator's ``nrlmsise00`` density model: heyoka's thermoNET fit of NRLMSISE-00
(:mod:`spacenav.propagation.atmosphere`), its space weather, and the integration against the
independent DOP853 reference with the same density (``tools/make_propagation_reference.py``, cases
i and j in ``tests/data/propagation/``, see PROVENANCE.md); NRLMSISE-00 itself is pymsis (version 0,
the indices given, so nothing is downloaded), called here and stored in the cases.

Measured (heyoka 7.13.2, pymsis 0.13.0):

=========================  ====  ==================  ==================  ===================  ====================
case                       days  drag displacement   heyoka - DOP853     thermoNET - pymsis   density thermoNET /
                                 1 d / end           1 d / end           run, 1 d / end       NRLMSISE-00: mean
                                                                                              (min..max)
=========================  ====  ==================  ==================  ===================  ====================
i 450 km, 51.6 deg, 2024   3     14478 / 130175 m    0.10 / 2.6 mm       15.7 / 283 m         1.0022 (0.929..1.084)
j SSO 500 km, 2022         1     2069 m              0.25 mm             1.5 m                1.0034 (0.910..1.078)
=========================  ====  ==================  ==================  ===================  ====================

(thermoNET - pymsis run: 0.11 % / 0.22 % and 0.07 % of the drag displacement.) A wrong Earth
rotation angle shows: 15 deg off (an hour of local time) is 1.3 % (i) and 6.3 % (j) of the drag
displacement at 1 d, an angle of 0 2.1 % and 1.8 %, the day of the year half a day off 4.1 % and
4.2 %; the exponential atmosphere from the same states is 28 % and 90 % off.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from spacenav.epochs import iso_to_mjd2000, mjd2000_to_iso
from spacenav.errors import ScenarioError
from spacenav.model import ModelSettings
from spacenav.propagation import numerical
from spacenav.propagation.atmosphere import (
    THERMONET_RANGE_M,
    day_of_year,
    space_weather,
    space_weather_coverage,
    thermonet_density,
)
from spacenav.propagation.numerical import NumericalPropagator

from .test_numerical_propagator import _heyoka, _reference, _situation

DATA = Path(__file__).parent / "data" / "propagation"
CASES = ["i_iss450_j6_msis", "j_sso500_j6_msis"]
DAY = 86400.0
R_E = 6378137.0
MU = 3.986004418e14


def _pymsis(mjd2000: np.ndarray, h_m: np.ndarray, lat: np.ndarray, lon: np.ndarray, weather) -> np.ndarray:
    """NRLMSISE-00's total mass density (kg/m^3; pymsis version 0, daily Ap mode) at (N,) points,
    with the indices ``weather`` (F10.7 of the day before, 81-day average, Ap) given."""
    from pymsis import msis

    mjd2000 = np.asarray(mjd2000, dtype=float).ravel()
    dates = np.datetime64("2000-01-01T00:00:00") + (mjd2000 * DAY * 1e6).round().astype("timedelta64[us]")
    n = mjd2000.size
    f107, f107a, ap = weather
    return msis.calculate(dates, np.degrees(np.ravel(lon)), np.degrees(np.ravel(lat)), np.ravel(h_m) / 1e3,
                          np.full(n, f107), np.full(n, f107a), np.tile([ap] * 7, (n, 1)), version=0,
                          geomagnetic_activity=1)[:, 0].astype(float)


def _drag_displacement(ref: dict) -> np.ndarray:
    return np.linalg.norm(ref["states"][:, :3] - ref["nodrag_states"][:, :3], axis=1)


# ----------------------------------------------------------------------------- the model's settings


def test_nrlmsise00_is_a_density_model():
    assert ModelSettings(propagator="numerical", density_model="nrlmsise00").density_model == "nrlmsise00"
    with pytest.raises(ScenarioError, match=r"unknown density model .*nrlmsise00"):
        ModelSettings(density_model="msis")
    from spacenav.io.scenario import dumps_toml, loads_toml

    ref = _reference("j_sso500_j6_msis")
    sit = _situation(ref["state0"], float(ref["epoch_mjd2000"]), float(ref["epoch_mjd2000"]), 1.0, 6, "nrlmsise00",
                     0.02)
    again = loads_toml(dumps_toml(sit), "msis.toml")
    assert again.model.density_model == "nrlmsise00"
    assert dataclasses.replace(again, name=sit.name) == sit


def test_the_integrators_events():
    """The density model's events come first: the band's floor and ceiling (exponential), the
    thermoNET's floor (nrlmsise00), none without drag; then the shadow's two and the re-entry."""
    counts = {model: len(numerical.integrator(2, model, MU).t_events) for model in ("exponential", "nrlmsise00",
                                                                                    "none")}
    assert counts == {"exponential": 5, "nrlmsise00": 4, "none": 3}
    assert numerical.integrator(2, "nrlmsise00", MU).pars.size == numerical._N_PARS
    assert numerical.integrator(2, "exponential", MU).pars.size == numerical._P_DENSITY_MODEL


# ----------------------------------------------------------------------------- space weather


def test_space_weather_comes_from_the_package_and_covers_what_it_says():
    first, last, stamp = space_weather_coverage()
    assert mjd2000_to_iso(first, 0) == "1957-10-03T00:00:00Z" and last >= iso_to_mjd2000("2026-09-22")
    assert stamp[:4].isdigit() and stamp[4] == "_"
    f107, f107a, ap = space_weather(iso_to_mjd2000("2024-01-15T12:00:00"))
    assert 100.0 < f107 < 300.0 and 100.0 < f107a < 250.0 and 0.0 <= ap < 50.0  # solar maximum, quiet
    assert space_weather(first) and space_weather(last)
    for outside in (first - 0.5, last + 0.5, iso_to_mjd2000("2030-01-01")):
        with pytest.raises(ScenarioError) as info:
            space_weather(outside)
        text = str(info.value)
        assert info.value.field == "start_mjd2000" and mjd2000_to_iso(outside) in text
        assert mjd2000_to_iso(first, 0) in text and mjd2000_to_iso(last, 0) in text


def test_a_situation_outside_the_space_weather_table_is_an_error():
    ref = _reference("j_sso500_j6_msis")
    start = space_weather_coverage()[1] + 10.0
    sit = _situation(ref["state0"], start, start, 1.0, 2, "nrlmsise00", 0.02)
    with pytest.raises(ScenarioError, match="outside the space-weather table"):
        NumericalPropagator(sit)
    NumericalPropagator(dataclasses.replace(sit, model=dataclasses.replace(sit.model, density_model="exponential")))


def test_day_of_year():
    assert day_of_year(iso_to_mjd2000("2024-01-01T00:00:00")) == 0.0
    assert day_of_year(iso_to_mjd2000("2024-01-15T12:00:00")) == pytest.approx(14.5, abs=1e-9)
    assert day_of_year(iso_to_mjd2000("2024-12-31T18:00:00")) == pytest.approx(365.75, abs=1e-9)  # a leap year


# ----------------------------------------------------------------------------- the stored references


@pytest.mark.parametrize("name", CASES)
def test_msis_references_are_what_they_say(name):
    """The stored case's own consistency, and the tool's independent look-ups against spacenav's:
    its space weather, day of the year and thermoNET (a heyoka cfunc of its own)."""
    ref = _reference(name)
    t, epoch = ref["t_s"], float(ref["epoch_mjd2000"])
    assert t[0] == 0.0 and np.all(np.diff(t)[:-1] == 600.0) and 0.0 < np.diff(t)[-1] <= 600.0
    assert np.array_equal(ref["states"][0], ref["state0"]) and np.array_equal(ref["pymsis_states"][0], ref["state0"])
    assert np.array_equal(ref["nodrag_final_state"], ref["nodrag_states"][-1])
    assert str(ref["density_model"]) == "nrlmsise00" and int(ref["band_crossings"]) == 0
    assert float(ref["rtol"]) <= 1e-13 and ref["convergence_tight_m"] < 1e-3  # measured 0.08 / 0.004 mm
    assert ref["convergence_pymsis_m"] < 0.05 * np.linalg.norm(ref["states"][-1, :3] - ref["pymsis_states"][-1, :3])
    assert np.allclose(ref["space_weather"], space_weather(epoch), rtol=1e-12, atol=0.0)
    dates = epoch + t / DAY
    assert np.allclose(ref["day_of_year"], [day_of_year(d) for d in dates], rtol=0.0, atol=1e-9)
    h, lat, lon = ref["geodetic"].T
    assert np.all((h > THERMONET_RANGE_M[0]) & (h < 600e3))
    ours = thermonet_density(h, lat, lon, *ref["space_weather"], ref["day_of_year"])
    assert np.allclose(ours, ref["density_thermonet"], rtol=1e-12, atol=0.0)
    assert _drag_displacement(ref)[-1] > 1000.0  # the drag is measurable


# ----------------------------------------------------------------------------- the integration


@pytest.mark.parametrize("name", CASES)
def test_nrlmsise00_matches_the_reference_to_1_percent_of_the_drag_displacement(name):
    """heyoka against the DOP853 integration with the same thermoNET density (found there from erfa's
    GAST at every time and erfa's exact geodetic coordinates): at 1 d and at the end (3 d for i)
    within 1 % of the drag displacement (measured 0.10 / 2.6 mm of 14.5 / 130 km and 0.25 mm of
    2.1 km); the model is told apart: the exponential atmosphere from the same state is off by 28 %
    and 90 % of it."""
    ref = _reference(name)
    drag = _drag_displacement(ref)
    day1 = int(np.searchsorted(ref["t_s"], DAY))
    err = np.linalg.norm(_heyoka(ref)[:, :3] - ref["states"][:, :3], axis=1)
    for k in (day1, -1):
        assert err[k] <= 0.01 * drag[k], (k, err[k], drag[k])
    assert err.max() < 0.01, err.max()  # measured <= 2.7 mm: no approximation of the frames or geodesy shows
    free = _heyoka(ref, density="none")  # the gravity alone agrees to the reference's precision
    assert np.linalg.norm(free[-1, :3] - ref["nodrag_final_state"][:3]) < 0.01
    exponential = np.linalg.norm(_heyoka(ref, density="exponential")[day1, :3] - ref["states"][day1, :3])
    assert exponential > 0.1 * drag[day1], (exponential, drag[day1])


# ----------------------------------------------------------------------------- thermoNET against NRLMSISE-00


@pytest.mark.parametrize("name", CASES)
def test_thermonet_against_pymsis_along_the_orbits(name):
    """The density along the reference trajectory: thermoNET over NRLMSISE-00 (pymsis) within 0.85..1.15
    at every stored state and 1 +- 0.02 on average (measured 0.929..1.084, mean 1.0022 for i;
    0.910..1.078, mean 1.0034 for j); pymsis called here on every 12th state gives the stored values."""
    ref = _reference(name)
    ratio = ref["density_thermonet"] / ref["density_pymsis"]
    assert np.all((ratio > 0.85) & (ratio < 1.15)), (ratio.min(), ratio.max())
    assert abs(ratio.mean() - 1.0) < 0.02, ratio.mean()
    rows = np.arange(0, ref["t_s"].size, 12)
    h, lat, lon = ref["geodetic"][rows].T
    dates = float(ref["epoch_mjd2000"]) + ref["t_s"][rows] / DAY
    msis = _pymsis(dates, h, lat, lon, ref["space_weather"])
    assert np.allclose(msis, ref["density_pymsis"][rows], rtol=1e-6, atol=0.0)
    ours = thermonet_density(h, lat, lon, *ref["space_weather"], ref["day_of_year"][rows])
    assert np.all(np.abs(ours / msis - 1.0) < 0.15)


@pytest.mark.parametrize("iso", ["2019-12-15T00:00:00", "2022-06-01T00:00:00", "2024-01-15T12:00:00"])
def test_thermonet_against_pymsis_over_the_thermosphere(iso):
    """thermoNET / NRLMSISE-00 (pymsis) on a grid (latitudes -80..80 deg, longitudes every 60 deg,
    UTC every 4 h) at solar minimum, moderate activity and solar maximum: from 200 to 600 km within
    1 +- 0.04 on average at each altitude and 0.75..1.25 everywhere (measured: means 0.972 (600 km,
    solar minimum)..1.016, extremes 0.79..1.19); above, where the density is small and helium's,
    it is low at solar minimum: 800 km mean 0.91 (min 0.55), 1000 km 0.86 (0.50) on a finer grid.
    Swapping F10.7 and its 81-day average (the thermoNET's arguments) fails it."""
    start = iso_to_mjd2000(iso)
    weather = space_weather(start)
    h, lat, lon, hour = np.meshgrid(np.arange(200e3, 600e3 + 1.0, 100e3), np.radians(np.arange(-80.0, 81.0, 20.0)),
                                    np.radians(np.arange(-180.0, 180.0, 60.0)), np.arange(0.0, 24.0, 4.0),
                                    indexing="ij")
    dates = start + hour / 24.0
    ours = thermonet_density(h, lat, lon, *weather, np.vectorize(day_of_year)(dates))
    ratio = (ours.ravel() / _pymsis(dates, h, lat, lon, weather)).reshape(h.shape)
    assert np.all((ratio > 0.75) & (ratio < 1.25)), (ratio.min(), ratio.max())
    means = ratio.reshape(ratio.shape[0], -1).mean(axis=1)
    assert np.all(np.abs(means - 1.0) < 0.04), means


@pytest.mark.parametrize("name", CASES)
def test_what_the_thermonet_costs_in_the_drag_displacement(name):
    """The reference integrated with pymsis's NRLMSISE-00 instead of the thermoNET, from the same
    state: within 1 % of the drag displacement at 1 d and at the end (measured 15.7 m = 0.11 % at
    1 d and 283 m = 0.22 % at 3 d for i, 1.5 m = 0.07 % for j): the fit's error averages out along
    the orbit, far below NRLMSISE-00's own against measured densities (typically quoted at ~15 %)."""
    ref = _reference(name)
    drag = _drag_displacement(ref)
    gap = np.linalg.norm(ref["states"][:, :3] - ref["pymsis_states"][:, :3], axis=1)
    day1 = int(np.searchsorted(ref["t_s"], DAY))
    for k in (day1, -1):
        assert gap[k] <= 0.01 * drag[k], (k, gap[k], drag[k])


# ----------------------------------------------------------------------------- the thermoNET's floor


def _low_orbit(perigee_m: float, apogee_m: float, drag: float | None, density: str = "nrlmsise00"):
    """A protected object at apogee (or on its circle) of a perigee x apogee orbit (heights above
    R_e), inclined 51.6 deg, on 2022-06-01, for half a day."""
    a = R_E + (perigee_m + apogee_m) / 2.0
    r = R_E + apogee_m
    v = np.sqrt(MU * (2.0 / r - 1.0 / a))
    i = np.radians(51.6)
    state = np.array([r, 0.0, 0.0, 0.0, v * np.cos(i), v * np.sin(i)])
    start = iso_to_mjd2000("2022-06-01T00:00:00")
    return _situation(state, start, start, 0.5, 2, density, drag)


def test_an_object_below_the_thermonets_floor_is_an_error():
    """The fit holds from 180 km up (0.77 of NRLMSISE-00 at 140 km, 0.03 at 100 km): an object with
    drag that starts below or comes down to 180 km is an error naming it; without drag it goes on,
    and the exponential atmosphere follows it."""
    with pytest.raises(ScenarioError, match=r"the protected object \(sat\) is below 180 km \(its altitude 17"):
        NumericalPropagator(_low_orbit(175e3, 175e3, 0.01))
    with pytest.raises(ScenarioError, match=r"the protected object \(sat\) is below 180 km at 2022-06-01T00:[34]"):
        NumericalPropagator(_low_orbit(170e3, 800e3, 0.01))  # at perigee after half an orbit
    NumericalPropagator(_low_orbit(170e3, 800e3, None))
    NumericalPropagator(_low_orbit(170e3, 800e3, 0.01, "exponential"))
