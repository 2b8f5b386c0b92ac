"""The "numerical" propagator (heyoka, :mod:`spacenav.propagation.numerical`) against an independent
integration of the same force model (scipy DOP853 on a numpy force model:
``tools/make_propagation_reference.py``, stored in ``tests/data/propagation/``, see its
PROVENANCE.md). The stored references are read, never recomputed here.

Measured (heyoka 7.13.2 against DOP853 rtol 1e-13; the reference's own spread against rtol 3e-14 is
0.005-1.5 mm):

=======================  =====  ===============  ==================  ===========================
case                     days   final |dr|       drag displacement   |dr| / drag displacement
=======================  =====  ===============  ==================  ===========================
a 500 km, J2             1      0.005 mm         -                   -
b 500 km, J2..J6         1      0.006 mm         -                   -
c 450 km, J6, B 0.022    1      0.23 mm          10410 m             0.000002 %
d SSO 700 km, B 0.01     3      0.15 m           986 m               0.015 %
e 400 x 2000 km, B 0.02  1      0.42 mm          2219 m              0.00002 %
=======================  =====  ===============  ==================  ===========================

The integrator stops where the altitude leaves a density band and goes on in the next (events);
the first version switched the band inside a Taylor step (``hy.select``), which kept a step's band
past the boundary: 0.77 m, 0.41 m and 24.6 m (1.1 % on the eccentric orbit) for c, d, e.

Solar radiation pressure (``SpaceObject.srp_coefficient_m2_kg`` = Cr A/m; cannonball, cylindrical
shadow, the Sun of Montenbruck & Gill eq. 3.38: see PROVENANCE.md), cases f, g, h; the bound at
every stored time is max(1 m, 1 % of the SRP displacement |r(end) - r_noSRP(end)|):

==========================  =====  =========  ==================  =========================  ==========
case                        days   shadow     SRP displacement    bound                      ref. spread
                                   crossings  1 d / end                                      (3e-14)
==========================  =====  =========  ==================  =========================  ==========
f SSO 800 km, J6, C 0.1     3      86         48.4 / 457.1 m      4.57 m                     1.6 mm
g MEO 20000 km, J2, C 0.02  3      13         314.2 / 924.4 m     9.24 m                     0.04 mm
h 500 km, J6, B 0.02, C     1      30         6.49 m              1 m                        0.04 mm
  0.015
==========================  =====  =========  ==================  =========================  ==========
"""

from __future__ import annotations

import dataclasses
import functools
import importlib.util
from pathlib import Path

import erfa
import numpy as np
import pytest

from spacenav.core import expansion, frames
from spacenav.engine import Environment
from spacenav.errors import ScenarioError
from spacenav.model import (
    CartesianState,
    KeplerianElements,
    ModelSettings,
    Situation,
    SpaceObject,
    Uncertainty,
)
from spacenav.propagation.atmosphere import EXPONENTIAL_TABLE, geodetic_altitude_m
from spacenav.propagation.numerical import _P_M, OBJECT_TOLERANCE, NumericalPropagator, _middle_and_last, integrator

DATA = Path(__file__).parent / "data" / "propagation"
TOOL = Path(__file__).parents[1] / "tools" / "make_propagation_reference.py"
SRP_CASES = ["f_sso800_j6_srp", "g_meo20000_j2_srp", "h_leo500_j6_drag_srp"]
AU = 149597870700.0
DAY = 86400.0
R_E = 6378137.0
SIGMA = Uncertainty(sigma_rtn_m=(100.0, 500.0, 100.0))


def _reference(name: str) -> dict:
    with np.load(DATA / f"{name}.npz", allow_pickle=False) as data:
        return {k: data[k] for k in data.files}


def _drag(ref: dict) -> float | None:
    b = float(ref["ballistic_coefficient_m2_kg"])
    return b if np.isfinite(b) else None


def _srp(ref: dict) -> float | None:
    return float(ref["srp_coefficient_m2_kg"]) if "srp_coefficient_m2_kg" in ref else None


def _situation(state: np.ndarray, epoch: float, start: float, days: float, degree: int, density: str,
               drag: float | None, srp: float | None = None) -> Situation:
    extra = {} if srp is None else {"srp_coefficient_m2_kg": srp}  # (no SRP: the field left out)
    obj = SpaceObject("sat", epoch, CartesianState(tuple(state[:3]), tuple(state[3:])),
                      ballistic_coefficient_m2_kg=drag, **extra)
    return Situation(obj, (), start, start + days,
                     model=ModelSettings(propagator="numerical", gravity_degree=degree, density_model=density))


def _heyoka(ref: dict, degree: int | None = None, density: str | None = None, srp: bool = True) -> np.ndarray:
    """The numerical propagator's states at the reference's times (its force model unless given;
    ``srp=False``: without the reference's solar radiation pressure)."""
    epoch = float(ref["epoch_mjd2000"])
    sit = _situation(ref["state0"], epoch, epoch, float(ref["t_s"][-1]) / DAY,
                     int(ref["gravity_degree"]) if degree is None else degree,
                     str(ref["density_model"]) if density is None else density, _drag(ref),
                     _srp(ref) if srp else None)
    return NumericalPropagator(sit).protected.states(ref["t_s"])


# ----------------------------------------------------------------------------- the stored references


def test_references_are_what_they_say():
    for name in ("a_leo500_j2", "b_leo500_j6", "c_iss450_j6_drag", "d_sso700_j6_drag", "e_ecc400x2000_j6_drag"):
        ref = _reference(name)
        t = ref["t_s"]
        assert t[0] == 0.0 and np.all(np.diff(t)[:-1] == 600.0) and 0.0 < np.diff(t)[-1] <= 600.0
        assert np.array_equal(ref["states"][0], ref["state0"])
        assert 8036.0 <= ref["epoch_mjd2000"] < 9862.0  # 2022-01-01 .. 2026-12-31
        assert float(ref["rtol"]) <= 1e-13 and np.all(ref["atol"][:3] <= 1e-6)
        assert ref["convergence_tight_m"] < 2e-3  # the reference against a rtol 3e-14 run
        assert (str(ref["density_model"]) == "exponential") == (_drag(ref) is not None)
        if _drag(ref) is not None:
            assert ref["nodrag_final_state"].shape == (6,)


# ----------------------------------------------------------------------------- gravity


@pytest.mark.parametrize("name", ["a_leo500_j2", "b_leo500_j6"])
def test_zonal_gravity_matches_the_reference_to_1_m_after_a_day(name):
    ref = _reference(name)
    err = np.linalg.norm(_heyoka(ref)[:, :3] - ref["states"][:, :3], axis=1)
    assert err.max() < 1.0, err.max()  # measured: 0.008 mm
    assert np.linalg.norm(_heyoka(ref)[-1, 3:] - ref["states"][-1, 3:]) < 1e-3


def test_the_degree_is_told_apart():
    """J2 only and J2..J6 from the same state differ by ~680 m within the day: 100 times the tolerance."""
    j2, j6 = _reference("a_leo500_j2"), _reference("b_leo500_j6")
    assert np.array_equal(j2["state0"], j6["state0"])
    ours_j2 = _heyoka(j6, degree=2)  # the J2..J6 case's state with the J2-only model
    gap = np.linalg.norm(ours_j2[:, :3] - j6["states"][:, :3], axis=1).max()
    assert gap > 100.0, gap
    assert np.linalg.norm(ours_j2[:, :3] - j2["states"][:, :3], axis=1).max() < 1.0


# ----------------------------------------------------------------------------- drag


@pytest.mark.parametrize("name", ["c_iss450_j6_drag", "d_sso700_j6_drag", "e_ecc400x2000_j6_drag"])
def test_drag_matches_the_reference_to_1_percent_of_its_displacement(name):
    ref = _reference(name)
    displacement = np.linalg.norm(ref["states"][-1, :3] - ref["nodrag_final_state"][:3])
    assert displacement > 500.0  # the drag is measurable
    free = _heyoka(ref, density="none")  # the gravity part alone agrees to the reference's precision
    assert np.linalg.norm(free[-1, :3] - ref["nodrag_final_state"][:3]) < 0.01
    err = np.linalg.norm(_heyoka(ref)[:, :3] - ref["states"][:, :3], axis=1)
    assert err.max() <= 0.01 * displacement, (err.max(), displacement)  # measured: <= 2 mm, 1e-4 %


def test_exponential_table_is_continuous():
    """Each band's density at the next band's base is the next band's rho0 (a check of the transcription
    of Vallado's Table 8-4): within 0.1 % from 25 km up (the integrator's bands, from 100 km, within
    0.01 %). The sea-level band meets the 25 km one 0.14 % low: so it is printed in Vallado's table
    (1.225 kg/m^3, H 7.249 km; 3.899e-2 at 25 km), and the integrator does not use it."""
    table = np.array(EXPONENTIAL_TABLE)
    h0, rho0, scale = table.T
    assert np.all(np.diff(h0) > 0) and h0[0] == 0.0 and rho0[0] == 1.225
    ratio = rho0[:-1] * np.exp(-(h0[1:] - h0[:-1]) / scale[:-1]) / rho0[1:]
    assert np.all(np.abs(ratio[1:] - 1.0) < 1e-3), ratio
    assert np.all(np.abs(ratio[h0[:-1] >= 100.0] - 1.0) < 1e-4)
    assert abs(ratio[0] - 1.0) < 2e-3


# ----------------------------------------------------------------------------- solar radiation pressure


@functools.cache
def _tool():
    """``tools/make_propagation_reference.py``, for its Sun, shadow and SRP functions."""
    spec = importlib.util.spec_from_file_location("make_propagation_reference", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _srp_displacement(ref: dict) -> float:
    return float(np.linalg.norm(ref["states"][-1, :3] - ref["nosrp_final_state"][:3]))


@pytest.mark.parametrize("name", SRP_CASES)
def test_srp_references_are_what_they_say(name):
    ref = _reference(name)
    t = ref["t_s"]
    assert t[0] == 0.0 and np.all(np.diff(t)[:-1] == 600.0) and 0.0 < np.diff(t)[-1] <= 600.0
    assert np.array_equal(ref["states"][0], ref["state0"]) and np.array_equal(ref["nosrp_states"][0], ref["state0"])
    assert np.array_equal(ref["nosrp_final_state"], ref["nosrp_states"][-1])
    assert 8036.0 <= ref["epoch_mjd2000"] < 9862.0  # 2022-01-01 .. 2026-12-31
    assert float(ref["rtol"]) <= 1e-13 and np.all(ref["atol"][:3] <= 1e-6)
    assert (str(ref["density_model"]) == "exponential") == (_drag(ref) is not None)
    assert float(ref["srp_pressure_n_m2"]) == 4.56e-6 and float(ref["au_m"]) == AU
    assert float(ref["shadow_radius_m"]) == R_E
    # the reference's own checks (--check): a rtol 3e-14 run; the SRP code with C = 0 against the
    # no-SRP integration (measured 0.007-2.5 mm); nu evaluated in the right-hand side with steps
    # <= 1 s instead of the shadow events, over the first day (measured 0.5-5.3 mm, <= 0.03 % of the
    # SRP displacement at 1 d: a jump inside a step costs first order in the step)
    assert ref["convergence_tight_m"] < 2e-3
    assert ref["check_c0_vs_nosrp_m"] < 5e-3
    day1 = int(np.searchsorted(t, DAY))
    at_1d = np.linalg.norm(ref["states"][day1, :3] - ref["nosrp_states"][day1, :3])
    assert ref["check_nu_in_rhs_1d_m"] < min(0.01, 1e-3 * at_1d), (ref["check_nu_in_rhs_1d_m"], at_1d)
    # SRP is measurable above the 1 m floor of the bound
    assert _srp_displacement(ref) > 5.0
    # the shadow crossings alternate, entries (-1) and exits (+1), from the state at the start
    kinds, times = ref["shadow_event_kind"], ref["shadow_event_t_s"]
    assert kinds.size == times.size == int(ref["shadow_crossings"]) > 0
    assert np.all(np.diff(times) > 0) and np.all(kinds[1:] == -kinds[:-1])
    assert kinds[0] == (1 if bool(ref["in_shadow_at_start"]) else -1)
    # ... and agree with the stored states and Sun: in the cylinder exactly between an entry and the next exit
    tool = _tool()
    assert np.allclose(ref["sun_eme2000_m"], tool.sun_position_eme2000(ref["epoch_mjd2000"] + t / DAY),
                       rtol=1e-15, atol=0.0)
    logged = np.searchsorted(times, t, side="right")  # events up to each stored time
    dark = np.where(logged == 0, bool(ref["in_shadow_at_start"]), kinds[np.maximum(logged - 1, 0)] < 0)
    geometric = np.array([tool.shadow_function(r, s) < 0.0
                          for r, s in zip(ref["states"][:, :3], ref["sun_eme2000_m"], strict=True)])
    assert np.array_equal(dark, geometric)


def test_the_srp_cases_eclipse_as_stated():
    """f (800 km, beta 17.6 deg) enters the shadow on every orbit, ~34 min of each 101; g (20000 km,
    beta -0.5 deg, eclipse season) ~55 min of each 11.9 h orbit; h (500 km) on every orbit."""
    for name, minutes in (("f_sso800_j6_srp", (34.0, 35.0)), ("g_meo20000_j2_srp", (54.5, 56.0)),
                          ("h_leo500_j6_drag_srp", (32.0, 34.0))):
        ref = _reference(name)
        a = float(ref["elements_tod"][0])
        period = 2 * np.pi * np.sqrt(a**3 / float(ref["mu"]))
        kinds, times = ref["shadow_event_kind"], ref["shadow_event_t_s"]
        entries = times[kinds < 0]
        gaps = np.diff(np.concatenate([[0.0], entries, [ref["t_s"][-1]]]))
        assert np.all(gaps < 1.02 * period), (name, gaps.max() / period)  # no orbit without an eclipse
        starts = times[kinds < 0]
        ends = times[kinds > 0]
        ends = ends[ends > starts[0]][: starts.size]
        lengths = (ends - starts[: ends.size]) / 60.0
        assert np.all((lengths > minutes[0]) & (lengths < minutes[1])), (name, lengths)
    assert int(_reference("f_sso800_j6_srp")["shadow_crossings"]) == 86  # 43 eclipses in 3 days


@pytest.mark.parametrize("name", SRP_CASES)
def test_srp_matches_the_reference(name):
    """The propagator with ``srp_coefficient_m2_kg`` = C against the reference: within max(1 m, 1 % of
    the SRP displacement) at every stored time; and without SRP against the reference's no-SRP run
    (so the bound measures the SRP and the shadow, not the rest of the force model)."""
    ref = _reference(name)
    displacement = _srp_displacement(ref)
    bound = max(1.0, 0.01 * displacement)
    free = _heyoka(ref, srp=False)
    free_err = np.linalg.norm(free[:, :3] - ref["nosrp_states"][:, :3], axis=1)
    assert free_err.max() < 0.05, free_err.max()
    ours = _heyoka(ref)
    err = np.linalg.norm(ours[:, :3] - ref["states"][:, :3], axis=1)
    assert err.max() <= bound, (err.max(), bound, int(np.argmax(err)))
    # measured 1.8 mm (f), 0.004 mm (g), 0.09 mm (h): the shadow switched at its boundary by events (a
    # switch inside the steps is off by 0.13 m for f and 0.21 m for h: this catches it)
    assert err.max() < 0.02, err.max()


def test_sun_at_the_2024_march_equinox():
    """The reference's Sun (M&G eq. 3.38, EME2000) at the March equinox 2024-03-20 03:06 UTC (US Naval
    Observatory, Astronomical Applications, "Earth's Seasons and Apsides" 2024): the Sun's apparent
    longitude of date is 0 then, so its direction is the true equinox OF DATE (erfa.pnm80's first
    row, in EME2000), within 0.1 deg (measured 0.070 deg: the formula's fixed perihelion, 0.32 deg per
    century, and aberration). That is not EME2000's x axis: the equinox has precessed 0.337 deg since
    J2000, and the Sun is 0.41 deg from (1, 0, 0). Distance 0.9959 AU (erfa.epv00: 0.99586 AU)."""
    mjd = 8845.0 + (3 * 60 + 6) / 1440.0  # 2024-03-20 03:06 UTC
    sun = np.asarray(_tool().sun_position_eme2000(mjd))
    distance = np.linalg.norm(sun)
    assert abs(distance / AU - 0.996) < 1e-3, distance / AU
    u = sun / distance
    equinox_of_date = erfa.pnm80(2451544.5, mjd + 69.184 / DAY)[0]  # TOD x axis in EME2000
    assert np.degrees(np.arccos(equinox_of_date[0])) == pytest.approx(0.337, abs=0.002)  # precession
    assert np.degrees(np.arccos(u @ equinox_of_date)) < 0.1
    assert 0.30 < np.degrees(np.arccos(u[0])) < 0.50
    assert abs(np.degrees(np.arcsin(u[2]))) < 0.2  # on the equator to the formula's precision


def test_sun_against_erfa_2022_to_2026():
    """Against erfa.epv00 (IAU SOFA's Earth ephemeris, BCRS ~ EME2000 to 0.02"; geocentric Sun = minus
    the heliocentric Earth) every 7.3 days: direction within 0.12 deg (measured <= 0.092 deg: the
    formula's fixed perihelion grows 0.32 deg/century from J2000), distance within 1.5e-4 (8e-5)."""
    mjd = np.arange(8036.0, 9862.0, 7.3)
    ours = _tool().sun_position_eme2000(mjd)
    for m, s in zip(mjd, ours, strict=True):
        heliocentric, _ = erfa.epv00(2451544.5, m + 69.184 / DAY)
        truth = -np.asarray(heliocentric[0]) * AU
        cos = s @ truth / (np.linalg.norm(s) * np.linalg.norm(truth))
        assert np.degrees(np.arccos(min(cos, 1.0))) < 0.12, m
        assert abs(np.linalg.norm(s) / np.linalg.norm(truth) - 1.0) < 1.5e-4, m


def test_srp_acceleration_and_shadow_of_the_reference():
    tool = _tool()
    r_sun = np.array([AU, 0.0, 0.0])
    # at 1 AU: P C, directed away from the Sun
    a = tool.srp_acceleration(np.array([0.0, 7e6, 0.0]), r_sun, 0.1)
    assert np.linalg.norm(a) == pytest.approx(4.56e-7 * AU**2 / (AU**2 + 7e6**2), rel=1e-12)
    assert a[0] < 0 and a[0] / np.linalg.norm(a) == pytest.approx(-1.0, abs=1e-8)
    s = r_sun / AU
    # the cylinder: behind the Earth within R of the axis; nowhere on the day side
    assert tool.shadow_function(np.array([-7e6, 0.99 * R_E, 0.0]), r_sun) < 0
    assert tool.shadow_function(np.array([-7e6, 0.0, 1.01 * R_E]), r_sun) > 0
    assert tool.shadow_function(np.array([7e6, 0.0, 0.0]), r_sun) > 0
    assert tool.shadow_function(np.array([-4e7, 0.0, 0.5 * R_E]), r_sun) < 0  # a cylinder, not a cone
    # continuous across the terminator plane (r.s = 0)
    r = np.array([0.0, 7e6, 0.0])
    eps = 1e-3 * s
    assert tool.shadow_function(r - eps, r_sun) == pytest.approx(tool.shadow_function(r + eps, r_sun), abs=1.0)


# ----------------------------------------------------------------------------- the engine path


def _object(name: str, h_perigee_km: float, h_apogee_km: float, i_deg: float, raan_deg: float, drag: float | None,
            epoch: float) -> SpaceObject:
    a = R_E + (h_perigee_km + h_apogee_km) * 500.0
    e = (h_apogee_km - h_perigee_km) * 1e3 / (2 * a)
    el = KeplerianElements(a, e, np.radians(i_deg), np.radians(raan_deg), 0.3, 1.0)
    return SpaceObject(name, epoch, el, 1.0, SIGMA, ballistic_coefficient_m2_kg=drag)


def test_the_engine_runs_the_numerical_propagator():
    start = 8780.5
    protected = _object("protected", 440.0, 460.0, 51.6, 120.0, 0.022, start)
    others = (_object("debris", 430.0, 480.0, 70.0, 125.0, 0.05, start + 0.2),
              _object("sat b", 445.0, 455.0, 51.6, 121.0, None, start - 0.1))
    sit = Situation(protected, others, start, start + 1.0, model=ModelSettings(propagator="numerical"))
    env = Environment(sit)
    batch = env.evaluate(None)
    assert len(batch) == 1 and np.isfinite(batch[0].total_pc)
    prop = env.propagator
    assert isinstance(prop, NumericalPropagator)
    t = np.linspace(0.0, sit.duration_s, 97)
    assert np.array_equal(env.protected_states(None, t), prop.protected.states(t))
    assert np.array_equal(env.nominal_grid, prop.protected.states(env.t_grid))
    objects = prop.object_states(t)
    assert objects.shape == (2, t.size, 6)
    for k, traj in enumerate(prop.objects):
        assert np.array_equal(objects[k], traj.states(t))
    # each object starts from its own epoch's state
    debris = prop.objects[0]
    assert debris.epoch_s == pytest.approx(0.2 * DAY)
    assert np.allclose(debris.states(np.array([debris.epoch_s]))[0], others[0].state_vector(sit.model.mu),
                       rtol=0.0, atol=1e-6)


def test_an_object_coming_down_is_an_error_naming_it():
    start = 8780.5
    protected = _object("protected", 440.0, 460.0, 51.6, 120.0, 0.022, start)
    others = (_object("sat b", 445.0, 455.0, 51.6, 121.0, None, start),
              _object("falling stage", 150.0, 300.0, 28.5, 10.0, 1.0, start))
    sit = Situation(protected, others, start, start + 1.0, model=ModelSettings(propagator="numerical"))
    with pytest.raises(ScenarioError, match=r"objects\[1\] \(falling stage\) re-enters"):
        Environment(sit)


# ----------------------------------------------------------------------------- maneuvers


#: (case, burn RTN m/s) -> the bound (m) on |reference + two-body deviation - re-integration| up to 24 h
BURNS = {"along 0.1": (0.0, 0.1, 0.0), "along 1": (0.0, 1.0, 0.0), "radial 0.1": (0.1, 0.0, 0.0),
         "normal 0.1": (0.0, 0.0, 0.1)}


@pytest.mark.parametrize("name", ["c_iss450_j6_drag", "b_leo500_j6"])
def test_maneuvers_carry_the_deviation_to_second_order(name):
    """The maneuvered protected trajectory (``NumericalPropagator.propagate``: the numerical reference,
    the deviation to first order by the state transition matrix of the variational equations, and
    two-body dynamics' higher-order terms turned into the reference's local frame) against a full
    re-integration of the burned state (the same integrator from the post-burn state), the burn 6 h
    after the start. Measured position error (m) at 6 h / 12 h / 24 h after the burn, with the
    deviation the burn makes at 24 h:

    =========== ====================== ====================== ============
    burn        c: 450 km, J6 + drag   b: 500 km, J6          deviation
    =========== ====================== ====================== ============
    T 0.1 m/s   0.012 / 0.037 / 0.29   0.008 / 0.014 / 0.12   25.7 km
    T 1 m/s     1.2 / 3.7 / 28.8       0.84 / 1.46 / 12.4     257 km
    R 0.1 m/s   0.000 / 0.002 / 0.006  0.000 / 0.000 / 0.000  0.2-0.4 km
    N 0.1 m/s   0.000 / 0.000 / 0.001  0.000 / 0.000 / 0.000  50-90 m
    =========== ====================== ====================== ============

    The error is of second order in the burn (T 1 m/s is 100 times T 0.1): the perturbations' share
    of the deviation's second-order terms. Before (two-body deviation carried in the local frame, as
    for SGP4): T 0.1 m/s 7.7 / 16.5 / 63.7 m and T 1 m/s 77 / 167 / 618 m for case c.
    Asserted: <= 1 m for 0.1 m/s up to 24 h, <= 3 m for 1 m/s up to 6 h, <= 0.02 % of the
    along-track deviation, and the second-order growth.
    """
    ref = _reference(name)
    start, drag = float(ref["epoch_mjd2000"]), _drag(ref)
    degree, density = int(ref["gravity_degree"]), str(ref["density_model"])
    prop = NumericalPropagator(_situation(ref["state0"], start, start, 1.5, degree, density, drag))
    t0 = 0.25 * DAY
    t = t0 + np.array([6.0, 12.0, 24.0]) * 3600.0
    s0 = prop.protected.states(np.array([t0]))[0]
    unburned = prop.protected.states(t)
    errors = {}
    for label, dv in BURNS.items():
        burned = s0.copy()
        burned[3:] += frames.rtn_to_eci(np.array(dv), s0[:3], s0[3:])
        carried = prop.propagate(burned[None], np.array([t0]), t[None])[0]
        full = NumericalPropagator(_situation(burned, start + 0.25, start, 1.5, degree, density, drag))
        truth = full.protected.states(t)
        err = np.linalg.norm(carried[:, :3] - truth[:, :3], axis=1)
        errors[label] = err
        size = float(np.linalg.norm(dv))
        if size <= 0.1 + 1e-12:
            assert np.all(err <= 1.0), (label, err)
        else:
            assert err[0] <= 3.0, (label, err)
        if label.startswith("along"):
            deviation = np.linalg.norm(truth[:, :3] - unburned[:, :3], axis=1)
            assert np.all(err < 2e-4 * deviation), (label, err / deviation)
    ratio = errors["along 1"] / errors["along 0.1"]
    assert np.all((ratio > 30.0) & (ratio < 300.0)), ratio  # second order: 100


def test_integrating_replaces_the_expansion_by_full_integration_and_optimize_confirms():
    """Within ``integrating()`` a maneuvered state is integrated in full from its burn: the same states
    as a propagator whose protected object starts there (the expansion is 29 m off a day after 1 m/s,
    above); the optimizer's plan is simulated so, and the model's figures are kept beside it."""
    from spacenav.agents import optimize
    from spacenav.generator import generate_situation

    ref = _reference("c_iss450_j6_drag")
    start, drag = float(ref["epoch_mjd2000"]), _drag(ref)
    prop = NumericalPropagator(_situation(ref["state0"], start, start, 1.5, 6, "exponential", drag))
    t0 = 0.25 * DAY
    t = t0 + np.array([6.0, 24.0]) * 3600.0
    s0 = prop.protected.states(np.array([t0]))[0]
    burned = s0.copy()
    burned[3:] += frames.rtn_to_eci(np.array([0.0, 1.0, 0.0]), s0[:3], s0[3:])
    full = NumericalPropagator(_situation(burned, start + 0.25, start, 1.5, 6, "exponential", drag))
    truth = full.protected.states(t)
    expanded = prop.propagate(burned[None], np.array([t0]), t[None])[0]
    with prop.integrating():
        integrated = prop.propagate(np.stack([burned, s0]), np.array([t0, t0]), np.stack([t, t]))
    assert np.abs(integrated[0] - truth).max() < 1e-6  # m and m/s: the same integration
    assert np.array_equal(integrated[1], prop.protected.states(t))  # on the reference: the reference
    assert np.linalg.norm(expanded[-1, :3] - truth[-1, :3]) > 10.0  # what the context is for
    assert prop._integrated is None  # left: the expansion again

    sit = generate_situation(np.random.default_rng(3), 4, propagator="numerical")
    env = Environment(sit)
    result = optimize(env, "auto", seed=0)
    assert result.plan.impulses and result.confirmation is not None
    with env.propagator.integrating():
        again = env.evaluate([result.plan])[0]
    assert result.outcome.total_pc == again.total_pc and result.reward == again.reward
    model = env.evaluate([result.plan])[0]
    assert result.confirmation["model_total_pc"] == model.total_pc
    assert 0.0 <= result.confirmation["largest_miss_change_m"] < 5.0
    assert result.to_json_dict()["confirmation"]["method"].startswith("full numerical integration")


def test_objects_integrated_together_equal_one_by_one():
    """The other objects go through heyoka's batch integrator, several per SIMD step
    (``integrate_together``): the same trajectories as the one-by-one integration (``Trajectory``)
    for objects crossing density bands, in and out of the Earth's shadow with solar pressure, at their
    own epochs before and after the start, more of them than the batch has lanes, and one that
    re-enters in the margin after the interval (its trajectory ends there): to 10 micrometres
    (measured 0.3-2 um). (Before the band hysteresis, BAND_HYSTERESIS_M, an orbit grazing a band's
    base made the two event searches disagree by up to 259 m, 3 % of the drag displacement.)"""
    from spacenav.propagation.numerical import Trajectory

    start = 8780.5
    protected = _object("protected", 440.0, 460.0, 51.6, 120.0, 0.022, start)
    others = [_object("band crosser", 445.0, 505.0, 53.0, 10.0, 0.05, start + 0.2),
              dataclasses.replace(_object("sunlit", 690.0, 710.0, 98.2, 200.0, 0.01, start - 0.3),
                                  srp_coefficient_m2_kg=0.1),
              _object("falling stage", 150.0, 300.0, 28.5, 10.0, 0.3, start),
              _object("no drag", 800.0, 1200.0, 70.0, 50.0, None, start + 0.05)]
    others += [_object(f"debris {k}", 400.0 + 20 * k, 600.0, 40.0 + 10 * k, 30.0 * k, 0.02, start + 0.1 * k)
               for k in range(4)]
    sit = Situation(protected, tuple(others), start, start + 0.05, model=ModelSettings(propagator="numerical"))
    prop = NumericalPropagator(sit)
    assert len(others) > integrator(6, "exponential", sit.model.mu, batch=True).batch_size
    falling = prop.objects[2]
    assert sit.duration_s < falling.end_s < sit.duration_s + DAY  # re-entered in the margin

    def alone(trajectory) -> Trajectory:
        pars = trajectory._pars
        altitude = float(geodetic_altitude_m(pars[_P_M].reshape(3, 3) @ trajectory._state0[:3]))
        return Trajectory(trajectory._ta, pars, trajectory._state0, trajectory.epoch_s, -DAY, sit.duration_s + DAY,
                          trajectory.label, start, altitude, (0.0, sit.duration_s))

    for together in prop.objects:
        one = alone(together)
        assert together.start_s == one.start_s and together.end_s == pytest.approx(one.end_s, abs=1e-6)
        t = np.linspace(one.start_s, min(one.end_s, together.end_s), 400)
        err = np.linalg.norm(together.states(t)[:, :3] - one.states(t)[:, :3], axis=1)
        assert err.max() < 1e-5, (together.label, err.max())


@pytest.mark.parametrize("eccentric", [False, True])
def test_screening_states_stay_within_their_tolerance(eccentric):
    """``screening_states`` leaves out two-body dynamics' higher-order terms where they stay below
    half its tolerance and elsewhere computes them on a lattice of times and interpolates (coarse
    where their orbital-period part is small, NumericalPropagator._lattice): on a week-long generated
    situation (and with an eccentric 400 x 2000 km protected orbit), for burns from 0.01 to 2 m/s in
    any direction, its states stay within the tolerance of ``propagate``'s."""
    from spacenav.generator import generate_situation

    sit = generate_situation(np.random.default_rng(11), 4, propagator="numerical")
    sit = dataclasses.replace(sit, end_mjd2000=sit.start_mjd2000 + 7.0)
    if eccentric:
        sit = dataclasses.replace(sit, protected=_object("eccentric", 400.0, 2000.0, 63.0, 40.0, 0.02,
                                                         sit.start_mjd2000))
    env = Environment(sit)
    prop = env.propagator
    rng = np.random.default_rng(4)
    n = 24
    t0 = rng.uniform(0.0, DAY, n)
    s0 = prop.protected.states(t0)
    grid = np.where(env.t_grid[None] >= t0[:, None], env.t_grid[None], np.nan)
    for size in (0.01, 0.1, 0.5, 2.0):
        burned = s0.copy()
        burned[:, 3:] += size * rng.uniform(-1.0, 1.0, (n, 3))
        exact = prop.propagate(burned, t0, grid)
        for tolerance in (74.0, 5.0):
            fast = prop.screening_states(burned, t0, grid, tolerance)
            error = np.linalg.norm(fast[..., :3] - exact[..., :3], axis=-1)
            assert np.array_equal(np.isnan(error), np.isnan(grid))
            assert np.nanmax(error) <= tolerance, (size, tolerance, np.nanmax(error))
        # the screening's first look: its coarse lattice's states within its stated error of the lattice's own
        rows = prop._expansion_rows(burned, t0, _middle_and_last(grid, t0), 74.0)
        table, index, _ = prop._reference_at(grid, transition=True)
        own, coarse = (np.empty((*grid.shape, 6)) for _ in range(2))
        for lattice, out in ((rows.lattice, own), (rows.coarse, coarse)):
            expansion.expanded_states(table, np.ascontiguousarray(index), np.ascontiguousarray(grid), *rows[:5],
                                      prop.mu, expansion.DIFFERENCE_STEP, lattice, out)
        for part, unit in ((slice(0, 3), 0), (slice(3, 6), 1)):
            gap = np.nanmax(np.linalg.norm(coarse[..., part] - own[..., part], axis=-1), axis=1)
            assert np.all(gap <= rows.coarse_error[:, unit] + 1e-9), (size, unit, gap, rows.coarse_error[:, unit])
        if size >= 0.5:
            assert np.any(rows.coarse_error[:, 0] > 0.0)  # the first look has work to do


@functools.lru_cache(maxsize=1)
def _week_environment() -> Environment:
    """A generated situation (seed 3, 8 objects) stretched to a week, numerical (shared, not changed)."""
    from spacenav.generator import generate_situation

    sit = generate_situation(np.random.default_rng(3), 8, propagator="numerical")
    return Environment(dataclasses.replace(sit, end_mjd2000=sit.start_mjd2000 + 7.0))


def test_screening_first_look_keeps_every_candidate(monkeypatch):
    """The screening's first look on the coarse lattice (``distance_minima._first_look``) drops only
    (object, step) pairs that the screening would prune anyway: over a week, for burns of 0.01-1 m/s,
    the screening kernel's candidates are the same as without it (its errors set to zero): the same
    brackets, and their times and distances within 1 mm."""
    from spacenav.core import distance_minima
    from spacenav.engine import PlanBatch
    env = _week_environment()
    sit, prop = env.situation, env.propagator
    screen = distance_minima.screen_reachable
    found = []

    def recording(*args):
        count = screen(*args)
        found.append((args[-5][:count].copy(), args[-4][:count].copy()))  # out_i, out_f
        return count

    monkeypatch.setattr(distance_minima, "screen_reachable", recording)
    full = prop.screening_expansion

    def without_first_look(*args):
        terms = full(*args)
        return (*terms[:8], np.zeros_like(terms[8]))

    rng = np.random.default_rng(5)
    lo = sit.maneuver_window[0]
    looked = []
    for size in (0.01, 0.1, 0.5, 1.0):
        epochs = np.sort(lo + rng.uniform(0.0, 1.0, (60, 2)), axis=1)
        plans = PlanBatch(epochs, size * rng.uniform(-1.0, 1.0, (60, 2, 3)))
        env.evaluate(plans)
        with_i, with_f = found[-1]
        looked.append(bool(np.any(prop._segments[1].coarse_error > 0.0)))
        with monkeypatch.context() as m:
            m.setattr(prop, "screening_expansion", without_first_look)
            env.evaluate(plans)
        without_i, without_f = found[-1]
        assert with_i.shape[0] > 0
        np.testing.assert_array_equal(with_i, without_i)
        np.testing.assert_allclose(with_f, without_f, rtol=0.0, atol=1e-3)  # (a node's Kepler solution
        # starts from the node before it, which may be another: its rounding moves a state by ~0.1 mm)
    assert looked[-1], looked  # the first look ran for the largest burns


def test_plans_of_several_burns_match_full_integration():
    """A plan's later segments are carried on from its first burn (expansion.chain_segments), not
    expanded afresh from each later burn's whole deviation (its along-track drift since the first
    burn, a large deviation in Cartesian terms): for plans of three burns of 0.01 and 0.1 m/s in the
    first day of a week, the protected states 6.9 days in are within 0.5 and 40 m of the fully
    integrated plans' (0.15 and 15 m measured; 2.2 and 716 m before). Each later segment starts
    exactly where its burn leaves the one before."""
    env = _week_environment()
    sit, prop = env.situation, env.propagator
    rng = np.random.default_rng(7)
    lo = sit.maneuver_window[0]
    t = np.array([1.0, 3.0, 6.9]) * DAY
    for size, bound in ((0.01, 0.5), (0.1, 40.0)):
        tau = (np.sort(lo + rng.uniform(0.0, 1.0, (6, 3)), axis=1) - sit.start_mjd2000) * DAY
        dv = size * rng.uniform(-1.0, 1.0, (6, 3, 3))
        seg_state, seg_t, pre, post = env._segments(tau, dv)
        model = np.stack([prop.segment_states(seg_state, seg_t, np.full(3, p), np.full(3, 3), t) for p in range(6)])
        with prop.integrating():
            flown, flown_t, _, _ = env._segments(tau, dv)
            full = np.stack([prop.propagate(flown[p:p + 1, 3], flown_t[p:p + 1, 3], t[None])[0] for p in range(6)])
        error = np.linalg.norm(model[..., :3] - full[..., :3], axis=-1)
        assert error[:, -1].max() < bound, (size, error.max(axis=0))
        plan = np.zeros(3, dtype=int)
        before = prop.segment_states(seg_state, seg_t, plan, np.arange(3), seg_t[0, 1:])
        after = prop.segment_states(seg_state, seg_t, plan, np.arange(1, 4), seg_t[0, 1:])
        np.testing.assert_allclose(before, pre[0], rtol=0.0, atol=1e-6)
        np.testing.assert_allclose(after, post[0], rtol=0.0, atol=1e-6)


def test_compiled_tca_refinement_matches_the_propagators_states(monkeypatch):
    """The compiled TCA refinement (``spacenav.core.tca.refine_expanded``, Horner's rule and the
    expansion inside the Newton loop) finds the approaches the refinement on
    ``Propagator.segment_states`` finds (burns of 0.01-1 m/s over a week): the same passes, TCAs
    within 1 us and misses within 1 mm; its terms are refused outside the integrated interval."""
    from spacenav.engine import PlanBatch
    env = _week_environment()
    sit, prop = env.situation, env.propagator
    rng = np.random.default_rng(8)
    lo = sit.maneuver_window[0]
    epochs = np.sort(lo + rng.uniform(0.0, 1.0, (120, 2)), axis=1)
    plans = PlanBatch(epochs, rng.choice([0.01, 0.1, 1.0], (120, 1, 1)) * rng.uniform(-1.0, 1.0, (120, 2, 3)))
    compiled = env.evaluate(plans)
    seg_state, seg_t = np.zeros((1, 1, 6)), np.zeros((1, 1))
    assert prop.refinement_terms(seg_state, seg_t, 0.0, sit.duration_s) is not None
    assert prop.refinement_terms(seg_state, seg_t, prop.protected.start_s - 1.0, sit.duration_s) is None
    monkeypatch.setattr(prop, "refinement_terms", lambda *args: None)
    python = env.evaluate(plans)
    assert compiled.approach_plan.size > 100
    for key in ("approach_plan", "approach_object", "approach_kind"):
        np.testing.assert_array_equal(getattr(compiled, key), getattr(python, key))
    np.testing.assert_allclose(compiled.approach_tca_s, python.approach_tca_s, rtol=0.0, atol=1e-6)
    np.testing.assert_allclose(compiled.approach_miss_m, python.approach_miss_m, rtol=0.0, atol=1e-3)


@pytest.mark.parametrize("name", ["a_leo500_j2", "b_leo500_j6", "c_iss450_j6_drag", "d_sso700_j6_drag",
                                  "e_ecc400x2000_j6_drag"])
def test_other_objects_match_the_references_at_their_tolerance(name):
    """The other objects are integrated together (the batch integrator) at ``OBJECT_TOLERANCE``, not
    the protected object's machine epsilon: the references' bounds hold for them too (no drag: 1 m
    after a day; drag: 1 % of its displacement)."""
    ref = _reference(name)
    epoch = float(ref["epoch_mjd2000"])
    elsewhere = ref["state0"] + np.array([0.0, 0.0, 1e4, 0.0, 0.0, 0.0])  # a protected object 10 km away
    sit = _situation(elsewhere, epoch, epoch, float(ref["t_s"][-1]) / DAY, int(ref["gravity_degree"]),
                     str(ref["density_model"]), _drag(ref))
    obj = SpaceObject("object", epoch, CartesianState(tuple(ref["state0"][:3]), tuple(ref["state0"][3:])),
                      ballistic_coefficient_m2_kg=_drag(ref))
    sit = dataclasses.replace(sit, objects=(obj,))
    prop = NumericalPropagator(sit)
    assert prop.objects[0]._ta.tol == OBJECT_TOLERANCE and prop.protected._ta.tol < 1e-15
    err = np.linalg.norm(prop.objects[0].states(ref["t_s"])[:, :3] - ref["states"][:, :3], axis=1)
    if _drag(ref) is None:
        assert err.max() < 1.0, err.max()
    else:
        displacement = np.linalg.norm(ref["states"][-1, :3] - ref["nodrag_final_state"][:3])
        assert err.max() <= 0.01 * displacement, (err.max(), displacement)
