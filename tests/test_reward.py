"""The paper's reward (docs/design.md, Reward) and custom rewards."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from spacenav.engine import Environment
from spacenav.io.scenario import read_scenario
from spacenav.reward import REWARDS, component_score, register_reward, threshold_reward

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sun_synchronous_covariance.toml"


def test_component_score_is_the_papers_piecewise_line():
    thr = 10.0
    v = np.array([0.0, 5.0, 10.0, 20.0, -20.0])
    np.testing.assert_allclose(component_score(v, thr), [0.0, -0.5, -1.0, -10.0, -10.0])
    np.testing.assert_array_equal(component_score(v, None), 0.0)


def test_appendix_c_unmaneuvered_reward():
    """Pc 8.54e-3 with threshold 1e-4 scores about -761 (paper, Appendix C)."""
    assert component_score(8.54e-3, 1e-4) == pytest.approx(-760.6, abs=0.05)


def test_threshold_reward_sums_components():
    values = {"pc": np.array([2e-4]), "fuel": np.array([0.5]), "a": np.array([-100.0]), "mean_anomaly": np.array([3.0])}
    scores, total = threshold_reward(values, {"pc": 1e-4, "fuel": 1.0, "a": 200.0, "mean_anomaly": None})
    assert scores["pc"][0] == pytest.approx(-10.0)
    assert scores["a"][0] == pytest.approx(-0.5)
    assert scores["mean_anomaly"][0] == 0.0
    assert total[0] == pytest.approx(-11.0)


def test_custom_reward_callable_and_registry():
    sit = read_scenario(EXAMPLE)

    def miss_only(values, thresholds):
        scores = {"pc": -1e4 * values["pc"]}
        return scores, scores["pc"]

    out = Environment(sit, reward=miss_only).evaluate()[0]
    assert out.reward == pytest.approx(-1e4 * out.total_pc)
    register_reward("pc-only-test", miss_only)
    try:
        sit2 = sit.with_model(reward="pc-only-test")
        assert Environment(sit2).evaluate()[0].reward == pytest.approx(out.reward)
    finally:
        REWARDS.pop("pc-only-test")


def test_total_pc_combines_passes():
    sit = read_scenario(EXAMPLE)
    out = Environment(sit).evaluate()[0]
    p = np.array([c.pc for c in out.conjunctions])
    assert out.total_pc == pytest.approx(1 - np.prod(1 - p), rel=1e-12)
    assert out.total_pc > p.max()
