"""The default agent ``auto`` (issue 13): its models against the true evaluator, its lockstep
CMA-ES against known optima, monotonicity in the number of impulses, and its plans against the
best-known optima of independent long searches (``benchmarks/data/best_known.json``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from spacenav.agents import DEFAULT_AGENT, optimize
from spacenav.agents.auto import AutoAgent, KnownConjunctions, LinearEncounters, Survey, auto_space
from spacenav.agents.cma_batch import BatchCMA
from spacenav.agents.space import ManeuverSpace, assess_danger
from spacenav.constants import SECONDS_PER_DAY
from spacenav.engine import Environment, PlanBatch
from spacenav.errors import SpaceNavError
from spacenav.generator import generate_situation, generate_situations
from spacenav.io.original import read_env
from spacenav.io.plans import plan_from_json_data

ROOT = Path(__file__).resolve().parents[1]
ORIGINAL = ROOT / "tests" / "data" / "original" / "data" / "environments" / "generated_sample_1_day"
BEST_KNOWN = json.loads((ROOT / "benchmarks" / "data" / "best_known.json").read_text())["cases"]


@pytest.fixture(scope="module")
def env():
    return Environment(generate_situation(np.random.default_rng(2), 10))


def original(k: int) -> Environment:
    return Environment(read_env(ORIGINAL / f"collision_{k}.env"))


def test_auto_is_the_default():
    assert DEFAULT_AGENT == "auto"


def test_known_conjunction_model_is_the_true_reward_on_the_known_passes(env):
    """The model the auto agent searches agrees with Environment.evaluate to 1e-3 relative on
    plans that create no new pass (the only thing it does not see)."""
    space = auto_space(env, 2, assess_danger(env))
    rng = np.random.default_rng(0)
    survey = Survey.build(space, rng)
    x = np.concatenate([rng.uniform(0, 0.5, (200, 2)), rng.normal(0, 0.02, (200, 6))], axis=1)
    plans = space.decode(x)
    model = survey.model.rewards(plans)
    truth = env.evaluate(plans)
    nominal = env.evaluate(None)
    known = {int(o) for o in nominal.approach_object}
    checked = 0
    for p in range(len(plans)):
        rows = truth.approach_plan == p
        if len(set(truth.approach_object[rows].tolist())) > len(known) or rows.sum() != nominal.approach_plan.size:
            continue  # a pass the maneuver created: the model does not see it
        assert model[p] == pytest.approx(truth.reward[p], rel=1e-3, abs=1e-9), p
        checked += 1
    assert checked > 100


def test_the_compiled_two_body_model_is_the_propagator_path(env):
    """KnownConjunctions flies plans in one compiled loop when the protected orbit is two-body;
    its rewards are those of the propagator's own path (to the Kepler solver's tolerance), -inf
    for a burn onto an escape orbit included."""
    space = auto_space(env, 3, assess_danger(env))
    rng = np.random.default_rng(4)
    survey = Survey.build(space, rng, pairs=False)
    lower, upper = space.bounds()
    plans = space.decode(rng.uniform(lower, upper, (300, space.dim)))
    plans.dv_rtn_mps[0, 1] = [0.0, 9000.0, 0.0]  # 9 km/s along track: an escape orbit
    assert env.propagator.protected_two_body
    fast = survey.model.rewards(plans)
    env.propagator.protected_two_body = False
    try:
        generic = survey.model.rewards(plans)
    finally:
        env.propagator.protected_two_body = True
    assert fast[0] == generic[0] == -np.inf
    assert np.all(np.isfinite(fast[1:]))
    np.testing.assert_allclose(fast, generic, rtol=1e-7)


def test_fly_gives_the_environment_s_trajectory(env):
    """spacenav.core.impulsive.fly: positions at chosen times and the final state of impulsive
    plans, against Environment.protected_states (segment by segment with the propagator)."""
    from spacenav.core import impulsive
    from spacenav.model import Impulse, ManeuverPlan

    sit = env.situation
    start = sit.start_mjd2000
    plan = ManeuverPlan((Impulse(start + 0.1, (0.3, -0.2, 0.1)), Impulse(start + 0.1, (0.0, 0.1, 0.0)),
                         Impulse(start + 0.5, (-0.1, 0.4, 0.2))))
    t_pass = np.array([0.0, 0.05, 0.1, 0.3, 0.5, 0.9]) * SECONDS_PER_DAY  # at a burn: the pre-burn state
    tau = np.array([[(i.epoch_mjd2000 - start) * SECONDS_PER_DAY for i in plan.impulses]])
    dv = np.array([[i.dv_rtn_mps for i in plan.impulses]])
    r_pass, final, escape = impulsive.fly(env.propagator.protected_state0, tau, dv, t_pass, env.duration_s,
                                          sit.model.mu)
    before = np.nextafter(t_pass, -np.inf)  # protected_states gives the post-burn state at a burn
    before[0] = 0.0
    truth = env.protected_states(plan, before)
    np.testing.assert_allclose(r_pass[0], truth[:, :3], atol=1e-4)
    # the passes before the first burn may be given (here marked: they are copied, not propagated)
    marked = np.full((t_pass.size, 3), 7.0)
    given, _, _ = impulsive.fly(env.propagator.protected_state0, tau, dv, t_pass, env.duration_s, sit.model.mu, marked)
    np.testing.assert_array_equal(given[0, :3], marked[:3])
    np.testing.assert_allclose(given[0, 3:], r_pass[0, 3:], atol=1e-4, rtol=0)
    np.testing.assert_allclose(final[0], env.protected_states(plan, np.array([env.duration_s]))[0],
                               atol=1e-4, rtol=0)
    assert not escape[0]


def test_valley_burns_sit_where_a_deviation_crosses_zero(env):
    """The reward is V-shaped in burn epoch where an element's deviation crosses zero (argp of a
    near-circular orbit: ~1e-4 rad per second of epoch); valley_burns puts single burns at those
    zeros between the scan's epochs: there the deviation is orders of magnitude below its values
    at both neighbouring epochs, and the burn mostly scores better than at either of them."""
    from spacenav.agents.auto import MAGNITUDES, element_deviations, surrogate_values, valley_burns
    from spacenav.constants import ELEMENT_NAMES

    space = auto_space(env, 1, assess_danger(env))
    lin = Survey.build(space, np.random.default_rng(0), pairs=False).lin
    n_b = lin.t_burn_s.size
    dv = (np.vstack([np.eye(3), -np.eye(3)])[:, None, :] * MAGNITUDES[None, ::4, None]).reshape(-1, 3)
    grid = np.broadcast_to(dv, (n_b, *dv.shape)).copy()
    rows = np.repeat(np.arange(n_b), len(dv))
    flat = grid.reshape(-1, 3)
    dev = element_deviations(env, lin.pre[rows], flat, lin.t_burn_s[rows], lin.pre_elements[rows])
    thresholds = env.situation.requirements.thresholds
    scores, total = env.reward_function(surrogate_values(env, lin, rows, flat, False, dev=dev), thresholds)
    total = np.asarray(total).reshape(n_b, len(dv))
    b, burn, dt, reward = valley_burns(env, lin, grid, dev, scores, total)
    assert b.size > 0
    step = lin.t_burn_s[1] - lin.t_burn_s[0]
    assert np.all(np.abs(dt) <= 0.5 * step + 1e-9)
    argp = ELEMENT_NAMES.index("argp")
    from spacenav.agents.auto import moved_deviations

    at_zero = np.abs(moved_deviations(env, lin, b, burn, dt)[0][:, argp])
    j = np.array([np.nonzero(np.all(dv == x, axis=1))[0][0] for x in burn])
    left = np.where(dt < 0, b - 1, b)  # the scan epochs on either side of the zero
    dev_grid = dev.reshape(n_b, len(dv), 6)
    sides = np.minimum(np.abs(dev_grid[left, j, argp]), np.abs(dev_grid[left + 1, j, argp]))
    crossing = at_zero < 1e-3 * sides  # the argp zeros (other elements' zeros are returned too)
    assert crossing.sum() >= 5
    # most score better than at either epoch (not all: the other elements' scores move with the epoch)
    better = reward[crossing] > np.maximum(total[left, j], total[left + 1, j])[crossing]
    assert better.mean() > 0.5


def test_linear_map_predicts_the_miss_of_a_small_burn(env):
    """G (central differences of the propagator) against the true miss change of a 2 cm/s burn
    at each burn epoch, projected on each encounter plane: within 1 % of the displacement."""
    danger = assess_danger(env)
    first = (danger.tca_mjd2000[0] - env.situation.start_mjd2000) * SECONDS_PER_DAY
    t_burn = np.linspace(0.0, first - 600.0, 5)
    lin = LinearEncounters.build(env, t_burn)
    model = KnownConjunctions(env, lin)
    dv = np.array([0.004, 0.02, -0.01])
    for b, t in enumerate(t_burn):
        batch = PlanBatch(np.array([[env.situation.start_mjd2000 + t / SECONDS_PER_DAY]]), dv[None, None])
        seg_state, seg_t, _, _ = env._segments(np.array([[t]]), dv[None, None])
        for k, tca in enumerate(lin.tca_s):
            if tca <= t:
                continue
            r_p = env.propagator.propagate(seg_state[:, 1], seg_t[:, 1], np.array([[tca]]))[0, 0, :3]
            true_shift = lin.miss0[k] - model.basis[k] @ (model.r_other[k] - r_p)
            linear = lin.gain[b, k] @ dv
            assert np.linalg.norm(linear - true_shift) <= 0.01 * np.linalg.norm(true_shift) + 1e-6, (b, k)
        assert batch.epoch_mjd2000.shape == (1, 1)


def test_the_model_learns_a_pass_a_maneuver_creates():
    """Generated situation 44 of seed 0 (the optimality benchmark's): a 0.22 m/s radial burn 61 min
    in brings an object the unmaneuvered case passes far from within reach (total Pc 3.9e-4); the
    known-conjunction model, blind to it, scores the plan -0.9 against a true -27.9. Learned from
    that one evaluation, the pass is counted: the model's reward matches the true one for the plan
    and for burns 10-20 % larger or smaller (the pass followed from its reference TCA); the same
    evaluation teaches nothing twice."""
    env = Environment(generate_situations(0, 45)[44])
    s0 = env.situation.start_mjd2000
    space = auto_space(env, 1, assess_danger(env))
    model = KnownConjunctions(env, LinearEncounters.build(env, np.arange(0.0, 7200.0, space.period_s / 16)))
    burn = np.array([-0.218, -0.042, -0.003])

    def plan(scale: float) -> PlanBatch:
        return PlanBatch(np.array([[s0 + 0.0423]]), (scale * burn)[None, None])

    outcome = env.evaluate(plan(1.0))
    known = model.tca_s.size
    assert outcome.reward[0] < -20.0 and model.rewards(plan(1.0))[0] > -1.0
    assert model.learn(outcome) == 1 and model.tca_s.size == known + 1
    assert model.learn(outcome) == 0
    assert np.all(np.diff(model.tca_s) >= 0)
    for scale in (1.0, 0.8, 0.9, 1.1, 1.2):
        true = env.evaluate(plan(scale)).reward[0]
        assert model.rewards(plan(scale))[0] == pytest.approx(true, rel=1e-3), scale


@pytest.mark.parametrize("dim", [2, 4, 8])
def test_batch_cma_finds_the_minimum_of_a_rotated_ellipsoid(dim):
    """Hansen's CMA-ES, vectorized over searches: each of 6 searches from its own start reaches the
    optimum of a rotated, ill-conditioned ellipsoid (condition 1e4) to 1e-6 in x."""
    rng = np.random.default_rng(dim)
    rotation, _ = np.linalg.qr(rng.normal(size=(dim, dim)))
    scales = np.logspace(0, 2, dim)
    optimum = rng.uniform(-0.5, 0.5, dim)

    def reward(x):
        z = (x - optimum) @ rotation.T * scales
        return -np.sum(z**2, axis=-1)

    starts = rng.uniform(-1, 1, (6, dim))
    cma = BatchCMA(starts, np.full((6, dim), 0.3), np.full(dim, -2.0), np.full(dim, 2.0), rng, tolx=1e-12,
                   tolfun=0.0, patience=10_000)
    for _ in range(3000):
        if cma.stop():
            break
        cma.tell(reward(cma.clipped(cma.ask())))
    assert np.max(np.abs(cma.best_x - optimum)) < 1e-6


def test_batch_cma_is_deterministic_and_respects_the_box():
    def run(seed):
        rng = np.random.default_rng(seed)
        cma = BatchCMA(np.zeros((3, 2)), np.full((3, 2), 0.5), np.zeros(2), np.ones(2), rng)
        for _ in range(50):
            x = cma.clipped(cma.ask())
            assert np.all((x >= 0) & (x <= 1))
            cma.tell(-np.sum((x - 1.5) ** 2, axis=-1))  # optimum outside the box: its corner
        return cma.best_x

    a, b = run(1), run(1)
    assert np.array_equal(a, b)
    assert np.allclose(a, 1.0, atol=1e-6)


def test_more_impulses_never_give_a_worse_plan(env):
    rewards = [optimize(env, "auto", seed=4, maneuvers=m).reward for m in (1, 2, 3)]
    assert rewards[0] <= rewards[1] <= rewards[2]
    assert rewards[0] > env.evaluate(None).reward[0]


def test_the_return_flag_is_refused_with_a_reason(env):
    with pytest.raises(SpaceNavError, match="--maneuvers 2"):
        optimize(env, "auto", maneuvers=1, return_impulse=True)


def test_auto_scores_risk_below_the_threshold_too():
    """No conjunction is dangerous (each Pc ~1e-5, total 3.5e-5 < 1e-4) but the Pc still costs
    reward (-0.35): the paper's agents answer "no maneuver", auto finds the cheap pair of burns
    a long independent search finds (best known -0.0135 with 2 impulses)."""
    env = original(9)
    assert not assess_danger(env).any
    assert optimize(env, "ce-out-of-plane-auto").plan.impulses == ()
    result = optimize(env, "auto", maneuvers=2)
    best = BEST_KNOWN["original/collision_9"]["2"]["reward"]
    assert result.reward >= best - 0.1 * abs(best)
    assert result.reward > env.evaluate(None).reward[0] + 0.3


@pytest.mark.parametrize(("case", "maneuvers"), [(16, 2), (1, 1), (4, 2), (11, 1)])
def test_auto_reaches_the_best_known_optimum(case, maneuvers):
    """Against the best of long independent searches (IPOP-CMA-ES, 10^5 plans, and every better
    plan any run found): within 1 %. collision_16 with 2 impulses is the issue's example (a
    retrograde phasing burn and its return: the issue's search found -0.0026)."""
    env = original(case)
    entry = BEST_KNOWN[f"original/collision_{case}"][str(maneuvers)]
    best = max(e["reward"] for m, e in BEST_KNOWN[f"original/collision_{case}"].items() if int(m) <= maneuvers)
    stored = env.evaluate(plan_from_json_data(entry["plan"]))[0]
    # the stored optimum is today's engine's (to rounding: the optimum sits where deviations cancel,
    # and the Kepler solver's tolerance on E, 1e-13 of E, moves such a reward by ~1e-10)
    assert stored.reward == pytest.approx(entry["reward"], rel=1e-7, abs=1e-9)
    result = optimize(env, "auto", seed=0, maneuvers=maneuvers)
    assert result.outcome.violations == ()
    assert result.reward >= best - 0.01 * abs(best)


def test_auto_follows_a_valley_of_the_reward_in_burn_epoch():
    """Generated situation 077 of the benchmark (seed 0): the one-impulse optimum is a 0.26 m/s
    radial burn at the one epoch where it leaves argp unchanged (the reward falls by 0.05 per
    10 s of epoch either side). Seed 1 of auto stopped 5.6 % below it before the valley burns and
    searches; now within 1 % of the best known."""
    from spacenav.generator import generate_situations

    env = Environment(generate_situations(0, 78)[77])
    best = BEST_KNOWN["generated-seed0/077"]["1"]["reward"]
    result = optimize(env, "auto", seed=1, maneuvers=1)
    assert result.reward >= best - 0.01 * abs(best)


def test_auto_steers_clear_of_a_pass_its_burn_creates():
    """Generated situation 044 of the benchmark (seed 0), one impulse: early radial burns bring an
    object within reach that the unmaneuvered case passes far from, and the model that guides the
    searches did not see it; seed 1 stopped 19.6 % below the best known (a 0.30 m/s radial burn).
    The model now learns created passes from the true evaluations: within 2.5 %."""
    from spacenav.generator import generate_situations

    env = Environment(generate_situations(0, 45)[44])
    best = BEST_KNOWN["generated-seed0/044"]["1"]["reward"]
    assert optimize(env, "auto", seed=1, maneuvers=1).reward >= best - 0.025 * abs(best)


def test_auto_finds_the_repair_burn_of_its_moved_first_burn():
    """The original's collision_19, two impulses: a 1.6 m/s radial burn at the start and a small
    burn after the conjunctions that puts a and argp back. The searches move the first burn; the
    repair that suits it best lies at another orbital phase, where the search does not go: 4.3 %
    below the best known until the repair is found again for the moved burn; within 2.5 % now."""
    env = original(19)
    best = max(e["reward"] for m, e in BEST_KNOWN["original/collision_19"].items() if int(m) <= 2)
    assert optimize(env, "auto", seed=0, maneuvers=2).reward >= best - 0.025 * abs(best)


def test_an_auto_agent_can_be_run_alone(env):
    space = ManeuverSpace(env, "out-of-plane", "auto", 1)
    agent = AutoAgent(space, np.random.default_rng(0))
    assert agent.ask().shape[1] == space.dim


def test_a_singular_repair_system_does_not_stop_the_search():
    """collision_19, 2 impulses, seed 1: the reweighted least squares of a repair burn met a
    normal matrix singular to working precision (weights 10^12 apart) and raised LinAlgError."""
    env = original(19)
    result = optimize(env, "auto", seed=1, maneuvers=2)
    best = max(e["reward"] for m, e in BEST_KNOWN["original/collision_19"].items() if int(m) <= 2)
    assert result.outcome.violations == ()
    assert result.reward >= best - 0.1 * abs(best)
