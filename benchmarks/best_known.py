"""Best-known optima of the optimality benchmark: long independent searches over the whole window.

    python benchmarks/best_known.py [--cases all|original|generated] [--limit N] [--maneuvers 1,2,3]
                                    [--evaluations 100000] [--searches 4] [--seed 0] [--workers 1]

For each case and number of impulses M: ``--searches`` IPOP-CMA-ES searches (population 32 at first) (pycma, through
``spacenav.agents.cma_pool``) side by side, each from a random start anywhere in the decision
space of ``ManeuverSpace(env, "out-of-plane", "auto", M)`` (every epoch anywhere in the
maneuver window, any RTN dv within the per-impulse maximum and the budget), restarted with a
doubled population and a new random start each time it stops, until ``--evaluations`` plans
(all searches together) have been evaluated. The searches for M also start one search at the
best (M - 1)-impulse plan padded with a zero impulse. Nothing of the agents' physics-based
starts is used: this is the independent reference the agents are judged against. With
``--from-best`` that search starts at the stored optimum of the same M instead (which may be an
agent's plan): a check of the stored optimum by a search around it and elsewhere.

Results are merged into ``benchmarks/data/best_known.json`` (a stored optimum is replaced only by
a better one) after every case, so an interrupted run keeps what it found; the command line is
appended to the file's ``commands``.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from concurrent.futures import ProcessPoolExecutor, as_completed  # noqa: E402

import numpy as np  # noqa: E402
from rich.progress import Progress  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
from optimality_cases import MANEUVERS, cases, load_best_known, offer, save_best_known, stored_plan  # noqa: E402

from spacenav.agents.base import feasible_rewards  # noqa: E402
from spacenav.agents.cma_pool import CmaPool, Start  # noqa: E402
from spacenav.agents.space import ManeuverSpace  # noqa: E402
from spacenav.engine import Environment  # noqa: E402
from spacenav.model import ManeuverPlan  # noqa: E402


def search(env: Environment, maneuvers: int, evaluations: int, n_searches: int, seed: int,
           start_plan: ManeuverPlan | None, popsize: int = 32) -> tuple[ManeuverPlan, float, int]:
    """The best plan the searches find, its reward and the plans evaluated."""
    space = ManeuverSpace(env, "out-of-plane", "auto", maneuvers)
    rng = np.random.default_rng(seed)
    lower, upper = space.bounds()
    m = maneuvers

    def random_start(popsize: int = popsize) -> Start:
        x0 = np.concatenate([rng.uniform(0.0, 1.0, m), rng.uniform(-0.3, 0.3, 3 * m)])
        return Start(x0, np.full(space.dim, 0.3), popsize)

    starts = [random_start() for _ in range(n_searches)]
    if start_plan is not None and start_plan.impulses:
        starts[0] = Start(space.encode(start_plan), np.concatenate([np.full(m, 0.02), np.full(3 * m, 0.01)]),
                          popsize)

    def restart(k, restarts, best_x, popsize):  # IPOP: a new random start, twice the population
        return random_start(min(2 * popsize, 512))

    pool = CmaPool(starts, lower, upper, rng, restart=restart)
    best_plan, best_reward = ManeuverPlan(), float(feasible_rewards(env.evaluate(None))[0])
    used = 1
    while used < evaluations:
        x, owner = pool.ask()
        plans = space.decode(x)
        rewards = feasible_rewards(env.evaluate(plans))
        pool.tell(x, owner, rewards)
        used += len(x)
        k = int(np.argmax(rewards))
        if rewards[k] > best_reward:
            best_reward, best_plan = float(rewards[k]), plans.plan(k)
    return best_plan, best_reward, used


def run_case(name: str, situation, maneuvers: tuple[int, ...], evaluations: int, n_searches: int, seed: int,
             known: dict, from_best: bool = False) -> tuple[str, list[tuple[int, ManeuverPlan, int, float]]]:
    env = Environment(situation)
    out = []
    previous = None
    for m in maneuvers:
        entries = known.get(name, {})
        lower = [stored_plan(entries[str(k)]) for k in range(1, m + (1 if from_best else 0)) if str(k) in entries]
        if previous is not None:
            lower.append(previous)
        start = max(lower, key=lambda p: env.evaluate(p)[0].reward) if lower else None
        t0 = time.perf_counter()
        plan, _, used = search(env, m, evaluations, n_searches, seed + 1000 * m, start)
        out.append((m, plan, used, time.perf_counter() - t0))
        previous = plan
    return name, out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", default="all", choices=("all", "original", "generated", "cdm"))
    parser.add_argument("--limit", type=int, default=None, help="at most this many cases per set")
    parser.add_argument("--maneuvers", default="1,2,3")
    parser.add_argument("--evaluations", type=int, default=100_000, help="plans per case and M")
    parser.add_argument("--searches", type=int, default=4)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--from-best", action="store_true",
                        help="start one search at the stored optimum of the same M (a check of it: does a "
                             "search around it find better?)")
    parser.add_argument("--skip-done", action="store_true",
                        help="skip cases whose every M already has a result of this script")
    args = parser.parse_args(argv)
    maneuvers = tuple(int(m) for m in args.maneuvers.split(","))
    assert set(maneuvers) <= set(MANEUVERS), maneuvers
    data = load_best_known()
    data["commands"].append("python benchmarks/best_known.py " + " ".join(argv if argv is not None else sys.argv[1:]))
    todo = cases(args.cases, args.limit)
    if args.skip_done:
        def done(name):
            entries = data["cases"].get(name, {})
            return all(str(m) in entries and "best_known.py" in entries[str(m)]["source"] for m in maneuvers)
        todo = [(n, s) for n, s in todo if not done(n)]
    situations = dict(todo)
    improved = 0
    with Progress() as bar, ProcessPoolExecutor(args.workers) as pool:
        task = bar.add_task("best-known optima", total=len(todo))
        futures = [pool.submit(run_case, name, sit, maneuvers, args.evaluations, args.searches, args.seed,
                               data["cases"], args.from_best) for name, sit in todo]
        for future in as_completed(futures):
            name, results = future.result()
            env = Environment(situations[name])
            for m, plan, used, wall in results:
                how = "best_known.py" + (" --from-best" if args.from_best else "")
                if offer(data, name, m, env, plan, f"{how} seed {args.seed}, {used} plans, {wall:.0f} s", used):
                    improved += 1
            save_best_known(data)
            bar.advance(task)
    print(f"{len(todo)} cases, {improved} optima stored or improved -> benchmarks/data/best_known.json")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
