"""Rewards: how an outcome is scored.

The paper's reward (its eq. 1 and Fig. 3; docs/design.md, Reward) sums one
piecewise-linear penalty per component. A component value ``v`` (absolute)
with threshold ``thr`` scores

    r(v) = -v / thr                 if v <= thr
    r(v) = -1 - 9 (v / thr - 1)     otherwise

and a component without a threshold scores 0. Components: total Pc, fuel and
the absolute deviations of a, e, i, raan, argp (mean anomaly has none by
default). Register your own reward with :func:`register_reward`.

``min-dv`` (:func:`min_dv_reward`) is an operator's objective beside it: the smallest total dv
that brings the total Pc (and with it every conjunction's, as the total is at least the largest)
to the Pc threshold X or below, within the deviation limits, measured for the shape of the orbit
in non-singular elements.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from ..constants import NONSINGULAR_NAMES
from ..errors import registered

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
    """The paper's reward: the sum of :func:`component_score` over its components (the
    non-singular inputs are not among them)."""
    scores = {name: component_score(val, thresholds.get(name)) for name, val in values.items()
              if name not in NONSINGULAR_NAMES}
    total = np.sum(np.stack(list(scores.values())), axis=0) if scores else np.zeros(0)
    return scores, total


#: Reward of the min-dv objective per unit of constraint violation, in m/s of fuel: any plan
#: that meets the constraints scores above any that does not.
INFEASIBLE_PENALTY = 1000.0
#: Pc limit of the min-dv objective when the situation has no Pc threshold (the paper's).
DEFAULT_PC_MAX = 1e-4
#: Limits of the min-dv objective: the input measured, and the threshold that bounds it. The shape
#: of the orbit is bounded through the eccentricity vector (by the e threshold) instead of e and
#: argp, its phase through the mean argument of latitude (by the mean-anomaly threshold, none by
#: default) instead of M: for near-circular orbits argp and M are not meaningful deviations.
MIN_DV_LIMITS = {"a": "a", "e_vector": "e", "i": "i", "raan": "raan", "arg_latitude": "mean_anomaly"}


def min_dv_reward(values: Mapping[str, np.ndarray],
                  thresholds: Mapping[str, float | None]) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The min-dv objective: minus the fuel (m/s) of a plan whose total Pc is at most X (the Pc
    threshold, else ``DEFAULT_PC_MAX``) and whose deviations are within their thresholds
    (``MIN_DV_LIMITS``; a limit without threshold does not bind); a plan that breaks a
    constraint scores ``-INFEASIBLE_PENALTY (1 + v)`` below that, v its violation: log10(Pc / X)
    for the Pc plus |dev| / threshold - 1 per deviation over its limit. The fuel threshold does
    not enter (the fuel budget is the plan's hard limit).

    Scores per component: ``fuel`` (minus the fuel), ``pc`` and each limit (minus the penalty of
    its violation), ``feasible`` (minus the penalty when any constraint is broken); they sum to
    the total.
    """
    fuel = np.abs(np.asarray(values["fuel"], dtype=float))
    pc_max = thresholds.get("pc") or DEFAULT_PC_MAX
    pc = np.asarray(values["pc"], dtype=float)
    with np.errstate(divide="ignore"):
        excess = {"pc": np.maximum(np.log10(np.maximum(pc, 1e-300) / pc_max), 0.0)}
    for name, limit in MIN_DV_LIMITS.items():
        threshold = thresholds.get(limit)
        if threshold is not None and name in values:
            excess[name] = np.maximum(np.abs(np.asarray(values[name], dtype=float)) / threshold - 1.0, 0.0)
    broken = np.any(np.stack(list(excess.values())) > 0.0, axis=0)
    scores = {"fuel": -fuel + 0.0}
    scores.update({name: -INFEASIBLE_PENALTY * v + 0.0 for name, v in excess.items()})
    scores["feasible"] = np.where(broken, -INFEASIBLE_PENALTY, 0.0)
    return scores, np.sum(np.stack(list(scores.values())), axis=0)


REWARDS: dict[str, RewardFunction] = {"threshold": threshold_reward, "min-dv": min_dv_reward}


def register_reward(name: str, function: RewardFunction) -> None:
    """Make a reward available under ``name`` (ModelSettings.reward).

    ``function(values, thresholds)`` receives the component values as (P,) arrays
    (keys: pc, fuel, a, e, i, raan, argp, mean_anomaly: deviations signed; e_vector, arg_latitude:
    the non-singular deviations, ``spacenav.constants.NONSINGULAR_NAMES``) and the
    situation's thresholds, and returns (scores per component, total (P,)).
    """
    REWARDS[name] = function


def get_reward(name: str, field: str = "reward") -> RewardFunction:
    """The reward registered as ``name``; a SpaceNavError naming ``field``, the known rewards and the
    closest one otherwise."""
    return registered(REWARDS, name, "reward", field)
