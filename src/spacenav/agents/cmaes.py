"""CMA-ES (Hansen 2016, "The CMA Evolution Strategy: A Tutorial") through the ``cma``
library (pycma), on the same decision space as the CE agents — beyond the paper."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

with warnings.catch_warnings():  # pycma warns when matplotlib (its optional plotting) is absent
    warnings.simplefilter("ignore")
    import cma

from .base import Agent
from .space import ManeuverSpace


class CmaesAgent(Agent):
    """pycma's ask/tell in our ask/tell: one ``ask`` = one CMA-ES generation."""

    summary = "CMA-ES (pycma)"

    def __init__(self, space: ManeuverSpace, rng: np.random.Generator, *, sigma0: float = 0.3,
                 population: int | None = None, max_evaluations: int = 2000) -> None:
        super().__init__(space, rng)
        lower, upper = space.bounds()
        options = {"bounds": [list(lower), list(upper)], "seed": int(rng.integers(1, 2**31 - 1)),
                   "maxfevals": int(max_evaluations), "verbose": -9, "tolx": 1e-4, "tolfun": 1e-6}
        if population is not None:
            options["popsize"] = int(population)
        x0 = np.clip(space.initial(), lower + 1e-9, upper - 1e-9)
        if space.dim == 1:  # pycma needs at least two dimensions: optimize a padded vector
            x0 = np.append(x0, 0.0)
            options["bounds"] = [[*lower, -1.0], [*upper, 1.0]]
        self.es = cma.CMAEvolutionStrategy(list(x0), sigma0, options)
        self._asked: list | None = None

    def ask(self) -> np.ndarray:
        self._asked = self.es.ask()
        return np.array(self._asked)[:, : self.space.dim]

    def tell(self, x: np.ndarray, rewards: np.ndarray) -> None:
        super().tell(x, rewards)
        finite = np.where(np.isfinite(rewards), rewards, np.nanmin(np.where(np.isfinite(rewards), rewards, 0)) - 1e6)
        self.es.tell(self._asked, list(-finite))  # pycma minimizes

    def stop(self) -> dict[str, Any]:
        return dict(self.es.stop())  # pycma's own termination criteria, e.g. {"tolfun": 1e-11}
