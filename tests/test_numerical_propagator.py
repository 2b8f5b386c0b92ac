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
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from spacenav.core import frames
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
from spacenav.propagation.atmosphere import EXPONENTIAL_TABLE
from spacenav.propagation.numerical import NumericalPropagator

DATA = Path(__file__).parent / "data" / "propagation"
DAY = 86400.0
R_E = 6378137.0
SIGMA = Uncertainty(sigma_rtn_m=(100.0, 500.0, 100.0))


def _reference(name: str) -> dict:
    with np.load(DATA / f"{name}.npz", allow_pickle=False) as data:
        return {k: data[k] for k in data.files}


def _drag(ref: dict) -> float | None:
    b = float(ref["ballistic_coefficient_m2_kg"])
    return b if np.isfinite(b) else None


def _situation(state: np.ndarray, epoch: float, start: float, days: float, degree: int, density: str,
               drag: float | None) -> Situation:
    obj = SpaceObject("sat", epoch, CartesianState(tuple(state[:3]), tuple(state[3:])),
                      ballistic_coefficient_m2_kg=drag)
    return Situation(obj, (), start, start + days,
                     model=ModelSettings(propagator="numerical", gravity_degree=degree, density_model=density))


def _heyoka(ref: dict, degree: int | None = None, density: str | None = None) -> np.ndarray:
    """The numerical propagator's states at the reference's times (its force model unless given)."""
    epoch = float(ref["epoch_mjd2000"])
    sit = _situation(ref["state0"], epoch, epoch, float(ref["t_s"][-1]) / DAY,
                     int(ref["gravity_degree"]) if degree is None else degree,
                     str(ref["density_model"]) if density is None else density, _drag(ref))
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
    assert err.max() <= 0.01 * displacement, (err.max(), displacement)  # measured: <= 0.11 %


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
