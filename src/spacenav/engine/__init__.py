"""The environment simulator (the paper's "Env. Simulator")."""

from .environment import EncounterPlane, Environment, PlanBatch
from .outcome import APPROACH_KINDS, Conjunction, Outcome, OutcomeBatch

__all__ = ["APPROACH_KINDS", "Conjunction", "EncounterPlane", "Environment", "Outcome", "OutcomeBatch", "PlanBatch"]
