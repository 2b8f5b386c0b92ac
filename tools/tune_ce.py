"""The experiment behind the cross-entropy defaults (docs/agents.md).

    python tools/tune_ce.py [--situations 30] [--seed 100] [--workers 2] [--cache FILE] [--settings JSON]

For generated situations of the paper's experiment (a seed distinct from the benchmark's 0, so
the defaults are not tuned on the benchmark itself) and three representative decision spaces
(out-of-plane auto, in-plane auto, in-plane half), it first finds a *reference optimum* of each
space: the best of six long CMA-ES runs (pycma, 2 seeds x initial sigma 0.15 / 0.3 / 0.6, up to
5,000 plans each) and of every CE run below. Then, for each CE setting, it runs CE the way the
agents do (the better of two seeded runs) and prints per setting and space the *gap* to the
reference, (reward - optimum) / |optimum|: its median, its mean (each gap clipped at -1 so one
hopeless case does not dominate), the share of situations within 1 % and within 10 % of the
optimum, the mean plans evaluated and the mean wall time of the two runs. The reference optima
are cached in ``--cache`` (JSON) so settings can be added without recomputing them.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from spacenav.agents import CmaesAgent, ManeuverSpace, assess_danger, cross_entropy_runs
from spacenav.agents.base import best_of, run
from spacenav.engine import Environment
from spacenav.generator import generate_situations

SPACES = (("out-of-plane", "auto"), ("in-plane", "auto"), ("in-plane", "half"))
SETTINGS = [
    {},
    {"covariance": "diagonal"},
    {"covariance": "diagonal", "population": 64, "learning_rate": 0.7, "epoch_sigma0_periods": 100.0},
    {"population": 64}, {"population": 128},
    {"learning_rate": 0.3}, {"learning_rate": 0.7},
    {"iterations": 20}, {"iterations": 45},
    {"elite_fraction": 0.05}, {"elite_fraction": 0.15},
    {"sigma0": 0.3}, {"sigma0": 0.8},
    {"sigma_decay": 0.95}, {"sigma_decay": 0.99},
    {"epoch_sigma0_periods": 0.1}, {"epoch_sigma0_periods": 0.5}, {"epoch_sigma0_periods": 1.0},
]


def label(settings: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in settings.items()) or "defaults"


def reference(situation, spaces=SPACES) -> dict[str, float]:
    """Best reward of six long CMA-ES runs per space (empty for a situation without danger)."""
    env = Environment(situation)
    danger = assess_danger(env)
    if not danger.any:
        return {}
    out = {}
    for direction, timing in spaces:
        space = ManeuverSpace(env, direction, timing, 1, False, danger)
        runs = [run(env, CmaesAgent(space, np.random.default_rng(seed), sigma0=s0, max_evaluations=5000), name="ref")
                for seed in (0, 1) for s0 in (0.15, 0.3, 0.6)]
        out[f"{direction}-{timing}"] = best_of(runs).reward
    return out


def ce_row(args) -> dict[str, tuple[float, int, float]]:
    """(reward, plans, wall s) of the better of two CE runs per space."""
    situation, settings, seed = args
    env = Environment(situation)
    danger = assess_danger(env)
    if not danger.any:
        return {}
    out = {}
    for direction, timing in SPACES:
        space = ManeuverSpace(env, direction, timing, 1, False, danger)
        start = time.perf_counter()
        best = best_of(cross_entropy_runs(env, space, (seed, seed + 1), **settings))
        out[f"{direction}-{timing}"] = (best.reward, best.evaluations, time.perf_counter() - start)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--situations", type=int, default=30)
    parser.add_argument("--seed", type=int, default=100)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--cache", type=Path, default=None, help="JSON file of the reference optima")
    parser.add_argument("--settings", default=None,
                        help='a JSON list of settings to try instead of the grid, e.g. \'[{}, {"population": 64}]\'')
    args = parser.parse_args()
    grid = SETTINGS if args.settings is None else json.loads(args.settings)
    situations = generate_situations(args.seed, args.situations)
    with ProcessPoolExecutor(args.workers) as pool:
        if args.cache is not None and args.cache.exists():
            optima = [{k: float(v) for k, v in row.items()} for row in json.loads(args.cache.read_text())]
        else:
            optima = list(pool.map(reference, situations))
            if args.cache is not None:
                args.cache.write_text(json.dumps(optima))
        results = {label(s): list(pool.map(ce_row, [(sit, s, args.seed) for sit in situations])) for s in grid}
    for rows in results.values():  # a CE run better than the CMA-ES reference raises the reference
        for optimum, row in zip(optima, rows, strict=True):
            for key, (reward, _, _) in row.items():
                optimum[key] = max(optimum[key], reward)
    print("| setting (others default) | space | median gap | mean gap | within 1 % | within 10 % | plans | wall (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for name, rows in results.items():
        for direction, timing in SPACES:
            key = f"{direction}-{timing}"
            cells = [(r[key], o[key]) for r, o in zip(rows, optima, strict=True) if key in r]
            gap = np.array([(reward - opt) / abs(opt) for (reward, _, _), opt in cells])
            plans = np.mean([c[0][1] for c in cells])
            wall = np.mean([c[0][2] for c in cells])
            print(f"| {name} | {key} | {np.median(gap):+.3f} | {np.mean(np.maximum(gap, -1)):+.3f} | "
                  f"{100 * np.mean(gap > -0.01):.0f} % | {100 * np.mean(gap > -0.1):.0f} % | {plans:.0f} | "
                  f"{wall:.3f} |")


if __name__ == "__main__":
    main()
