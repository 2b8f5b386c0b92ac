"""Cross-entropy (CE) maneuver optimization (the paper's method; de Boer et al. 2005,
"A tutorial on the cross-entropy method", Ann. Oper. Res. 134; Rubinstein & Kroese 2004,
"The Cross-Entropy Method", §8 for continuous optimization with a multivariate normal).

Each iteration samples ``population`` decision vectors from a Gaussian N(mean, C) (in the
normalized units of :class:`~spacenav.agents.space.ManeuverSpace`), keeps the ``elite``
best, and moves the distribution towards them with a learning rate lr:

    mean <- (1 - lr) mean + lr mean(elite)
    C    <- (1 - lr) C    + lr cov(elite)          (covariance="full", the default)
    sigma <- (1 - lr) sigma + lr std(elite)         (covariance="diagonal", the paper's form)

then C *= decay^2 (sigma *= decay). It stops after ``iterations`` or when every standard
deviation is below ``sigma_min``. The full covariance follows the correlated ridges of the
reward (e.g. burn epoch against radial dv) that the diagonal form cannot, and with "auto"
timing each epoch starts with a spread of ``epoch_sigma0_periods`` orbital periods around the
"half" rule's epoch instead of a fraction of the whole window. Defaults chosen by experiment
(docs/agents.md, ``tools/tune_ce.py``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..constants import SECONDS_PER_DAY
from .base import Agent
from .space import ManeuverSpace

COVARIANCES = ("full", "diagonal")


class CrossEntropyAgent(Agent):
    """CE over a :class:`ManeuverSpace`; ``mean0`` overrides the initial mean (e.g. a GS result)."""

    summary = "cross-entropy method"

    def __init__(self, space: ManeuverSpace, rng: np.random.Generator, *, population: int = 96,
                 elite_fraction: float = 0.08, learning_rate: float = 0.5, sigma0: float = 0.5,
                 epoch_sigma0_periods: float = 0.25, sigma_decay: float = 0.97, sigma_min: float = 2e-3,
                 iterations: int = 30, covariance: str = "full", mean0: np.ndarray | None = None) -> None:
        super().__init__(space, rng)
        if covariance not in COVARIANCES:
            raise ValueError(f"covariance must be one of {', '.join(COVARIANCES)}, got {covariance!r}")
        self.population = int(population)
        self.n_elite = max(2, round(elite_fraction * population))
        self.learning_rate = float(learning_rate)
        self.covariance = covariance
        self.mean = np.array(space.initial() if mean0 is None else mean0, dtype=float)
        sigma = np.full(space.dim, float(sigma0))
        if space.timing == "auto":  # epochs are fractions of the window: a spread in periods
            lo, hi = space.window
            window_s = max(hi - lo, 1e-12) * SECONDS_PER_DAY
            sigma[: space.maneuvers] = min(epoch_sigma0_periods * space.period_s / window_s, 0.5)
        self.cov = np.diag(sigma**2)
        self.sigma_decay = float(sigma_decay)
        self.sigma_min = float(sigma_min)
        self.iterations = int(iterations)
        self.iteration = 0
        self.lower, self.upper = space.bounds()

    @property
    def sigma(self) -> np.ndarray:
        """Standard deviations (dim,) of the sampling distribution."""
        return np.sqrt(np.diag(self.cov))

    def _factor(self) -> np.ndarray:
        """A square root L of the covariance (C = L L^T), robust to a singular C."""
        values, vectors = np.linalg.eigh(0.5 * (self.cov + self.cov.T))
        return vectors * np.sqrt(np.clip(values, 0.0, None))

    def ask(self) -> np.ndarray:
        z = self.rng.standard_normal((self.population, self.space.dim))
        x = self.mean + z @ self._factor().T
        x[0] = self.mean  # the current mean is always evaluated
        return np.clip(x, self.lower, self.upper)

    def tell(self, x: np.ndarray, rewards: np.ndarray) -> None:
        super().tell(x, rewards)
        order = np.argsort(-rewards, kind="stable")[: self.n_elite]
        elite = x[order][np.isfinite(rewards[order])]
        if len(elite) >= 2:
            lr = self.learning_rate
            self.mean = (1 - lr) * self.mean + lr * elite.mean(axis=0)
            if self.covariance == "full":
                self.cov = (1 - lr) * self.cov + lr * np.atleast_2d(np.cov(elite.T, bias=True))
            else:
                self.cov = np.diag(((1 - lr) * self.sigma + lr * elite.std(axis=0)) ** 2)
        self.cov = self.cov * self.sigma_decay**2
        self.iteration += 1

    def stop(self) -> dict[str, Any]:
        if self.iteration >= self.iterations:
            return {"iterations": self.iteration}
        if np.all(self.sigma < self.sigma_min):
            return {"sigma_min": self.sigma_min}
        return {}
