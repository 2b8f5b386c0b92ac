"""The ``nn`` agent: the policy network's candidate plans, judged by the simulator.

One observation (:class:`~spacenav.rl.observation.Observer`), one forward pass of the network
(:class:`~spacenav.rl.policy.PolicyNetwork`: ``hypotheses`` candidates for each head of at most
M impulses), then two true evaluations, each one ``Environment.evaluate`` call:

1. every candidate at the dv scale factors of the default agent's ``LADDER`` (a candidate just short
   of a threshold may be just past it at 1 % or 3 % more dv); for M >= 2 each one-impulse candidate
   also with its exact return burn (:func:`with_returns`, the default agent's burn + return pairs);
2. the best at the ``POLISH`` factors (0.85-1.15) of its common magnitude (a Pc just meeting its
   threshold).

That is ~120 plans for M >= 2 (16 candidates and 8 returns x 4 rungs + 23) in a few milliseconds. The plan
returned is the best evaluated, never worse than "no maneuver" (the optimization loop's first
candidate). The network is the shipped one (:func:`spacenav.rl.policy.shipped_network`) unless
another is given (:func:`use_network`, or ``NetworkAgent(..., network=)``).
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from ..agents.auto import LADDER, POLISH, scaled
from ..agents.base import Agent
from ..agents.space import ManeuverSpace
from ..constants import SECONDS_PER_DAY
from ..core import kepler
from .observation import Observer
from .policy import PolicyNetwork, shipped_network

_network: PolicyNetwork | None = None


def use_network(network: PolicyNetwork | str | Path | None) -> PolicyNetwork | None:
    """Make ``network`` (a PolicyNetwork or its file; None: the shipped one) the one the ``nn`` agent
    uses in this process; returns the one set before (None: the shipped one)."""
    global _network
    previous = _network
    _network = network if network is None or isinstance(network, PolicyNetwork) else PolicyNetwork.load(network)
    return previous


#: the environment variable naming a model file for the nn agents (``--model``; batch workers inherit it)
MODEL_VARIABLE = "SPACENAV_MODEL"


def current_network() -> PolicyNetwork:
    """The network the ``nn`` agents use: :func:`use_network`'s, else the file ``$SPACENAV_MODEL``
    names, else the shipped one."""
    if _network is not None:
        return _network
    path = os.environ.get(MODEL_VARIABLE)
    return _network_file(path) if path else shipped_network()


@cache
def _network_file(path: str) -> PolicyNetwork:
    return PolicyNetwork.load(path)


def with_returns(space: ManeuverSpace, x: np.ndarray) -> np.ndarray:
    """For M >= 2: each one-impulse row of x (N, dim) also with its exact return, minus its dv as
    late as a whole number of the new orbit's periods allows in the window (a, e, i, Omega, omega
    restored; the phase shift kept: auto's burn + return pairs); returns x with those rows added."""
    m = space.maneuvers
    if m < 2 or len(x) == 0:
        return x
    dv = x[:, m:].reshape(len(x), m, 3)
    single = np.count_nonzero(np.linalg.norm(dv, axis=2), axis=1) == 1
    if not single.any():
        return x
    plans = space.decode(x[single])
    k = np.argmax(np.linalg.norm(plans.dv_rtn_mps, axis=2), axis=1)
    rows = np.arange(len(k))
    epoch, burn = plans.epoch_mjd2000[rows, k], plans.dv_rtn_mps[rows, k]
    one = type(plans)(epoch[:, None], burn[:, None])
    _, _, post = space.env.burn_states(one)
    mu = space.env.situation.model.mu
    a = kepler.rv_to_elements(post[:, 0, :3], post[:, 0, 3:], mu)[:, 0]
    period_d = np.where(a > 0, kepler.orbital_period(np.abs(a), mu), np.inf) / SECONDS_PER_DAY
    lo, hi = space.window
    whole = np.floor((hi - epoch) / period_d)
    ok = np.isfinite(whole) & (whole >= 1)
    span = max(hi - lo, 1e-12)
    out = np.zeros((int(ok.sum()), space.dim))
    out[:, :m] = 1.0
    out[:, 0] = (epoch[ok] - lo) / span
    out[:, 1] = (epoch[ok] + whole[ok] * period_d[ok] - lo) / span
    out[:, m: m + 3] = burn[ok] / space.dv_scale
    out[:, m + 3: m + 6] = -burn[ok] / space.dv_scale
    return np.concatenate([x, out])


def network_starts(space: ManeuverSpace, network: PolicyNetwork | None = None) -> np.ndarray:
    """The network's candidate plans for ``space``'s situation as its decision vectors (C, dim), and for
    M >= 2 each one-impulse candidate with its exact return (:func:`with_returns`): the ``nn``
    agent's candidates and ``nn-auto``'s warm starts. ``network``: default :func:`current_network`."""
    network = network if network is not None else current_network()
    observer = Observer(space.env, space.maneuvers)
    return with_returns(space, network.candidate_vectors(observer, observer.observe(), space))


class NetworkAgent(Agent):
    """The policy network's candidates on an out-of-plane, auto-timed space of M impulses (see the
    module's docstring). ``network``: default :func:`current_network`; ``starts``: decision vectors
    (N, dim) to judge in the network's place (another policy's plan, e.g. benchmarks/bench_ppo.py's)."""

    summary = "a trained neural network's candidate plans, judged by the simulator (milliseconds)"

    def __init__(self, space: ManeuverSpace, rng: np.random.Generator, *, network: PolicyNetwork | None = None,
                 starts: np.ndarray | None = None) -> None:
        super().__init__(space, rng)
        if starts is not None:
            self.start_x = np.atleast_2d(np.asarray(starts, dtype=float))
        else:
            self.start_x = network_starts(space, network if network is not None else current_network())
        self.stage = "ladder"

    def ask(self) -> np.ndarray:
        if self.stage == "ladder":
            return scaled(self.space, self.start_x, LADDER)
        return scaled(self.space, self.best_x[None], POLISH)

    def tell(self, x: np.ndarray, rewards: np.ndarray) -> None:
        super().tell(x, rewards)
        self.stage = "polish" if self.stage == "ladder" and self.best_x is not None else "done"

    def stop(self) -> dict[str, Any]:
        return {"stage": "done"} if self.stage == "done" else {}


__all__ = ["MODEL_VARIABLE", "NetworkAgent", "current_network", "network_starts", "use_network", "with_returns"]
