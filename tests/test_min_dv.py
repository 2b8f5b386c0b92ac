"""The min-dv objective (issue 13, item 6): the smallest total dv that brings the total Pc to X
within the deviation limits, measured in non-singular elements.

The plans are checked against an independent minimum (``min_dv_reference``: two-body and
variational equations integrated by scipy, the linear encounter, the Pc = X curve, the
minimum-norm burn; verified by brute force) on the repository's real red CDMs, and re-scored
without linearization.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from spacenav.agents import optimize
from spacenav.batch import batch_inputs, run_batch
from spacenav.constants import MU_EARTH
from spacenav.core.kepler import nonsingular_deviations, orbital_period
from spacenav.engine import Environment
from spacenav.errors import SpaceNavError
from spacenav.io.cdm import read_cdm, situation_from_cdms
from spacenav.io.scenario import read_scenario
from spacenav.model import REWARD_COMPONENTS
from spacenav.reward import INFEASIBLE_PENALTY, min_dv_reward

from .min_dv_reference import Encounter, brute_force_check, disc_pc, minimum_burn, nonlinear_pc
from .pc_reference import reference_pc

ROOT = Path(__file__).resolve().parents[1]
FIVE = ROOT / "examples" / "five_debris.toml"
CDM = ROOT / "tests" / "data" / "cdm"
TERRA = CDM / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"
ION = CDM / "orekit_ION_SCV8_vs_STARLINK_1233.txt"


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "spacenav.cli.main", *args], capture_output=True, text=True,
                          timeout=300)


# ----------------------------------------------------------------------------- the reward

def test_any_plan_meeting_the_limits_beats_any_plan_that_does_not():
    thresholds = {"pc": 1e-4, "fuel": 1.0, "a": 200.0, "e": 0.01, "i": 0.01, "raan": 0.01, "argp": 0.01,
                  "mean_anomaly": None}
    values = {"pc": np.array([1e-4, 1.01e-4, 1e-6, 1e-6, 1e-6]), "fuel": np.array([5.0, 0.01, 0.2, 0.1, 0.1]),
              "a": np.array([0.0, 0.0, 199.0, 201.0, 0.0]), "e": np.zeros(5), "i": np.zeros(5), "raan": np.zeros(5),
              "argp": np.array([3.0, 0.0, 3.0, 0.0, 0.0]),  # argp does not bind: the e vector does
              "mean_anomaly": np.zeros(5), "e_vector": np.array([0.0, 0.0, 0.0, 0.0, 0.02]),
              "arg_latitude": np.full(5, 3.0)}
    scores, total = min_dv_reward(values, thresholds)
    assert total[0] == pytest.approx(-5.0) and total[2] == pytest.approx(-0.2)  # feasible: minus the fuel
    assert max(total[1], total[3], total[4]) < -INFEASIBLE_PENALTY < total[0]  # Pc 1% over, a 1 m over, e vector
    assert np.allclose(sum(scores.values()), total)
    assert scores["pc"][1] == pytest.approx(-INFEASIBLE_PENALTY * math.log10(1.01))
    assert scores["a"][3] == pytest.approx(-INFEASIBLE_PENALTY * (201.0 / 200.0 - 1.0))
    assert "arg_latitude" not in scores  # the mean-anomaly threshold is None: the phase is free
    # no Pc threshold: the default limit 1e-4
    _, total = min_dv_reward({"pc": np.array([2e-4]), "fuel": np.array([0.0])}, {"pc": None})
    assert total[0] < -INFEASIBLE_PENALTY


def test_nonsingular_deviations_of_a_near_circular_orbit():
    reference = np.array([[7e6, 1e-4, 1.0, 0.5, 0.0, 1.0]])
    # e 1e-4 -> 1e-4 with perigee moved by pi: argp changes by pi, the e vector by 2e-4
    moved = np.array([[0.0, 0.0, 0.0, 0.0, np.pi, -np.pi + 0.01]])
    d = nonsingular_deviations(reference, moved)[0]
    assert d[0] == pytest.approx(2e-4, rel=1e-12)
    assert d[1] == pytest.approx(0.01, abs=1e-12)  # argument of latitude: omega + M moved by 0.01 only
    # a circular orbit becoming slightly eccentric: |de vector| = e
    d = nonsingular_deviations(np.array([[7e6, 0.0, 1.0, 0.5, 2.0, 0.0]]), np.array([[0.0, 3e-5, 0, 0, 1.0, 0]]))[0]
    assert d[0] == pytest.approx(3e-5, rel=1e-12)


def test_objective_errors_name_the_field():
    sit = read_scenario(FIVE)
    with pytest.raises(SpaceNavError, match=r"field 'objective'.*known: reward, min-dv"):
        sit.with_objective("cheapest")
    with pytest.raises(SpaceNavError, match="field 'pc_max'"):
        sit.with_objective("min-dv", 1.5)
    res = run("optimize", str(FIVE), "--objective", "min-dv", "--pc-max", "0")
    assert res.returncode != 0 and "--pc-max" in res.stderr and "Traceback" not in res.stderr
    res = run("optimize", str(FIVE), "--objective", "cheap")
    assert res.returncode != 0 and "--objective" in res.stderr and "Traceback" not in res.stderr


# ----------------------------------------------------------------------------- plans

def test_min_dv_plan_meets_the_limit_and_is_cheaper_than_the_reward_plan():
    sit = read_scenario(FIVE)
    reward_plan = optimize(Environment(sit), "auto", seed=0).outcome
    env = Environment(sit.with_objective("min-dv", 1e-5))
    out = optimize(env, "auto", seed=0).outcome
    assert out.total_pc <= 1e-5 < env.evaluate(None)[0].total_pc
    assert out.reward == pytest.approx(-out.fuel_mps) and out.reward_components["feasible"] == 0.0
    assert abs(out.deviations["a"]) <= sit.requirements.thresholds["a"]
    assert set(out.deviations) >= {"e_vector", "arg_latitude"}
    # the paper's reward trades fuel against Pc below its knee; min-dv at the same limit spends less
    env4 = Environment(sit.with_objective("min-dv", 1e-4))
    cheap = optimize(env4, "auto", seed=0).outcome
    assert cheap.total_pc <= 1e-4 and cheap.fuel_mps < reward_plan.fuel_mps


def test_cli_json_and_batch_carry_the_objective(tmp_path):
    res = run("optimize", str(FIVE), "--objective", "min-dv", "--pc-max", "1e-5", "--json")
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["objective"] == "min-dv" and data["pc_max"] == 1e-5
    outcome = data["outcome"]
    assert outcome["total_pc"] <= 1e-5 and outcome["reward"] == pytest.approx(-outcome["fuel_mps"])
    items = batch_inputs([FIVE])
    summary = run_batch(items, "auto", tmp_path, objective="min-dv", pc_max=1e-5)
    again = run_batch(items, "auto", tmp_path)  # another objective: not a resume of the first
    assert summary.done == 1 and again.done == 1 and again.skipped == 0
    lines = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert [(r["objective"], r["pc_max"]) for r in lines] == [("min-dv", 1e-5), ("reward", None)]
    assert lines[0]["outcome"]["total_pc"] <= 1e-5
    assert sorted(p.name for p in (tmp_path / "plans").iterdir()) == sorted(
        [f"{FIVE}".replace("/", "_").strip("_") + s for s in (".auto.json", ".auto.min-dv@1e-05.json")])
    assert run_batch(items, "auto", tmp_path, objective="min-dv", pc_max=1e-5).skipped == 1  # resumed


# ----------------------------------------------------------------------------- against the independent minimum

def _conjunction(path: Path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_cdm(path)


def test_reference_pc_quadrature_agrees_with_the_definition():
    enc = Encounter.from_cdm(_conjunction(TERRA))
    miss, cov = enc.miss_and_cov()
    for m in (miss, miss * 3.0, np.array([0.0, 0.0])):
        assert disc_pc(m[None], cov, enc.hbr_m)[0] == pytest.approx(reference_pc(m, cov, enc.hbr_m), rel=1e-9)
    assert enc.pc() == pytest.approx(0.02117, rel=1e-3)  # the CDM's own COLLISION_PROBABILITY


@pytest.mark.parametrize("path, lead_orbits", [(TERRA, 0.5), (TERRA, None), (ION, 0.5)])
def test_min_dv_plan_is_within_5_percent_of_the_independent_minimum(path, lead_orbits):
    pc_max = 1e-4
    conj = _conjunction(path)
    enc = Encounter.from_cdm(conj)
    a = float(np.linalg.norm(conj.primary.r_eci_m))  # near-circular: the radius for the period
    lead_s = 86400.0 if lead_orbits is None else lead_orbits * float(orbital_period(a, MU_EARTH))
    ref = minimum_burn(enc, pc_max, -lead_s, -1.0, step_s=30.0, n_rays=720)
    assert brute_force_check(enc, ref, pc_max, np.random.default_rng(0), samples=4000, epochs=4) >= 0.999
    assert nonlinear_pc(enc, ref.t_s, ref.dv_eci) == pytest.approx(pc_max, rel=0.02)

    situation = situation_from_cdms([conj], lead_days=lead_s / 86400.0 + 1e-3,
                                    earliest_mjd2000=conj.tca_mjd2000 - lead_s / 86400.0)
    no_limits = {k: None for k in REWARD_COMPONENTS if k not in ("pc", "fuel")}  # the reference has none
    situation = situation.with_requirements(thresholds={**situation.requirements.thresholds, **no_limits})
    situation = situation.with_objective("min-dv", pc_max)
    env = Environment(situation)
    result = optimize(env, "auto", seed=0)
    assert len(result.plan.impulses) == 1 and result.outcome.total_pc <= pc_max
    imp = result.plan.impulses[0]
    dv = imp.dv_norm
    assert dv <= 1.05 * ref.dv_mps, (dv, ref.dv_mps)
    assert dv >= 0.98 * ref.dv_mps  # not below the minimum either (the linearization is that good)
    t_s = (imp.epoch_mjd2000 - conj.tca_mjd2000) * 86400.0
    assert nonlinear_pc(enc, t_s, np.asarray(env.impulses_eci(result.plan)[0])) <= 1.02 * pc_max
