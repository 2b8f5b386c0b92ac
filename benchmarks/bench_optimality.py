"""How close the agents' plans come to the best-known optimum (issue 13).

    python benchmarks/bench_optimality.py [--cases all|original|generated] [--limit N]
        [--maneuvers 1,2,3] [--agents auto] [--seed 0] [--update] [--out DIR]
    python benchmarks/bench_optimality.py --records DIR/records.json    # re-judge an earlier run

For every case (``optimality_cases.cases``: the original's 20 ``generated_sample_1_day``
scenarios and 100 situations of the paper's generator, seed 0) and every M, each agent plans with
``--maneuvers M`` on one core; its reward is compared with the best-known optimum for that case
and M (``benchmarks/data/best_known.json``: long independent searches, ``best_known.py``, and every
better plan any run found; the best for M' <= M counts, since fewer impulses are allowed too).
With ``--update`` a plan better than the stored optimum replaces it (re-evaluated, with its
source), so the reference only ever improves.

Per agent and M: cases, the share within 1 % and within 10 % of the best known (gap =
(reward - best) / |best|), the worst gap, the median and largest wall time, and how often M
impulses gave a worse plan than M - 1 (the same agent and seed). The last line is one JSON object.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from rich.progress import Progress  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
from optimality_cases import best_reward, cases, load_best_known, offer, save_best_known  # noqa: E402

from spacenav.agents import optimize  # noqa: E402
from spacenav.engine import Environment  # noqa: E402


def gap(reward: float, best: float) -> float:
    """(reward - best) / |best| (0 when both are 0)."""
    if best == 0.0:
        return 0.0 if reward >= 0.0 else -np.inf
    return (reward - best) / abs(best)


def gap_shares(gaps: np.ndarray) -> dict:
    """The shares of gaps (N,) within 1 % and 10 % of the best known, the worst and the median gap."""
    return {"within_1pct": float(np.mean(gaps >= -0.01)), "within_10pct": float(np.mean(gaps >= -0.10)),
            "worst_gap": float(gaps.min()), "median_gap": float(np.median(gaps))}


def summarize(records: list[dict]) -> list[dict]:
    rows = []
    for agent in sorted({r["agent"] for r in records}):
        for m in sorted({r["maneuvers"] for r in records}):
            mine = [r for r in records if r["agent"] == agent and r["maneuvers"] == m]
            if not mine:
                continue
            gaps = np.array([r["gap"] for r in mine])
            walls = np.array([r["wall_s"] for r in mine])
            worse = sum(1 for r in mine if r.get("worse_than_fewer"))
            rows.append({"agent": agent, "maneuvers": m, "cases": len(mine), **gap_shares(gaps),
                         "median_wall_s": float(np.median(walls)), "max_wall_s": float(walls.max()),
                         "worse_than_fewer": worse})
    return rows


def markdown(rows: list[dict]) -> str:
    lines = ["| agent | M | cases | within 1 % | within 10 % | worst gap | median gap | median s | max s "
             "| M worse than M-1 |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['agent']} | {r['maneuvers']} | {r['cases']} | {100 * r['within_1pct']:.0f} % | "
                     f"{100 * r['within_10pct']:.0f} % | {100 * r['worst_gap']:.1f} % | "
                     f"{100 * r['median_gap']:.2f} % | "
                     f"{r['median_wall_s']:.2f} | {r['max_wall_s']:.2f} | {r['worse_than_fewer']} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", default="all", choices=("all", "original", "generated", "cdm"))
    parser.add_argument("--limit", type=int, default=None)
    parser.add_argument("--maneuvers", default="1,2,3")
    parser.add_argument("--agents", default="auto")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--update", action="store_true", help="store plans better than the best known")
    parser.add_argument("--out", type=Path, default=None, help="write records.json and table.md there")
    parser.add_argument("--records", type=Path, default=None,
                        help="no runs: the table of a records.json of an earlier run, against today's best known")
    args = parser.parse_args(argv)
    if args.records is not None:
        data = load_best_known()
        records = json.loads(args.records.read_text())
        for r in records:
            best = best_reward(data, r["case"], r["maneuvers"])
            r["best_known"] = r["reward"] if best is None else max(best, r["reward"])
            r["gap"] = gap(r["reward"], r["best_known"])
        print(markdown(summarize(records)))
        print(json.dumps({"rows": summarize(records)}))
        return 0
    maneuvers = [int(m) for m in args.maneuvers.split(",")]
    agents = [a.strip() for a in args.agents.split(",")]
    data = load_best_known()
    todo = cases(args.cases, args.limit)
    records = []
    command = "python benchmarks/bench_optimality.py " + " ".join(argv if argv is not None else sys.argv[1:])
    with Progress() as bar:
        task = bar.add_task("optimality", total=len(todo) * len(maneuvers) * len(agents))
        for name, situation in todo:
            env = Environment(situation)
            for agent in agents:
                previous = None
                for m in maneuvers:
                    t0 = time.perf_counter()
                    result = optimize(env, agent, seed=args.seed, maneuvers=m)
                    wall = time.perf_counter() - t0
                    if args.update and offer(data, name, m, env, result.plan, f"{command} ({agent})",
                                             result.evaluations):
                        save_best_known(data)
                    best = best_reward(data, name, m)
                    best = result.reward if best is None else max(best, result.reward)
                    records.append({"case": name, "agent": agent, "maneuvers": m, "reward": result.reward,
                                    "best_known": best, "gap": gap(result.reward, best), "wall_s": wall,
                                    "evaluations": result.evaluations,
                                    "worse_than_fewer": previous is not None and result.reward < previous - 1e-12})
                    previous = result.reward
                    bar.advance(task)
    rows = summarize(records)
    table = markdown(rows)
    print(table)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "records.json").write_text(json.dumps(records, indent=1) + "\n")
        (args.out / "table.md").write_text(f"`{command}`\n\n{table}\n")
    print(json.dumps({"rows": rows}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
