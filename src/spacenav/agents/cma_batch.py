"""Many small CMA-ES searches in lockstep, vectorized over the searches (NumPy).

The update is the standard (mu/mu_w, lambda)-CMA-ES of Hansen's tutorial (N. Hansen, "The
CMA Evolution Strategy: A Tutorial", arXiv:1604.00772, 2016, Table 1 and Fig. 6 defaults:
recombination weights, cumulation c_c / c_sigma, rank-one c_1 and rank-mu c_mu updates, step-size
damping), written once for arrays with a leading search axis S. pycma (``cma``, used by the
``cmaes`` agent and by the reference search ``benchmarks/best_known.py``) does the same for one
search at a time with about a millisecond of bookkeeping per generation; the auto agent runs 10-30
searches of 4-12 coordinates on a cheap model for about a hundred generations, where that
bookkeeping would cost more than the model.

Searches maximize; samples are clipped into the box for evaluation and penalized by their
distance outside it (so the distribution is led back inside). A search stops when its step
(sigma times the largest axis) falls below ``tolx`` or its best reward improved by less than
``tolfun`` over the last ``patience`` generations.
"""

from __future__ import annotations

import numpy as np


class BatchCMA:
    """S CMA-ES searches of one dimension d and population lambda, asked and told together.

    Parameters
    ----------
    mean : (S, d) start means.
    stds : (S, d) initial standard deviation per coordinate (sigma0 = 1, C0 = diag(stds^2)).
    lower, upper : (d,) box.
    rng : the random generator (same seed, same searches).
    popsize : lambda (default 4 + 3 ln d).
    """

    def __init__(self, mean: np.ndarray, stds: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                 rng: np.random.Generator, *, popsize: int | None = None, tolx: float = 1e-9,
                 tolfun: float = 1e-9, patience: int = 20) -> None:
        self.mean = np.array(mean, dtype=float)
        s, d = self.mean.shape
        self.s, self.d = s, d
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        self.rng = rng
        self.lam = int(popsize or 4 + int(3 * np.log(d)))
        mu = self.lam // 2
        w = np.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
        self.weights = w / w.sum()
        self.mu = mu
        self.mueff = 1.0 / np.sum(self.weights**2)
        self.cc = (4 + self.mueff / d) / (d + 4 + 2 * self.mueff / d)
        self.cs = (self.mueff + 2) / (d + self.mueff + 5)
        self.c1 = 2 / ((d + 1.3) ** 2 + self.mueff)
        self.cmu = min(1 - self.c1, 2 * (self.mueff - 2 + 1 / self.mueff) / ((d + 2) ** 2 + self.mueff))
        self.damps = 1 + 2 * max(0.0, np.sqrt((self.mueff - 1) / (d + 1)) - 1) + self.cs
        self.chi_n = np.sqrt(d) * (1 - 1 / (4 * d) + 1 / (21 * d**2))
        self.sigma = np.ones(s)
        self.cov = np.einsum("si,ij->sij", np.asarray(stds, float) ** 2, np.eye(d))
        self.pc = np.zeros((s, d))
        self.ps = np.zeros((s, d))
        self.generation = 0
        self.tolx, self.tolfun, self.patience = float(tolx), float(tolfun), int(patience)
        self.active = np.ones(s, dtype=bool)
        self.best_x = self.mean.copy()
        self.best_reward = np.full(s, -np.inf)
        self._history: list[np.ndarray] = []
        self._y: np.ndarray | None = None
        self._decompose()

    def _decompose(self, rows: np.ndarray | None = None) -> None:
        """Eigen-decomposition of the covariances of ``rows`` (default all): axes (S, d) and basis
        (S, d, d), columns eigenvectors."""
        if rows is None:
            self.axes, self.basis = np.empty((self.s, self.d)), np.empty((self.s, self.d, self.d))
            rows = np.arange(self.s)
        cov = self.cov[rows]
        values, vectors = np.linalg.eigh(0.5 * (cov + np.swapaxes(cov, 1, 2)))
        self.axes[rows] = np.sqrt(np.clip(values, 1e-300, None))
        self.basis[rows] = vectors

    def ask(self) -> np.ndarray:
        """Samples (S_active, lambda, d) of the active searches (unclipped)."""
        z = self.rng.standard_normal((self.s, self.lam, self.d))  # every search's: the same stream
        act = self.active
        y = (z[act] * self.axes[act, None, :]) @ np.swapaxes(self.basis[act], 1, 2)  # B D z per sample
        self._y = y
        self._x = self.mean[act, None, :] + self.sigma[act, None, None] * y
        return self._x

    def clipped(self, x: np.ndarray) -> np.ndarray:
        return np.clip(x, self.lower, self.upper)

    def tell(self, rewards: np.ndarray) -> None:
        """Rewards (S_active, lambda) of the last ask's samples, evaluated at their clipped points."""
        act = np.nonzero(self.active)[0]
        x, y = self._x, self._y
        r = np.where(np.isfinite(rewards), rewards, -np.inf)
        outside = np.linalg.norm(x - self.clipped(x), axis=-1)
        finite_min = np.where(np.isfinite(r), r, np.inf).min(axis=1, keepdims=True)
        base = np.where(np.isfinite(r), r, np.where(np.isfinite(finite_min), finite_min, 0.0) - 1e6)
        score = base - (1.0 + np.abs(base)) * (outside + outside**2)
        k = np.argmax(r, axis=1)
        top = r[np.arange(len(act)), k]
        better = top > self.best_reward[act]
        self.best_reward[act[better]] = top[better]
        self.best_x[act[better]] = self.clipped(x[better, k[better]])
        order = np.argsort(-score, axis=1, kind="stable")[:, : self.mu]
        y_sel = np.take_along_axis(y, order[..., None], axis=1)  # (A, mu, d)
        y_w = self.weights @ y_sel  # (A, d)
        sigma = self.sigma[act]
        self.mean[act] = self.mean[act] + sigma[:, None] * y_w
        # C^-1/2 y_w = B D^-1 B^T y_w
        basis, axes = self.basis[act], self.axes[act]
        inv_half_y = (basis @ ((y_w[:, None, :] @ basis)[:, 0] / axes)[..., None])[..., 0]
        ps = (1 - self.cs) * self.ps[act] + np.sqrt(self.cs * (2 - self.cs) * self.mueff) * inv_half_y
        norm_ps = np.linalg.norm(ps, axis=1)
        damped = norm_ps / np.sqrt(1 - (1 - self.cs) ** (2 * (self.generation + 1)))
        h_sig = damped < (1.4 + 2 / (self.d + 1)) * self.chi_n
        pc = (1 - self.cc) * self.pc[act] + h_sig[:, None] * np.sqrt(self.cc * (2 - self.cc) * self.mueff) * y_w
        rank_mu = np.swapaxes(y_sel * self.weights[None, :, None], 1, 2) @ y_sel
        delta = (1 - h_sig) * self.cc * (2 - self.cc)
        cov = ((1 - self.c1 - self.cmu + self.c1 * delta)[:, None, None] * self.cov[act]
               + self.c1 * pc[:, :, None] * pc[:, None, :] + self.cmu * rank_mu)
        self.ps[act], self.pc[act], self.cov[act] = ps, pc, cov
        self.sigma[act] = sigma * np.exp(np.minimum(1.0, (self.cs / self.damps) * (norm_ps / self.chi_n - 1)))
        self._decompose(act)
        self.generation += 1
        self._history.append(self.best_reward.copy())
        # stopping
        small = self.sigma * self.axes.max(axis=1) < self.tolx
        stalled = np.zeros(self.s, dtype=bool)
        if len(self._history) > self.patience:
            old = self._history[-1 - self.patience]
            stalled = (self.best_reward - old) <= self.tolfun * np.maximum(1.0, np.abs(self.best_reward))
        self.active &= ~(small | stalled)

    def stop(self) -> bool:
        return not self.active.any()


__all__ = ["BatchCMA"]
