"""The learning agents on situations their training never saw (issue 19).

    python benchmarks/bench_learning.py [--cases generated,original,cdm] [--maneuvers 1,2]
        [--agents nn,nn-auto,light,auto] [--model FILE] [--seed 0] [--out DIR]

Cases (``optimality_cases``): the paper's generator with seed 0 (100 situations: the training used
the streams ``default_rng([1, k])``, never this one), the original project's 20 scenarios, and the
real red CDMs at three leads (``cdm``: out of distribution, real conjunctions). Each agent plans
with ``--maneuvers M`` on one core; its reward is judged against the best-known optimum of the case
(``benchmarks/data/best_known.json``), as in ``bench_optimality.py``.

Agents: ``nn`` (the network's candidates judged by the simulator), ``nn-auto`` (auto with the
network's candidates as more starts, ``WARM_STARTED`` settings), ``light`` (the control: the same
settings without the network), ``nn-only-starts`` (the same settings, the network's candidates in
place of auto's surrogate scan: faster, see docs/learning.md), ``auto`` (the default).

Also the network's inference time per situation (the observation and the forward pass, best of 5
after a first call) and the nn agent's whole time. The last line is one JSON object.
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
from bench_optimality import gap, gap_shares  # noqa: E402
from optimality_cases import best_reward, cases, load_best_known  # noqa: E402

from spacenav.agents import WARM_STARTED, auto_runs, optimize  # noqa: E402
from spacenav.agents.space import assess_danger  # noqa: E402
from spacenav.engine import Environment  # noqa: E402
from spacenav.rl.agent import current_network, network_starts, use_network  # noqa: E402
from spacenav.rl.observation import Observer  # noqa: E402


def plan(env: Environment, agent: str, maneuvers: int, seed: int) -> tuple[float, int, float]:
    """(reward, evaluations, wall s) of one agent's plan."""
    t0 = time.perf_counter()
    if agent in ("light", "nn-only-starts"):
        # light: the control, nn-auto's settings with auto's own scan and no network; nn-only-starts: the
        # network's candidates in place of the scan
        warm = None if agent == "light" else network_starts
        runs = auto_runs(env, np.random.default_rng(seed), maneuvers, False, assess_danger(env), None, None, agent,
                         settings=WARM_STARTED, warm=warm, surrogate=agent == "light")
        best = max(runs, key=lambda r: r.reward)
        return best.reward, sum(r.evaluations for r in runs), time.perf_counter() - t0
    result = optimize(env, agent, seed=seed, maneuvers=maneuvers)
    return result.reward, result.evaluations, time.perf_counter() - t0


def inference_ms(env: Environment, maneuvers: int) -> float:
    """The network's time for one situation (observation + forward pass), best of 5, ms."""
    network = current_network()
    times = []
    for _ in range(6):
        t0 = time.perf_counter()
        observer = Observer(env, maneuvers)
        network.raw(observer.observe()[None])
        times.append(time.perf_counter() - t0)
    return 1e3 * min(times[1:])


def summarize(records: list[dict]) -> list[dict]:
    rows = []
    for case_set in sorted({r["set"] for r in records}):
        for agent in dict.fromkeys(r["agent"] for r in records):
            for m in sorted({r["maneuvers"] for r in records}):
                mine = [r for r in records if r["set"] == case_set and r["agent"] == agent and r["maneuvers"] == m]
                if not mine:
                    continue
                gaps = np.array([r["gap"] for r in mine])
                rows.append({"set": case_set, "agent": agent, "maneuvers": m, "cases": len(mine), **gap_shares(gaps),
                             "median_evaluations": float(np.median([r["evaluations"] for r in mine])),
                             "median_wall_s": float(np.median([r["wall_s"] for r in mine]))})
    return rows


def markdown(rows: list[dict]) -> str:
    lines = ["| cases | agent | M | n | within 1 % | within 10 % | median gap | worst gap | median evaluations | "
             "median s |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['set']} | {r['agent']} | {r['maneuvers']} | {r['cases']} | "
                     f"{100 * r['within_1pct']:.0f} % | {100 * r['within_10pct']:.0f} % | "
                     f"{100 * r['median_gap']:.1f} % | {100 * r['worst_gap']:.0f} % | "
                     f"{r['median_evaluations']:,.0f} | {r['median_wall_s']:.3f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", default="generated,original,cdm")
    parser.add_argument("--maneuvers", default="1,2")
    parser.add_argument("--agents", default="nn,nn-auto,light,nn-only-starts,auto")
    parser.add_argument("--model", type=Path, default=None, help="a model file (default: the shipped one)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--limit", type=int, default=None)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    if args.model is not None:
        use_network(args.model)
    maneuvers = [int(m) for m in args.maneuvers.split(",")]
    agents = [a.strip() for a in args.agents.split(",")]
    data = load_best_known()
    todo = [(which, name, situation) for which in args.cases.split(",") for name, situation in cases(which, args.limit)]
    records, timings = [], []
    with Progress() as bar:
        task = bar.add_task("learning agents", total=len(todo) * len(maneuvers) * len(agents))
        for which, name, situation in todo:
            env = Environment(situation)
            for m in maneuvers:
                timings.append({"set": which, "case": name, "maneuvers": m, "inference_ms": inference_ms(env, m)})
                best = best_reward(data, name, m)
                for agent in agents:
                    reward, evaluations, wall = plan(env, agent, m, args.seed)
                    reference = reward if best is None else max(best, reward)
                    records.append({"set": which, "case": name, "agent": agent, "maneuvers": m, "reward": reward,
                                    "best_known": reference, "gap": gap(reward, reference),
                                    "evaluations": evaluations, "wall_s": wall})
                    bar.advance(task)
    rows = summarize(records)
    print(markdown(rows))
    inference = np.array([t["inference_ms"] for t in timings])
    nn_walls = np.array([1e3 * r["wall_s"] for r in records if r["agent"] == "nn"])
    speed = {"inference_ms_median": float(np.median(inference)), "inference_ms_max": float(inference.max()),
             "nn_agent_ms_median": float(np.median(nn_walls)) if nn_walls.size else None,
             "nn_agent_ms_max": float(nn_walls.max()) if nn_walls.size else None}
    print(f"\ninference (observation + forward pass): median {speed['inference_ms_median']:.2f} ms, "
          f"max {speed['inference_ms_max']:.2f} ms per situation" + (
              f"; the nn agent (with its ~100 simulator evaluations): median {speed['nn_agent_ms_median']:.1f} ms, "
              f"max {speed['nn_agent_ms_max']:.1f} ms" if nn_walls.size else ""))
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "records.json").write_text(json.dumps({"records": records, "timings": timings}, indent=1) + "\n")
        (args.out / "table.md").write_text(markdown(rows) + "\n")
    print(json.dumps({"rows": rows, "speed": speed}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
