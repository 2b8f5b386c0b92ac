"""Batch throughput on Dask LocalClusters of 1 and 2 workers (docs/scaling.md).

    python benchmarks/bench_batch.py [--situations 200] [--objects 10] [--agent ce-out-of-plane-auto] [--seed 0]

Generates the paper's dangerous situations (Appendix A; ``spacenav generate``) as TOML files in a
temporary directory, then runs ``spacenav.batch.run_batch`` on all of them with a LocalCluster of
1 worker process and again with 2 (one thread each, a fresh results directory each time, one
warm-up situation per worker first so that numba's compilation is not timed). Prints the wall
times, the speedup, the throughput and, from it, what a fleet of ``--events`` conjunction events a
day would need. The last line is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from spacenav.batch import batch_inputs, run_batch  # noqa: E402
from spacenav.generator import generate_situations  # noqa: E402
from spacenav.io.scenario import write_scenario  # noqa: E402


def timed_batch(items, agent: str, out: Path, workers: int) -> tuple[float, dict]:
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        run_batch(items[:workers], agent, out / "warm-up", client=client)  # compile numba in every worker
        t0 = time.perf_counter()
        summary = run_batch(items, agent, out / "results", client=client)
        wall = time.perf_counter() - t0
    assert summary.done == len(items) and not summary.failed, summary.failed
    return wall, summary.to_json_dict()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--situations", type=int, default=200)
    parser.add_argument("--objects", type=int, default=10)
    parser.add_argument("--agent", default="ce-out-of-plane-auto")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--events", type=int, default=1000, help="conjunction events a day, for the sizing")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "situations"
        folder.mkdir()
        for situation in generate_situations(args.seed, args.situations, args.objects):
            write_scenario(situation, folder / f"{situation.name}.toml")
        items = batch_inputs([folder])
        walls = {}
        for workers in (1, 2):
            walls[workers], _ = timed_batch(items, args.agent, Path(tmp) / f"w{workers}", workers)
            print(f"{workers} worker(s): {args.situations} situations in {walls[workers]:.1f} s "
                  f"({walls[workers] / args.situations:.3f} s per situation)", flush=True)
    speedup = walls[1] / walls[2]
    per_core_s = walls[1] / args.situations
    cores_needed = args.events * per_core_s / 86400.0
    print(f"speedup 2 vs 1 worker: {speedup:.2f}x (target >= 1.8x)")
    print(f"throughput: {3600.0 / per_core_s:.0f} situations per core-hour; {args.events} events a day need "
          f"{args.events * per_core_s / 3600.0:.2f} core-hours, i.e. {cores_needed:.3f} core busy all day "
          f"(one 2-core machine: {math.ceil(args.events * per_core_s / 2 / 60.0)} min a day)")
    print(json.dumps({"situations": args.situations, "objects": args.objects, "agent": args.agent,
                      "wall_s_1_worker": walls[1], "wall_s_2_workers": walls[2], "speedup": speedup,
                      "s_per_situation_per_core": per_core_s, "events_per_day": args.events,
                      "core_hours_per_day": args.events * per_core_s / 3600.0, "cpu_count": os.cpu_count(),
                      "machine": platform.machine()}))


if __name__ == "__main__":
    main()
