"""The environment simulator (the paper's "Env. Simulator")."""

from .environment import EncounterPlane, Environment, PlanBatch
from .outcome import APPROACH_KINDS, SAME_PASS_S, Conjunction, Outcome, OutcomeBatch

__all__ = ["APPROACH_KINDS", "SAME_PASS_S", "Conjunction", "EncounterPlane", "Environment", "Outcome", "OutcomeBatch",
           "PlanBatch"]
