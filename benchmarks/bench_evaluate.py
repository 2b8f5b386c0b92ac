"""Throughput of Environment.evaluate on the paper's worst case, on one core.

    python benchmarks/bench_evaluate.py [--plans 1000] [--seed 0] [--repeat 3] [--profile]
                                        [--epochs uniform|first-orbit] [--speed-spread 0.05]

Situation: ``spacenav.generator.generate_situation`` with 10 objects (the paper's
experiment: 24 h plus one orbital period, first conjunction one period after the
start). Plans: one impulse each, epoch uniform over the interval (or, with
``--epochs first-orbit``, before the first conjunction, where the paper's agents
burn: then nothing of the unmaneuvered trajectory can be reused), each RTN dv
component uniform in [-1, 1] m/s. The first evaluate call compiles the numba
kernels and is not timed; the best of ``--repeat`` timed calls is reported.

A machine-speed unit is timed in the same run (1e6 Kepler-equation solves with
``spacenav.core.kepler.solve_kepler``, best of 3) so numbers from different
machines compare. The last line of output is one JSON object.
"""

from __future__ import annotations

import os

# One core: set before numpy (and its BLAS) or numba are imported.
for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import cProfile  # noqa: E402
import functools  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import pstats  # noqa: E402
import time  # noqa: E402
from collections import defaultdict  # noqa: E402

import numba  # noqa: E402
import numpy as np  # noqa: E402

from spacenav.core import kepler  # noqa: E402
from spacenav.engine import Environment, PlanBatch  # noqa: E402
from spacenav.generator import generate_situation  # noqa: E402

#: Environment methods timed by --profile, in pipeline order (missing ones are skipped).
STAGES = ("as_plan_batch", "_check_batch", "_segments", "_protected_grid", "_screen", "_refine", "_pc",
          "_deviations", "_violations")


def check_threads() -> str:
    """One line saying how many threads numba and the BLAS/OpenMP pools may use."""
    parts = [f"numba threads {numba.get_num_threads()}"]
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        parts.append("threadpoolctl not installed (BLAS pools not checked)")
    else:
        pools = threadpool_info()
        parts += [f"{p['internal_api']} {p['num_threads']}" for p in pools] or ["no BLAS/OpenMP pools loaded"]
    return ", ".join(parts)


def random_batch(rng: np.random.Generator, situation, n_plans: int, epochs: str = "uniform") -> PlanBatch:
    """One-impulse plans, each RTN dv component ~ U(-1, 1) m/s; epoch ~ U(start, end)
    ("uniform") or ~ U(start, first conjunction) ("first-orbit", as the paper's agents burn)."""
    end = situation.end_mjd2000 if epochs == "uniform" else situation.objects[0].epoch_mjd2000
    epochs = rng.uniform(situation.start_mjd2000, end, (n_plans, 1))
    dv = rng.uniform(-1.0, 1.0, (n_plans, 1, 3))
    return PlanBatch(epochs, dv)


def best_time(func, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - t0)
    return best


def machine_unit(rng: np.random.Generator) -> float:
    """Best of 3 timings (s) of 1e6 Kepler solves, M ~ U(0, 2 pi), e ~ U(0, 0.1)."""
    mean = rng.uniform(0.0, 2.0 * np.pi, 1_000_000)
    ecc = rng.uniform(0.0, 0.1, 1_000_000)
    return best_time(lambda: kepler.solve_kepler(mean, ecc), 3)


def stage_profile(env: Environment, batch: PlanBatch, repeat: int) -> tuple[dict[str, float], float]:
    """Seconds spent in each Environment stage (best of ``repeat``) and the total."""
    spent: dict[str, float] = defaultdict(float)

    def timed(name, method):
        @functools.wraps(method)
        def wrapper(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                spent[name] += time.perf_counter() - t0
        return wrapper

    stages = {name: getattr(env, name) for name in STAGES if hasattr(env, name)}
    stages["propagator.object_states"] = env.propagator.object_states
    try:
        for name, method in stages.items():
            owner, attr = (env.propagator, "object_states") if name.startswith("propagator.") else (env, name)
            setattr(owner, attr, timed(name, method))
        best: dict[str, float] = {}
        best_total = float("inf")
        for _ in range(repeat):
            spent.clear()
            t0 = time.perf_counter()
            env.evaluate(batch)
            total = time.perf_counter() - t0
            if total < best_total:
                best_total, best = total, dict(spent)
    finally:
        for name in stages:
            owner, attr = (env.propagator, "object_states") if name.startswith("propagator.") else (env, name)
            vars(owner).pop(attr, None)
    return best, best_total


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plans", type=int, default=1000, help="plans per batch (default 1000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the situation and the plans (default 0)")
    parser.add_argument("--repeat", type=int, default=3, help="timed runs; the best is reported (default 3)")
    parser.add_argument("--profile", action="store_true", help="also print where the time goes per stage")
    parser.add_argument("--epochs", choices=("uniform", "first-orbit"), default="uniform",
                        help="impulse epochs over the whole interval (default) or before the first conjunction")
    parser.add_argument("--speed-spread", type=float, default=0.05,
                        help="relative spread of the debris speed in the generator (default 0.05)")
    args = parser.parse_args(argv)

    rng = np.random.default_rng(args.seed)
    situation = generate_situation(rng, 10, name=f"bench-{args.seed}", speed_spread=args.speed_spread)
    t0 = time.perf_counter()
    env = Environment(situation)
    build_s = time.perf_counter() - t0
    batch = random_batch(rng, situation, args.plans, args.epochs)

    print(f"python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, "
          f"{platform.machine()}")
    print(f"threads: {check_threads()}")
    spread = f"|v| * N(1, {args.speed_spread})"
    print(f"situation: seed {args.seed}, {env.n_objects} objects (debris speed {spread}), "
          f"{situation.duration_s / 3600:.3f} h, "
          f"grid step {env.grid_step_s:.1f} s ({env.t_grid.size} points), environment built in {build_s:.3f} s")
    span = "U(start, end)" if args.epochs == "uniform" else "U(start, first conjunction)"
    print(f"plans: {args.plans} x 1 impulse, epoch ~ {span}, dv_R, dv_T, dv_N each ~ U(-1, 1) m/s")

    t0 = time.perf_counter()
    outcome = env.evaluate(batch)  # warm-up: numba compiles (or loads its cache) here
    warm_s = time.perf_counter() - t0
    elapsed = best_time(lambda: env.evaluate(batch), args.repeat)
    unit_s = machine_unit(rng)
    nominal = env.evaluate(None)

    n_app = len(outcome.approach_miss_m)
    us_per_plan = elapsed / args.plans * 1e6
    print(f"warm-up call (compilation included): {warm_s:.3f} s")
    print(f"unmaneuvered: {len(nominal.approach_miss_m)} approaches within {env.gate:.0f} m, "
          f"total Pc {float(nominal.total_pc[0]):.3e}")
    print(f"batch: {n_app / args.plans:.2f} approaches per plan; median total Pc "
          f"{float(np.median(outcome.total_pc)):.3e}")
    print(f"evaluate: best of {args.repeat}: {elapsed:.4f} s for {args.plans} plans = {us_per_plan:.1f} us per plan "
          f"(target <= 100)")
    print(f"machine unit (1e6 solve_kepler, best of 3): {unit_s:.4f} s; "
          f"us_per_plan / machine_unit_s = {us_per_plan / unit_s:.0f}")

    if args.profile:
        spent, total = stage_profile(env, batch, args.repeat)
        print(f"\nstages (best of {args.repeat} evaluate calls, {total:.4f} s, "
              f"{total / args.plans * 1e6:.1f} us per plan):")
        for name, sec in sorted(spent.items(), key=lambda kv: -kv[1]):
            print(f"  {name:26s} {sec * 1e3:9.2f} ms  {sec / args.plans * 1e6:8.2f} us/plan  "
                  f"{100 * sec / total:5.1f} %")
        rest = total - sum(v for k, v in spent.items() if not k.startswith("propagator."))
        print(f"  {'(rest of evaluate)':26s} {rest * 1e3:9.2f} ms  {rest / args.plans * 1e6:8.2f} us/plan  "
              f"{100 * rest / total:5.1f} %")
        print("  (propagator.object_states runs inside evaluate for the objects at the impulse epochs)")
        prof = cProfile.Profile()
        prof.runcall(env.evaluate, batch)
        print("\ncProfile of one evaluate call, top 15 by cumulative time:")
        pstats.Stats(prof).sort_stats("cumulative").print_stats(15)

    print(json.dumps({
        "us_per_plan": round(us_per_plan, 3),
        "machine_unit_s": round(unit_s, 5),
        "plans": args.plans,
        "objects": env.n_objects,
        "seed": args.seed,
        "speed_spread": args.speed_spread,
        "epochs": args.epochs,
        "repeat": args.repeat,
        "grid_step_s": round(env.grid_step_s, 3),
        "grid_points": int(env.t_grid.size),
        "approaches_per_plan": round(n_app / args.plans, 3),
        "nominal_approaches": len(nominal.approach_miss_m),
        "warmup_s": round(warm_s, 3),
    }))


if __name__ == "__main__":
    main()
