"""Rewards: how an outcome is scored.

The paper's reward (its eq. 1 and Fig. 3; DESIGN.md section 3) sums one
piecewise-linear penalty per component. A component value ``v`` (absolute)
with threshold ``thr`` scores

    r(v) = -v / thr                 if v <= thr
    r(v) = -1 - 9 (v / thr - 1)     otherwise

and a component without a threshold scores 0. Components: total Pc, fuel and
the absolute deviations of a, e, i, raan, argp (mean anomaly has none by
default). Register your own reward with :func:`register_reward`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

#: A reward maps component values (name -> (P,) array) and thresholds to
#: (per-component scores dict, total (P,) array).
RewardFunction = Callable[[Mapping[str, np.ndarray], Mapping[str, float | None]],
                          tuple[dict[str, np.ndarray], np.ndarray]]


def component_score(value: np.ndarray, threshold: float | None) -> np.ndarray:
    """The paper's piecewise-linear penalty of one component (see module doc)."""
    v = np.abs(np.asarray(value, dtype=float))
    if threshold is None:
        return np.zeros_like(v)
    ratio = v / threshold
    return np.where(ratio <= 1.0, -ratio, -1.0 - 9.0 * (ratio - 1.0)) + 0.0  # + 0.0: no negative zero


def threshold_reward(values: Mapping[str, np.ndarray],
                     thresholds: Mapping[str, float | None]) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The paper's reward: the sum of :func:`component_score` over components."""
    scores = {name: component_score(val, thresholds.get(name)) for name, val in values.items()}
    total = np.sum(np.stack(list(scores.values())), axis=0) if scores else np.zeros(0)
    return scores, total


REWARDS: dict[str, RewardFunction] = {"threshold": threshold_reward}


def register_reward(name: str, function: RewardFunction) -> None:
    """Make a reward available under ``name`` (ModelSettings.reward).

    ``function(values, thresholds)`` receives the component values as (P,) arrays
    (keys: pc, fuel, a, e, i, raan, argp, mean_anomaly; deviations signed) and the
    situation's thresholds, and returns (scores per component, total (P,)).
    """
    REWARDS[name] = function
