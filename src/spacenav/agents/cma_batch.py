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

import numba
import numpy as np


@numba.njit(cache=True)
def _tell(act, x, y, rewards, lower, upper, weights, mueff, cs, cc, c1, cmu, damps, chi_n, generation,
          mean, sigma, ps, pc, cov, axes, basis, best_reward, best_x):
    """One generation's update of the searches ``act`` (A,) from samples x, y (A, lambda, d) (x = mean
    + sigma y, unclipped) and their rewards (A, lambda), in place (Hansen 2016, Table 1 and Fig. 6).
    Samples outside the box score their clipped point's reward less (1 + |reward|) (o + o^2), o
    their distance outside; a non-finite reward ranks below every finite one."""
    n_act, lam, d = x.shape
    mu = weights.shape[0]
    score = np.empty(lam)
    y_w = np.empty(d)
    half = np.empty(d)
    sym = np.empty((d, d))
    h_ps = np.sqrt(cs * (2.0 - cs) * mueff)
    h_pc = np.sqrt(cc * (2.0 - cc) * mueff)
    for a in range(n_act):
        s = act[a]
        finite_min = np.inf
        best, k_best = -np.inf, 0
        for i in range(lam):
            r = rewards[a, i]
            if np.isfinite(r):
                finite_min = min(finite_min, r)
                if r > best:
                    best, k_best = r, i
        fallback = (finite_min if np.isfinite(finite_min) else 0.0) - 1e6
        for i in range(lam):
            out2 = 0.0
            for j in range(d):
                o = x[a, i, j] - min(max(x[a, i, j], lower[j]), upper[j])
                out2 += o * o
            out = np.sqrt(out2)
            base = rewards[a, i] if np.isfinite(rewards[a, i]) else fallback
            score[i] = base - (1.0 + abs(base)) * (out + out * out)
        if best > best_reward[s]:
            best_reward[s] = best
            for j in range(d):
                best_x[s, j] = min(max(x[a, k_best, j], lower[j]), upper[j])
        order = np.argsort(-score, kind="mergesort")[:mu]  # stable: ties keep the sample order
        for j in range(d):
            acc = 0.0
            for m in range(mu):
                acc += weights[m] * y[a, order[m], j]
            y_w[j] = acc
        for j in range(d):
            mean[s, j] += sigma[s] * y_w[j]
        # C^-1/2 y_w = B D^-1 B^T y_w
        for j in range(d):
            acc = 0.0
            for i in range(d):
                acc += y_w[i] * basis[s, i, j]
            half[j] = acc / axes[s, j]
        norm2 = 0.0
        for i in range(d):
            acc = 0.0
            for j in range(d):
                acc += basis[s, i, j] * half[j]
            ps[s, i] = (1.0 - cs) * ps[s, i] + h_ps * acc
            norm2 += ps[s, i] * ps[s, i]
        norm_ps = np.sqrt(norm2)
        damped = norm_ps / np.sqrt(1.0 - (1.0 - cs) ** (2 * (generation + 1)))
        h_sig = 1.0 if damped < (1.4 + 2.0 / (d + 1)) * chi_n else 0.0
        for j in range(d):
            pc[s, j] = (1.0 - cc) * pc[s, j] + h_sig * h_pc * y_w[j]
        keep = 1.0 - c1 - cmu + c1 * (1.0 - h_sig) * cc * (2.0 - cc)
        for i in range(d):
            for j in range(d):
                rank_mu = 0.0
                for m in range(mu):
                    rank_mu += weights[m] * y[a, order[m], i] * y[a, order[m], j]
                cov[s, i, j] = keep * cov[s, i, j] + c1 * pc[s, i] * pc[s, j] + cmu * rank_mu
        sigma[s] *= np.exp(min(1.0, (cs / damps) * (norm_ps / chi_n - 1.0)))
        for i in range(d):
            for j in range(d):
                sym[i, j] = 0.5 * (cov[s, i, j] + cov[s, j, i])
        values, vectors = np.linalg.eigh(sym)
        for j in range(d):
            axes[s, j] = np.sqrt(max(values[j], 1e-300))
            for i in range(d):
                basis[s, i, j] = vectors[i, j]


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

    def _decompose(self) -> None:
        """Eigen-decomposition of the start covariances (``_tell`` updates it each generation)."""
        values, vectors = np.linalg.eigh(0.5 * (self.cov + np.swapaxes(self.cov, 1, 2)))
        self.axes = np.sqrt(np.clip(values, 1e-300, None))  # (S, d)
        self.basis = np.ascontiguousarray(vectors)  # (S, d, d), columns eigenvectors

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
        _tell(act, self._x, self._y, np.ascontiguousarray(rewards, dtype=np.float64), self.lower, self.upper,
              self.weights, self.mueff, self.cs, self.cc, self.c1, self.cmu, self.damps, self.chi_n, self.generation,
              self.mean, self.sigma, self.ps, self.pc, self.cov, self.axes, self.basis, self.best_reward, self.best_x)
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
