"""SpaceNav's public API: everything a script needs, in one flat namespace.

>>> from spacenav.api import read_scenario, Environment, ManeuverPlan, Impulse
>>> env = Environment(read_scenario("examples/five_debris.toml"))
>>> outcome = env.evaluate()[0]
>>> outcome.total_pc, [c.object for c in outcome.conjunctions]
"""

from __future__ import annotations

from .agents import AGENTS, optimize
from .catalog import Catalog, load_catalog
from .catalog_screening import screen, situation_from_screen
from .collision import PC_METHODS, pc, pc_2d, register_pc_method
from .engine import Conjunction, Environment, Outcome, OutcomeBatch, PlanBatch
from .epochs import datetime_to_mjd2000, mjd2000_to_datetime, mjd2000_to_iso
from .errors import FormatError, PlanError, ScenarioError, SpaceNavError
from .io.ccsds_plan import write_oem, write_opm
from .io.cdm import assess, read_cdm, situation_from_cdms
from .io.original import read_action_table, read_env
from .io.plans import read_plan, write_plan
from .io.scenario import read_scenario, write_scenario
from .model import (
    MU_EARTH,
    PAPER_THRESHOLDS,
    REWARD_COMPONENTS,
    CartesianState,
    Impulse,
    KeplerianElements,
    ManeuverPlan,
    MeanElements,
    ModelSettings,
    Requirements,
    Situation,
    SpaceObject,
    Uncertainty,
)
from .propagation import PROPAGATORS, Propagator, register_propagator
from .rescreen import optimize_rescreened, rescreen_plan
from .reward import REWARDS, component_score, register_reward

__all__ = [
    "AGENTS",
    "MU_EARTH",
    "PAPER_THRESHOLDS",
    "PC_METHODS",
    "PROPAGATORS",
    "REWARDS",
    "REWARD_COMPONENTS",
    "CartesianState",
    "Catalog",
    "Conjunction",
    "Environment",
    "FormatError",
    "Impulse",
    "KeplerianElements",
    "ManeuverPlan",
    "MeanElements",
    "ModelSettings",
    "Outcome",
    "OutcomeBatch",
    "PlanBatch",
    "PlanError",
    "Propagator",
    "Requirements",
    "ScenarioError",
    "Situation",
    "SpaceNavError",
    "SpaceObject",
    "Uncertainty",
    "assess",
    "component_score",
    "datetime_to_mjd2000",
    "load_catalog",
    "mjd2000_to_datetime",
    "mjd2000_to_iso",
    "optimize",
    "optimize_rescreened",
    "pc",
    "pc_2d",
    "read_action_table",
    "read_cdm",
    "read_env",
    "read_plan",
    "read_scenario",
    "register_pc_method",
    "register_propagator",
    "register_reward",
    "rescreen_plan",
    "screen",
    "situation_from_cdms",
    "situation_from_screen",
    "write_oem",
    "write_opm",
    "write_plan",
    "write_scenario",
]
