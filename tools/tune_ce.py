"""The experiment behind the cross-entropy defaults (docs/agents.md).

    python tools/tune_ce.py [--situations 30] [--seed 100] [--workers 2]

Runs CE (the better of two runs, as the agents do) on generated situations of the paper's
experiment for a grid of settings, for two representative agents (in-plane half, out-of-plane
auto), and prints per setting: the mean reward (clipped at -100 per situation so one hopeless
case does not dominate), the share within all thresholds, the share with Pc <= 1e-4, the mean
plans evaluated and wall time. Situations use a seed distinct from the benchmark's (0) so the
defaults are not tuned on the benchmark itself.
"""

from __future__ import annotations

import argparse
import itertools
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from spacenav.agents import ManeuverSpace, assess_danger, cross_entropy_runs
from spacenav.agents.base import best_of
from spacenav.benchmark import within_thresholds
from spacenav.engine import Environment
from spacenav.generator import generate_situations

AGENTS = (("in-plane", "half"), ("out-of-plane", "auto"))


def one(args):
    situation, settings, seed = args
    env = Environment(situation)
    danger = assess_danger(env)
    out = []
    for direction, timing in AGENTS:
        space = ManeuverSpace(env, direction, timing, 1, False, danger)
        start = time.perf_counter()
        best = best_of(cross_entropy_runs(env, space, (seed, seed + 1), **settings))
        within = within_thresholds(best.outcome)
        out.append((best.reward, within, best.outcome.total_pc <= 1e-4, best.evaluations,
                    time.perf_counter() - start))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--situations", type=int, default=30)
    parser.add_argument("--seed", type=int, default=100)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    situations = generate_situations(args.seed, args.situations)
    grid = [dict(population=p, iterations=i) for p, i in itertools.product((32, 64, 128), (15, 30, 60))]
    grid += [dict(learning_rate=lr, sigma_decay=d) for lr, d in itertools.product((0.5, 0.9), (0.95, 0.99))]
    grid += [dict(elite_fraction=f) for f in (0.08, 0.3)] + [dict(sigma0=s) for s in (0.25, 1.0)]
    print("| setting (others default) | agent | mean reward (clip -100) | ≤ thr % | Pc ≤ 1e-4 % | plans | wall (s) |")
    print("|---|---|---|---|---|---|---|")
    with ProcessPoolExecutor(args.workers) as pool:
        for settings in [{}, *grid]:
            rows = list(pool.map(one, [(s, settings, args.seed) for s in situations]))
            for a, (direction, timing) in enumerate(AGENTS):
                col = np.array([r[a] for r in rows], dtype=float)
                label = ", ".join(f"{k}={v}" for k, v in settings.items()) or "defaults"
                print(f"| {label} | ce-{direction}-{timing} | {np.mean(np.maximum(col[:, 0], -100)):.3f} | "
                      f"{100 * col[:, 1].mean():.0f} | {100 * col[:, 2].mean():.0f} | {col[:, 3].mean():.0f} | "
                      f"{col[:, 4].mean():.3f} |", flush=True)


if __name__ == "__main__":
    main()
