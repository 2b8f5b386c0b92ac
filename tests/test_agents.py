"""Maneuver agents: the ask/tell loop, feasibility, determinism and the paper's behaviours."""

from __future__ import annotations

import numpy as np
import pytest

from spacenav.agents import AGENTS, ManeuverSpace, assess_danger, optimize
from spacenav.constants import SECONDS_PER_DAY
from spacenav.engine import Environment
from spacenav.generator import generate_situation

PAPER_NAMES = {"baseline", "gs", "gs-ce", "ce-in-track-half", "ce-in-plane-half", "ce-out-of-plane-half",
               "ce-in-track-auto", "ce-in-plane-auto", "ce-out-of-plane-auto", "cmaes"}


@pytest.fixture(scope="module")
def env():
    return Environment(generate_situation(np.random.default_rng(2), 10))


def test_registry_has_the_papers_agents():
    assert set(AGENTS) == PAPER_NAMES | {"auto", "nn", "nn-auto"}


@pytest.mark.parametrize("name", sorted(PAPER_NAMES | {"auto", "nn", "nn-auto"}))
def test_every_agent_returns_a_feasible_plan_better_than_nothing(env, name):
    nominal = env.evaluate(None)
    result = optimize(env, name, seed=3)
    assert result.outcome.violations == ()
    assert result.reward >= nominal.reward[0]
    assert result.reward == pytest.approx(env.evaluate(result.plan).reward[0], rel=1e-9)
    assert result.plan.impulses, "this situation is dangerous: some maneuver helps"
    assert result.outcome.total_pc < nominal.total_pc[0]
    assert result.evaluations > 1 and result.wall_s > 0


def test_same_seed_same_plan(env):
    for name in ("ce-out-of-plane-auto", "cmaes", "auto"):
        a, b = optimize(env, name, seed=11), optimize(env, name, seed=11)
        assert a.plan == b.plan and a.reward == b.reward
    assert optimize(env, "ce-out-of-plane-auto", seed=12).plan != optimize(env, "ce-out-of-plane-auto", seed=11).plan


def test_every_ask_batch_is_one_evaluate_call(env):
    calls = []
    original = env.evaluate

    def counting(plans=None):
        calls.append(1 if plans is None else len(plans))
        return original(plans)

    env.evaluate = counting
    try:
        progress = []
        result = optimize(env, "ce-in-plane-half", seed=0, progress=lambda i, r, n: progress.append(n))
    finally:
        del env.evaluate
    # one assessment, then per run (two CE runs) one nominal and one call per iteration
    assert len(calls) == 1 + 2 + len(progress)
    assert sum(calls) == result.evaluations + 1


def test_hard_restrictions_are_respected():
    sit = generate_situation(np.random.default_rng(5), 10)
    lo = sit.start_mjd2000 + 0.01
    hi = sit.start_mjd2000 + 0.06
    sit = sit.with_requirements(max_dv_per_impulse_mps=0.05, fuel_budget_mps=0.08, maneuver_window_mjd2000=(lo, hi))
    env = Environment(sit)
    for name in ("ce-out-of-plane-auto", "gs", "cmaes", "auto"):
        result = optimize(env, name, seed=1, maneuvers=2)
        assert result.outcome.violations == ()
        norms = [np.linalg.norm(i.dv_rtn_mps) for i in result.plan.impulses]
        assert all(n <= 0.05 for n in norms) and sum(norms) <= 0.08
        assert all(lo <= i.epoch_mjd2000 <= hi for i in result.plan.impulses)
        assert len(result.plan.impulses) <= 2


def test_no_dangerous_conjunction_means_no_maneuver():
    sit = generate_situation(np.random.default_rng(2), 10)
    sit = sit.with_requirements(thresholds={**sit.requirements.thresholds, "pc": 0.5})
    env = Environment(sit)
    for name in ("ce-in-track-half", "baseline", "gs-ce"):
        result = optimize(env, name, seed=0)
        assert result.plan.impulses == ()
        assert "no dangerous conjunction" in result.message


def test_half_timing_burns_half_an_orbit_before_the_first_danger(env):
    danger = assess_danger(env)
    space = ManeuverSpace(env, "in-track", "half", danger=danger)
    batch = space.decode(np.array([[0.5]]))
    lag_s = (danger.tca_mjd2000[0] - batch.epoch_mjd2000[0, 0]) * SECONDS_PER_DAY
    assert lag_s == pytest.approx(0.5 * space.period_s, rel=1e-9)
    # in-track: the dv is along the velocity (RTN: no normal part, radial part ~ e)
    dv = batch.dv_rtn_mps[0, 0]
    assert abs(dv[2]) < 1e-12 and abs(dv[0]) < 0.01 * abs(dv[1])
    assert np.linalg.norm(dv) == pytest.approx(0.5 * space.dv_scale)


def test_return_impulse_restores_the_orbit(env):
    """One in-track burn and its computed return a whole number of (maneuvered) periods later:
    a, e, i, Omega, omega come back (the original timed it with the unmaneuvered period)."""
    space = ManeuverSpace(env, "in-track", "half", return_impulse=True)
    batch = space.decode(np.array([[0.8]]))
    assert batch.epoch_mjd2000.shape == (1, 2)
    assert batch.epoch_mjd2000[0, 1] > space.danger.tca_mjd2000[-1] or batch.epoch_mjd2000[0, 1] == space.window[1]
    with_return = env.evaluate(batch)
    without = env.evaluate(ManeuverSpace(env, "in-track", "half").decode(np.array([[0.8]])))
    da_with, da_without = abs(with_return.deviations[0, 0]), abs(without.deviations[0, 0])
    assert da_without > 100 * da_with
    assert with_return.fuel_mps[0] == pytest.approx(2 * without.fuel_mps[0], rel=1e-6)


def test_several_maneuvers(env):
    result = optimize(env, "ce-out-of-plane-auto", seed=2, maneuvers=3)
    assert 1 <= len(result.plan.impulses) <= 3
    assert result.outcome.violations == ()


def test_many_small_conjunctions_make_the_largest_dangerous():
    """No single Pc above the threshold but a total above it: the largest contributors are the
    dangerous ones, just enough for the rest to total at most the threshold."""
    from spacenav.generator import generate_situations

    sit = generate_situations(0, 26)[25]
    env = Environment(sit)
    batch = env.evaluate(None)
    threshold = sit.requirements.thresholds["pc"]
    assert batch.approach_pc.max() <= threshold < batch.total_pc[0]
    danger = assess_danger(env)
    tca_s = (danger.tca_mjd2000 - sit.start_mjd2000) * SECONDS_PER_DAY
    chosen = np.any(np.abs(batch.approach_tca_s[:, None] - tca_s[None, :]) < 1e-3, axis=1)
    rest = -np.expm1(np.sum(np.log1p(-batch.approach_pc[~chosen])))
    assert 1 <= chosen.sum() < len(chosen) and rest <= threshold
    smallest_chosen = batch.approach_pc[chosen].min()
    assert np.all(batch.approach_pc[~chosen] <= smallest_chosen)
    # one fewer would not do
    with_back = -np.expm1(np.sum(np.log1p(-batch.approach_pc[~chosen])) + np.log1p(-smallest_chosen))
    assert with_back > threshold
    result = optimize(env, "ce-out-of-plane-auto", seed=1)
    assert result.outcome.total_pc <= threshold


@pytest.mark.parametrize("maneuvers", [1, 2])
def test_agents_beat_the_original_projects_action_tables(maneuvers):
    """The original project's scenario test.env with its settings (Chen-Bai 50/300 m, its thresholds,
    10 m/s per impulse): its three stored action tables (retimed to the epochs it actually burned at,
    tests/data/original/PROVENANCE.md) score -13.12, -16.89, -11.98 in its own printout; our agents
    must do better."""
    from pathlib import Path

    from spacenav.io.plans import read_plan
    from spacenav.io.scenario import read_scenario

    data = Path(__file__).parent / "data" / "original"
    env = Environment(read_scenario(data / "vr" / "examples" / "test.env"))
    tables = [env.evaluate(read_plan(data / "retimed" / f"{kind}_all_obj_act.csv", env)).reward[0]
              for kind in ("in-plane", "in-track", "out-plane")]
    assert max(tables) == pytest.approx(-11.98, abs=0.01)
    for name in ("ce-out-of-plane-auto", "ce-in-plane-auto", "cmaes"):
        result = optimize(env, name, seed=0, maneuvers=maneuvers)
        assert result.reward > max(tables) and result.outcome.violations == ()


def test_baseline_targets_the_largest_contributors_too():
    """Baseline re-plans on the same danger rule: with ten conjunctions just below the threshold
    (total above it) it still burns, and improves the total Pc."""
    from spacenav.generator import generate_situations

    env = Environment(generate_situations(0, 26)[25])
    result = optimize(env, "baseline", seed=0)
    assert result.plan.impulses and result.outcome.total_pc < env.evaluate(None).total_pc[0]


class _QuadraticSpace:
    """A stand-in ManeuverSpace: two normalized variables, a known optimum (no engine)."""

    dim, maneuvers, timing, direction = 2, 1, "half", "in-plane"

    def initial(self):
        return np.zeros(2)

    def bounds(self):
        return np.full(2, -1.0), np.full(2, 1.0)


def _ridge(x):
    """A narrow ridge at 45 degrees (condition number 100), maximum 0 at (0.4, 0.4)."""
    u = (x[:, 0] + x[:, 1] - 0.8) / np.sqrt(2)
    w = (x[:, 0] - x[:, 1]) / np.sqrt(2)
    return -(u**2 + 100.0 * w**2)


def _minimize_ridge(covariance, seed):
    from spacenav.agents import CrossEntropyAgent

    # an elite of 15 % (14 of 96): enough samples for a stable 2x2 covariance estimate
    agent = CrossEntropyAgent(_QuadraticSpace(), np.random.default_rng(seed), covariance=covariance,
                              elite_fraction=0.15)
    while not agent.stop():
        x = agent.ask()
        agent.tell(x, _ridge(x))
    return agent.result


def test_full_covariance_cross_entropy_follows_a_correlated_ridge():
    # the elite's covariance aligns the samples with the ridge, so CE reaches the optimum
    # that a diagonal Gaussian (sigma per axis, as the paper's CE) approaches only slowly
    stalled = 0
    for seed in range(5):
        x_full, reward_full = _minimize_ridge("full", seed)
        np.testing.assert_allclose(x_full, [0.4, 0.4], atol=2e-3)
        x_diagonal, reward_diagonal = _minimize_ridge("diagonal", seed)
        assert reward_full >= reward_diagonal
        stalled += np.max(np.abs(x_diagonal - 0.4)) > 5e-3
    assert stalled >= 3


def test_cross_entropy_is_deterministic_and_checks_its_covariance():
    from spacenav.agents import CrossEntropyAgent

    a, b = _minimize_ridge("full", 5), _minimize_ridge("full", 5)
    np.testing.assert_array_equal(a[0], b[0])
    with pytest.raises(ValueError, match="covariance"):
        CrossEntropyAgent(_QuadraticSpace(), np.random.default_rng(0), covariance="spherical")


# ----------------------------------------------------------------------------- one result type (issue 16)

def test_every_agent_says_why_it_stopped_and_the_result_writes_its_own_json(env):
    """Agent.stop() gives the reason as pycma does ({"iterations": 30}, {"tolfun": ...}); the loop
    adds {"budget": N} when the evaluations ran out; the result carries it into its JSON."""
    import json

    from spacenav.verdict import verdict

    reasons = {name: optimize(env, name, seed=3).stopped for name in ("ce-out-of-plane-auto", "cmaes", "gs", "auto")}
    assert set(reasons["ce-out-of-plane-auto"]) <= {"iterations", "sigma_min"} and reasons["ce-out-of-plane-auto"]
    assert reasons["cmaes"] and set(reasons["cmaes"]) <= {"tolfun", "tolx", "tolfunhist", "tolstagnation",
                                                          "maxiter", "maxfevals", "tolflatfitness", "tolupsigma"}
    assert set(reasons["gs"]) == {"grid_points"} and reasons["gs"]["grid_points"] > 1
    assert reasons["auto"] and not {"budget"} & set(reasons["auto"])
    capped = optimize(env, "ce-out-of-plane-auto", seed=3, budget=150)
    assert capped.stopped == {"budget": 150} and capped.evaluations >= 150

    result = optimize(env, "auto", seed=3)
    data = json.loads(json.dumps(result.to_json_dict(), allow_nan=False))
    assert set(data) == {"agent", "objective", "pc_max", "plan", "outcome", "outcome_without_maneuver", "verdict",
                         "reward", "evaluations", "wall_s", "message", "stopped", "confirmation"}
    assert data["outcome"] == result.outcome.to_json_dict()
    assert data["outcome_without_maneuver"] == env.evaluate(None)[0].to_json_dict()
    assert data["verdict"] == verdict(env.situation, result.outcome, result.plan).to_json_dict()
    assert data["pc_max"] == env.situation.danger_pc and data["objective"] == "reward"
    assert [i["dv_rtn_mps"] for i in data["plan"]] == [list(i.dv_rtn_mps) for i in result.plan.impulses]
