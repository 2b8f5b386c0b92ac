"""In-track grid search (the paper's GS, general and baseline modes).

The paper (Section "Agents"): an in-track maneuver (n + 1/2) orbital periods before a
dangerous conjunction, its dv on a grid over [-dV_max, dV_max]. *General mode* considers
every object at once and makes one maneuver; *baseline mode* considers only the closest
dangerous conjunction, burns, re-simulates and repeats while a dangerous conjunction
remains (each target at most once: the original crashed re-finding an avoided one).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..constants import SECONDS_PER_DAY
from ..engine import PlanBatch
from ..engine.environment import reward_values
from .base import Agent
from .space import ManeuverSpace, dangerous_rows

GRID_POINTS = 201  #: dv values on [-dV_max, dV_max] (0.01 dV_max apart)


class GridSearchAgent(Agent):
    """General mode: the ``"half"``-timed in-track space, every dv of the grid in one ask."""

    summary = "in-track grid search, one maneuver considering all objects"

    def __init__(self, space: ManeuverSpace, rng: np.random.Generator, *, points: int = GRID_POINTS) -> None:
        if space.direction != "in-track" or space.timing != "half":
            raise ValueError("grid search works on the in-track, half-timed space")
        super().__init__(space, rng)
        self.points = int(points)
        self.done = False

    def ask(self) -> np.ndarray:
        grid = np.linspace(-1.0, 1.0, self.points)
        if self.space.maneuvers == 1:
            return grid[:, None]
        # several impulses: the same dv at every burn (a grid per impulse would explode)
        return np.repeat(grid[:, None], self.space.maneuvers, axis=1)

    def tell(self, x: np.ndarray, rewards: np.ndarray) -> None:
        super().tell(x, rewards)
        self.done = True

    def stop(self) -> dict[str, Any]:
        return {"grid_points": self.points} if self.done else {}


class BaselineAgent(Agent):
    """Baseline mode: one in-track burn per dangerous conjunction, closest first, each chosen
    on its object's Pc alone (plus fuel and deviations), then re-simulated."""

    summary = "in-track grid search, closest dangerous conjunction first, re-planned after each burn"

    def __init__(self, space: ManeuverSpace, rng: np.random.Generator, *, points: int = GRID_POINTS,
                 max_burns: int = 10) -> None:
        super().__init__(space, rng)
        self.env = space.env
        self.points = int(points)
        self.max_burns = int(max_burns)
        self.committed_epochs: list[float] = []
        self.committed_dv: list[np.ndarray] = []
        self.targets_done: set[tuple[int, float]] = set()
        self.target: tuple[int, float] | None = None
        self.epoch: float | None = None
        self._next_target(self.env.evaluate(None))

    def _next_target(self, outcomes) -> None:
        """The closest dangerous conjunction after the last burn not yet targeted, and its burn epoch."""
        self.target = None
        if len(self.committed_epochs) >= self.max_burns:
            return
        sit = self.env.situation
        lo, hi = self.space.window
        after = max(self.committed_epochs, default=lo)
        period_d = self.space.period_s / SECONDS_PER_DAY
        for r in dangerous_rows(outcomes, 0, self.space.danger.pc_threshold):
            tca = sit.start_mjd2000 + outcomes.approach_tca_s[r] / SECONDS_PER_DAY
            key = (int(outcomes.approach_object[r]), round(tca, 4))
            if key in self.targets_done:
                continue
            epoch = tca - 0.5 * period_d  # n + 1/2 periods before it, the latest n that fits
            while epoch > hi:
                epoch -= period_d
            if epoch < after:
                self.targets_done.add(key)  # no room to burn before it
                continue
            self.target, self.epoch = key, float(epoch)
            return

    def ask(self) -> np.ndarray:
        return np.linspace(-1.0, 1.0, self.points)[:, None]

    def plans(self, x: np.ndarray) -> PlanBatch:
        p = x.shape[0]
        m = len(self.committed_epochs)
        epochs = np.empty((p, m + 1))
        epochs[:, :m] = self.committed_epochs
        epochs[:, m] = self.epoch
        comps = np.clip(x, -1.0, 1.0).reshape(p, 1, 1) * self.space.dv_scale
        new = self.space.dv_rtn(epochs[:, m:], comps)
        committed = np.broadcast_to(np.array(self.committed_dv).reshape(1, m, 3), (p, m, 3))
        dv = np.concatenate([committed, new], axis=1)
        order = np.argsort(epochs, axis=1, kind="stable")
        epochs = np.take_along_axis(epochs, order, axis=1)
        dv = np.take_along_axis(dv, order[..., None], axis=1)
        return PlanBatch(epochs, self.space.limit(dv, 0.0))

    def score(self, outcomes, rewards: np.ndarray) -> np.ndarray:
        """The reward with the target object's Pc alone in place of the total Pc."""
        k = self.target[0]
        mine = outcomes.approach_object == k
        values = reward_values(outcomes.approach_plan[mine], outcomes.approach_pc[mine], outcomes.fuel_mps,
                               outcomes.deviations, self.env._nominal_end_elements)
        _, reward = self.env.reward_function(values, self.env.situation.requirements.thresholds)
        return np.where(np.isfinite(rewards), np.asarray(reward, dtype=float), -np.inf)

    def tell(self, x: np.ndarray, rewards: np.ndarray) -> None:
        k = int(np.argmax(rewards))
        self.targets_done.add(self.target)
        if np.isfinite(rewards[k]) and x[k, 0] != 0:
            batch = self.plans(x[k:k + 1])
            self.committed_epochs = list(batch.epoch_mjd2000[0])
            self.committed_dv = list(batch.dv_rtn_mps[0])
        if self.committed_epochs:
            outcome = self.env.evaluate(PlanBatch(np.array([self.committed_epochs]), np.array([self.committed_dv])))
        else:
            outcome = self.env.evaluate(None)
        self._next_target(outcome)

    def stop(self) -> dict[str, Any]:
        return {"conjunctions_planned": len(self.targets_done)} if self.target is None else {}
