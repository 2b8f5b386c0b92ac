"""SpaceNav's public API: everything a script needs, in one flat namespace.

>>> from spacenav.api import read_scenario, Environment, ManeuverPlan, Impulse
>>> env = Environment(read_scenario("examples/five_debris.toml"))
>>> outcome = env.evaluate()[0]
>>> outcome.total_pc, [c.object for c in outcome.conjunctions]
"""

from __future__ import annotations

from .agents import AGENTS, OptimizeResult, get_agent, optimize
from .catalog import Catalog, dumps_omm_csv, dumps_omm_xml, load_catalog, loads_catalog
from .catalog_screening import screen, situation_from_screen
from .collision import PC_METHODS, get_pc_method, pc, pc_2d, register_pc_method
from .constants import MU_EARTH
from .engine import Conjunction, Environment, Outcome, OutcomeBatch, PlanBatch, Violation
from .epochs import datetime_to_mjd2000, mjd2000_to_datetime, mjd2000_to_iso
from .errors import FormatError, PlanError, ScenarioError, SpaceNavError
from .io.ccsds_plan import oem_text, opm_text, write_oem, write_opm
from .io.cdm import CdmConjunction, assess, loads_cdm, read_cdm, situation_from_cdms
from .io.original import loads_action_table, loads_env, read_action_table, read_env
from .io.plans import dumps_plan, loads_plan, read_plan, write_plan
from .io.scenario import dumps_toml, loads_scenario, read_scenario, write_scenario
from .model import (
    PAPER_THRESHOLDS,
    REWARD_COMPONENTS,
    CartesianState,
    ExecutionError,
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
from .planning import Planned, Simulation, plan_cdms, plan_situation, simulate
from .propagation import PROPAGATORS, Propagator, get_propagator, register_propagator
from .rescreen import optimize_rescreened, rescreen_plan
from .reward import REWARDS, component_score, get_reward, register_reward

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
    "CdmConjunction",
    "Conjunction",
    "Environment",
    "ExecutionError",
    "FormatError",
    "Impulse",
    "KeplerianElements",
    "ManeuverPlan",
    "MeanElements",
    "ModelSettings",
    "OptimizeResult",
    "Outcome",
    "OutcomeBatch",
    "PlanBatch",
    "PlanError",
    "Planned",
    "Propagator",
    "Requirements",
    "ScenarioError",
    "Simulation",
    "Situation",
    "SpaceNavError",
    "SpaceObject",
    "Uncertainty",
    "Violation",
    "annotations",
    "assess",
    "component_score",
    "datetime_to_mjd2000",
    "dumps_omm_csv",
    "dumps_omm_xml",
    "dumps_plan",
    "dumps_toml",
    "get_agent",
    "get_pc_method",
    "get_propagator",
    "get_reward",
    "load_catalog",
    "loads_action_table",
    "loads_catalog",
    "loads_cdm",
    "loads_env",
    "loads_plan",
    "loads_scenario",
    "mjd2000_to_datetime",
    "mjd2000_to_iso",
    "oem_text",
    "opm_text",
    "optimize",
    "optimize_rescreened",
    "pc",
    "pc_2d",
    "plan_cdms",
    "plan_situation",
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
    "simulate",
    "situation_from_cdms",
    "situation_from_screen",
    "write_oem",
    "write_opm",
    "write_plan",
    "write_scenario",
]
