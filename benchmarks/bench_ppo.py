"""Reinforcement learning against the supervised network (issue 19): PPO on the one-decision environment.

    python benchmarks/bench_ppo.py [--timesteps 100000] [--seed 0] [--cases 100] [--out DIR]
    python benchmarks/bench_ppo.py --policy DIR/ppo_policy.zip [--cases 100]   # judge a saved policy again

Trains stable-baselines3's PPO (an MLP policy, 2 x 64 tanh units, its defaults otherwise) on
``SpaceNavEnv`` in its one-decision form with one impulse: each episode a new situation of the paper's
generator (the environment's own, seeded), one action, its reward. ``--timesteps`` episodes are
``--timesteps`` simulator calls. The deterministic policy (the Gaussian's mean) then plans the held-out
situations (``generate_situations(0, N)``, never drawn in training), one simulator call each, and is
judged against the best-known optimum beside

- ``ppo+polish``: its action put through the ``nn`` agent's ladder and polish
  (``NetworkAgent(starts=...)``, 28 calls), as the network's candidates are,
- ``nn`` (the supervised network's candidates judged by the simulator, ~56 calls for one impulse),
- CMA-ES (the ``cmaes`` agent) and the paper's cross-entropy agent (``ce-out-of-plane-auto``) each
  with a budget of as many calls as ``nn`` used and of ten times that,

all at one impulse. stable-baselines3 is not a dependency of SpaceNav: ``pip install stable-baselines3
tqdm 'spacenav[train]'`` (tqdm for its progress bar, PyTorch for its policy). The last line is one JSON
object.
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

sys.path.insert(0, os.path.dirname(__file__))
from bench_optimality import gap  # noqa: E402
from optimality_cases import best_reward, cases, load_best_known  # noqa: E402

from spacenav.agents import optimize  # noqa: E402
from spacenav.agents.base import run  # noqa: E402
from spacenav.rl import SpaceNavEnv  # noqa: E402
from spacenav.rl.agent import NetworkAgent  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timesteps", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cases", type=int, default=100)
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--policy", type=Path, default=None,
                        help="a PPO policy saved by an earlier run (DIR/ppo_policy.zip): judged, not trained")
    args = parser.parse_args(argv)
    try:
        import torch
        from stable_baselines3 import PPO
    except ImportError:
        print("bench_ppo needs stable-baselines3: pip install stable-baselines3 tqdm 'spacenav[train]'")
        return 2
    torch.set_num_threads(1)
    env = SpaceNavEnv(maneuvers=1)
    env.reset(seed=args.seed)
    t0 = time.perf_counter()
    if args.policy is not None:
        if not args.policy.is_file():
            print(f"bench_ppo: --policy {args.policy}: no such file (a run's DIR/ppo_policy.zip)")
            return 2
        model = PPO.load(args.policy, device="cpu")
        args.timesteps = int(model.num_timesteps)
    else:
        model = PPO("MlpPolicy", env, seed=args.seed, verbose=0, device="cpu")
        model.learn(total_timesteps=args.timesteps, progress_bar=True)
    train_s = time.perf_counter() - t0
    data = load_best_known()
    records = []
    for name, situation in cases("generated", args.cases):
        best = best_reward(data, name, 1)
        playing = SpaceNavEnv(situation, maneuvers=1)
        observation, _ = playing.reset(seed=0)
        action, _ = model.predict(observation, deterministic=True)
        _, reward, *_ = playing.step(action)
        reward = max(reward, float(playing.environment.evaluate(None).reward[0]))  # as every agent: never worse
        environment = playing.environment
        polished = run(playing.environment, NetworkAgent(playing.space, np.random.default_rng(args.seed),
                                                         starts=playing.decision_vector(action)), name="ppo+polish")
        best = max(best, reward, polished.reward)
        row = {"case": name, "ppo": gap(reward, best), "ppo+polish": gap(polished.reward, best),
               "ppo+polish_calls": polished.evaluations}
        nn = optimize(environment, "nn", seed=args.seed)
        row["nn"], calls = gap(nn.reward, max(best, nn.reward)), nn.evaluations
        row["nn_calls"] = calls
        for agent in ("cmaes", "ce-out-of-plane-auto"):
            for factor in (1, 10):
                result = optimize(environment, agent, seed=args.seed, budget=factor * calls)
                row[f"{agent} x{factor}"] = gap(result.reward, max(best, result.reward))
        records.append(row)
    columns = ["ppo", "ppo+polish", "nn"] + [f"{a} x{f}" for a in ("cmaes", "ce-out-of-plane-auto") for f in (1, 10)]
    calls = float(np.median([r["nn_calls"] for r in records]))
    trained = f"loaded from {args.policy}" if args.policy is not None else f"in {train_s:.0f} s"
    print(f"PPO: {args.timesteps} training episodes (simulator calls) {trained}; "
          f"{len(records)} held-out situations; nn's median calls {calls:.0f}")
    print("| planner | simulator calls per situation | within 1 % | within 10 % | median gap |")
    print("|---|---|---|---|---|")
    per_column = {"ppo": "1", "ppo+polish": f"{np.median([r['ppo+polish_calls'] for r in records]):.0f}",
                  "nn": f"{calls:.0f}"}
    summary = {}
    for c in columns:
        g = np.array([r[c] for r in records])
        per = per_column.get(c) or f"{int(c.split('x')[-1]) * calls:.0f} (budget)"
        summary[c] = {"within_1pct": float(np.mean(g >= -0.01)), "within_10pct": float(np.mean(g >= -0.1)),
                      "median_gap": float(np.median(g))}
        print(f"| {c} | {per} | {100 * summary[c]['within_1pct']:.0f} % | {100 * summary[c]['within_10pct']:.0f} % | "
              f"{100 * summary[c]['median_gap']:.1f} % |")
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "ppo_records.json").write_text(json.dumps(records, indent=1) + "\n")
        model.save(args.out / "ppo_policy.zip")
    print(json.dumps({"timesteps": args.timesteps, "train_s": None if args.policy is not None else train_s,
                      "summary": summary}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
