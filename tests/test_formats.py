"""Scenario and plan formats: TOML/JSON round trips, .env import, plan files."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from spacenav.engine import Environment
from spacenav.errors import FormatError, PlanError, SpaceNavError
from spacenav.io.original import loads_action_table, loads_env, read_action_table, read_env
from spacenav.io.plans import dumps_plan, loads_plan, plan_from_json_data, read_plan, write_plan
from spacenav.io.scenario import (
    dumps_json,
    dumps_toml,
    loads_json,
    loads_scenario,
    loads_toml,
    read_scenario,
    write_scenario,
)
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


# ----------------------------------------------------------------------------- text forms of the readers and writers

ENV = ORIGINAL / "examples" / "test.env"


@pytest.mark.parametrize("path", [EXAMPLES / "five_debris.toml", EXAMPLES / "five_debris.json", ENV],
                         ids=lambda p: p.name)
def test_loads_scenario_is_read_scenario_of_the_text(path):
    assert loads_scenario(path.read_text(), str(path)) == read_scenario(path)
    expected = read_scenario(path)
    if path.suffix == ".env":  # named after the source; a native file names itself
        expected = dataclasses.replace(expected, name="renamed")
    assert loads_scenario(path.read_text(), "renamed" + path.suffix.upper()) == expected  # any case of extension
    text, kind = path.read_text(), path.suffix.lstrip(".")
    assert loads_scenario(text, "upload", fmt=kind) == loads_scenario(text, "upload" + path.suffix)


def test_scenario_text_errors_name_the_source():
    with pytest.raises(FormatError, match=r"^mine\.toml: not valid TOML"):
        loads_toml("a = [", "mine.toml")
    with pytest.raises(FormatError, match=r"^mine\.json: not valid JSON"):
        loads_json("{", "mine.json")
    bad = (EXAMPLES / "five_debris.toml").read_text().replace("e = 0.14889210324889154", "e = 1.2")
    with pytest.raises(SpaceNavError, match=r"^mine\.toml, field 'objects\[0\]\.elements\.e', value 1\.2: "):
        loads_scenario(bad, "mine.toml")
    with pytest.raises(FormatError, match=r"^mine\.yaml, field 'extension', value '\.yaml': unknown scenario ext"):
        loads_scenario("a: 1", "mine.yaml")
    with pytest.raises(FormatError, match=r"field 'extension'"):  # refused before the file is read
        read_scenario("/nonexistent/x.yaml")


def test_loads_env_is_read_env_named_after_the_source():
    text = ENV.read_text()
    assert loads_env(text, str(ENV)) == read_env(ENV)
    assert read_env(ENV).name == "test"
    mine = loads_env(text, "mine.env")
    assert mine.name == "mine" and mine.objects == read_env(ENV).objects and mine.model == read_env(ENV).model


def test_loads_env_errors_name_the_source_and_the_field():
    lines = ENV.read_text().splitlines()
    assert lines[6] == "10"  # the protected object's fuel
    bad = "\n".join([*lines[:6], "ten", *lines[7:]]) + "\n"
    with pytest.raises(FormatError) as err:
        loads_env(bad, "mine.env")
    message = str(err.value)
    assert message.startswith("mine.env, field 'protected (PROTECTED, lines 3-7).protected fuel', value 'ten': ")
    assert "line 7: not a finite number" in message
    with pytest.raises(FormatError, match=r"^mine\.env: file is empty or truncated"):
        loads_env("6600.9, 6601.1\n", "mine.env")


def test_loads_action_table_is_read_action_table_of_the_text(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("# dVx,dVy,dVz,time to request\n0,0,0,0.25\n1,2,3,0.5\n0,0,0,0.1\n-1,0,0,nan\n")
    text_rows, path_rows = loads_action_table(path.read_text(), "t.csv"), read_action_table(path)
    assert [r[0] for r in text_rows] == [r[0] for r in path_rows] == [0.25, 0.85]
    np.testing.assert_array_equal(np.array([r[1] for r in text_rows]), np.array([r[1] for r in path_rows]))
    with pytest.raises(FormatError, match=r"^mine\.csv, field 'time to request', value -1\.0: line 2"):
        loads_action_table("# dVx,dVy,dVz,time to request\n1,0,0,-1\n0,0,0,nan\n", "mine.csv")


@pytest.mark.parametrize("path", [EXAMPLES / "five_debris_plan.json", EXAMPLES / "five_debris_plan.csv",
                                  ORIGINAL / "retimed" / "in-plane_all_obj_act.csv"], ids=lambda p: p.name)
def test_loads_plan_is_read_plan_of_the_text(path):
    env = Environment(read_env(ENV)) if "act" in path.name else None
    assert loads_plan(path.read_text(), str(path), env) == read_plan(path, env)
    assert loads_plan(path.read_text(), "upload", env, fmt=path.suffix[1:]) == read_plan(path, env)


def test_plan_text_errors_name_the_source():
    with pytest.raises(FormatError, match=r"^mine\.csv, field 'header', value 'a,b': line 1: header must be"):
        loads_plan("a,b\n", "mine.csv")
    with pytest.raises(FormatError, match=r"^mine\.json: not valid JSON"):
        loads_plan("[", "mine.json")
    with pytest.raises(PlanError, match=r"^mine\.csv, field 'table': an action table needs the situation"):
        loads_plan("# dVx,dVy,dVz,time to request\n1,0,0,nan\n", "mine.csv")
    with pytest.raises(FormatError, match=r"^mine\.txt, field 'extension', value '\.txt': unknown plan extension"):
        loads_plan("[]", "mine.txt")
    with pytest.raises(FormatError, match=r"^mine, field 'fmt', value 'yaml': unknown plan format"):
        loads_plan("[]", "mine", fmt="yaml")


def test_dumps_plan_is_what_write_plan_writes(tmp_path):
    plan = read_plan(EXAMPLES / "five_debris_plan.json")
    for fmt in ("json", "csv"):
        write_plan(plan, tmp_path / f"p.{fmt}")
        assert dumps_plan(plan, fmt) == (tmp_path / f"p.{fmt}").read_text()
        assert loads_plan(dumps_plan(plan, fmt), f"p.{fmt}") == plan
    assert dumps_plan(plan) == dumps_plan(plan, "json")
    with pytest.raises(FormatError, match=r"field 'fmt', value 'toml'"):
        dumps_plan(plan, "toml")
    with pytest.raises(FormatError, match=r"p\.toml, field 'extension', value '\.toml': can write \.json or \.csv"):
        write_plan(plan, tmp_path / "p.toml")


def test_the_numerical_propagators_settings_round_trip_and_old_files_keep_their_text():
    """ballistic_coefficient_m2_kg, gravity_degree and density_model are read and written; a situation
    that leaves them at their defaults is written as before (its text, and so its web-store key)."""
    from spacenav.io.scenario import dumps_toml, loads_toml

    five = (EXAMPLES / "five_debris.toml").read_text()
    plain = loads_toml(five, "five_debris.toml")
    assert "gravity_degree" not in dumps_toml(plain) and "density_model" not in dumps_toml(plain)
    assert "ballistic_coefficient_m2_kg" not in dumps_toml(plain)
    protected = dataclasses.replace(plain.protected, ballistic_coefficient_m2_kg=0.022, srp_coefficient_m2_kg=0.011)
    tuned = dataclasses.replace(plain.with_model(propagator="numerical", gravity_degree=2, density_model="none"),
                                protected=protected)
    again = loads_toml(dumps_toml(tuned), "tuned.toml")
    assert again == tuned and again.protected.ballistic_coefficient_m2_kg == 0.022
    assert again.protected.srp_coefficient_m2_kg == 0.011
    assert (again.model.propagator, again.model.gravity_degree, again.model.density_model) == ("numerical", 2, "none")
    for old, new, words in (("[model]", "[model]\ngravity_degree = 1", "from 2 (J2 only) to 20"),
                            ("[model]", '[model]\ndensity_model = "msis"', "unknown density model"),
                            ('name = "DEBRIS4"', 'name = "DEBRIS4"\nballistic_coefficient_m2_kg = -1.0',
                             "between 0 and 10")):
        assert old in five
        with pytest.raises(SpaceNavError) as info:
            loads_toml(five.replace(old, new, 1), "bad.toml")
        assert "bad.toml" in str(info.value) and words in str(info.value)
