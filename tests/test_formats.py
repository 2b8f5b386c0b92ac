"""Scenario and plan formats: TOML/JSON round trips, .env import, plan files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from spacenav.engine import Environment
from spacenav.io.original import read_action_table, read_env
from spacenav.io.plans import plan_from_json_data, read_plan, write_plan
from spacenav.io.scenario import dumps_json, dumps_toml, loads_json, loads_toml, read_scenario, write_scenario
from spacenav.model import ManeuverPlan

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
ORIGINAL = Path(__file__).parent / "data" / "original"


@pytest.mark.parametrize("name", ["sun_synchronous_covariance.toml", "five_debris.toml", "five_debris.json"])
def test_toml_json_round_trip_is_lossless(name):
    situation = read_scenario(EXAMPLES / name)
    via_json = loads_json(dumps_json(situation))
    assert via_json == situation
    via_toml = loads_toml(dumps_toml(via_json))
    assert via_toml == situation
    # and the files written are the same text again
    assert dumps_toml(via_toml) == dumps_toml(situation)


def test_examples_toml_and_json_describe_the_same_situation():
    assert read_scenario(EXAMPLES / "five_debris.toml") == read_scenario(EXAMPLES / "five_debris.json")


def test_env_import_gets_the_original_model():
    sit = read_env(ORIGINAL / "examples" / "test.env")
    assert sit.model.pc_method == "chen-bai"
    assert sit.model.screening_distance_m == 2000.0
    assert sit.model.mu == 398600441800000.0
    assert sit.protected.uncertainty.sigma_rtn_m == (50.0, 50.0, 50.0)
    assert all(o.uncertainty.sigma_rtn_m == (300.0, 300.0, 300.0) for o in sit.objects)
    assert sit.requirements.thresholds["fuel"] == 10.0 and sit.requirements.thresholds["a"] == 100.0
    assert sit.requirements.thresholds["mean_anomaly"] is None
    assert sit.requirements.max_dv_per_impulse_mps == 10.0
    assert [o.name for o in sit.objects] == ["DEBRIS0", "DEBRIS1", "DEBRIS2", "DEBRIS3", "DEBRIS4"]
    assert sit.start_mjd2000 == 6600.9 and sit.end_mjd2000 == 6601.1


def test_env_converted_to_toml_simulates_identically(tmp_path):
    sit = read_env(ORIGINAL / "examples" / "test.env")
    write_scenario(sit, tmp_path / "s.toml")
    again = read_scenario(tmp_path / "s.toml")
    a = Environment(sit).evaluate()[0]
    b = Environment(again).evaluate()[0]
    assert a.total_pc == b.total_pc and a.reward == b.reward


def test_eph_env_file(tmp_path):
    """The 'eph' variant (Cartesian states) reads and gives the same orbit as 'osc'."""
    osc = read_env(ORIGINAL / "examples" / "test.env")
    lines = [f"{osc.start_mjd2000}, {osc.end_mjd2000}", "eph"]
    for obj in (osc.protected, *osc.objects):
        sv = obj.state_vector(osc.model.mu)
        lines += [obj.name, repr(obj.epoch_mjd2000), ", ".join(repr(float(x)) for x in sv[:3]),
                  ", ".join(repr(float(x)) for x in sv[3:]),
                  f"{osc.model.mu!r}, 0.1, {obj.radius_m!r}, {obj.radius_m!r}", "10" if obj is osc.protected else "0"]
    path = tmp_path / "eph.env"
    path.write_text("\n".join(lines) + "\n")
    eph = read_env(path)
    a = Environment(osc).evaluate()[0]
    b = Environment(eph).evaluate()[0]
    assert len(a.conjunctions) == len(b.conjunctions) == 5
    assert b.total_pc == pytest.approx(a.total_pc, rel=1e-9)


def test_action_table_uses_documented_semantics(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("# dVx,dVy,dVz,time to request\n0,0,0,0.25\n1,2,3,0.5\n0,0,0,0.1\n-1,0,0,nan\n")
    rows = read_action_table(path)
    assert [r[0] for r in rows] == [0.25, 0.85]
    np.testing.assert_array_equal(rows[0][1], [1, 2, 3])


def test_plan_json_csv_round_trip(tmp_path):
    plan = read_plan(EXAMPLES / "five_debris_plan.json")
    for ext in ("json", "csv"):
        write_plan(plan, tmp_path / f"p.{ext}")
        assert read_plan(tmp_path / f"p.{ext}") == plan
    assert read_plan(EXAMPLES / "five_debris_plan.csv") == plan


def test_eci_plan_is_rotated_with_the_pre_burn_state():
    sit = read_scenario(EXAMPLES / "five_debris.toml")
    env = Environment(sit)
    rtn = read_plan(EXAMPLES / "five_debris_plan.json")
    eci = env.impulses_eci(rtn)[0]
    as_eci = plan_from_json_data([{"epoch_mjd2000": rtn.impulses[0].epoch_mjd2000, "dv_eci_mps": list(eci)}], env)
    np.testing.assert_allclose(as_eci.impulses[0].dv_rtn_mps, rtn.impulses[0].dv_rtn_mps, atol=1e-12)
    # the ECI and RTN forms fly the same orbit
    a, b = env.evaluate([rtn, as_eci])
    assert a.total_pc == pytest.approx(b.total_pc, rel=1e-9)


def test_action_table_plan_matches_its_eci_content():
    sit = read_env(ORIGINAL / "examples" / "test.env")
    env = Environment(sit)
    plan = read_plan(ORIGINAL / "retimed" / "in-plane_all_obj_act.csv", env)
    assert len(plan) == 1
    assert plan.impulses[0].epoch_mjd2000 == pytest.approx(6600.9 + 0.06379552055932436, abs=1e-12)
    np.testing.assert_allclose(env.impulses_eci(plan)[0],
                               [-0.05677216005260096, -0.12709807579612298, 0.040259328083647586], atol=1e-12)


def test_optimize_json_output_form_is_accepted():
    data = {"agent": "x", "plan": [{"epoch_mjd2000": 6601.0, "dv_rtn_mps": [0, 0.1, 0]}]}
    plan = plan_from_json_data(data)
    assert plan == ManeuverPlan(plan.impulses) and plan.impulses[0].dv_rtn_mps == (0.0, 0.1, 0.0)


def test_simulate_json_is_serializable():
    sit = read_scenario(EXAMPLES / "five_debris.toml")
    out = Environment(sit).evaluate()[0]
    text = json.dumps(out.to_json_dict())
    assert json.loads(text)["total_pc"] == out.total_pc
