"""The ask/tell interface of the maneuver agents and the one optimization loop.

An agent proposes decision vectors (``ask``), is told their rewards (``tell``), and
says when it is done (``stop``); ``result`` is its best (vector, reward). The loop
:func:`optimize` is written once for every agent (pycma's ask/tell style): each
``ask()`` batch is decoded into feasible plans and evaluated by ONE
``Environment.evaluate`` call; the loop, not the agent, keeps the best plan seen,
and "no maneuver" is always a candidate, so the returned plan is never worse than
doing nothing and never breaks a hard restriction.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..constants import SECONDS_PER_DAY
from ..engine import PlanBatch
from ..engine.environment import Environment
from ..engine.outcome import Outcome
from ..io.plans import plan_to_json_data
from ..model import ManeuverPlan, Situation
from ..strict_json import finite_or_none
from ..verdict import Verdict, verdict
from .space import Danger, ManeuverSpace, assess_danger


class Agent(ABC):
    """Ask/tell optimizer over normalized decision vectors of a :class:`ManeuverSpace`."""

    #: a short description for tables and --help
    summary: str = ""

    def __init__(self, space: ManeuverSpace, rng: np.random.Generator) -> None:
        self.space = space
        self.rng = rng
        self.best_x: np.ndarray | None = None
        self.best_reward = -np.inf

    @abstractmethod
    def ask(self) -> np.ndarray:
        """Decision vectors (P, dim) to evaluate next."""

    def tell(self, x: np.ndarray, rewards: np.ndarray) -> None:
        """Rewards (P,) of the vectors ``x`` (P, dim) last asked; -inf marks an infeasible plan."""
        k = int(np.argmax(rewards))
        if rewards[k] > self.best_reward:
            self.best_reward = float(rewards[k])
            self.best_x = np.array(x[k])

    @abstractmethod
    def stop(self) -> dict[str, Any]:
        """Why the agent has nothing more to ask (e.g. ``{"iterations": 30}``), as pycma's
        ``CMAEvolutionStrategy.stop()`` says it; empty (false) while it has."""

    def plans(self, x: np.ndarray) -> PlanBatch:
        """The feasible plans of decision vectors ``x`` (P, dim): the space's decoding by default."""
        return self.space.decode(x)

    def score(self, outcomes, rewards: np.ndarray) -> np.ndarray:
        """The rewards the agent learns from (default: the situation's reward, -inf if infeasible)."""
        return rewards

    @property
    def result(self) -> tuple[np.ndarray | None, float]:
        """(best decision vector, its reward) so far."""
        return self.best_x, self.best_reward


@dataclass
class OptimizeResult:
    """What :func:`optimize` returns: the one answer of every agent, written to JSON by itself
    (:meth:`to_json_dict`) for the command line, the web app, batches and benchmarks.

    plan : the best feasible plan found ("no maneuver" when nothing beats it).
    outcome : its simulation.
    reward : its total reward.
    evaluations : plans evaluated (all agents, all iterations).
    wall_s : wall time of the whole optimization (s).
    message : a sentence for the user (e.g. why no maneuver is returned).
    history : best reward after each iteration.
    outcome_without_maneuver : the simulation of "no maneuver".
    stopped : why the search stopped, as pycma says it (``{"iterations": 30}``, ``{"tolfun": 1e-11}``,
        ``{"budget": 2000}`` when the evaluation budget ran out, ``{"no_danger": True}``).
    verdict : whether the plan mitigates the situation (:func:`spacenav.verdict.verdict`).
    confirmation : for a propagator whose batch model approximates maneuvers (numerical), how the
        plan's outcome by full integration of its maneuvered trajectory (the ``outcome`` then)
        differs from the model's the search used: ``{"method", "model_total_pc", "model_reward",
        "largest_miss_change_m"}``; None otherwise.
    objective : "reward" or "min-dv" (:data:`spacenav.model.OBJECTIVES`).
    pc_max : the situation's Pc threshold (:attr:`spacenav.model.Situation.danger_pc`).
    """

    agent: str
    plan: ManeuverPlan
    outcome: Outcome
    reward: float
    evaluations: int
    wall_s: float
    message: str = ""
    history: list[float] = field(default_factory=list)
    outcome_without_maneuver: Outcome | None = None
    stopped: dict[str, Any] = field(default_factory=dict)
    verdict: Verdict | None = None
    objective: str = "reward"
    confirmation: dict[str, Any] | None = None
    pc_max: float | None = None

    def confirmed(self, env: Environment) -> OptimizeResult:
        """This result with its plan simulated again by full integration of the maneuvered
        trajectory (``env.propagator.integrating()``): that outcome and reward replace the batch
        model's, whose figures go to :attr:`confirmation`."""
        with env.propagator.integrating():
            outcome = env.evaluate([self.plan])[0]
        changes = []
        for c in outcome.conjunctions:  # each pass against the model's nearest of the object (within a minute)
            same = [m for m in self.outcome.conjunctions
                    if m.object == c.object and abs(m.tca_mjd2000 - c.tca_mjd2000) * SECONDS_PER_DAY < 60.0]
            if same:
                nearest = min(same, key=lambda m: abs(m.tca_mjd2000 - c.tca_mjd2000))
                changes.append(abs(c.miss_distance_m - nearest.miss_distance_m))
        self.confirmation = {"method": "full numerical integration of the maneuvered trajectory",
                             "model_total_pc": self.outcome.total_pc, "model_reward": self.reward,
                             "largest_miss_change_m": max(changes, default=0.0)}
        self.outcome, self.reward = outcome, outcome.reward
        return self

    def judged(self, situation: Situation) -> OptimizeResult:
        """This result with the verdict, objective and Pc threshold of ``situation`` (the one planned)."""
        self.verdict = verdict(situation, self.outcome, self.plan)
        self.objective = "min-dv" if situation.model.reward == "min-dv" else "reward"
        self.pc_max = situation.danger_pc
        return self

    def to_json_dict(self) -> dict[str, Any]:
        """JSON-ready form (NaN as null): agent, objective, pc_max, plan, outcome,
        outcome_without_maneuver, verdict, reward, evaluations, wall_s, message, stopped, confirmation."""
        return finite_or_none({
            "agent": self.agent,
            "objective": self.objective,
            "pc_max": self.pc_max,
            "plan": plan_to_json_data(self.plan),
            "outcome": self.outcome.to_json_dict(),
            "outcome_without_maneuver": None if self.outcome_without_maneuver is None
            else self.outcome_without_maneuver.to_json_dict(),
            "verdict": None if self.verdict is None else self.verdict.to_json_dict(),
            "reward": self.reward,
            "evaluations": self.evaluations,
            "wall_s": self.wall_s,
            "message": self.message,
            "stopped": dict(self.stopped),
            "confirmation": None if self.confirmation is None else dict(self.confirmation),
        })


Progress = Callable[[int, float, int], None]
"""progress(iteration, best reward so far, evaluations so far)."""


def feasible_rewards(batch_outcomes) -> np.ndarray:
    """Rewards (P,) with -inf for plans that break a hard restriction (or escape: NaN)."""
    reward = np.array(batch_outcomes.reward, dtype=float)
    bad = np.array([bool(v) for v in batch_outcomes.violations]) | ~np.isfinite(reward)
    return np.where(bad, -np.inf, reward)


def evaluate_vectors(env: Environment, agent: Agent, x: np.ndarray):
    """Decode (P, dim) vectors and evaluate them in one call: (PlanBatch, OutcomeBatch, rewards)."""
    plans = agent.plans(x)
    outcomes = env.evaluate(plans)
    return plans, outcomes, feasible_rewards(outcomes)


def run(env: Environment, agent: Agent, *, name: str, budget: int | None = None,
        progress: Progress | None = None, danger: Danger | None = None,
        start: float | None = None) -> OptimizeResult:
    """The optimization loop: ask, evaluate in one call, tell, until stop or budget.

    Keeps the best feasible plan seen, with "no maneuver" as the first candidate. The
    budget (plans evaluated) is checked between iterations, so the last ask may pass it
    by one batch.
    """
    start = time.perf_counter() if start is None else start
    without_maneuver = env.evaluate(None)
    best_reward = float(feasible_rewards(without_maneuver)[0])
    best_plan, best_outcome = ManeuverPlan(), without_maneuver[0]
    evaluations, iteration, history = 1, 0, []
    while True:
        stopped = agent.stop() or ({"budget": budget} if budget is not None and evaluations >= budget else {})
        if stopped:
            break
        x = agent.ask()
        plans, outcomes, rewards = evaluate_vectors(env, agent, x)
        agent.tell(x, agent.score(outcomes, rewards))
        evaluations += len(x)
        k = int(np.argmax(rewards))
        if rewards[k] > best_reward:
            best_reward = float(rewards[k])
            best_plan, best_outcome = plans.plan(k), outcomes[k]
        iteration += 1
        history.append(best_reward)
        if progress is not None:
            progress(iteration, best_reward, evaluations)
    message = "" if best_plan.impulses else "no maneuver improves on doing nothing"
    return OptimizeResult(name, best_plan, best_outcome, best_reward, evaluations,
                          time.perf_counter() - start, message, history, without_maneuver[0], dict(stopped))


def no_danger_result(env: Environment, name: str, danger: Danger, start: float) -> OptimizeResult:
    """The "no maneuver" answer for a situation without dangerous conjunctions."""
    without_maneuver = env.evaluate(None)[0]
    return OptimizeResult(name, ManeuverPlan(), without_maneuver, without_maneuver.reward, 1,
                          time.perf_counter() - start,
                          f"no dangerous conjunction (every Pc and the total Pc {danger.total_pc:.3g} are at most "
                          f"the threshold {danger.pc_threshold:g}): no maneuver",
                          outcome_without_maneuver=without_maneuver, stopped={"no_danger": True})


def best_of(results: list[OptimizeResult]) -> OptimizeResult:
    """The result with the highest reward (evaluations and wall time summed over all)."""
    best = max(results, key=lambda r: r.reward)
    best.evaluations = sum(r.evaluations for r in results)
    best.wall_s = sum(r.wall_s for r in results)
    return best


__all__ = ["Agent", "OptimizeResult", "PlanBatch", "assess_danger", "best_of", "evaluate_vectors",
           "feasible_rewards", "no_danger_result", "run"]
