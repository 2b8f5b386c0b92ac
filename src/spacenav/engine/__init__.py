"""The environment simulator (the paper's "Env. Simulator")."""

from .environment import Environment, PlanBatch
from .outcome import APPROACH_KINDS, Conjunction, Outcome, OutcomeBatch

__all__ = ["APPROACH_KINDS", "Conjunction", "Environment", "Outcome", "OutcomeBatch", "PlanBatch"]
