"""The "sgp4" propagator plug-in: objects with TLE/OMM mean elements inside the engine.

References: the sgp4 library's own scalar ``Satrec.sgp4`` (for the unmaneuvered trajectory), the
independent catalog screener (:mod:`spacenav.catalog_screening`: its own grid, Bezier bounds and TCA
refinement on SGP4 positions) on the real CelesTrak catalog, and a numerical J2 integration
(scipy DOP853) for the maneuver's effect.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from spacenav.catalog import load_catalog
from spacenav.catalog_screening import screen, situation_from_screen
from spacenav.core import frames, kepler
from spacenav.engine import Environment
from spacenav.epochs import JD_MJD2000, julian_date_split
from spacenav.errors import ScenarioError
from spacenav.io.scenario import dumps_json, dumps_toml, loads_json, loads_toml, read_scenario
from spacenav.model import (
    CartesianState,
    Impulse,
    ManeuverPlan,
    MeanElements,
    ModelSettings,
    Situation,
    SpaceObject,
    Uncertainty,
)
from spacenav.propagation.sgp4 import add_two_body_deviation

DATA = Path(__file__).parent / "data" / "catalog"
CATALOG = DATA / "celestrak_active_omm_2026-07-10.csv"
SIGMA = Uncertainty(sigma_rtn_m=(200.0, 1000.0, 200.0))
MU = 3.986004418e14


@pytest.fixture(scope="module")
def catalog():
    return load_catalog(CATALOG)


@pytest.fixture(scope="module")
def stations():
    return load_catalog(DATA / "stations.tle")


def _tle_lines(norad: int) -> tuple[str, str]:
    lines = (DATA / "stations.tle").read_text().splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith(f"1 {norad:05d}"))
    return lines[k].rstrip(), lines[k + 1].rstrip()


def _station_situation(stations, n_objects=4, days=1.0) -> Situation:
    iss = MeanElements(tle=_tle_lines(25544))
    protected = SpaceObject.from_mean_elements("ISS", iss, 10.0, SIGMA)
    objects = tuple(SpaceObject.from_mean_elements(f"{stations.names[i]} #{i}",
                                                   MeanElements.from_satrec(stations.satrecs[i], stations.norad[i]),
                                                   1.0, SIGMA)
                    for i in range(20, 20 + n_objects))
    return Situation(protected, objects, iss.epoch_mjd2000 + 0.1, iss.epoch_mjd2000 + 0.1 + days,
                     model=ModelSettings(propagator="sgp4"))


# ----------------------------------------------------------------------------- unmaneuvered = SGP4


def test_unmaneuvered_trajectories_are_sgp4_in_eme2000(stations):
    situation = _station_situation(stations)
    env = Environment(situation)
    t = np.linspace(0.0, situation.duration_s, 7)
    sat = situation.protected.state.satrec()
    others = [o.state.satrec() for o in situation.objects]
    ours = env.protected_states(None, t)
    ours_objects = env.propagator.object_states(t)
    for k, tk in enumerate(t):
        mjd = situation.start_mjd2000 + tk / 86400.0
        jd, fr = julian_date_split(mjd)
        jd_tt = jd + fr + frames.TT_MINUS_UTC_S / 86400.0
        for s, state in [(sat, ours[k])] + [(o, ours_objects[j, k]) for j, o in enumerate(others)]:
            err, r, v = s.sgp4(jd, fr)  # the library's scalar path
            assert err == 0
            r_e, v_e = frames.teme_to_eme2000(np.array(r) * 1e3, np.array(v) * 1e3, jd_tt)
            # 1 mm: the two paths split the epoch into jd + fraction differently (~1e-8 s)
            np.testing.assert_allclose(state[:3], r_e, rtol=0, atol=1e-3)
            np.testing.assert_allclose(state[3:], v_e, rtol=0, atol=1e-6)
    # the chosen objects at chosen times are the same states
    at = env.propagator.object_states_at(np.array([2, 0, 2]), t[[1, 3, 5]])
    np.testing.assert_allclose(at, ours_objects[[2, 0, 2], [1, 3, 5]], rtol=0, atol=1e-9)


@pytest.mark.parametrize("norad", [46043, 47400, 44714])
def test_engine_finds_every_approach_of_the_catalog_screen(catalog, norad):
    """An SGP4 situation written from a screen of the real catalog: the engine's own screening
    and TCA refinement find the independent screener's approaches again (46043: 57 approaches,
    the slowest at 308 m/s)."""
    index = catalog.index_of(norad)
    result = screen(catalog, index, float(catalog.epoch_mjd2000[index]), 1.0, threshold_m=10_000.0)
    assert len(result.approaches) >= 5
    situation = situation_from_screen(result, catalog)
    assert situation.model.propagator == "sgp4"
    outcome = Environment(situation).evaluate(None)[0]
    found = [(c.object, c.tca_mjd2000, c.miss_distance_m, c.relative_speed_mps) for c in outcome.conjunctions]
    assert len(found) == len(result.approaches)
    for a in result.approaches:
        name = f"{a.name or 'object'} ({a.norad})"
        _, tca, miss, speed = min((f for f in found if f[0] == name), key=lambda f: abs(f[1] - a.tca_mjd2000))
        assert abs(tca - a.tca_mjd2000) * 86400.0 < 1e-3
        assert miss == pytest.approx(a.miss_m, abs=0.01)
        assert speed == pytest.approx(a.relative_speed_mps, abs=0.01)


# ----------------------------------------------------------------------------- maneuvers


def _j2(t, y):
    j2, re = 1.08262668e-3, 6378137.0
    r = y[:3]
    rn = np.linalg.norm(r)
    zz = 5.0 * r[2] ** 2 / rn**2
    a = -MU * r / rn**3 + 1.5 * j2 * MU * re**2 / rn**5 * np.array([r[0] * (zz - 1), r[1] * (zz - 1), r[2] * (zz - 3)])
    return np.concatenate([y[3:], a])


@pytest.mark.parametrize("inclination_deg", [53.0, 98.0])
def test_two_body_deviation_against_numerical_j2(inclination_deg):
    """The maneuver model (reference + two-body deviation turned into the reference's RTN axes)
    against an independent J2 integration of the maneuvered and unmaneuvered orbits."""
    el = np.array([6928e3 if inclination_deg < 90 else 7078e3, 0.001, np.radians(inclination_deg), 0.3, 0.5, 1.0])
    r, v = kepler.elements_to_rv(el, MU)
    s0 = np.concatenate([r, v])
    t = np.array([3600.0, 6 * 3600.0, 86400.0])

    def fly(state):
        return solve_ivp(_j2, (0.0, t[-1]), state, method="DOP853", t_eval=t, rtol=1e-12, atol=1e-6).y.T

    reference = fly(s0)
    twin = kepler.propagate(s0[None], t[None], MU)[0]
    for dv_rtn, limit_m in (((0.0, 0.1, 0.0), None), ((0.1, 0.0, 0.0), 40.0), ((0.0, 0.0, 0.1), 40.0)):
        s1 = s0.copy()
        s1[3:] += frames.rtn_to_eci(np.array(dv_rtn), r, v)
        truth = fly(s1)
        maneuvered_twin = kepler.propagate(s1[None], t[None], MU)[0]
        ours = add_two_body_deviation(reference, twin, maneuvered_twin)
        err = np.linalg.norm(ours[:, :3] - truth[:, :3], axis=1)
        deviation = np.linalg.norm(truth[:, :3] - reference[:, :3], axis=1)
        if limit_m is None:  # along-track: the deviation grows to ~26 km a day
            assert np.all(err < 0.01 * deviation), (err, deviation)
            plain = reference[-1, :3] + maneuvered_twin[-1, :3] - twin[-1, :3]  # inertial axes, no RTN turn
            assert np.linalg.norm(plain - truth[-1, :3]) > 0.05 * deviation[-1]
        else:
            assert np.all(err < limit_m), err


def test_burn_moves_the_protected_object_only_after_it(stations):
    situation = _station_situation(stations)
    env = Environment(situation)
    burn_s = 0.3 * situation.duration_s
    plan = ManeuverPlan((Impulse(situation.start_mjd2000 + burn_s / 86400.0, (0.0, 0.2, 0.0)),))
    burn_s = (plan.impulses[0].epoch_mjd2000 - situation.start_mjd2000) * 86400.0
    t = np.array([0.0, burn_s - 1.0, burn_s, burn_s + 600.0, situation.duration_s])
    nominal = env.protected_states(None, t)
    moved = env.protected_states(plan, t)
    np.testing.assert_array_equal(moved[:2], nominal[:2])
    dv_eci = env.impulses_eci(plan)[0]
    np.testing.assert_allclose(moved[2, :3], nominal[2, :3], rtol=0, atol=1e-6)
    np.testing.assert_allclose(moved[2, 3:] - nominal[2, 3:], dv_eci, rtol=0, atol=1e-9)
    assert np.linalg.norm(dv_eci) == pytest.approx(0.2)
    # along-track drift after the burn, ~3 dv t
    drift = np.linalg.norm(moved[-1, :3] - nominal[-1, :3])
    assert 0.5 * 3 * 0.2 * (t[-1] - burn_s) < drift < 2 * 3 * 0.2 * (t[-1] - burn_s)
    # and the engine's evaluation of the plan uses the same trajectory (fuel, deviations)
    outcome = env.evaluate([plan])[0]
    assert outcome.fuel_mps == pytest.approx(0.2)
    assert abs(outcome.deviations["a"]) > 100.0


def test_objects_with_states_move_by_two_body_in_an_sgp4_situation(stations):
    base = _station_situation(stations, n_objects=2)
    state = base.protected.state_vector(MU)
    extra = SpaceObject("state object", base.protected.epoch_mjd2000,
                        CartesianState(tuple(state[:3] + 1e3), tuple(state[3:])), 1.0, SIGMA)
    situation = Situation(base.protected, (*base.objects, extra), base.start_mjd2000, base.end_mjd2000,
                          model=base.model)
    env = Environment(situation)
    t = np.linspace(0.0, situation.duration_s, 5)
    dt0 = (situation.start_mjd2000 - extra.epoch_mjd2000) * 86400.0
    expected = kepler.propagate(extra.state.as_array()[None], (t + dt0)[None], MU)[0]
    np.testing.assert_allclose(env.propagator.object_states(t)[2], expected, rtol=0, atol=1e-6)


def test_decayed_object_is_a_clear_error():
    f9 = load_catalog(DATA / "f9_upper_stage_62878_decay_2025-02.txt", duplicates="keep")  # its whole history
    last = int(np.argmax(f9.epoch_mjd2000))
    elements = MeanElements.from_satrec(f9.satrecs[last], int(f9.norad[last]))
    obj = SpaceObject.from_mean_elements("F9 stage", elements, 1.0, SIGMA)
    first = SpaceObject.from_mean_elements("F9 earlier", MeanElements.from_satrec(f9.satrecs[0], 62878), 1.0, SIGMA)
    situation = Situation(first, (obj,), elements.epoch_mjd2000, elements.epoch_mjd2000 + 2.0,
                          model=ModelSettings(propagator="sgp4"))
    with pytest.raises(ScenarioError, match=r"SGP4 cannot propagate objects\[0\] \(F9 stage\) to 20"):
        Environment(situation)


# ----------------------------------------------------------------------------- files


def test_scenario_round_trip_with_tle_and_omm(stations):
    situation = _station_situation(stations)
    assert situation.protected.state.tle is not None and situation.objects[0].state.omm is not None
    for text, load in ((dumps_toml(situation), loads_toml), (dumps_json(situation), loads_json)):
        again = load(text)
        assert again == situation
        np.testing.assert_array_equal(Environment(again).nominal_grid, Environment(situation).nominal_grid)
    assert situation.protected.norad == 25544


def test_bad_mean_elements_in_a_scenario_name_file_and_field(tmp_path, stations):
    text = dumps_toml(_station_situation(stations))
    l1, _ = _tle_lines(25544)
    bad_checksum = l1[:-1] + str((int(l1[-1]) + 1) % 10)
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(l1, bad_checksum))
    with pytest.raises(ScenarioError) as err:
        read_scenario(path)
    assert str(path) in str(err.value) and "protected.tle.checksum" in str(err.value)
    assert "bad checksum" in str(err.value)
    path.write_text(text.replace("ECCENTRICITY = 0.", "ECCENTRICITY = 1.", 1))
    with pytest.raises(ScenarioError) as err:
        read_scenario(path)
    assert str(path) in str(err.value) and "objects[0].omm.ECCENTRICITY" in str(err.value)
    epoch_line = next(line for line in text.splitlines()[text.splitlines().index("[protected]"):]
                      if line.startswith("epoch_mjd2000"))
    path.write_text(text.replace(epoch_line, "epoch_mjd2000 = 6000.0", 1))
    with pytest.raises(ScenarioError, match="must be the epoch of the mean elements") as err:
        read_scenario(path)
    assert "protected.epoch_mjd2000" in str(err.value)


def test_tabulated_teme_rotation_equals_the_exact_one():
    from spacenav.core.frames import TT_MINUS_UTC_S, teme_to_eme2000_matrix
    from spacenav.propagation.sgp4 import TemeRotation

    start, span = 9687.25, 1.5 * 86400.0
    rotation = TemeRotation(start, span)
    t = np.concatenate([np.random.default_rng(3).uniform(-0.5 * 86400.0, span + 0.5 * 86400.0, 2000),
                        [-3.0 * 86400.0, span + 3.0 * 86400.0]])  # two outside the table: exact
    exact = teme_to_eme2000_matrix(JD_MJD2000 + start + (t + TT_MINUS_UTC_S) / 86400.0)
    assert np.abs(rotation(t) - exact).max() < 1e-11  # 0.07 mm at 7,000 km
