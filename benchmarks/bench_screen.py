"""Wall time of one-day SGP4 catalog screens (spacenav.catalog_screening.screen).

    python benchmarks/bench_screen.py [--workers 2] [--repeat 2] [--total 50000] [--threshold 10000]

Protected objects: a Starlink (NORAD 49730), the ISS (25544) and a sun-synchronous
satellite (39084, LANDSAT 8), each against the whole real catalog
(``tests/data/catalog/celestrak_active_omm_2026-07-10.csv``, 15,985 objects) over
one day from 2026-07-10 00:00 UTC, then again with synthetic LEO debris
(``tests/sgp4_synth.random_debris``, fixed seed) added up to ``--total`` objects.
Printed per case: best wall time of ``--repeat`` runs, approaches under the
threshold, objects left by the radial filter, windows refined, co-located and
skipped objects, and the stage times of the best run. The last line is one JSON
object. Target: <= 5 s per one-day screen on a 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.sgp4_synth import random_debris  # noqa: E402

from spacenav.catalog import JD_MJD2000, Catalog, load_catalog  # noqa: E402
from spacenav.catalog_screening import screen  # noqa: E402

CATALOG = ROOT / "tests" / "data" / "catalog" / "celestrak_active_omm_2026-07-10.csv"
START = 9687.0  # 2026-07-10 00:00 UTC
PROTECTED = ((49730, "Starlink"), (25544, "ISS"), (39084, "SSO (LANDSAT 8)"))


def run_case(cat: Catalog, norad: int, args: argparse.Namespace) -> dict:
    pi = cat.index_of(norad)
    best = None
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        res = screen(cat, pi, START, 1.0, threshold_m=args.threshold, workers=args.workers)
        wall = time.perf_counter() - t0
        if best is None or wall < best[0]:
            best = (wall, res)
    wall, res = best
    return dict(norad=norad, objects=len(cat), wall_s=round(wall, 3), approaches=len(res.approaches),
                after_radial=res.n_after_radial, windows=res.n_windows, colocated=len(res.colocated),
                skipped=len(res.skipped), stages_s={k: round(v, 3) for k, v in res.timings_s.items()})


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--total", type=int, default=50_000)
    ap.add_argument("--threshold", type=float, default=10_000.0)
    args = ap.parse_args()
    print(f"python {platform.python_version()}, {os.cpu_count()} CPUs, workers={args.workers}, "
          f"best of {args.repeat}, threshold {args.threshold / 1e3:.0f} km, one day from MJD2000 {START}")
    t0 = time.perf_counter()
    real = load_catalog(CATALOG)
    t_load = time.perf_counter() - t0
    print(f"loaded {len(real)} objects in {t_load:.2f} s")
    t0 = time.perf_counter()
    n_syn = max(0, args.total - len(real))
    debris = random_debris(n_syn, JD_MJD2000 + START, np.random.default_rng(42))
    big = real.concatenate(Catalog.from_satrecs(debris, 1_000_000 + np.arange(n_syn), ["DEBRIS"] * n_syn))
    print(f"added {n_syn} synthetic debris in {time.perf_counter() - t0:.2f} s -> {len(big)} objects")
    results = []
    for cat in (real, big):
        for norad, label in PROTECTED:
            r = run_case(cat, norad, args)
            r["label"] = label
            results.append(r)
            print(f"{label:16s} vs {r['objects']:6d}: {r['wall_s']:6.3f} s  approaches {r['approaches']:4d}  "
                  f"after radial {r['after_radial']:6d}  windows {r['windows']:5d}  co-located {r['colocated']:2d}  "
                  f"skipped {r['skipped']:2d}  stages " + " ".join(f"{k}={v}" for k, v in r["stages_s"].items()))
    print(json.dumps(dict(load_s=round(t_load, 3), workers=args.workers, results=results)))


if __name__ == "__main__":
    main()
