"""Several CMA-ES searches side by side, asked and told together (pycma; Hansen 2016, "The CMA
Evolution Strategy: A Tutorial"; IPOP restarts: Auger & Hansen 2005, "A restart CMA evolution
strategy with increasing population size").

One round asks every live search for its generation and concatenates them, so the environment
evaluates all of them in ONE call (the per-call set-up of ``Environment.evaluate`` is paid once,
not once per search). A search that stops (pycma's own criteria, or its evaluation share) is
restarted by a caller-given rule, e.g. IPOP (population doubled, new start) or retired.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

with warnings.catch_warnings():  # pycma warns when matplotlib (its optional plotting) is absent
    warnings.simplefilter("ignore")
    import cma


@dataclass
class Start:
    """Where one search starts: the mean x0 (dim,) and the initial standard deviation of each
    coordinate stds (dim,) (pycma's sigma0 = 1 times CMA_stds), in the caller's coordinates."""

    x0: np.ndarray
    stds: np.ndarray
    popsize: int | None = None


#: restart(search index, restarts so far, its best x or None, its last popsize) -> a new Start, or None
Restart = Callable[[int, int, np.ndarray | None, int], Start | None]


@dataclass
class _Search:
    es: object
    asked: list = field(default_factory=list)
    best_x: np.ndarray | None = None
    best_reward: float = -np.inf
    restarts: int = 0
    evaluations: int = 0


class CmaPool:
    """Maximize a reward with several pycma searches asked and told together.

    Parameters
    ----------
    starts : one :class:`Start` per search.
    lower, upper : (dim,) box of the coordinates: samples are clipped into it for evaluation and
        penalized for the distance outside it.
    rng : seeds each search (one draw per search and restart).
    restart : called when a search stops; its Start replaces it, None retires it.
    tolfun, tolx : pycma's stopping tolerances (reward units, coordinate units).
    max_evaluations : per search and restart (pycma's maxfevals), None = pycma's default.
    """

    def __init__(self, starts: list[Start], lower: np.ndarray, upper: np.ndarray, rng: np.random.Generator, *,
                 restart: Restart | None = None, tolfun: float = 1e-9, tolx: float = 1e-7,
                 max_evaluations: int | None = None) -> None:
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        self.dim = self.lower.size
        self.rng = rng
        self.restart = restart
        self.tolfun = float(tolfun)
        self.tolx = float(tolx)
        self.max_evaluations = max_evaluations
        self.searches: list[_Search | None] = [self._make(s) for s in starts]
        self.best_x: np.ndarray | None = None
        self.best_reward = -np.inf

    # pycma needs at least two coordinates: a one-dimensional problem gets a dummy one
    def _pad(self, x: np.ndarray, value: float = 0.0) -> np.ndarray:
        return np.append(x, value) if self.dim == 1 else np.asarray(x, dtype=float)

    def _make(self, start: Start) -> _Search:
        lo, hi = self._pad(self.lower, -1.0), self._pad(self.upper, 1.0)
        span = hi - lo
        x0 = np.clip(self._pad(start.x0), lo + 1e-9 * span, hi - 1e-9 * span)
        stds = np.maximum(self._pad(start.stds, 0.3), 1e-12)
        options = {"CMA_stds": list(stds), "seed": int(self.rng.integers(1, 2**31 - 1)),
                   "verbose": -9, "tolfun": self.tolfun, "tolx": self.tolx, "tolfunhist": self.tolfun,
                   "tolstagnation": 1000}
        if start.popsize is not None:
            options["popsize"] = int(start.popsize)
        if self.max_evaluations is not None:
            options["maxfevals"] = int(self.max_evaluations)
        return _Search(cma.CMAEvolutionStrategy(list(x0), 1.0, options))

    @property
    def live(self) -> int:
        return sum(s is not None for s in self.searches)

    def ask(self) -> tuple[np.ndarray, np.ndarray]:
        """(x (P, dim), search index (P,)) of one generation of every live search."""
        xs, owner = [], []
        for k, search in enumerate(self.searches):
            if search is None:
                continue
            search.asked = search.es.ask()
            xs.append(np.clip(np.array(search.asked)[:, : self.dim], self.lower, self.upper))
            owner.append(np.full(len(search.asked), k))
        if not xs:
            return np.zeros((0, self.dim)), np.zeros(0, dtype=int)
        return np.concatenate(xs), np.concatenate(owner)

    def tell(self, x: np.ndarray, owner: np.ndarray, rewards: np.ndarray) -> None:
        """Rewards (P,) of the last ask (-inf: infeasible); stopped searches are restarted or retired."""
        for k, search in enumerate(self.searches):
            if search is None:
                continue
            mine = owner == k
            r = rewards[mine]
            search.evaluations += int(mine.sum())
            if r.size and np.max(r) > search.best_reward:
                j = int(np.argmax(r))
                search.best_reward, search.best_x = float(r[j]), np.array(x[mine][j])
            if r.size and np.max(r) > self.best_reward:
                j = int(np.argmax(r))
                self.best_reward, self.best_x = float(r[j]), np.array(x[mine][j])
            finite = np.isfinite(r)
            worst = np.min(r[finite]) if finite.any() else 0.0
            cost = -np.where(finite, r, worst - 1e6 - abs(worst))  # pycma minimizes
            # samples outside the box were evaluated at the nearest point inside: a penalty growing
            # with the distance outside leads the search back (pycma's own bound handling costs more
            # per sample than an evaluation)
            asked = np.array(search.asked)[:, : self.dim]
            outside = np.linalg.norm(asked - np.clip(asked, self.lower, self.upper), axis=1)
            search.es.tell(search.asked, list(cost + (1.0 + np.abs(cost)) * (outside + outside**2)))
            if search.es.stop():
                self._stopped(k, search)

    def _stopped(self, k: int, search: _Search) -> None:
        start = None
        if self.restart is not None:
            start = self.restart(k, search.restarts, search.best_x, int(search.es.popsize))
        if start is None:
            self.searches[k] = None
            return
        new = self._make(start)
        new.restarts = search.restarts + 1
        new.best_x, new.best_reward = search.best_x, search.best_reward
        new.evaluations = search.evaluations
        self.searches[k] = new

    def stop(self) -> bool:
        return self.live == 0


__all__ = ["CmaPool", "Restart", "Start"]
