"""Covariances given at the objects' epochs, carried to each TCA, and the burns' execution error.

References: Alfano (2009, AAS 09-233) test cases, which give both objects' 6x6 covariances at an
epoch and at the TCA days later (``tests/data/pc/alfano2009_epoch_tca.json``, converted from
nasa/CARA_Analysis_Tools' spreadsheets by ``tools/convert_alfano_2009.py``), with the published Pc
of ``tests/data/pc/pc_test_vectors.json``; and a Monte Carlo of executed burns, each propagated
exactly (two-body), for the execution error.
"""

from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from spacenav.collision.covariance import execution_covariance, propagate_covariance
from spacenav.collision.encounter import radial_encounter_basis
from spacenav.constants import MU_EARTH, SECONDS_PER_DAY
from spacenav.core import frames, kepler
from spacenav.engine import Environment
from spacenav.errors import ScenarioError
from spacenav.io.scenario import dumps_toml, loads_scenario
from spacenav.model import (
    CartesianState,
    ExecutionError,
    Impulse,
    ManeuverPlan,
    ModelSettings,
    Requirements,
    Situation,
    SpaceObject,
    Uncertainty,
)

DATA = Path(__file__).parent / "data" / "pc"
START = 8000.0  # MJD2000 of the cases' epoch (Alfano's states are epoch-free)


@cache
def alfano_cases() -> tuple[dict, ...]:
    return tuple(json.loads((DATA / "alfano2009_epoch_tca.json").read_text())["cases"])


@cache
def published() -> dict[str, dict]:
    return {v["name"]: v for v in json.loads((DATA / "pc_test_vectors.json").read_text())}


def symmetric(cov) -> np.ndarray:
    """Alfano's case 6 TCA covariances are asymmetric in their 4th digit ([2][5] vs [5][2]): averaged."""
    cov = np.array(cov)
    return 0.5 * (cov + cov.T)


def alfano_situation(case: dict, given_at: str, *, pc_method: str = "foster", propagator: str = "kepler",
                     **model) -> Situation:
    """Both objects at Alfano's epoch, with his epoch (``given_at="epoch"``) or TCA covariances."""
    objects = []
    for name in ("primary", "secondary"):
        state = case["epoch"][name]
        cov = symmetric(case[given_at][name]["covariance"])
        objects.append(SpaceObject(name, START, CartesianState(state["r_m"], state["v_mps"]), 0.0,
                                   Uncertainty(covariance=cov, frame="ECI", given_at=given_at)))
    end = START + (case["tca_after_epoch_s"] + 3000.0) / SECONDS_PER_DAY
    return Situation(objects[0], (objects[1],), START, end, name=f"Alfano 2009 case {case['case']}",
                     model=ModelSettings(propagator=propagator, pc_method=pc_method,
                                         hard_body_radius_m=case["hard_body_radius_m"], **model))


def per_element_error(got: np.ndarray, want: np.ndarray) -> float:
    """Largest relative error over the elements, each against itself; elements below 1e-6 of the
    geometric mean of their two variances (correlations < 1e-6, rounding noise) against that mean."""
    scale = np.sqrt(np.outer(np.diag(want), np.diag(want)))
    return float(np.max(np.abs(got - want) / np.maximum(np.abs(want), 1e-6 * scale)))


@pytest.mark.parametrize("case", range(1, 13))
def test_two_body_transition_reproduces_alfanos_tca_covariances(case):
    c = alfano_cases()[case - 1]
    env = Environment(alfano_situation(c, "epoch")) if case != 12 else None
    for k, name in enumerate(("primary", "secondary")):
        epoch = c["epoch"][name]
        state = np.r_[epoch["r_m"], epoch["v_mps"]]
        phi = kepler.transition_matrices(state[None], np.array([c["tca_after_epoch_s"]]), MU_EARTH)[0]
        got = propagate_covariance(np.array(epoch["covariance"]), phi)
        want = symmetric(c["tca"][name]["covariance"])
        assert per_element_error(got, want) <= 0.01, (case, name)
        if env is not None:  # the same through the engine's propagator (case 12: one object twice)
            phi_env = env.propagator.epoch_transition(k, np.array([c["tca_after_epoch_s"]]))[0]
            assert np.allclose(phi_env, phi, rtol=0, atol=1e-9 * np.abs(phi).max())


@pytest.mark.parametrize("case", [1, 5, 8, 11])
def test_numerical_variational_equations_reproduce_alfanos_tca_covariances(case):
    """The numerical propagator without perturbations (point mass, no drag) is two-body motion:
    its variational equations are an independent route to the same transition matrix."""
    c = alfano_cases()[case - 1]
    env = Environment(alfano_situation(c, "epoch", propagator="numerical", gravity_degree=0, density_model="none"))
    for k, name in enumerate(("primary", "secondary")):
        phi = env.propagator.epoch_transition(k, np.array([c["tca_after_epoch_s"]]))[0]
        got = propagate_covariance(np.array(c["epoch"][name]["covariance"]), phi)
        assert per_element_error(got, symmetric(c["tca"][name]["covariance"])) <= 0.01, (case, name)


# cases 11 and 12 are co-orbital (the same orbit, 0.08 m/s and 0 m/s apart): no single encounter,
# the engine finds its own minimum (case 11) or refuses one object given twice (case 12)
@pytest.mark.parametrize("case", range(1, 11))
def test_pc_from_epoch_covariances_matches_the_published_2d_pc(case):
    c = alfano_cases()[case - 1]
    want = published()[f"Alfano2009_case{case:02d}_Pc2D"]["expected_pc"]
    results = {}
    for given_at in ("epoch", "tca"):
        batch = Environment(alfano_situation(c, given_at)).evaluate()
        row = int(np.argmin(np.abs(batch.approach_tca_s - c["tca_after_epoch_s"])))
        results[given_at] = batch.approach_pc[row]
    assert results["epoch"] == pytest.approx(want, rel=1e-3)
    # the TCA covariances hold at Alfano's TCA, the carried ones at the engine's (case 4: 3 s later)
    assert results["epoch"] == pytest.approx(results["tca"], rel=5e-4)


@pytest.mark.parametrize("case", [3, 4, 5, 6, 7, 8, 10])
def test_pc_from_epoch_covariances_matches_halls_3d_pc(case):
    """Cases whose published 3D Pc integrates over the whole encounter (cases 1, 2 and 9 are cut
    at Alfano's interval ends, the engine's integration is not)."""
    c = alfano_cases()[case - 1]
    want = published()[f"Alfano2009_case{case:02d}_Pc3D_Hall"]["expected_pc"]
    batch = Environment(alfano_situation(c, "epoch", pc_method="nc3d")).evaluate()
    row = int(np.argmin(np.abs(batch.approach_tca_s - c["tca_after_epoch_s"])))
    assert batch.approach_pc[row] == pytest.approx(want, rel=1e-3)


def test_epoch_covariance_needs_a_state_covariance_and_round_trips():
    with pytest.raises(ScenarioError, match="6x6 state covariance"):
        Uncertainty(sigma_rtn_m=(10.0, 10.0, 10.0), given_at="epoch")
    with pytest.raises(ScenarioError, match="given_at must be one of") as err:
        Uncertainty(sigma_rtn_m=(10.0, 10.0, 10.0), given_at="od")
    assert err.value.field == "given_at"
    sit = alfano_situation(alfano_cases()[0], "epoch")
    sit = Situation(sit.protected, sit.objects, sit.start_mjd2000, sit.end_mjd2000, name=sit.name,
                    requirements=Requirements(execution_error=ExecutionError(5.0, 1.5)), model=sit.model)
    text = dumps_toml(sit)
    assert 'given_at = "epoch"' in text and "magnitude_percent = 5.0" in text
    back = loads_scenario(text, source="case1.toml")
    assert back.protected.uncertainty == sit.protected.uncertainty
    assert back.requirements.execution_error == ExecutionError(5.0, 1.5)
    bad = text.replace("pointing_deg = 1.5", "pointing_deg = 90.0")
    with pytest.raises(ScenarioError) as err:
        loads_scenario(bad, source="case1.toml")
    assert err.value.field == "requirements.execution_error.pointing_deg" and "case1.toml" in str(err.value)


def test_execution_covariance_along_and_across_the_burn():
    dv = np.array([0.0, 0.3, 0.4])  # |dv| = 0.5 m/s
    cov = execution_covariance(dv, 0.02, math.radians(1.0))
    u = dv / 0.5
    assert u @ cov @ u == pytest.approx((0.02 * 0.5) ** 2)
    across = np.array([1.0, 0.0, 0.0])
    assert across @ cov @ across == pytest.approx((0.5 * math.radians(1.0)) ** 2)
    assert np.array_equal(execution_covariance(np.zeros(3), 0.02, 0.1), np.zeros((3, 3)))


# ---------------------------------------------------------------- execution error: Monte Carlo

SIGMA_M = 30.0  # each object's isotropic position sigma at TCA
T_BURN, T_TCA = 1000.0, 4000.0  # s from start
DV_RTN = np.array([0.0, 0.1, 0.0])  # along-track, m/s
EXECUTION = ExecutionError(magnitude_percent=10.0, pointing_deg=5.0)


@cache
def crossing_situation() -> tuple[Situation, np.ndarray, np.ndarray]:
    """A 7,000 km circular protected orbit burning DV_RTN at T_BURN and an object crossing it at 60 deg
    at T_TCA, 25 m radially from where the burn takes the protected object: (situation, the
    protected state at the start, the post-burn state)."""
    r, v = 7.0e6, math.sqrt(MU_EARTH / 7.0e6)
    start_state = kepler.propagate(np.array([[r, 0.0, 0.0, 0.0, v, 0.0]]), np.array([[-T_TCA]]), MU_EARTH)[0, 0]
    pre = kepler.propagate(start_state[None], np.array([[T_BURN]]), MU_EARTH)[0, 0]
    post = pre.copy()
    post[3:] += frames.rtn_to_eci(DV_RTN, pre[:3], pre[3:])
    at_tca = kepler.propagate(post[None], np.array([[T_TCA - T_BURN]]), MU_EARTH)[0, 0]
    rhat = at_tca[:3] / np.linalg.norm(at_tca[:3])
    cross_v = np.linalg.norm(at_tca[3:]) * np.array([0.0, math.cos(math.radians(60)), math.sin(math.radians(60))])
    other = np.r_[at_tca[:3] + 25.0 * rhat, cross_v]
    other0 = kepler.propagate(other[None], np.array([[-T_TCA]]), MU_EARTH)[0, 0]
    unc = Uncertainty(sigma_rtn_m=(SIGMA_M,) * 3)
    protected = SpaceObject("protected", START, CartesianState(start_state[:3], start_state[3:]), 10.0, unc)
    crossing = SpaceObject("crossing", START, CartesianState(other0[:3], other0[3:]), 10.0, unc)
    sit = Situation(protected, (crossing,), START, START + 7000.0 / SECONDS_PER_DAY, name="crossing",
                    requirements=Requirements(execution_error=EXECUTION))
    return sit, start_state, post


def plan() -> ManeuverPlan:
    return ManeuverPlan((Impulse(START + T_BURN / SECONDS_PER_DAY, tuple(DV_RTN)),))


def monte_carlo_pc(n: int, seed: int) -> tuple[float, float, np.ndarray]:
    """Pc of executed burns: each sample's burn with a magnitude error and its direction turned by two
    small rotations, flown by exact two-body propagation to T_TCA, plus both objects' Gaussian errors
    at TCA; a hit is a sample whose miss across the relative velocity is below the hard-body radius.
    Returns (Pc, its standard error, the sampled protected positions at TCA (n, 3))."""
    sit, _, post = crossing_situation()
    rng = np.random.default_rng(seed)
    dv = post[3:] - kepler.propagate(crossing_situation()[1][None], np.array([[T_BURN]]), MU_EARTH)[0, 0, 3:]
    size = np.linalg.norm(dv)
    u = dv / size
    e1 = np.cross(u, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    magnitude = size * (1.0 + EXECUTION.magnitude_sigma * rng.standard_normal(n))
    a1, a2 = (EXECUTION.pointing_sigma_rad * rng.standard_normal(n) for _ in range(2))
    direction = ((np.cos(a1) * np.cos(a2))[:, None] * u + np.sin(a1)[:, None] * e1
                 + (np.cos(a1) * np.sin(a2))[:, None] * e2)
    states = np.repeat(post[None], n, axis=0)
    states[:, 3:] += magnitude[:, None] * direction - dv
    protected = kepler.propagate(states, np.full((n, 1), T_TCA - T_BURN), MU_EARTH)[:, 0]
    other = kepler.propagate(np.r_[sit.objects[0].state.r_m, sit.objects[0].state.v_mps][None],
                             np.array([[T_TCA]]), MU_EARTH)[0, 0]
    rel_r = other[:3] - protected[:, :3] + SIGMA_M * math.sqrt(2.0) * rng.standard_normal((n, 3))
    rel_v = other[3:] - protected[:, 3:]
    w = rel_v / np.linalg.norm(rel_v, axis=1, keepdims=True)
    miss = np.linalg.norm(rel_r - np.sum(rel_r * w, axis=1, keepdims=True) * w, axis=1)
    pc = float(np.mean(miss < 20.0))
    return pc, math.sqrt(pc * (1.0 - pc) / n), protected[:, :3]


def test_execution_error_pc_matches_a_monte_carlo_of_executed_burns():
    sit, _, _ = crossing_situation()
    env = Environment(sit)
    batch = env.evaluate([plan()])
    exact = Environment(Situation(sit.protected, sit.objects, sit.start_mjd2000, sit.end_mjd2000, name=sit.name))
    without = exact.evaluate([plan()])
    assert batch.approach_miss_m.min() == pytest.approx(25.0, abs=0.5)
    pc_mc, se, positions = monte_carlo_pc(400_000, seed=7)
    pc, pc_exact = float(batch.total_pc[0]), float(without.total_pc[0])
    assert abs(pc - pc_mc) <= 4.0 * se, (pc, pc_mc, se)
    assert abs(pc_exact - pc_mc) > 10.0 * se  # the execution error matters here
    # the covariance the burn adds, in the encounter plane at T_TCA: against the samples'
    tca = START + T_TCA / SECONDS_PER_DAY

    def at_tca(planes):
        return min(planes, key=lambda p: abs(p.conjunction.tca_mjd2000 - tca))

    added = at_tca(env.encounter_planes(batch)).covariance_m2 - at_tca(exact.encounter_planes(without)).covariance_m2
    row = int(np.argmin(batch.approach_miss_m))
    p_state, o_state = batch.approach_states[row]
    axes = radial_encounter_basis(o_state[:3] - p_state[:3], o_state[3:] - p_state[3:], p_state[:3])
    sampled = np.cov((positions @ axes.T).T)
    assert np.allclose(added, sampled, rtol=0.05, atol=0.02 * np.abs(sampled).max()), (added, sampled)


def test_the_varying_covariances_travel_with_the_outcomes_and_the_agents_use_them():
    """A PlanBatch (no ManeuverPlan objects) keeps each approach's covariances, chunked or not, and
    the default agent plans with an execution error."""
    from spacenav.agents import optimize
    from spacenav.engine import PlanBatch

    sit, _, _ = crossing_situation()
    env = Environment(sit)
    epochs = np.full((3, 1), START + T_BURN / SECONDS_PER_DAY)
    dv = np.array([[[0.0, 0.1, 0.0]], [[0.0, 0.0, 0.0]], [[0.0, 0.2, 0.0]]])
    batch = env.evaluate(PlanBatch(epochs, dv))
    assert batch.approach_covariances is not None and batch.approach_covariances.shape[1:] == (2, 6, 6)
    one = env.evaluate([plan()])
    rows = batch.approach_plan == 0
    assert np.allclose(batch.approach_covariances[rows], one.approach_covariances)
    assert np.allclose(batch.approach_pc[rows], one.approach_pc)
    # no burn: the fixed covariances; a larger burn: a wider protected covariance at the TCA
    at_tca = [int(np.argmin(np.where(batch.approach_plan == i, np.abs(batch.approach_tca_s - T_TCA), np.inf)))
              for i in range(3)]
    traces = [np.trace(batch.approach_covariances[r, 0, :3, :3]) for r in at_tca]
    assert traces[1] == pytest.approx(3 * SIGMA_M**2) and traces[0] < traces[2]
    result = optimize(env, "auto", seed=1)
    assert result.outcome.total_pc <= 1e-4 and result.plan.impulses


def test_the_command_line_takes_an_execution_error(tmp_path):
    from typer.testing import CliRunner

    from spacenav.cli.main import app
    from spacenav.io.plans import write_plan

    sit, _, _ = crossing_situation()
    exact = Situation(sit.protected, sit.objects, sit.start_mjd2000, sit.end_mjd2000, name=sit.name)
    scenario = tmp_path / "crossing.toml"
    scenario.write_text(dumps_toml(exact))
    write_plan(plan(), tmp_path / "plan.json")
    runner = CliRunner()

    def total_pc(*options):
        result = runner.invoke(app, ["simulate", str(scenario), "--plan", str(tmp_path / "plan.json"), "--json",
                                     *options])
        assert result.exit_code == 0, result.output
        return json.loads(result.output)["outcome"]["total_pc"]

    with_error = total_pc("--execution-error", "10,5")
    assert total_pc() == pytest.approx(Environment(exact).evaluate([plan()])[0].total_pc)
    assert with_error == pytest.approx(Environment(sit).evaluate([plan()])[0].total_pc)
    bad = runner.invoke(app, ["simulate", str(scenario), "--execution-error", "10"])
    assert bad.exit_code != 0 and "--execution-error" in bad.output and "Traceback" not in bad.output
    bad = runner.invoke(app, ["optimize", str(scenario), "--execution-error", "10,90"])
    assert bad.exit_code != 0 and "--execution-error" in bad.output and "45" in bad.output
