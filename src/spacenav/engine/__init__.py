"""The environment simulator (the paper's "Env. Simulator")."""

from .environment import EncounterPlane, Environment, PlanBatch, model_plugins
from .outcome import APPROACH_KINDS, SAME_PASS_S, VIOLATION_CODES, Conjunction, Outcome, OutcomeBatch, Violation

__all__ = [
           "APPROACH_KINDS",
           "SAME_PASS_S",
           "VIOLATION_CODES",
           "Conjunction",
           "EncounterPlane",
           "Environment",
           "Outcome",
           "OutcomeBatch",
           "PlanBatch",
           "Violation",
           "model_plugins",
]
