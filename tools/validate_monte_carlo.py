"""Run every two-body Monte Carlo test vector with many trials; print the docs table.

    .venv/bin/python tools/validate_monte_carlo.py [--trials 10000000] [--seed 2024]

For Alfano's (2009) twelve cases the reference is CARA's 1e8-trial two-body Monte
Carlo sampled at TCA (``reference_interval``), run with CARA's windows (from the
matching ``*_Pc3D_Hall`` vectors) and CARA's hit rule (``count="entry"``: first
contact inside the window); the default rule (``"contact"``) is shown next to it.
The verdict compares the two estimates with a two-proportion z test (both are
binomial): "agree" when |z| < 1.96, and says whether CARA's value lies in our 95 %
interval. For the two Omitron CDMs the reference is CARA's unit test of
``Pc_MC_Kep2body_parallel`` (RelTol 0.1), run with our default window.
Also prints the trials per second of a LEO and a GEO case.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.test_pc_monte_carlo import ALFANO, MU, OMITRON, load_case, vectors  # noqa: E402

from spacenav.collision.monte_carlo import _simulate, clopper_pearson, monte_carlo_window  # noqa: E402


def run(args: tuple, window: float, trials: int, seed: int) -> tuple[int, int, float]:
    """(contact hits, entry hits, seconds); same stream as pc_monte_carlo(..., seed=seed) on a scalar case."""
    r1, v1, c1, r2, v2, c2, hbr = args
    child = np.random.SeedSequence(seed).spawn(1)[0]
    start = time.perf_counter()
    contacts, entries = _simulate(np.concatenate([r1, v1]), np.concatenate([r2, v2]), c1, c2, hbr, window,
                                  trials, child, MU)
    return contacts, entries, time.perf_counter() - start


def fmt(x: float) -> str:
    return f"{x:.5g}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10_000_000)
    parser.add_argument("--seed", type=int, default=2024)
    opts = parser.parse_args()
    data = vectors()
    n = opts.trials
    speed: dict[str, float] = {}
    print(f"Two-body Monte Carlo Pc vs CARA ({n:.3g} trials per vector, seed {opts.seed}, "
          f"{numba.get_num_threads()} threads)\n")
    print("| vector | expected (CARA) | CARA 95 % | ours | our 95 % | trials | window (s) | verdict "
          "| ours, rule \"contact\" |")
    print("|---|---:|---|---:|---|---:|---:|---|---:|")
    for name in ALFANO:
        vec = data[name]
        args, window = load_case(vec, data)
        contacts, entries, seconds = run(args, window, n, opts.seed)
        speed[name] = n / seconds
        ref = vec["reference_interval"]
        p_ref, n_ref = ref["CARA_PcMC"], ref["CARA_MCTrials"]
        pc = entries / n
        low, high = clopper_pearson(entries, n)
        z = (pc - p_ref) / np.sqrt(pc * (1 - pc) / n + p_ref * (1 - p_ref) / n_ref)
        inside = "CARA inside ours" if low <= p_ref <= high else "CARA outside ours"
        verdict = f"{'agree' if abs(z) < 1.96 else 'DIFFER'} (z = {z:+.2f}; {inside})"
        print(f"| {name} | {fmt(p_ref)} | [{fmt(ref['CARA_PcMCLo95'])}, {fmt(ref['CARA_PcMCHi95'])}] | {fmt(pc)} "
              f"| [{fmt(low)}, {fmt(high)}] | {n:.0e} | ±{window:g} | {verdict} | {fmt(contacts / n)} |")
    for name in OMITRON:
        vec = data[name]
        args, _ = load_case(vec, data)
        window = float(monte_carlo_window(*args, mu=MU))
        contacts, entries, seconds = run(args, window, n, opts.seed)
        speed[name] = n / seconds
        expected = vec["expected_pc"]
        tol = vec["tolerance_used_by_source"]["value"]
        pc = contacts / n
        low, high = clopper_pearson(contacts, n)
        rel = pc / expected - 1
        verdict = f"{'agree' if abs(rel) <= tol else 'DIFFER'} ({rel:+.1%}, RelTol {tol:g})"
        print(f"| {name} | {fmt(expected)} | RelTol {tol:g} | {fmt(pc)} | [{fmt(low)}, {fmt(high)}] | {n:.0e} "
              f"| ±{window:.4g} (default) | {verdict} | {fmt(contacts / n)} |")
    print()
    print("Speed (trials/s, this machine, closest-approach search included):")
    for label, name in (("LEO, 0.06 s window (Omitron01)", OMITRON[0]),
                        ("LEO, ±1419 s window (Alfano case 5)", ALFANO[4]),
                        ("GEO, ±21600 s window (Alfano case 1)", ALFANO[0]),
                        ("HEO e=0.74, ±21600 s window (Alfano case 10)", ALFANO[9])):
        print(f"- {label}: {speed[name]:,.0f}")


if __name__ == "__main__":
    main()
