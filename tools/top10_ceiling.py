"""How often could an agent be in the *top 10 %* at all? (docs/benchmark.md)

    python tools/top10_ceiling.py RESULTS.jsonl [--situations 30] [--seed 0] [--objects 10] [--workers 2]

Table 3's *top 10 %* is relative: an agent's reward within 10 % of the best agent's on that
situation. An agent restricted to a smaller decision space (in-track only, or the "half" timing)
can only reach that when the optimum of its own space is that close to what the best agent found.
For the first ``--situations`` situations of a benchmark run (its ``results.jsonl``; the same
``--seed`` and ``--objects`` regenerate them), this computes the reference optimum of each CE
agent's space (the best of six long CMA-ES runs, ``tools/tune_ce.py``) and prints, per agent:
its top-10 share in the records, the share its space's optimum would reach against the same field
(the *ceiling*), and the median gap of the agent to that optimum. The field is the agents in the
records (pass the records of the paper's nine agents to compare with the paper).
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from tune_ce import reference

from spacenav.generator import generate_situations

SPACES = {f"ce-{d}-{t}": (d, t) for d in ("in-track", "in-plane", "out-of-plane") for t in ("half", "auto")}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path)
    parser.add_argument("--situations", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--objects", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--agents", default=None, help="comma-separated field (default: every agent in the file)")
    args = parser.parse_args()
    field = set(args.agents.split(",")) if args.agents else None
    records: dict[int, dict[str, float]] = {}
    for line in args.results.read_text().splitlines():
        r = json.loads(line)
        if r["index"] < args.situations and (field is None or r["agent"] in field):
            records.setdefault(r["index"], {})[r["agent"]] = float(r["reward"])
    situations = generate_situations(args.seed, args.situations, args.objects)
    with ProcessPoolExecutor(args.workers) as pool:
        optima = list(pool.map(partial(reference, spaces=tuple(SPACES.values())), situations))
    print("| agent | top 10 % (records) | ceiling: its space's optimum | median gap to that optimum |")
    print("|---|---|---|---|")
    for agent, (direction, timing) in SPACES.items():
        key = f"{direction}-{timing}"
        top = ceiling = 0
        gaps = []
        rows = [(records[i], optima[i]) for i in range(args.situations) if key in optima[i] and agent in records[i]]
        for rewards, optimum in rows:
            best = max(rewards.values())
            limit = best - 0.1 * abs(best)
            opt = max(optimum[key], rewards[agent])
            top += rewards[agent] >= limit
            ceiling += opt >= limit
            gaps.append((rewards[agent] - opt) / abs(opt))
        n = len(rows)
        print(f"| {agent} | {100 * top / n:.0f} % | {100 * ceiling / n:.0f} % | {np.median(gaps):+.3f} |")


if __name__ == "__main__":
    main()
