"""spacenav.planning: the library procedures that the command line, the web app and batches only
call (simulate a plan, plan a situation, plan the situation of CDMs)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from spacenav.agents import optimize
from spacenav.engine import Environment
from spacenav.errors import PlanError
from spacenav.io.cdm import read_cdm
from spacenav.io.plans import read_plan
from spacenav.io.scenario import read_scenario
from spacenav.model import Impulse, ManeuverPlan
from spacenav.planning import plan_cdms, plan_situation, simulate

ROOT = Path(__file__).resolve().parents[1]
FIVE = ROOT / "examples" / "five_debris.toml"
TERRA = ROOT / "tests" / "data" / "cdm" / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"


def test_simulate_gives_both_outcomes_and_its_json_is_the_command_lines():
    from typer.testing import CliRunner

    from spacenav.cli.main import app

    env = Environment(read_scenario(FIVE))
    plan = read_plan(ROOT / "examples" / "five_debris_plan.json", env)  # the file the command reads below
    sim = simulate(env, plan)
    assert sim.outcome == env.evaluate(plan)[0] and sim.outcome_without_maneuver == env.evaluate(None)[0]
    assert sim.outcome.total_pc < sim.outcome_without_maneuver.total_pc
    assert simulate(env, ManeuverPlan()).plan is None  # no impulse: no plan
    plan_file = ROOT / "examples" / "five_debris_plan.json"
    printed = CliRunner().invoke(app, ["simulate", str(FIVE), "--plan", str(plan_file), "--json"])
    assert printed.exit_code == 0 and json.loads(printed.stdout) == json.loads(json.dumps(sim.to_json_dict()))


def test_simulate_refuses_an_escape_burn_naming_the_plan():
    env = Environment(read_scenario(FIVE))
    escape = ManeuverPlan((Impulse(6601.0, (0.0, 5000.0, 0.0)),))
    with pytest.raises(PlanError, match=r"mine\.json.*escape orbit"):
        simulate(env, escape, source="mine.json")


def test_simulate_warns_of_a_slow_encounter_for_a_2d_method_only():
    from tests.test_tca_bruteforce import crossing, protected, situation

    prot, s0 = protected()
    slow = crossing("SLOW", s0, 3000.0, offset_rtn=(40.0, 0.0, 0.0), theta=np.radians(0.02))
    sit = situation(prot, [slow], 0.2, 5000.0)
    warned = simulate(Environment(sit)).warnings
    assert warned and all(w.startswith("SLOW at ") and "nc3d" in w for w in warned)
    assert simulate(Environment(sit.with_model(pc_method="nc3d"))).warnings == []


def test_plan_situation_is_the_optimizers_answer_with_nothing_to_rescreen():
    env = Environment(read_scenario(FIVE))
    planned = plan_situation(env, lambda e: optimize(e, "gs", seed=0))
    direct = optimize(env, "gs", seed=0)
    assert planned.rescreened is None and planned.environment is env
    assert planned.result.plan == direct.plan and planned.result.reward == direct.reward
    data = planned.to_json_dict()
    assert data["rescreen"] is None and data["plan"] == direct.to_json_dict()["plan"]


def test_plan_cdms_names_the_ccsds_files_after_the_primary_and_writes_text():
    terra = read_cdm(TERRA)
    planned = plan_cdms([terra], lambda e: optimize(e, "auto", seed=0), earliest_mjd2000=None)
    assert planned.result.verdict.mitigated
    assert planned.ccsds_names == {"object_name": "TERRA", "object_id": "1999-068A"}
    opm = planned.opm_text()
    assert "OBJECT_NAME" in opm and "TERRA" in opm and "MAN_EPOCH_IGNITION" in opm
    assert planned.oem_text().count("\n") > 100
