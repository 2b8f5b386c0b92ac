"""Throughput and accuracy of the 2D Pc methods on one core, in one vectorized call.

    python benchmarks/bench_pc.py [--conjunctions 100000] [--seed 0] [--repeat 3] [--check 1000]
                                  [--geometry stress|operational]

Geometries: ``stress`` (default) is ``tests/pc_reference.random_geometries``: major
sigma 1 m-10 km, aspect ratio up to 1e4, HBR 1e-3-1e3 minor sigmas, miss up to 8 sigma
per axis — much harder than real conjunctions; ``operational`` is LEO-like: major
sigma 30 m-5 km, aspect ratio 1-50, HBR 5-30 m, miss up to 5 sigma. Each method gets the whole batch in one
``spacenav.collision.pc_2d`` call; the first call compiles and is not timed, the
best of ``--repeat`` is reported. Accuracy: the worst relative error of ``foster``
against the independent adaptive integral of the tests on ``--check`` cases
(axis-aligned, so that the rounding of a rotated covariance does not blur the
comparison), and of every method against ``foster`` on the whole batch. The last
line is one JSON object.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # for tests.pc_reference

from bench_evaluate import best_time, check_threads, machine_unit  # noqa: E402
from tests.pc_reference import random_geometries, reference_pc  # noqa: E402

from spacenav.collision import PC_METHODS, pc_2d  # noqa: E402


def operational_geometries(n: int, seed: int, axis_aligned: bool = False):
    """LEO-like conjunctions in the encounter plane: (miss (n, 2), cov (n, 2, 2), hbr (n,))."""
    rng = np.random.default_rng(seed)
    s1 = 10 ** rng.uniform(np.log10(30.0), np.log10(5000.0), n)
    s2 = s1 / rng.uniform(1.0, 50.0, n)
    hbr = rng.uniform(5.0, 30.0, n)
    z = rng.uniform(-5.0, 5.0, (n, 2))
    angle = np.zeros(n) if axis_aligned else rng.uniform(0.0, np.pi, n)
    c, s = np.cos(angle), np.sin(angle)
    rot = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
    cov = rot @ (np.eye(2) * np.stack([s1**2, s2**2], -1)[:, None, :]) @ np.swapaxes(rot, -1, -2)
    cov = 0.5 * (cov + np.swapaxes(cov, -1, -2))
    return np.einsum("nij,nj->ni", rot, z * np.stack([s1, s2], -1)), cov, hbr


GEOMETRIES = {"stress": random_geometries, "operational": operational_geometries}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--conjunctions", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--check", type=int, default=1000, help="cases checked against the independent integral")
    parser.add_argument("--geometry", choices=("stress", "operational"), default="stress")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")
    print(check_threads())
    miss, cov, hbr = GEOMETRIES[args.geometry](args.conjunctions, seed=args.seed)
    results: dict[str, dict[str, float]] = {}
    foster = pc_2d(miss, cov, hbr, "foster")
    for name, method in sorted(PC_METHODS.items()):
        if method.inputs != "encounter-plane":
            continue
        n = args.conjunctions if name != "max" else min(args.conjunctions, 2000)
        pc_2d(miss[:10], cov[:10], hbr[:10], name)  # compile
        seconds = best_time(lambda n=n, name=name: pc_2d(miss[:n], cov[:n], hbr[:n], name), args.repeat)
        entry = {"per_second": n / seconds, "conjunctions": n}
        if method.accuracy is not None:
            got = pc_2d(miss, cov, hbr, name)
            ok = foster > 1e-290
            rel = np.abs(got - foster)[ok] / foster[ok]
            entry["worst_rel_vs_foster_all"] = float(rel.max())
        results[name] = entry
        print(f"{name:10s} {entry['per_second']:12.4g} per s ({n} in one call)")
    miss_c, cov_c, hbr_c = GEOMETRIES[args.geometry](args.check, seed=args.seed + 1, axis_aligned=True)
    ours = pc_2d(miss_c, cov_c, hbr_c, "foster")
    ref = np.array([reference_pc(m, c, h) for m, c, h in zip(miss_c, cov_c, hbr_c, strict=True)])
    ok = ref > 1e-280
    worst = float(np.max(np.abs(ours - ref)[ok] / ref[ok]))
    results["foster"]["worst_rel_vs_independent"] = worst
    print(f"foster worst relative error vs the independent integral on {ok.sum()} cases: {worst:.2e}")
    unit = machine_unit(np.random.default_rng(args.seed))
    print(json.dumps({"seed": args.seed, "geometry": args.geometry, "machine_unit_s": unit, "methods": results}))


if __name__ == "__main__":
    main()
