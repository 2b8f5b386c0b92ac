"""Cross-entropy (CE) maneuver optimization (the paper's method; de Boer et al. 2005,
"A tutorial on the cross-entropy method", Ann. Oper. Res. 134).

Each iteration samples ``population`` decision vectors from a Gaussian N(mean, sigma^2)
(diagonal, in the normalized units of :class:`~spacenav.agents.space.ManeuverSpace`),
keeps the ``elite`` best, and moves the distribution towards them with a learning
rate: mean <- (1 - lr) mean + lr mean(elite), sigma <- (1 - lr) sigma + lr std(elite),
then sigma *= decay. It stops after ``iterations`` or when every sigma is below
``sigma_min``. Defaults chosen by experiment (docs/benchmark.md).
"""

from __future__ import annotations

import numpy as np

from .base import Agent
from .space import ManeuverSpace


class CrossEntropyAgent(Agent):
    """CE over a :class:`ManeuverSpace`; ``mean0`` overrides the initial mean (e.g. a GS result)."""

    summary = "cross-entropy method"

    def __init__(self, space: ManeuverSpace, rng: np.random.Generator, *, population: int = 64,
                 elite_fraction: float = 0.15, learning_rate: float = 0.7, sigma0: float = 0.5,
                 sigma_decay: float = 0.97, sigma_min: float = 2e-3, iterations: int = 30,
                 mean0: np.ndarray | None = None) -> None:
        super().__init__(space, rng)
        self.population = int(population)
        self.n_elite = max(2, round(elite_fraction * population))
        self.learning_rate = float(learning_rate)
        self.mean = np.array(space.initial() if mean0 is None else mean0, dtype=float)
        self.sigma = np.full(space.dim, float(sigma0))
        if space.timing == "auto":
            self.sigma[: space.maneuvers] = min(sigma0, 0.3)
        self.sigma_decay = float(sigma_decay)
        self.sigma_min = float(sigma_min)
        self.iterations = int(iterations)
        self.iteration = 0
        self.lower, self.upper = space.bounds()

    def ask(self) -> np.ndarray:
        x = self.mean + self.sigma * self.rng.standard_normal((self.population, self.space.dim))
        x[0] = self.mean  # the current mean is always evaluated
        return np.clip(x, self.lower, self.upper)

    def tell(self, x: np.ndarray, rewards: np.ndarray) -> None:
        super().tell(x, rewards)
        order = np.argsort(-rewards, kind="stable")[: self.n_elite]
        elite = x[order][np.isfinite(rewards[order])]
        if len(elite) >= 2:
            lr = self.learning_rate
            self.mean = (1 - lr) * self.mean + lr * elite.mean(axis=0)
            self.sigma = (1 - lr) * self.sigma + lr * elite.std(axis=0)
        self.sigma *= self.sigma_decay
        self.iteration += 1

    def stop(self) -> bool:
        return self.iteration >= self.iterations or bool(np.all(self.sigma < self.sigma_min))
