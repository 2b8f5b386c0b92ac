"""Cost of the numerical propagator (``propagator = "numerical"``): compiling, building an
Environment, evaluating plans, propagating an object for a day. One core.

    python benchmarks/bench_numerical.py [--days 7] [--objects 10] [--plans 500] [--seed 0] [--repeats 3]
                                         [--batch-sizes 1,4,16,64] [--optimize auto,cmaes,gs-ce]

Situation: a protected satellite on a 500 km, 53 deg orbit with drag (B = 0.022 m^2/kg) and
``--objects`` debris (B = 0.05 m^2/kg) each meeting it at a random time of the ``--days`` window
with a crossing angle of 30-150 deg and a miss of 50-500 m (built with
``spacenav.io.cdm.situation_from_encounters``, which places each object at its TCA on the numerical
trajectory). Plans: one impulse in the first day (the first half of a shorter window), each RTN
component uniform in [-s, s] m/s for s in ``DV_SIZES`` (0.01, 0.1, 0.5: a LEO avoidance burn is
typically 0.01-0.1 m/s).
Compile times: heyoka keeps compiled integrators on disk (``~/.cache/heyoka``), so only the first
run of a machine pays the cold figure; ``--cold`` empties that cache first. The last line of output
is one JSON object.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from spacenav.constants import SECONDS_PER_DAY  # noqa: E402
from spacenav.core import frames, kepler  # noqa: E402
from spacenav.engine import Environment, PlanBatch  # noqa: E402
from spacenav.io.cdm import Encounter, situation_from_encounters  # noqa: E402

START = 9500.0  # 2026-01-05 (MJD2000)
#: the plans' burn sizes: each RTN component uniform in [-size, size] m/s
DV_SIZES = (0.01, 0.1, 0.5)
MU = 3.986004418e14


def situation(days: float, n_objects: int, seed: int):
    """The benchmark situation (see the module text)."""
    rng = np.random.default_rng(seed)
    a, inc = 6378137.0 + 500e3, np.radians(53.0)
    r0, v0 = kepler.elements_to_rv(np.array([a, 0.0005, inc, 0.3, 0.0, 0.0]), MU)
    first = START + 1.0 / 24.0
    tcas = np.sort(first + rng.uniform(0.0, days - 0.1, n_objects))
    tcas[0] = first
    encounters = []
    for k, tca in enumerate(tcas):
        r, v = np.asarray(r0, float), np.asarray(v0, float)  # turned into the primary's axes at each TCA
        q = frames.rtn_basis(r, v)
        miss = rng.uniform(50.0, 500.0)
        theta = rng.uniform(np.radians(30.0), np.radians(150.0))
        offset = q.T @ (miss * np.array([np.cos(rng.uniform(0, np.pi)), 0.0, np.sin(rng.uniform(0, np.pi))]))
        speed = np.linalg.norm(v)
        v_obj = q.T @ (speed * np.array([0.0, np.cos(theta), np.sin(theta)]))
        cov = np.diag([100.0**2, 500.0**2, 100.0**2, 0.1**2, 0.5**2, 0.1**2])
        encounters.append(Encounter(f"DEB{k}", float(tca), r, v, r + offset, v_obj,
                                    frames.covariance_rtn_to_eci(cov, r, v), 10.0, None, 0.05))
    return situation_from_encounters("SAT", encounters, lead_days=1.0 / 24.0, propagator="numerical",
                                     primary_ballistic_m2_kg=0.022, name=f"numerical-{days:g}d-{n_objects}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--days", type=float, default=7.0)
    parser.add_argument("--objects", type=int, default=10)
    parser.add_argument("--plans", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3,
                        help="evaluations of each plan batch (the median is reported)")
    parser.add_argument("--cold", action="store_true", help="empty heyoka's compiled-code cache first")
    parser.add_argument("--batch-sizes", default="",
                        help="also evaluate batches of these sizes (comma-separated, s = 0.01 m/s): the fixed "
                             "cost of a call, which small batches (an optimizer's population) pay")
    parser.add_argument("--optimize", default="",
                        help="also run these agents (comma-separated) on the situation: wall time, plans "
                             "evaluated, and the time spent in evaluate")
    args = parser.parse_args()
    import heyoka as hy

    from spacenav.propagation import numerical

    if args.cold:
        hy.llvm_state.clear_memcache()
        hy.llvm_state.set_diskcache_path(hy.llvm_state.get_diskcache_path().parent / "spacenav-bench-cold")
    t0 = time.perf_counter()
    numerical.integrator(6, "exponential", MU, variational=True, solar_pressure=False)  # the protected object's
    numerical.integrator(6, "exponential", MU, solar_pressure=False, tolerance=numerical.OBJECT_TOLERANCE)
    numerical.integrator(6, "exponential", MU, batch=True, solar_pressure=False, tolerance=numerical.OBJECT_TOLERANCE)
    compile_s = time.perf_counter() - t0

    sit = situation(args.days, args.objects, args.seed)
    t0 = time.perf_counter()
    env = Environment(sit)
    build_s = time.perf_counter() - t0
    traj = env.propagator.objects[0]
    t0 = time.perf_counter()
    repeats = 5
    for _ in range(repeats):
        traj._dense(traj.epoch_s + SECONDS_PER_DAY)  # one day forward, the Taylor coefficients kept
    alone_ms = (time.perf_counter() - t0) / repeats * 1e3
    # the objects as the propagator integrates them: together, in the lanes of the batch integrator
    # (as the propagator integrates these objects: no solar pressure, OBJECT_TOLERANCE)
    lanes = numerical.integrator(6, "exponential", MU, batch=True, solar_pressure=False,
                                 tolerance=numerical.OBJECT_TOLERANCE)
    copies = [numerical.Trajectory(o._ta, o._pars, o._state0, o.epoch_s, o.start_s, o.end_s, o.label,
                                   sit.start_mjd2000, 500e3, (0.0, sit.duration_s), integrate=False)
              for o in env.propagator.objects]
    object_days = sum(o.end_s - o.start_s for o in copies) / SECONDS_PER_DAY
    t0 = time.perf_counter()
    numerical.integrate_together(copies, lanes)
    object_day_ms = (time.perf_counter() - t0) / object_days * 1e3

    rng = np.random.default_rng(args.seed + 1)
    lo, hi = sit.maneuver_window
    epochs = lo + rng.uniform(0.0, min(1.0, 0.5 * (hi - lo)), (args.plans, 1))
    unit = rng.uniform(-1.0, 1.0, (args.plans, 1, 3))
    evaluate_us = {}
    for size in DV_SIZES:  # the screening examines the grid steps a burn can reach: cost grows with |dv|
        batch = PlanBatch(epochs, size * unit)
        env.evaluate(PlanBatch(epochs[:5], batch.dv_rtn_mps[:5]))
        runs = []
        for _ in range(args.repeats):  # the median of a few runs: this machine's speed wanders
            t0 = time.perf_counter()
            out = env.evaluate(batch)
            runs.append((time.perf_counter() - t0) / args.plans * 1e6)
        evaluate_us[size] = float(np.median(runs))
    per_call = {}
    for size in [int(x) for x in args.batch_sizes.split(",") if x]:
        batch = PlanBatch(epochs[:size], 0.01 * unit[:size])
        env.evaluate(batch)
        runs = []
        for _ in range(max(3, 2000 // size)):
            t0 = time.perf_counter()
            env.evaluate(batch)
            runs.append(time.perf_counter() - t0)
        per_call[size] = float(np.median(runs)) / size * 1e6
    agents = {name: _optimize(env, name) for name in args.optimize.split(",") if name}
    nominal = env.evaluate(None)[0]
    result = {"days": args.days, "objects": args.objects, "plans": args.plans, "compile_s": round(compile_s, 3),
              "build_s": round(build_s, 3),
              "evaluate_us_per_plan": {f"{size:g}": round(us, 1) for size, us in evaluate_us.items()},
              "object_day_ms": round(object_day_ms, 3), "object_day_alone_ms": round(alone_ms, 3),
              "lanes": lanes.batch_size, "conjunctions": len(nominal.conjunctions),
              "heyoka": hy.__version__, "feasible": int(np.isfinite(out.reward).sum()),
              "batch_us_per_plan": {str(k): round(v, 1) for k, v in per_call.items()}, "agents": agents}
    print(f"compile (first use in this process, disk cache {'emptied' if args.cold else 'as is'}): {compile_s:.2f} s")
    print(f"Environment of {args.days:g} days, {args.objects} objects: {build_s:.2f} s "
          f"({len(nominal.conjunctions)} conjunctions without a maneuver)")
    for size, us in evaluate_us.items():
        print(f"evaluate, each RTN component uniform in [-{size:g}, {size:g}] m/s: {us:.0f} us per plan "
              f"({args.plans} plans, median of {args.repeats} runs)")
    print(f"propagation: {object_day_ms:.2f} ms per object-day (J2..J6 and drag, continuous output; "
          f"{lanes.batch_size} objects per batch step; one by one: {alone_ms:.2f} ms)")
    for size, us in per_call.items():
        print(f"evaluate, batches of {size} plans (s = 0.01 m/s): {us:.0f} us per plan")
    for name, figures in agents.items():
        print(f"optimize --agent {name}: {figures['wall_s']:.2f} s, {figures['plans']} plans evaluated in "
              f"{figures['evaluate_s']:.2f} s ({figures['evaluate_us_per_plan']:.0f} us each), reward "
              f"{figures['reward']:.4g}")
    print(json.dumps(result))


def _optimize(env: Environment, agent: str) -> dict:
    """``spacenav.agents.optimize(env, agent, seed=0)``: its wall time and the time its plan batches
    spent in ``evaluate``."""
    from spacenav.agents import optimize

    evaluate, spent = env.evaluate, [0.0, 0]

    def timed(plans=None, *rest, **options):
        t0 = time.perf_counter()
        out = evaluate(plans, *rest, **options)
        if isinstance(plans, PlanBatch):
            spent[0] += time.perf_counter() - t0
            spent[1] += len(plans.epoch_mjd2000)
        return out

    env.evaluate = timed
    try:
        t0 = time.perf_counter()
        result = optimize(env, agent, seed=0)
        wall = time.perf_counter() - t0
    finally:
        env.evaluate = evaluate
    return {"wall_s": round(wall, 3), "plans": spent[1], "evaluate_s": round(spent[0], 3),
            "evaluate_us_per_plan": round(spent[0] / max(spent[1], 1) * 1e6, 1), "reward": float(result.reward)}


if __name__ == "__main__":
    main()
