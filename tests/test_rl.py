"""The learning agents (issue 19): the Gymnasium environment, the observation, the data set, the
policy network's training and inference, and the nn agent."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import spacenav.rl  # noqa: F401  (registers the environment)
from spacenav.agents import optimize
from spacenav.agents.base import run
from spacenav.agents.space import ManeuverSpace
from spacenav.core import frames, kepler
from spacenav.engine import Environment
from spacenav.errors import SpaceNavError
from spacenav.generator import generate_situations
from spacenav.model import MU_EARTH, Impulse, ManeuverPlan
from spacenav.rl import OBSERVATION_NAMES, OBSERVATION_SIZE, Observer, SpaceNavEnv
from spacenav.rl.agent import NetworkAgent, use_network, with_returns
from spacenav.rl.dataset import HEADS, build_dataset, impulse_targets
from spacenav.rl.observation import cw_position_gain
from spacenav.rl.policy import OUTPUTS_PER_HYPOTHESIS, PolicyNetwork
from spacenav.rl.situations import cdm_like_situation, training_situations
from spacenav.rl.training import TrainingSettings, train_network


@pytest.fixture(scope="module")
def paper_situation():
    return generate_situations(11, 1)[0]


# ---------------------------------------------------------------------- the environment


@pytest.mark.parametrize("kwargs", [{}, {"maneuvers": 2}, {"form": "sequential"},
                                    {"form": "sequential", "maneuvers": 2}])
def test_registered_environment_passes_gymnasiums_checker(kwargs):
    env = gymnasium.make("spacenav/CollisionAvoidance-v0", **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings count as failures
        check_env(env.unwrapped, skip_render_check=True)
    assert env.observation_space.shape == (OBSERVATION_SIZE,)
    assert env.action_space.shape == ((4 * kwargs.get("maneuvers", 1),) if kwargs.get("form") != "sequential"
                                      else (4,))


def test_reset_is_seeded():
    env = SpaceNavEnv()
    a, info_a = env.reset(seed=5)
    b, info_b = env.reset(seed=5)
    c, _ = env.reset(seed=6)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert info_a["total_pc"] == info_b["total_pc"]


def test_one_decision_reward_is_the_plans_reward(paper_situation):
    env = SpaceNavEnv(paper_situation, maneuvers=2)
    env.reset(seed=0)
    action = np.array([-1.0, 0.0, 0.1, -0.2, 0.05, 0.0, 0.0, 0.3], dtype=np.float32)
    _, reward, terminated, truncated, info = env.step(action)
    assert terminated and not truncated
    lo, hi = paper_situation.maneuver_window
    # the documented mapping: epoch -1 the window's start, 0 its middle; dv in units of max_dv (1 m/s here)
    plan = ManeuverPlan((Impulse(lo, (0.1, -0.2, 0.05)), Impulse(0.5 * (lo + hi), (0.0, 0.0, 0.3))))
    assert [i.epoch_mjd2000 for i in info["plan"].impulses] == pytest.approx([lo, 0.5 * (lo + hi)], abs=1e-9)
    assert [i.dv_rtn_mps for i in info["plan"].impulses] == [pytest.approx((0.1, -0.2, 0.05), abs=1e-6),
                                                            pytest.approx((0.0, 0.0, 0.3), abs=1e-6)]
    independent = Environment(paper_situation).evaluate(plan)[0]
    assert reward == pytest.approx(independent.reward, rel=1e-6)  # (the action is float32)


def test_sequential_return_is_the_final_plans_reward(paper_situation):
    env = SpaceNavEnv(paper_situation, form="sequential", maneuvers=2, decisions_per_orbit=4)
    env.reset(seed=1)
    rng = np.random.default_rng(3)
    total, steps = 0.0, 0
    while True:  # a burn at the third and the ninth decision epochs, coasting otherwise
        burn = 1.0 if steps in (2, 8) else -1.0
        _, reward, terminated, truncated, info = env.step(np.array([burn, *rng.uniform(-0.2, 0.2, 3)]))
        total += reward
        steps += 1
        if terminated or truncated:
            break
    plan = info["plan"]
    assert len(plan.impulses) == 2 and steps == 9  # it ends with the last burn allowed
    step_d = env.space.period_s / 4 / 86400.0
    lo = paper_situation.maneuver_window[0]
    assert [i.epoch_mjd2000 for i in plan.impulses] == pytest.approx([lo + 2 * step_d, lo + 8 * step_d], abs=1e-9)
    assert total == pytest.approx(Environment(paper_situation).evaluate(plan)[0].reward, rel=1e-9)


def test_sequential_coasting_returns_the_unmaneuvered_reward(paper_situation):
    env = SpaceNavEnv(paper_situation, form="sequential", decisions_per_orbit=1)
    env.reset(seed=0)
    total, steps = 0.0, 0
    while True:
        _, reward, terminated, _, info = env.step(np.array([-1.0, 0.5, 0.5, 0.5]))
        total, steps = total + reward, steps + 1
        if terminated:
            break
    assert not info["plan"].impulses
    assert steps == len(env.epochs)
    assert total == pytest.approx(Environment(paper_situation).evaluate(None)[0].reward, rel=1e-12)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="form"):
        SpaceNavEnv(form="many")
    with pytest.raises(ValueError, match="maneuvers"):
        SpaceNavEnv(maneuvers=0)


# ---------------------------------------------------------------------- the observation


def test_observation_reads_the_conjunction():
    situation = cdm_like_situation(np.random.default_rng(4))
    env = Environment(situation)
    nominal = env.evaluate(None)
    obs = Observer(env).observe()
    assert obs.shape == (OBSERVATION_SIZE,) and obs.dtype == np.float32 and np.all(np.isfinite(obs))
    value = dict(zip(OBSERVATION_NAMES, obs.astype(float), strict=True))
    first = int(np.argmax(nominal.approach_pc == nominal.approach_pc.max()))
    rows = np.argsort(nominal.approach_tca_s)
    k = int(np.nonzero(rows == first)[0][0]) if len(situation.objects) > 1 else 0
    pc = float(nominal.approach_pc[first])
    assert value[f"c{k}_present"] == 1.0
    assert value[f"c{k}_log10_pc"] == pytest.approx(np.log10(pc) / 10, abs=1e-6)
    miss_km = np.array([value[f"c{k}_miss_{a}_km"] for a in "rtn"])
    assert np.linalg.norm(miss_km) == pytest.approx(nominal.approach_miss_m[first] / 1e3, rel=1e-5)
    period = kepler.orbital_period(kepler.rv_to_elements(env.propagator.protected_state0[None, :3],
                                                         env.propagator.protected_state0[None, 3:], MU_EARTH)[0, 0],
                                   MU_EARTH)
    lead = nominal.approach_tca_s[first] - (situation.maneuver_window[0] - situation.start_mjd2000) * 86400.0
    assert value[f"c{k}_tca_orbits"] == pytest.approx(lead / period / 16.0, rel=1e-5)
    assert value["log10_pc_threshold"] == pytest.approx(-0.4)
    # slots after the conjunctions are empty
    assert all(value[f"c{j}_present"] == 0.0 for j in range(len(situation.objects), 4))


def test_clohessy_wiltshire_gain_matches_two_body_motion():
    """The observation's gains against central differences of the Kepler propagator (an independent
    two-body solution) for a near-circular orbit: the linear CW model within 1 % of the largest term."""
    a = 7.0e6
    r0, v0 = kepler.elements_to_rv(np.array([a, 0.0005, 1.0, 0.3, 0.2, 0.1]), MU_EARTH)
    state0 = np.concatenate([r0, v0])
    period = kepler.orbital_period(a, MU_EARTH)
    for lead in (0.25 * period, 0.5 * period, 1.5 * period):
        reference = kepler.propagate(state0[None], np.array([[lead]]), MU_EARTH)[0, 0]
        q_end = frames.rtn_basis(reference[:3], reference[3:])
        q0 = frames.rtn_basis(r0, v0)
        gain = np.zeros((3, 3))
        for j in range(3):
            step = np.zeros(6)
            step[3:] = q0[j] * 1e-3
            plus = kepler.propagate((state0 + step)[None], np.array([[lead]]), MU_EARTH)[0, 0]
            minus = kepler.propagate((state0 - step)[None], np.array([[lead]]), MU_EARTH)[0, 0]
            gain[:, j] = q_end @ (plus[:3] - minus[:3]) / 2e-3
        cw = cw_position_gain(2 * np.pi / period, np.array(lead))
        assert np.abs(cw - gain).max() < 0.01 * np.abs(gain).max()


# ---------------------------------------------------------------------- situations and data


def test_cdm_like_situations_are_dangerous_and_reproducible():
    a = training_situations(3, 4)
    b = training_situations(3, 4)
    assert [s.name for s in a] == ["paper-3-0", "cdm-like-3-1", "paper-3-2", "cdm-like-3-3"]
    for s, t in zip(a, b, strict=True):
        assert s == t
    for s in a[1::2]:
        env = Environment(s)
        assert float(env.evaluate(None).total_pc[0]) > s.danger_pc
        assert 1 <= len(s.objects) <= 3
        assert s.maneuver_window[1] < min(o.epoch_mjd2000 for o in s.objects)  # every burn before the first TCA


@pytest.fixture(scope="module")
def tiny_data():
    """Four situations planned by auto (the paper's and CDM-like in turn)."""
    return build_dataset(7, 4, workers=1)


def test_data_set_records_autos_plans(tiny_data):
    assert len(tiny_data) == 4
    situation = training_situations(7, 2)[1]
    env = Environment(situation)
    result = optimize(env, "auto", seed=7, maneuvers=2)
    observer = Observer(env, 2)
    targets, present = impulse_targets(result.plan, 2, situation.maneuver_window[0], observer.period_s,
                                       observer.dv_scale)
    assert np.array_equal(tiny_data.present[2][1], present)
    assert np.allclose(tiny_data.targets[2][1], targets)
    assert tiny_data.rewards[2][1] == pytest.approx(result.reward)
    assert np.all(tiny_data.rewards[2] >= tiny_data.rewards[1] - 1e-12)  # more impulses, never worse
    assert np.allclose(tiny_data.observations[1], observer.observe())


def _network_answering(fields: dict[int, np.ndarray], hypotheses: int = 2) -> PolicyNetwork:
    """A network whose every candidate is the given impulse fields (zero weights, the output as bias)."""
    out = np.concatenate([fields[m].ravel() for m in HEADS]).astype(np.float32)
    assert out.size == OUTPUTS_PER_HYPOTHESIS
    return PolicyNetwork([np.zeros((OBSERVATION_SIZE, hypotheses * out.size), np.float32)],
                         [np.tile(out, hypotheses)], np.zeros(OBSERVATION_SIZE, np.float32),
                         np.ones(OBSERVATION_SIZE, np.float32), hypotheses)


def test_candidates_decode_the_targets_encoding(paper_situation):
    """The network's units round-trip: a plan encoded as training targets and decoded as candidates is the plan."""
    env = Environment(paper_situation)
    observer = Observer(env, 2)
    lo = paper_situation.maneuver_window[0]
    plan2 = ManeuverPlan((Impulse(lo + 0.01, (0.02, -0.13, 0.004)), Impulse(lo + 0.4, (-0.02, 0.13, 0.0))))
    plan1 = ManeuverPlan((Impulse(lo + 0.05, (0.0, 0.25, 0.01)),))
    fields = {1: impulse_targets(plan1, 1, lo, observer.period_s, observer.dv_scale)[0],
              2: impulse_targets(plan2, 2, lo, observer.period_s, observer.dv_scale)[0]}
    network = _network_answering(fields)
    space = ManeuverSpace(env, "out-of-plane", "auto", 2)
    batch = network.candidates(observer, observer.observe(), space)
    assert len(batch) == 2 * 2  # two candidates per head
    for k, expected in ((0, plan1), (2, plan2)):
        got = [i for i in batch.plan(k).impulses if any(i.dv_rtn_mps)]
        assert len(got) == len(expected.impulses)
        for g, e in zip(got, expected.impulses, strict=True):
            assert g.epoch_mjd2000 == pytest.approx(e.epoch_mjd2000, abs=1e-7)
            assert g.dv_rtn_mps == pytest.approx(e.dv_rtn_mps, abs=1e-6)


# ---------------------------------------------------------------------- training and the nn agent


TINY = TrainingSettings(hidden=(32,), hypotheses=3, epochs=80, batch=2, learning_rate=3e-3, validation=0.25, seed=3)


@pytest.fixture(scope="module")
def tiny_network(tiny_data):
    return train_network(tiny_data, TINY)


def test_training_is_deterministic_and_learns(tiny_data, tiny_network):
    network, history = tiny_network
    again, _ = train_network(tiny_data, TINY)
    assert all(np.array_equal(a, b) for a, b in zip(network.weights, again.weights, strict=True))
    assert history.train_loss[-1] < 0.5 * history.train_loss[0]
    assert len(history.validation_names) == 1 and len(history.train_names) == 3


def test_numpy_inference_is_the_torch_model(tiny_data, tiny_network):
    torch = pytest.importorskip("torch")  # (a dev dependency: CI has it)
    network, _ = tiny_network
    layers = []
    for k, (w, b) in enumerate(zip(network.weights, network.biases, strict=True)):
        linear = torch.nn.Linear(*w.shape)
        with torch.no_grad():
            linear.weight.copy_(torch.from_numpy(w.T.copy()))
            linear.bias.copy_(torch.from_numpy(b))
        layers += [linear] + ([torch.nn.ReLU()] if k < len(network.weights) - 1 else [])
    x = (tiny_data.observations - network.mean) / network.std
    with torch.no_grad():
        expected = torch.nn.Sequential(*layers)(torch.from_numpy(x)).numpy()
    assert np.allclose(network.raw(tiny_data.observations).reshape(len(x), -1), expected, atol=1e-5)


def test_network_file_round_trip_and_errors(tiny_network, tmp_path):
    network, _ = tiny_network
    network.card = {"command": "test", "seed": 3}
    path = network.save(tmp_path / "m.npz")
    back = PolicyNetwork.load(path)
    assert back.card == network.card and back.hypotheses == network.hypotheses
    assert all(np.array_equal(a, b) for a, b in zip(back.weights, network.weights, strict=True))
    assert "spacenav train" not in back.card_markdown() and "test" in back.card_markdown()
    (tmp_path / "bad.npz").write_text("not a model")
    with pytest.raises(SpaceNavError, match=r"bad\.npz"):
        PolicyNetwork.load(tmp_path / "bad.npz")
    with pytest.raises(SpaceNavError, match="no such model file"):
        PolicyNetwork.load(tmp_path / "none.npz")


def test_nn_agent_plans_feasibly_and_never_worse_than_nothing(tiny_network, paper_situation):
    network, _ = tiny_network
    previous = use_network(network)
    try:
        env = Environment(paper_situation)
        first = optimize(env, "nn", seed=0, maneuvers=2)
        again = optimize(env, "nn", seed=0, maneuvers=2)
    finally:
        use_network(previous)
    assert first.plan == again.plan and first.reward == again.reward
    assert not first.outcome.violations
    assert first.reward >= first.outcome_without_maneuver.reward
    # the candidates (two heads, and each one-impulse candidate with its return) x 4 rungs, then the polish,
    # after the optimization loop's "no maneuver"
    space = ManeuverSpace(env, "out-of-plane", "auto", 2)
    starts = NetworkAgent(space, np.random.default_rng(0), network=network).start_x
    assert 3 * network.hypotheses >= len(starts) > 2 * network.hypotheses
    assert first.evaluations == 1 + len(starts) * 4 + (23 if first.plan.impulses else 0)
    with pytest.raises(SpaceNavError, match="--maneuvers 2"):
        optimize(env, "nn", return_impulse=True)


def test_nn_agent_class_takes_a_network(tiny_network, paper_situation):
    network, _ = tiny_network
    env = Environment(paper_situation)
    agent = NetworkAgent(ManeuverSpace(env, "out-of-plane", "auto", 1), np.random.default_rng(0), network=network)
    assert agent.start_x.shape == (network.hypotheses, 4)


def test_nn_agent_judges_given_starts_like_the_env_plays_them(paper_situation):
    # another policy's action (here a fixed one) through SpaceNavEnv.decision_vector and the ladder + polish:
    # the env's own reward for it is one of the plans judged, so the polished result is at least as good
    playing = SpaceNavEnv(paper_situation, maneuvers=1)
    playing.reset(seed=0)
    action = np.array([0.2, 0.5, -0.1, 0.0], dtype=np.float32)
    _, played, *_ = playing.step(action)
    x = playing.decision_vector(action)
    assert x[0] == pytest.approx(0.6) and np.allclose(x[1:], action[1:])
    direct = float(playing.environment.evaluate(playing.space.decode(x[None])).reward[0])
    assert direct == pytest.approx(played, abs=1e-12)
    agent = NetworkAgent(playing.space, np.random.default_rng(0), starts=x)
    assert np.array_equal(agent.start_x, x[None])
    result = run(playing.environment, agent, name="given")
    assert result.evaluations == 1 + 4 + (23 if agent.best_x is not None else 0)  # polish if any is feasible
    assert result.reward >= max(played, float(playing.environment.evaluate(None).reward[0])) - 1e-12


def test_train_command_writes_model_card_and_curve(tmp_path):
    out = tmp_path / "model" / "tiny.npz"
    done = subprocess.run([sys.executable, "-m", "spacenav.cli.main", "train", "--situations", "3", "--epochs", "3",
                           "--hidden", "8", "--hypotheses", "2", "--workers", "1", "--work", str(tmp_path / "work"),
                           "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert out.is_file() and out.with_suffix(".md").is_file()
    assert (tmp_path / "model" / "tiny_learning_curve.png").stat().st_size > 1000
    card = PolicyNetwork.load(out).card
    assert card["data"]["situations"] == 3 and card["seed"] == 1
    assert card["validation"]["situations"] == 1
    assert "spacenav train --situations 3" in card["command"]
    assert json.loads(json.dumps(card)) == card
    assert len(list((tmp_path / "work").glob("data-1-0-3.npz"))) == 1
    bad = subprocess.run([sys.executable, "-m", "spacenav.cli.main", "train", "--hidden", "8,x"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode != 0 and "--hidden" in bad.stderr and "Traceback" not in bad.stderr


def test_random_agent_example_runs():
    done = subprocess.run([sys.executable, "examples/gym_random_agent.py", "--episodes", "2", "--form", "sequential"],
                          capture_output=True, text=True, timeout=300,
                          cwd=Path(__file__).resolve().parents[1])
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("episode") == 2 and "return" in done.stdout


def test_returns_restore_the_orbit(paper_situation):
    env = Environment(paper_situation)
    space = ManeuverSpace(env, "out-of-plane", "auto", 2)
    x = with_returns(space, np.array([[0.1, 1.0, 0.05, 0.1, 0.0, 0.0, 0.0, 0.0]]))
    assert len(x) == 2
    plan = space.decode(x[1:]).plan(0)
    first, second = plan.impulses
    assert second.dv_rtn_mps == pytest.approx(tuple(-v for v in first.dv_rtn_mps))
    assert second.epoch_mjd2000 <= paper_situation.maneuver_window[1]
    deviations = env.evaluate(plan).deviations[0]
    assert abs(deviations[0]) < 1e-3 and np.all(np.abs(deviations[1:5]) < 1e-9)  # a (m), e, i, raan, argp
    assert abs(deviations[5]) > 1e-4  # the phase stays shifted


def test_nn_auto_starts_from_the_networks_candidates(tiny_network, paper_situation):
    network, _ = tiny_network
    env = Environment(paper_situation)
    previous = use_network(network)
    try:
        warm = optimize(env, "nn-auto", seed=0, maneuvers=2)
    finally:
        use_network(previous)
    full = optimize(env, "auto", seed=0, maneuvers=2)
    assert not warm.outcome.violations and warm.reward >= warm.outcome_without_maneuver.reward
    assert warm.evaluations <= full.evaluations / 3


def test_model_option_names_a_bad_file(tmp_path):
    (tmp_path / "bad.npz").write_text("no")
    done = subprocess.run([sys.executable, "-m", "spacenav.cli.main", "optimize", "examples/five_debris.toml",
                           "--agent", "nn", "--model", str(tmp_path / "bad.npz")], capture_output=True, text=True,
                          timeout=300, cwd=Path(__file__).resolve().parents[1])
    assert done.returncode == 2 and "bad.npz" in done.stderr and "Traceback" not in done.stderr
