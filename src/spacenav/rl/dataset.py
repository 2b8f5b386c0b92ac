"""The network's training data: situations, their observations, and the default agent's plans.

For each situation (:func:`spacenav.rl.situations.training_situations`) ``auto`` plans with 1 and 2
impulses (one run, :func:`spacenav.agents.optimize_runs`: its 1-impulse answer is the start of the
2-impulse search) and the record keeps

- the one-decision observation (:func:`spacenav.rl.observation.observe`);
- each plan as :data:`IMPULSE_FIELDS` per impulse (:func:`impulse_targets`): the burn's epoch in
  orbits after the window's start, log10 of its |dv| over the dv scale, and its RTN unit direction;
  a 2-impulse plan that needs only one impulse has the other marked absent;
- the plans' rewards, the unmaneuvered reward and the evaluations ``auto`` spent.

:func:`build_dataset` makes the records in parallel (one process per core; each situation comes from
its own generator, so the result does not depend on the number of workers), with a progress bar;
:class:`Dataset` writes and reads them as one ``.npz`` file.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..constants import SECONDS_PER_DAY
from ..model import ManeuverPlan, Situation
from .policy import ABSENT_LOG10_DV, HEADS, IMPULSE_FIELDS


def impulse_targets(plan: ManeuverPlan, maneuvers: int, window_start_mjd2000: float, period_s: float,
                    dv_scale: float) -> tuple[np.ndarray, np.ndarray]:
    """A plan as (targets (maneuvers, 5) of IMPULSE_FIELDS, present (maneuvers,) bool), impulses in
    epoch order; absent ones at the last present epoch with ABSENT_LOG10_DV."""
    out = np.zeros((maneuvers, len(IMPULSE_FIELDS)))
    present = np.zeros(maneuvers, dtype=bool)
    impulses = sorted((i for i in plan.impulses if np.linalg.norm(i.dv_rtn_mps) > 0), key=lambda i: i.epoch_mjd2000)
    for j, imp in enumerate(impulses[:maneuvers]):
        dv = np.asarray(imp.dv_rtn_mps, dtype=float)
        norm = float(np.linalg.norm(dv))
        out[j] = [(imp.epoch_mjd2000 - window_start_mjd2000) * SECONDS_PER_DAY / period_s,
                  np.log10(norm / dv_scale), *(dv / norm)]
        present[j] = True
    for j in range(len(impulses[:maneuvers]), maneuvers):
        out[j, 0] = out[j - 1, 0] if j else 0.0
        out[j, 1] = ABSENT_LOG10_DV
    return out, present


@dataclass
class Dataset:
    """Records of N situations.

    observations : (N, OBSERVATION_SIZE) float32.
    targets : {M: (N, M, 5)} the M-impulse plans (IMPULSE_FIELDS) for M in HEADS.
    present : {M: (N, M) bool}.
    rewards : {M: (N,)} their rewards; ``reward_none`` (N,) the unmaneuvered one.
    evaluations : (N,) plans ``auto`` evaluated (both runs).
    names : (N,) situation names; ``seed`` the data set's seed.
    """

    observations: np.ndarray
    targets: dict[int, np.ndarray]
    present: dict[int, np.ndarray]
    rewards: dict[int, np.ndarray]
    reward_none: np.ndarray
    evaluations: np.ndarray
    names: np.ndarray
    seed: int = 0
    about: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.observations.shape[0])

    def save(self, path: str | Path) -> None:
        arrays = {"observations": self.observations, "reward_none": self.reward_none,
                  "evaluations": self.evaluations, "names": self.names, "seed": np.array(self.seed)}
        for m in HEADS:
            arrays[f"targets{m}"], arrays[f"present{m}"] = self.targets[m], self.present[m]
            arrays[f"rewards{m}"] = self.rewards[m]
        np.savez_compressed(path, **arrays)

    @classmethod
    def load(cls, path: str | Path) -> Dataset:
        with np.load(path) as f:
            return cls(f["observations"], {m: f[f"targets{m}"] for m in HEADS}, {m: f[f"present{m}"] for m in HEADS},
                       {m: f[f"rewards{m}"] for m in HEADS}, f["reward_none"], f["evaluations"], f["names"],
                       int(f["seed"]))


def concatenate(parts: list[Dataset]) -> Dataset:
    """One data set of the records of ``parts``, in order (the first part's seed)."""
    return Dataset(np.concatenate([p.observations for p in parts]),
                   {m: np.concatenate([p.targets[m] for p in parts]) for m in HEADS},
                   {m: np.concatenate([p.present[m] for p in parts]) for m in HEADS},
                   {m: np.concatenate([p.rewards[m] for p in parts]) for m in HEADS},
                   np.concatenate([p.reward_none for p in parts]), np.concatenate([p.evaluations for p in parts]),
                   np.concatenate([p.names for p in parts]), parts[0].seed)


def plan_record(situation: Situation, seed: int = 0) -> dict:
    """One situation's record: its observation and ``auto``'s 1- and 2-impulse plans (see the
    module's docstring)."""
    from ..agents import optimize_runs
    from ..engine import Environment
    from .observation import Observer

    env = Environment(situation)
    observer = Observer(env, max(HEADS))
    results = optimize_runs(env, "auto", seed=seed, maneuvers=max(HEADS))
    lo = situation.maneuver_window[0]
    record = {"observation": observer.observe(), "name": situation.name,
              "reward_none": float(env.evaluate(None).reward[0]),
              "evaluations": int(sum(r.evaluations for r in results))}
    best = -np.inf
    for m in HEADS:  # the best plan with at most m impulses (no run: "no maneuver")
        mine = [r for r in results if len(r.plan.impulses) <= m]
        chosen = max(mine, key=lambda r: r.reward) if mine else results[0]
        plan = chosen.plan if mine else ManeuverPlan()
        best = max(best, chosen.reward if mine else record["reward_none"])
        record[f"targets{m}"], record[f"present{m}"] = impulse_targets(plan, m, lo, observer.period_s,
                                                                       observer.dv_scale)
        record[f"rewards{m}"] = best
    return record


def _record_job(job: tuple[str, int, int, int]) -> dict:
    from .situations import draw_situation

    kind, seed, k, agent_seed = job
    situation = draw_situation(kind, np.random.default_rng([seed, k]), name=f"{kind}-{seed}-{k}")
    return plan_record(situation, agent_seed)


def _single_threaded() -> None:
    for var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = "1"


def build_dataset(seed: int, count: int, *, kinds: tuple[str, ...] = ("paper", "cdm-like"), workers: int = 1,
                  first: int = 0, progress: Callable[[int, int], None] | None = None) -> Dataset:
    """Records of ``count`` situations k = first, ..., first + count - 1 (situation k of kind
    ``kinds[k % len(kinds)]`` drawn from ``default_rng([seed, k])``, as
    :func:`spacenav.rl.situations.training_situations`), ``auto`` seeded with ``seed``;
    ``workers`` processes; ``progress(done, count)`` after each."""
    jobs = [(kinds[k % len(kinds)], seed, k, seed) for k in range(first, first + count)]
    records: list[dict] = []
    if workers <= 1:
        for job in jobs:
            records.append(_record_job(job))
            if progress is not None:
                progress(len(records), count)
    else:
        with ProcessPoolExecutor(workers, initializer=_single_threaded) as pool:
            for record in pool.map(_record_job, jobs, chunksize=1):
                records.append(record)
                if progress is not None:
                    progress(len(records), count)
    return Dataset(
        np.array([r["observation"] for r in records], dtype=np.float32).reshape(count, -1),
        {m: np.array([r[f"targets{m}"] for r in records]).reshape(count, m, len(IMPULSE_FIELDS)) for m in HEADS},
        {m: np.array([r[f"present{m}"] for r in records], dtype=bool).reshape(count, m) for m in HEADS},
        {m: np.array([r[f"rewards{m}"] for r in records]) for m in HEADS},
        np.array([r["reward_none"] for r in records]), np.array([r["evaluations"] for r in records]),
        np.array([r["name"] for r in records]), seed)


__all__ = ["ABSENT_LOG10_DV", "HEADS", "IMPULSE_FIELDS", "Dataset", "build_dataset", "concatenate", "impulse_targets",
           "plan_record"]
