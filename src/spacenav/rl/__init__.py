"""Learning agents: SpaceNav as a Gymnasium environment, and the neural network that proposes plans.

    import gymnasium
    import spacenav.rl  # registers spacenav/CollisionAvoidance-v0

    env = gymnasium.make("spacenav/CollisionAvoidance-v0")          # one decision: the whole plan
    observation, info = env.reset(seed=0)
    observation, reward, terminated, truncated, info = env.step(env.action_space.sample())

- :mod:`spacenav.rl.observation`: a situation as a fixed-size vector (``OBSERVATION_SIZE``);
- :mod:`spacenav.rl.env`: :class:`SpaceNavEnv`, one-decision and sequential forms (docs/learning.md).
"""

from .env import FORMS, SpaceNavEnv, paper_situation, register
from .observation import OBSERVATION_NAMES, OBSERVATION_SIZE, Observer, observe

register()

__all__ = ["FORMS", "OBSERVATION_NAMES", "OBSERVATION_SIZE", "Observer", "SpaceNavEnv", "observe",
           "paper_situation", "register"]
