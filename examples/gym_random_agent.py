"""A random agent in SpaceNav's Gymnasium environment (docs/learning.md).

    python examples/gym_random_agent.py [--episodes 5] [--form plan|sequential] [--seed 0]

Each episode draws a situation of the paper's experiment, the agent acts at random, and the
episode's return (the situation's reward of the plan it made) is printed beside the reward of
doing nothing. (The paper's reward counts a Pc above its threshold ten times over, so any burn that
moves the orbit often beats doing nothing; ``spacenav optimize`` finds rewards near zero.)
"""

from __future__ import annotations

import argparse

import gymnasium

import spacenav.rl  # noqa: F401  (registers spacenav/CollisionAvoidance-v0)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--form", default="plan", choices=("plan", "sequential"))
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    env = gymnasium.make("spacenav/CollisionAvoidance-v0", form=args.form, maneuvers=2)
    env.action_space.seed(args.seed)
    for episode in range(args.episodes):
        _, info = env.reset(seed=args.seed + episode)
        nothing = info["situation_reward"]  # the unmaneuvered plan's reward
        episode_return, steps = 0.0, 0
        while True:
            _, reward, terminated, truncated, info = env.step(env.action_space.sample())  # (observation first)
            episode_return += reward
            steps += 1
            if terminated or truncated:
                break
        print(f"episode {episode}: {steps} steps, {len(info['plan'].impulses)} burns, return {episode_return:.4g} "
              f"(no maneuver: {nothing:.4g}; total Pc {info['total_pc']:.3g})")
    env.close()


if __name__ == "__main__":
    main()
