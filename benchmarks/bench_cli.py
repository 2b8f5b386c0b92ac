"""Start-up of the ``spacenav`` command: --help, --version, a warm simulate, the first run.

    python benchmarks/bench_cli.py [--repeat 5] [--first-run] [--importtime]

Each command runs as a fresh process (what a user waits for), wall time measured around
``subprocess.run``; best and median of ``--repeat`` after one warm-up run. ``--first-run`` also
times ``simulate`` with an empty numba cache (``NUMBA_CACHE_DIR`` in a temporary directory: the
first run after an install) and checks that it says it is compiling. ``--importtime`` lists the
imports that cost --help most (``python -X importtime``). Targets (issue 14): --help and
--version <= 0.5 s, a warm simulate of the example <= 1.5 s (docs/performance.md).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "five_debris.toml"
SPACENAV = [sys.executable, "-m", "spacenav.cli.main"]


def wall_s(args: list[str], env: dict | None = None) -> tuple[float, subprocess.CompletedProcess]:
    """Wall time (s) of one process and its result (it must succeed)."""
    start = time.perf_counter()
    done = subprocess.run(args, capture_output=True, text=True, env=env, check=False)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed ({done.returncode}): {done.stderr.strip()[-500:]}")
    return elapsed, done


def timed(label: str, args: list[str], repeat: int) -> None:
    wall_s(args)  # warm-up: the OS file cache, numba's on-disk kernels
    times = [wall_s(args)[0] for _ in range(repeat)]
    print(f"| {label} | {min(times):.2f} s | {statistics.median(times):.2f} s |")


def importtime(top: int = 10) -> None:
    done = subprocess.run([*SPACENAV[:1], "-X", "importtime", *SPACENAV[1:], "--help"], capture_output=True,
                          text=True, check=False)
    rows = []
    for line in done.stderr.splitlines():
        fields = line.removeprefix("import time:").split("|")
        if line.startswith("import time:") and len(fields) == 3 and fields[0].strip().isdigit():  # not the header
            rows.append((int(fields[0]), fields[2].strip()))
    print(f"\nlargest self import times of --help (top {top}):")
    for self_us, name in sorted(rows, reverse=True)[:top]:
        print(f"  {self_us / 1e3:7.1f} ms  {name}")


def first_run() -> None:
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        seconds, done = wall_s([*SPACENAV, "simulate", str(EXAMPLE)], env)
        said = "compiling numerical kernels" in done.stderr
        again, _ = wall_s([*SPACENAV, "simulate", str(EXAMPLE)], env)
    print(f"| simulate, empty kernel cache (first run) | {seconds:.1f} s | says it compiles: {said} |")
    print(f"| simulate, right after it | {again:.2f} s | |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--first-run", action="store_true")
    parser.add_argument("--importtime", action="store_true")
    args = parser.parse_args()
    print("| command | best | median |\n|---|---|---|")
    timed("spacenav --help", [*SPACENAV, "--help"], args.repeat)
    timed("spacenav --version", [*SPACENAV, "--version"], args.repeat)
    timed("spacenav simulate examples/five_debris.toml (warm)", [*SPACENAV, "simulate", str(EXAMPLE)], args.repeat)
    if args.first_run:
        first_run()
    if args.importtime:
        importtime()


if __name__ == "__main__":
    main()
