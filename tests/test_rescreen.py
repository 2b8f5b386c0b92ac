"""Re-screening plans against a catalog (spacenav.rescreen, ``--catalog``).

The catalog: a real Starlink element set (NORAD 44714, from the CelesTrak file), a threat planted
on it (``tests/sgp4_synth.plant``: SGP4 itself puts it at a chosen miss distance at the distance
minimum, so TCA and miss are known by construction), 100 random debris, and for the re-screen a
trap planted on the *maneuvered* trajectory of a plan.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from spacenav.agents import optimize
from spacenav.catalog import Catalog, load_catalog, write_omm_csv
from spacenav.catalog_screening import screen, situation_from_screen
from spacenav.cli.main import app
from spacenav.engine import Environment
from spacenav.epochs import iso_to_mjd2000, julian_date_split
from spacenav.errors import ScenarioError
from spacenav.io.cdm import read_cdm, situation_from_cdms
from spacenav.io.plans import plan_from_json_data
from spacenav.io.scenario import write_scenario
from spacenav.model import Impulse, ManeuverPlan
from spacenav.propagation.sgp4 import sgp4_eme2000
from spacenav.rescreen import ManeuveredSatrec, add_catalog_objects, rescreen_plan

from .sgp4_synth import cdm_from_states, plant, random_debris

DATA = Path(__file__).parent / "data"
PROTECTED = 44714
THREAT, TRAP = 90001, 90002


def _catalog(sats, ids, names) -> Catalog:
    return Catalog.from_satrecs(sats, ids, names, source="synthetic.csv")


@pytest.fixture(scope="module")
def world():
    full = load_catalog(DATA / "catalog" / "celestrak_active_omm_2026-07-10.csv")
    index = full.index_of(PROTECTED)
    protected = full.satrecs[index]
    start = float(full.epoch_mjd2000[index])
    rng = np.random.default_rng(1)
    tca = start + 0.5
    threat, residual = plant(protected, *julian_date_split(tca), 150.0, 60.0, rng)
    assert residual < 0.01
    debris = random_debris(100, julian_date_split(start)[0], rng)
    catalog = _catalog([protected, threat, *debris], [PROTECTED, THREAT, *range(90100, 90200)],
                       ["STARLINK-1008", "THREAT A", *[f"DEB {k}" for k in range(100)]])
    situation = situation_from_screen(screen(catalog, 0, start, 1.0, threshold_m=10e3), catalog)
    return {"catalog": catalog, "start": start, "tca": tca, "situation": situation}


def _with_trap(world, env, plan, at_mjd, miss_m, cross_deg=90.0):
    motion = ManeuveredSatrec(world["catalog"].satrecs[0], env, plan)
    trap, residual = plant(motion, *julian_date_split(at_mjd), miss_m, cross_deg, np.random.default_rng(7))
    assert residual < 0.01
    return world["catalog"].concatenate(_catalog([trap], [TRAP], ["TRAP B"]))


def test_maneuvered_trajectory_of_an_sgp4_situation_is_the_engines(world):
    env = Environment(world["situation"])
    plan = ManeuverPlan((Impulse(world["start"] + 0.1, (0.0, 0.5, 0.0)),))
    motion = ManeuveredSatrec(world["catalog"].satrecs[0], env, plan)
    t = np.linspace(0.0, env.duration_s, 9)
    np.testing.assert_allclose(motion.states_eme2000(t), env.protected_states(plan, t), rtol=0, atol=1e-6)


def test_rescreen_finds_the_object_the_maneuver_flies_into(world):
    env = Environment(world["situation"])
    plan = ManeuverPlan((Impulse(world["start"] + 0.1, (0.0, 0.5, 0.0)),))  # ~65 km along-track after 0.5 day
    meet = world["start"] + 0.6
    catalog = _with_trap(world, env, plan, meet, 200.0)
    report = rescreen_plan(env, plan, catalog)
    trap = [a for a in report.approaches if a.norad == TRAP]
    hit = min(trap, key=lambda a: abs(a.tca_mjd2000 - meet))
    assert abs(hit.tca_mjd2000 - meet) * 86400.0 < 1e-3  # the planted TCA
    assert hit.miss_m == pytest.approx(200.0, abs=0.5)  # the planted miss distance
    assert hit.dangerous and hit.created and not hit.in_situation and not hit.modelled and not hit.counted
    assert hit.pc_without_maneuver <= report.pc_threshold
    assert report.uncounted_dangerous and all(a.norad == TRAP for a in report.uncounted_dangerous)
    # the known threat is in the situation, and the re-screen agrees with the engine about it
    outcome = env.evaluate([plan])[0]
    for a in (a for a in report.approaches if a.norad == THREAT):
        conj = min((c for c in outcome.conjunctions if c.object == f"THREAT A ({THREAT})"),
                   key=lambda c: abs(c.tca_mjd2000 - a.tca_mjd2000))
        assert a.in_situation and a.modelled and a.counted
        assert abs(conj.tca_mjd2000 - a.tca_mjd2000) * 86400.0 < 1e-3
        assert conj.miss_distance_m == pytest.approx(a.miss_m, abs=0.01)
    # without the maneuver nothing new is met
    assert not rescreen_plan(env, ManeuverPlan(), catalog).uncounted_dangerous


def test_added_object_in_a_two_body_situation_keeps_the_rescreened_geometry(world):
    """A CDM-like two-body situation (protected placed from SGP4 at the threat's TCA): the trap added
    by add_catalog_objects is met by the engine with the re-screen's miss distance."""
    from spacenav.io.cdm import Encounter, situation_from_encounters

    catalog = world["catalog"]
    tca = (world["tca"] - world["start"]) * 86400.0
    p, a = (sgp4_eme2000([catalog.satrecs[k]], world["start"], np.array([tca]))[0, 0] for k in (0, 1))
    cov = np.diag([1e4, 1e6, 1e4, 0, 0, 0]).astype(float)
    threat = Encounter(f"THREAT A ({THREAT})", world["tca"], p[:3], p[3:], a[:3], a[3:], cov, 10.0, THREAT)
    situation = situation_from_encounters("STARLINK-1008", [threat], lead_days=0.45, primary_norad=PROTECTED)
    env = Environment(situation)
    plan = ManeuverPlan((Impulse(situation.start_mjd2000 + 0.05, (0.0, 0.3, 0.0)),))
    meet = world["tca"] + 0.04  # the situation ends one period after the threat's TCA
    assert meet < situation.end_mjd2000
    trapped = _with_trap(world, env, plan, meet, 300.0)
    report = rescreen_plan(env, plan, trapped)
    hit = min((a for a in report.approaches if a.norad == TRAP), key=lambda a: abs(a.tca_mjd2000 - meet))
    assert hit.miss_m == pytest.approx(300.0, abs=0.5)
    closest = min((x for x in report.approaches if x.norad == TRAP), key=lambda x: x.miss_m)
    assert not closest.modelled
    bigger = add_catalog_objects(env, trapped, [closest])
    assert [o.norad for o in bigger.objects] == [THREAT, TRAP]
    # placed at that approach: the engine meets it there as the re-screen did
    assert [a.counted for a in rescreen_plan(Environment(bigger), plan, trapped).approaches
            if a.norad == TRAP and a.tca_mjd2000 == closest.tca_mjd2000] == [True]
    outcome = Environment(bigger).evaluate([plan])[0]
    conj = min((c for c in outcome.conjunctions if c.object == f"TRAP B ({TRAP})"),
               key=lambda c: abs(c.tca_mjd2000 - closest.tca_mjd2000))
    assert abs(conj.tca_mjd2000 - closest.tca_mjd2000) * 86400.0 < 0.1
    assert conj.miss_distance_m == pytest.approx(closest.miss_m, abs=20.0)  # the deviation model's accuracy


def test_rescreen_needs_the_protected_object_in_a_catalog_of_its_days(world):
    env = Environment(world["situation"])
    others = world["catalog"].subset(range(1, 50))
    with pytest.raises(ScenarioError, match="no object with this NORAD id"):
        rescreen_plan(env, ManeuverPlan(), others)
    old = load_catalog(DATA / "catalog" / "stations.tle")  # 2017 elements, given the protected object's id
    stale = _catalog(old.satrecs[:5], [PROTECTED, *old.norad[1:5]], old.names[:5])
    with pytest.raises(ScenarioError, match="days from the situation start"):
        rescreen_plan(env, ManeuverPlan(), stale)
    from spacenav.io.cdm import Encounter, situation_from_encounters

    cov = np.diag([1e4, 1e6, 1e4, 0, 0, 0]).astype(float)
    state = world["situation"].protected.state_vector(3.986004418e14)
    anonymous = situation_from_encounters("X", [Encounter("Y", world["tca"], state[:3], state[3:], state[:3] + 100.0,
                                                          state[3:] * 0.99, cov, 10.0)])
    assert anonymous.protected.norad is None
    with pytest.raises(ScenarioError, match="has no NORAD id"):
        rescreen_plan(Environment(anonymous), ManeuverPlan(), world["catalog"])


# ----------------------------------------------------------------------------- the command line


def test_optimize_with_catalog_plans_again_until_no_new_danger(world, tmp_path):
    """Round 1 is the plan without the trap (same seed, same situation); the trap sits on its
    trajectory, so round 2 plans with the trap in the situation and avoids both."""
    situation = world["situation"]
    env = Environment(situation)
    first = optimize(env, "ce-out-of-plane-auto", seed=0)
    catalog = _with_trap(world, env, first.plan, world["tca"] + 0.2, 100.0)
    scenario = tmp_path / "situation.toml"
    write_scenario(situation, scenario)
    result = CliRunner().invoke(app, ["optimize", str(scenario), "--catalog", str(write_omm_csv(catalog, tmp_path /
                                      "catalog.csv")), "--seed", "0", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    rescreen = data["rescreen"]
    assert rescreen["rounds"] == 2
    assert rescreen["added_objects"] == [[f"TRAP B ({TRAP})"]]
    assert rescreen["uncounted_dangerous"] == 0
    assert data["outcome"]["total_pc"] <= 1e-4
    trap_pcs = [c["pc"] for c in data["outcome"]["conjunctions"] if c["object"] == f"TRAP B ({TRAP})"]
    assert trap_pcs and max(trap_pcs) <= 1e-4  # the trap is in the final reward, and avoided
    assert all(a["counted"] or not a["dangerous"] for a in rescreen["approaches"])
    assert data["plan"] != [{"epoch_mjd2000": i.epoch_mjd2000, "dv_rtn_mps": list(i.dv_rtn_mps)}
                            for i in first.plan.impulses]


def test_wrong_catalog_is_a_one_line_error_before_any_planning(world, tmp_path):
    scenario = tmp_path / "situation.toml"
    write_scenario(world["situation"], scenario)
    others = write_omm_csv(world["catalog"].subset(range(1, 20)), tmp_path / "others.csv")
    result = CliRunner().invoke(app, ["optimize", str(scenario), "--catalog", str(others)])
    assert result.exit_code == 2
    assert "others.csv" in result.stderr and "44714" in result.stderr and "\n" not in result.stderr.strip()
    assert "Maneuver plan" not in result.stdout


def test_optimize_without_catalog_says_it_did_not_rescreen(world, tmp_path):
    scenario = tmp_path / "situation.toml"
    write_scenario(world["situation"], scenario)
    result = CliRunner().invoke(app, ["optimize", str(scenario), "--agent", "gs"])
    # gs may leave this situation dangerous: exit 3 then, with the verdict that says so
    assert result.exit_code in (0, 3), result.output
    assert ("verdict: mitigated" in result.stdout) == (result.exit_code == 0)
    assert "not re-screened against a catalog" in result.stderr


def _cdm_from_catalog(catalog: Catalog, tca_mjd: float, start: float) -> str:
    """The TERRA CDM with the catalog's protected object and threat at their planted TCA."""
    t = np.array([(tca_mjd - start) * 86400.0])
    states = tuple(sgp4_eme2000([catalog.satrecs[k]], start, t)[0, 0] / 1e3 for k in (0, 1))
    template = (DATA / "cdm" / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm").read_text()
    return cdm_from_states(template, tca_mjd, start, states, (str(PROTECTED), str(THREAT)),
                           ("STARLINK-1008", "THREAT A"), (200.0, 1000.0, 200.0))


def test_cdm_optimize_with_catalog(world, tmp_path):
    cdm_path = tmp_path / "starlink.cdm"
    cdm_path.write_text(_cdm_from_catalog(world["catalog"], world["tca"], world["start"]))
    conj = read_cdm(cdm_path)
    assert conj.primary.norad == PROTECTED and conj.secondary.norad == THREAT
    assert conj.miss_distance_m == pytest.approx(150.0, abs=0.5)
    catalog_path = write_omm_csv(world["catalog"], tmp_path / "catalog.csv")
    result = CliRunner().invoke(app, ["cdm", str(cdm_path), "--optimize", "--catalog", str(catalog_path), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    rescreen = data["rescreen"]
    assert rescreen["protected_norad"] == PROTECTED and rescreen["objects"] == len(world["catalog"])
    threat = [a for a in rescreen["approaches"] if a["norad"] == THREAT]
    assert threat and all(a["in_situation"] for a in threat)
    # near the CDM's TCA the two-body CDM situation (plus the burn) and the SGP4 re-screen (plus the
    # same burn, turned into SGP4's RTN axes) see the same geometry
    own_pass = min(threat, key=lambda a: abs(iso_to_mjd2000(a["tca_utc"]) - conj.tca_mjd2000))
    situation = situation_from_cdms([conj])
    env = Environment(situation)
    plan = plan_from_json_data(data["plan"])
    assert plan.impulses, "the CDM's Pc is above the threshold: a maneuver is planned"
    t = np.array([(iso_to_mjd2000(own_pass["tca_utc"]) - situation.start_mjd2000) * 86400.0])
    distance = np.linalg.norm(env.propagator.object_states_at(np.array([0]), t)[0, :3]
                              - env.protected_states(plan, t)[0, :3])
    assert distance == pytest.approx(own_pass["miss_distance_m"], abs=20.0)
    assert own_pass["miss_distance_m"] > 1000.0  # the burn moved it away (150 m before)


def test_cdm_secondary_counts_only_in_its_own_pass(world, tmp_path):
    """Two-body motion brings a CDM secondary back half an orbit after its TCA at about a kilometre;
    SGP4 (the catalog's dynamics) does not: the secondary counts only within a quarter orbit."""
    from dataclasses import replace

    cdm_path = tmp_path / "starlink.cdm"
    cdm_path.write_text(_cdm_from_catalog(world["catalog"], world["tca"], world["start"]))
    conj = read_cdm(cdm_path)
    situation = situation_from_cdms([conj])
    from spacenav.core import kepler

    state = situation.protected.state_vector(situation.model.mu)
    period = float(kepler.orbital_period(kepler.rv_to_elements(state[None, :3], state[None, 3:],
                                                               situation.model.mu)[0, 0], situation.model.mu))
    lo, hi = situation.objects[0].pass_window_mjd2000
    assert (hi - lo) * 86400.0 == pytest.approx(0.5 * period, rel=1e-6)  # a quarter orbit either side
    windowed = Environment(situation).evaluate(None)[0].conjunctions
    assert [c.tca_mjd2000 for c in windowed] == [pytest.approx(conj.tca_mjd2000, abs=1e-8)]
    free = replace(situation, objects=(replace(situation.objects[0], pass_window_mjd2000=None),))
    invented = [c for c in Environment(free).evaluate(None)[0].conjunctions
                if abs(c.tca_mjd2000 - conj.tca_mjd2000) * 86400.0 > 0.25 * period]
    assert invented and min(c.miss_distance_m for c in invented) < 2000.0
    truth = screen(world["catalog"], 0, situation.start_mjd2000, situation.duration_s / 86400.0,
                   threshold_m=10e3).approaches
    for c in invented:  # SGP4: that pass is far, or not within 10 km at all
        near = [a for a in truth if a.norad == THREAT and abs(a.tca_mjd2000 - c.tca_mjd2000) * 86400.0 < 600.0]
        assert all(a.miss_m > 3 * c.miss_distance_m for a in near)
