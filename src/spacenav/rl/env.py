"""SpaceNav as a Gymnasium environment: State -> Action -> Reward (the paper's Fig. 1 loop).

    import gymnasium, spacenav.rl
    env = gymnasium.make("spacenav/CollisionAvoidance-v0")                  # one decision
    env = gymnasium.make("spacenav/CollisionAvoidance-v0", form="sequential")
    observation, info = env.reset(seed=0)
    observation, reward, terminated, truncated, info = env.step(env.action_space.sample())

Both forms run on one :class:`spacenav.engine.Environment` per episode (a situation drawn at
``reset`` from ``situations``: the paper's generator by default) and score the situation's own
reward; the observation is :mod:`spacenav.rl.observation`'s (``OBSERVATION_SIZE`` numbers in
[-10, 10]).

**One decision** (``form="plan"``): one step. The action is a plan of ``maneuvers`` impulses in the
agents' out-of-plane, auto-timed space (:class:`spacenav.agents.space.ManeuverSpace`), every
coordinate in [-1, 1]: per impulse its epoch, -1 the maneuver window's start and +1 its end, and
its radial, transverse and normal dv in units of the dv scale (``max_dv``), clipped into the hard
limits (dv per impulse, fuel budget) by the space's decoding. The reward is the plan's reward;
the episode ends.

**Sequential** (``form="sequential"``): decision epochs every ``1 / decisions_per_orbit`` of an
orbit from the window's start to its end. At each, the action [burn, dR, dT, dN] in [-1, 1]^4
burns the impulse (dR, dT, dN) x dv scale when ``burn > 0`` (clipped into what is left of the
limits), else coasts. The reward of a step is the change of the situation's reward of the plan so
far (its burns, and none after), the first step's counted from zero: the episode's return is the
final plan's reward, as in the one-decision form. The observation is seen from the decision epoch:
the passes still to come of the plan so far, the fuel spent, the impulses left, the deviations the
plan leaves. The episode ends at the window's end or after ``maneuvers`` burns (nothing more can
change); ``info["plan"]`` is the plan.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from ..agents.space import ManeuverSpace, assess_danger
from ..constants import SECONDS_PER_DAY
from ..engine.environment import Environment
from ..generator import generate_situation
from ..model import Impulse, ManeuverPlan, Situation
from .observation import CLIP, OBSERVATION_SIZE, Observer

FORMS = ("plan", "sequential")

SituationSource = Situation | Sequence[Situation] | Callable[[np.random.Generator], Situation] | None


def paper_situation(rng: np.random.Generator) -> Situation:
    """A situation of the paper's experiment (:func:`spacenav.generator.generate_situation`, 10 objects)."""
    return generate_situation(rng, 10, name="gym")


class SpaceNavEnv(gym.Env):
    """The collision-avoidance environment (see the module's docstring).

    Parameters
    ----------
    situations : a Situation, a sequence of them (one drawn per episode), a callable
        ``rng -> Situation``, or None (the paper's generator, :func:`paper_situation`).
    form : ``"plan"`` (one decision) or ``"sequential"``.
    maneuvers : impulses per plan (one decision) or the most burns (sequential).
    decisions_per_orbit : decision epochs per orbital period (sequential form).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}

    def __init__(self, situations: SituationSource = None, form: str = "plan", maneuvers: int = 1,
                 decisions_per_orbit: int = 8) -> None:
        if form not in FORMS:
            raise ValueError(f"form must be one of {', '.join(FORMS)}, got {form!r}")
        if not isinstance(maneuvers, int) or maneuvers < 1:
            raise ValueError(f"maneuvers must be a whole number >= 1, got {maneuvers!r}")
        if not isinstance(decisions_per_orbit, int) or decisions_per_orbit < 1:
            raise ValueError(f"decisions_per_orbit must be a whole number >= 1, got {decisions_per_orbit!r}")
        self.situations = situations
        self.form = form
        self.maneuvers = maneuvers
        self.decisions_per_orbit = decisions_per_orbit
        self.observation_space = gym.spaces.Box(-CLIP, CLIP, (OBSERVATION_SIZE,), np.float32)
        size = 4 * maneuvers if form == "plan" else 4
        self.action_space = gym.spaces.Box(-1.0, 1.0, (size,), np.float32)
        self.environment: Environment | None = None

    # ------------------------------------------------------------------ episodes
    def _draw(self) -> Situation:
        source = self.situations
        if source is None:
            return paper_situation(self.np_random)
        if isinstance(source, Situation):
            return source
        if callable(source):
            return source(self.np_random)
        return source[int(self.np_random.integers(len(source)))]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """A new episode: a situation drawn with the environment's generator (seeded by ``seed``);
        ``options={"situation": s}`` plays ``s`` instead."""
        super().reset(seed=seed)
        situation = (options or {}).get("situation") or self._draw()
        if self.environment is None or self.environment.situation is not situation:
            self.environment = Environment(situation)  # (a fixed situation keeps its simulator)
        env = self.environment
        self.space = ManeuverSpace(env, "out-of-plane", "auto", self.maneuvers, False, assess_danger(env))
        self.observer = Observer(env, self.maneuvers)
        self.impulses: list[Impulse] = []
        self.fuel_mps = 0.0
        lo, hi = self.space.window
        step_d = self.space.period_s / self.decisions_per_orbit / SECONDS_PER_DAY
        self.epochs = np.arange(lo, hi, step_d) if self.form == "sequential" else np.array([lo])
        self.step_index = 0
        self.outcomes = env.evaluate(None)
        self.last_reward = 0.0
        return self._observation(), self._info()

    def _now_s(self) -> float:
        sit = self.environment.situation
        return (self.epochs[min(self.step_index, len(self.epochs) - 1)] - sit.start_mjd2000) * SECONDS_PER_DAY

    def _observation(self) -> np.ndarray:
        return self.observer.observe(self.outcomes, 0, self._now_s(), self.fuel_mps,
                                     self.maneuvers - len(self.impulses))

    def _info(self) -> dict[str, Any]:
        outcome = self.outcomes
        return {"plan": ManeuverPlan(tuple(self.impulses)), "total_pc": float(outcome.total_pc[0]),
                "fuel_mps": float(outcome.fuel_mps[0]), "situation_reward": float(outcome.reward[0]),
                "situation": self.environment.situation.name}

    def step(self, action):
        if self.environment is None:
            raise RuntimeError("call reset() before step()")
        action = np.clip(np.asarray(action, dtype=float).ravel(), -1.0, 1.0)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {action.shape}")
        if self.form == "plan":
            return self._plan_step(action)
        return self._sequential_step(action)

    def decision_vector(self, action: np.ndarray) -> np.ndarray:
        """The one-decision form's action (dim,) as the episode's maneuver-space decision vector (dim,):
        the epochs from [-1, 1] to fractions of the window, the dv as they are (in dv scales)."""
        x = np.clip(np.asarray(action, dtype=float).ravel(), -1.0, 1.0)
        x[: self.maneuvers] = 0.5 * (x[: self.maneuvers] + 1.0)
        return x

    def _plan_step(self, action: np.ndarray):
        plans = self.space.decode(self.decision_vector(action)[None])
        plan = plans.plan(0)
        self.impulses = [i for i in plan.impulses if any(i.dv_rtn_mps)]
        self.outcomes = self.environment.evaluate(plans)
        reward = float(self.outcomes.reward[0])
        return self._observation(), reward, True, False, self._info()

    def _sequential_step(self, action: np.ndarray):
        env = self.environment
        if action[0] > 0.0 and len(self.impulses) < self.maneuvers:
            epoch = float(self.epochs[self.step_index])
            dv = self.space.limit(action[None, None, 1:] * self.space.dv_scale, 0.0)[0, 0]
            req = env.situation.requirements
            if req.fuel_budget_mps is not None:  # what is left of the budget
                norm = float(np.linalg.norm(dv))
                left = max(req.fuel_budget_mps - self.fuel_mps, 0.0)
                dv = dv * min(1.0, left * (1.0 - 1e-12) / norm) if norm > 0 else dv
            if np.linalg.norm(dv) > 0.0:
                self.impulses.append(Impulse(epoch, tuple(float(v) for v in dv)))
                self.fuel_mps += float(np.linalg.norm(dv))
                self.outcomes = env.evaluate(ManeuverPlan(tuple(self.impulses)))
        total = float(self.outcomes.reward[0])
        reward, self.last_reward = total - self.last_reward, total
        self.step_index += 1
        terminated = self.step_index >= len(self.epochs) or len(self.impulses) >= self.maneuvers
        return self._observation(), reward, terminated, False, self._info()


def register() -> None:
    """Register ``spacenav/CollisionAvoidance-v0`` with Gymnasium (done by ``import spacenav.rl``)."""
    if "spacenav/CollisionAvoidance-v0" not in gym.registry:
        gym.register("spacenav/CollisionAvoidance-v0", entry_point="spacenav.rl.env:SpaceNavEnv")


__all__ = ["FORMS", "SpaceNavEnv", "paper_situation", "register"]
