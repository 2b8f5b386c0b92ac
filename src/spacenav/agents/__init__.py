"""Maneuver agents: ask/tell optimizers of the reward, and the one loop that runs them.

    from spacenav.agents import optimize, AGENTS
    result = optimize(Environment(situation), seed=0)      # the default agent, "auto"
    result.plan, result.outcome, result.reward

Names: ``auto`` (the default, beyond the paper: the optimum of the situation's reward over the
whole maneuver window, see :mod:`spacenav.agents.auto`); the paper's Table 3 agents (docs/design.md
§3) ``baseline``, ``gs``, ``gs-ce``, ``ce-{in-track,in-plane,out-of-plane}-{half,auto}``; and
``cmaes`` (beyond the paper).
CE agents run twice with independent seeds and keep the better result, as the paper
did. Every agent: several impulses (``maneuvers``), an optional computed return
impulse (``return_impulse``), only feasible plans (window, dv per impulse, budget),
"no maneuver" when nothing is dangerous or nothing beats doing nothing.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..engine.environment import Environment
from ..errors import SpaceNavError, registered
from ..plugin_names import DEFAULT_AGENT
from .auto import LATER_IMPULSES, WARM_STARTED, AutoAgent, Survey, auto_space
from .base import Agent, OptimizeResult, Progress, best_of, no_danger_result, run
from .cmaes import CmaesAgent
from .cross_entropy import CrossEntropyAgent
from .grid_search import BaselineAgent, GridSearchAgent
from .space import Danger, ManeuverSpace, assess_danger, max_dv

__all__ = [
    "AGENTS",
    "DEFAULT_AGENT",
    "WARM_STARTED",
    "Agent",
    "AgentSpec",
    "AutoAgent",
    "CmaesAgent",
    "CrossEntropyAgent",
    "Danger",
    "ManeuverSpace",
    "OptimizeResult",
    "assess_danger",
    "auto_runs",
    "best_of",
    "cross_entropy_runs",
    "get_agent",
    "max_dv",
    "optimize",
    "optimize_runs",
    "register_agent",
]


@dataclass(frozen=True)
class AgentSpec:
    """A registered agent: ``runs(env, rng, maneuvers, return_impulse, danger, budget, progress)``
    returns the OptimizeResults of its runs (the best is kept)."""

    name: str
    summary: str
    runs: Callable[..., list[OptimizeResult]]
    #: optimize the reward even when no conjunction is dangerous (any Pc above 0 costs reward);
    #: the paper's agents answer "no maneuver" then
    always: bool = False


AGENTS: dict[str, AgentSpec] = {}


def register_agent(name: str, summary: str, runs: Callable[..., list[OptimizeResult]], *,
                   always: bool = False) -> None:
    """Add an agent to the registry (replaces an existing one)."""
    AGENTS[name] = AgentSpec(name, summary, runs, always)


def _space(env, direction, timing, maneuvers, return_impulse, danger):
    return ManeuverSpace(env, direction, timing, maneuvers, return_impulse, danger)


def cross_entropy_runs(env: Environment, space: ManeuverSpace, seeds, *, name: str = "ce",
                       budget: int | None = None, progress: Progress | None = None,
                       **settings) -> list[OptimizeResult]:
    """One CE run per seed on ``space`` (the paper keeps the better of two); ``settings`` go to
    :class:`CrossEntropyAgent` (population, learning_rate, mean0, ...)."""
    return [run(env, CrossEntropyAgent(space, np.random.default_rng(int(seed)), **settings), name=name,
                budget=budget, progress=progress) for seed in seeds]


def _ce(direction: str, timing: str, repeats: int = 2):
    def runs(env, rng, maneuvers, return_impulse, danger, budget, progress, name):
        space = _space(env, direction, timing, maneuvers, return_impulse, danger)
        return cross_entropy_runs(env, space, rng.integers(0, 2**63 - 1, repeats), name=name, budget=budget,
                                  progress=progress)
    return runs


def _gs(env, rng, maneuvers, return_impulse, danger, budget, progress, name):
    space = _space(env, "in-track", "half", maneuvers, return_impulse, danger)
    return [run(env, GridSearchAgent(space, rng), name=name, budget=budget, progress=progress)]


def _gs_ce(env, rng, maneuvers, return_impulse, danger, budget, progress, name):
    first = _gs(env, rng, maneuvers, return_impulse, danger, budget, progress, name)[0]
    space = _space(env, "in-plane", "half", maneuvers, return_impulse, danger)
    mean0 = np.zeros(space.dim)
    if first.plan.impulses:  # start from the GS burns, in (R, T) units of dV_max
        dv = np.array([imp.dv_rtn_mps for imp in first.plan.impulses[:maneuvers]]) / space.dv_scale
        mean0[: 2 * len(dv)] = dv[:, :2].ravel()
    tuned = cross_entropy_runs(env, space, rng.integers(0, 2**63 - 1, 2), name=name, budget=budget,
                               progress=progress, mean0=mean0)
    return [first, *tuned]


def _baseline(env, rng, maneuvers, return_impulse, danger, budget, progress, name):
    space = _space(env, "in-track", "half", 1, False, danger)
    return [run(env, BaselineAgent(space, rng), name=name, budget=budget, progress=progress)]


def _cmaes(env, rng, maneuvers, return_impulse, danger, budget, progress, name):
    space = _space(env, "out-of-plane", "auto", maneuvers, return_impulse, danger)
    return [run(env, CmaesAgent(space, rng, max_evaluations=budget or 2000), name=name, budget=budget,
                progress=progress)]


def _refuse_return(name: str, return_impulse: bool) -> None:
    """The agents that plan their own return burns (auto, nn, nn-auto) refuse --return, saying so."""
    if return_impulse:
        raise SpaceNavError(f"the {name} agent plans its own return burns (burn + return pairs) when given "
                            "2 or more impulses: use --maneuvers 2 instead of --return", field="return",
                            value=True)


def auto_runs(env, rng, maneuvers, return_impulse, danger, budget, progress, name, *, settings=None, warm=None,
              surrogate=True):
    """``auto``'s runs for M = 1, ..., ``maneuvers`` impulses in turn, each started from the smaller
    one's answer; ``settings``: :class:`AutoAgent` keyword arguments for every M (``LATER_IMPULSES``
    from M = 3 on, unless ``settings`` sets them); ``warm(space)``: more start vectors for each M;
    ``surrogate=False``: no surrogate scan (:meth:`Survey.build`), the searches start from ``warm``."""
    _refuse_return(name, return_impulse)
    results: list[OptimizeResult] = []
    previous = None
    survey = Survey.build(auto_space(env, 1, danger), rng, pairs=maneuvers > 1, surrogate=surrogate)
    for m in range(1, maneuvers + 1):  # each larger search starts from the smaller one's answer
        space = auto_space(env, m, danger)
        options = {**(LATER_IMPULSES if m >= 3 else {}), **(settings or {})}
        agent = AutoAgent(space, np.random.default_rng(rng.integers(0, 2**63 - 1)), previous=previous,
                          survey=survey, warm=None if warm is None else warm(space), **options)
        results.append(run(env, agent, name=name, budget=budget, progress=progress))
        if results[-1].plan.impulses:
            previous = results[-1].plan
    return results


def _auto(env, rng, maneuvers, return_impulse, danger, budget, progress, name):
    return auto_runs(env, rng, maneuvers, return_impulse, danger, budget, progress, name)


def _nn(env, rng, maneuvers, return_impulse, danger, budget, progress, name):
    from ..rl.agent import NetworkAgent  # (the learning agents import the agents' spaces, not the other way)

    _refuse_return(name, return_impulse)
    return [run(env, NetworkAgent(auto_space(env, maneuvers, danger), rng), name=name, budget=budget,
                progress=progress)]


def _nn_auto(env, rng, maneuvers, return_impulse, danger, budget, progress, name):
    from ..rl.agent import network_starts

    return auto_runs(env, rng, maneuvers, return_impulse, danger, budget, progress, name, settings=WARM_STARTED,
                     warm=network_starts)


register_agent("auto", AutoAgent.summary, _auto, always=True)
register_agent("nn", "a trained neural network's candidate plans, judged by the simulator (milliseconds)", _nn,
               always=True)
register_agent("nn-auto", "auto started from the nn agent's candidates, with a third of auto's evaluations",
               _nn_auto, always=True)
register_agent("baseline", BaselineAgent.summary, _baseline)
register_agent("gs", GridSearchAgent.summary, _gs)
register_agent("gs-ce", "grid search tuned by in-plane cross-entropy", _gs_ce)
for _direction in ("in-track", "in-plane", "out-of-plane"):
    for _timing in ("half", "auto"):
        register_agent(f"ce-{_direction}-{_timing}",
                       f"cross-entropy, {_direction} dv, "
                       + ("half an orbit before the first dangerous conjunction" if _timing == "half"
                          else "epoch optimized"), _ce(_direction, _timing))
register_agent("cmaes", CmaesAgent.summary + ", out-of-plane dv, epoch optimized", _cmaes)


def get_agent(name: str, field: str = "agent") -> AgentSpec:
    """The agent registered as ``name``; a SpaceNavError naming ``field``, the known agents and the
    closest one otherwise."""
    return registered(AGENTS, name, "agent", field)


def optimize_runs(env: Environment, agent: str = DEFAULT_AGENT, *, seed: int = 0, maneuvers: int = 1,
                  return_impulse: bool = False, budget: int | None = None,
                  progress: Progress | None = None) -> list[OptimizeResult]:
    """Every run of ``agent`` on the situation, as :func:`optimize` makes them (its arguments), before
    the best is chosen: for ``auto`` one result per number of impulses 1..M (the learning agents'
    targets, :mod:`spacenav.rl.dataset`), for the CE agents one per seed; the one "no maneuver"
    result when nothing is dangerous."""
    start = time.perf_counter()
    spec = get_agent(agent)
    if not isinstance(maneuvers, int) or maneuvers < 1:
        raise SpaceNavError("must be a whole number >= 1", field="maneuvers", value=maneuvers)
    danger = assess_danger(env)
    if not danger.any and not (spec.always and danger.total_pc > 0.0):
        return [no_danger_result(env, agent, danger, start)]
    return spec.runs(env, np.random.default_rng(seed), maneuvers, return_impulse, danger, budget, progress, agent)


def optimize(env: Environment, agent: str = DEFAULT_AGENT, *, seed: int = 0, maneuvers: int = 1,
             return_impulse: bool = False, budget: int | None = None,
             progress: Progress | None = None) -> OptimizeResult:
    """Find the plan that maximizes the situation's reward with the agent ``agent``.

    Parameters
    ----------
    env : the situation's Environment.
    agent : a name in ``AGENTS``.
    seed : seeds every random choice (same seed, same plan).
    maneuvers : optimized impulses per plan (baseline plans one per dangerous conjunction).
    return_impulse : append the computed return impulse (see ManeuverSpace).
    budget : at most this many plans evaluated per run (checked between iterations).
    progress : called after every iteration with (iteration, best reward, evaluations).

    Returns
    -------
    OptimizeResult: the best feasible plan (never worse than no maneuver), its outcome,
    reward, evaluations, wall time and a message.
    """
    start = time.perf_counter()
    results = optimize_runs(env, agent, seed=seed, maneuvers=maneuvers, return_impulse=return_impulse,
                            budget=budget, progress=progress)
    best = best_of(results)
    if best.stopped.get("no_danger"):
        return best.judged(env.situation)
    if best.plan.impulses and env.propagator.approximates_maneuvers:
        best = best.confirmed(env)
    best.wall_s = time.perf_counter() - start
    return best.judged(env.situation)
