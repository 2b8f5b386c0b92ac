"""Pydantic models of the REST API: what the OpenAPI document shows and the responses are checked against.

Units follow the project (docs/design.md, Units and time): m, m/s, s, MJD2000 days; positions in the views in km.
A number the engine could not compute (NaN, e.g. after an escape burn) is ``null``.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from ..agents import DEFAULT_AGENT
from .store import RunKind, RunStatus


class ErrorResponse(BaseModel):
    """Every 4xx/5xx answer: one line, as the command line prints it (file, field, value, reason)."""

    detail: str = Field(examples=["five_debris.toml, field 'objects[1].elements.e', value 1.2: eccentricity must be "
                                  "in [0, 1) (elliptic orbit)"])


class Health(BaseModel):
    status: Literal["ok"]
    version: str


class Agents(BaseModel):
    agents: list[str] = Field(description="spacenav.agents.AGENTS, in registry order")
    default: str


class ExampleInfo(BaseModel):
    name: str = Field(description="the id to fetch it with: GET /api/examples/{name}")
    title: str


class Examples(BaseModel):
    examples: list[ExampleInfo]


class ScenarioDocument(BaseModel):
    name: str = Field(description="the situation's name (the file name's stem when the file gives none)")
    scenario: dict[str, Any] = Field(description="the native scenario schema (docs/scenario-format.md)")
    warnings: list[str] = Field(default_factory=list, description="notes from reading CCSDS CDMs (units, NaN values)")


class CdmAssessment(BaseModel):
    """One CDM's conjunction as ``spacenav cdm --json`` shows it (spacenav.io.cdm.Assessment.to_json_dict; the
    keys it adds beyond these pass through)."""

    model_config = ConfigDict(extra="allow")
    file: str
    primary: str
    object: str = Field(description="the secondary object")
    tca_utc: str
    miss_distance_m: float
    relative_speed_mps: float | None
    hbr_m: float
    hbr_source: str = Field(description="where the hard-body radius came from: 'COMMENT HBR', 'Exclusion Volume "
                            "Radius comments', '--hbr' (the upload's hbr_m field) or 'AREA_PC of both objects'")
    method: str = Field(description="the Pc method of our Pc")
    pc: float = Field(description="our Pc")
    cdm_pc: float | None = Field(description="the CDM's own COLLISION_PROBABILITY")
    cdm_pc_method: str | None
    pc_2d_valid: bool = Field(description="CARA's check that a 2D (encounter-plane) Pc is trustworthy here")
    pc_2d_reasons: list[str]
    notes: list[str] = Field(description="what to read beside the numbers (spacenav.io.cdm.Assessment.notes): "
                             "the reader's notes, the disagreement with the CDM's Pc, a 2D Pc that may be wrong")
    warnings: list[str]


class CatalogSummary(BaseModel):
    """A TLE/OMM catalog as read (spacenav.catalog.load_catalog)."""

    file: str
    objects: int = Field(description="element sets kept")
    duplicates: Literal["error", "latest", "keep"] = Field(description="the duplicate policy it was read with")
    first_epoch_utc: str
    last_epoch_utc: str
    sample: list[dict[str, Any]] = Field(description="the first objects: {norad, name}")


class UploadDocument(BaseModel):
    """POST /api/scenario: a scenario (from a scenario file or CDMs), or a catalog (a TLE set)."""

    kind: Literal["scenario", "catalog"]
    name: str = Field(description="the situation's name (the file name's stem when the file gives none); the "
                      "catalog's file name")
    scenario: dict[str, Any] | None = Field(description="the native scenario schema (docs/scenario-format.md); "
                                            "null for a catalog")
    warnings: list[str] = Field(default_factory=list, description="notes from reading CCSDS CDMs (units, NaN values)")
    cdm: list[CdmAssessment] = Field(default_factory=list, description="for CDMs: each CDM's conjunction with "
                                     "our Pc beside the CDM's (spacenav cdm)")
    catalog: CatalogSummary | None = Field(None, description="for a TLE set (a .txt or .tle file that is not a "
                                           "CDM): the catalog read, to re-screen plans against")


class GenerateRequest(BaseModel):
    """A random dangerous situation of the paper's experiment (spacenav.generator, Appendix A)."""

    model_config = ConfigDict(extra="forbid")
    seed: int = Field(0, ge=0, description="same seed, same situation")
    objects: int = Field(10, ge=1, le=1000, description="objects meeting the protected one")


class Generated(BaseModel):
    scenario: dict[str, Any]


# ----------------------------------------------------------------------------- request bodies (JSON)

class SimulateJSON(BaseModel):
    """JSON body of POST /api/simulate (a bare native scenario dict is accepted too)."""

    model_config = ConfigDict(extra="forbid")
    scenario: dict[str, Any] = Field(description="the native scenario schema")
    plan: list[dict[str, Any]] | None = Field(
        None, description="impulses as plan JSON files give them: {epoch_mjd2000, dv_rtn_mps: [R, T, N]} (or "
        "dv_eci_mps); none or [] simulates without a maneuver",
        examples=[[{"epoch_mjd2000": 6600.9637955, "dv_rtn_mps": [0.1048, 0.1001, 0.0]}]])


class OptimizeOptions(BaseModel):
    """The agent's settings (form fields of a multipart POST /api/optimize, or keys of its JSON body)."""

    model_config = ConfigDict(extra="forbid")
    agent: str = Field(DEFAULT_AGENT, description="a name of GET /api/agents")
    seed: int = Field(0, ge=0, description="seeds every random choice: same scenario, agent and seed, same plan")
    maneuvers: int = Field(1, ge=1, le=10, description="optimized impulses per plan")
    return_impulse: bool = Field(False, description="add the impulse that brings the orbit back after the last "
                                 "dangerous conjunction (spacenav optimize --return)")
    objective: Literal["reward", "min-dv"] = Field("reward", description="'reward': the situation's reward (the "
                                                   "paper's); 'min-dv': the smallest total dv that brings the total "
                                                   "Pc to pc_max or below (spacenav optimize --objective)")
    pc_max: float | None = Field(None, gt=0.0, lt=1.0, description="Pc the plan must reach: replaces the situation's "
                                 "Pc threshold (spacenav optimize --pc-max)")
    earliest: str | None = Field(None, description="earliest burn: UTC (2021-03-24T06:00:00) or MJD2000 days; opens "
                                 "the maneuver window there (spacenav cdm --earliest)",
                                 examples=["2018-01-26T22:00:00"])


class OptimizeJSON(OptimizeOptions):
    """JSON body of POST /api/optimize (a bare native scenario dict is accepted too: default settings)."""

    scenario: dict[str, Any] = Field(description="the native scenario schema")


# ----------------------------------------------------------------------------- results

class Impulse(BaseModel):
    epoch_mjd2000: float
    dv_rtn_mps: list[float] = Field(description="[R, T, N] m/s in the RTN frame of the state just before the burn")


class OutcomeConjunction(BaseModel):
    object: str
    tca_mjd2000: float
    tca_utc: str = Field(description="the TCA in UTC, ISO 8601 with milliseconds and Z")
    miss_distance_m: float
    relative_speed_mps: float
    pc: float | None
    kind: str = Field(description="tca (a true minimum), start / end (at the interval's boundary), impulse (at a burn)")
    dangerous: bool | None = Field(None, description="Pc above the situation's threshold")
    pc_threshold: float | None = Field(None, description="the situation's Pc threshold")


class Outcome(BaseModel):
    """Outcome.to_json_dict(): one plan's simulation."""

    conjunctions: list[OutcomeConjunction]
    total_pc: float | None
    fuel_mps: float | None
    deviations: dict[str, float | None] = Field(description="a (m), e, i, raan, argp, mean_anomaly (rad); e_vector "
                                                 "(change of the eccentricity vector), arg_latitude (of argp + M, rad)")
    reward: float | None
    reward_components: dict[str, float | None]
    violations: list[Violation] = Field(description="hard restrictions the plan breaks")


class Violation(BaseModel):
    """A hard restriction a plan breaks (spacenav.engine.Violation)."""

    code: Literal["window", "max_dv", "budget", "escape"] = Field(
        description="window: a burn outside the maneuver window; max_dv: an impulse above the dv cap; budget: the "
                    "fuel budget exceeded; escape: a burn onto an escape orbit (not simulated, values null)")
    message: str = Field(description="the same in words, with the limit")


class BPlane(BaseModel):
    """The encounter plane at TCA (axes of Environment.encounter_planes: x along the radial direction
    projected on the plane perpendicular to the relative velocity, y completing it)."""

    miss_m: list[float] = Field(description="(2,) the object's position relative to the protected one")
    cov_m2: list[list[float]] = Field(description="(2, 2) combined position covariance")
    hbr_m: float


class ViewConjunction(BaseModel):
    object: str
    tca_s: float = Field(description="s from the situation start")
    tca_mjd2000: float
    miss_m: float
    relative_speed_mps: float
    pc: float | None
    dangerous: bool = Field(description="pc > threshold_pc")
    kind: str
    position_km: list[float] = Field(description="the protected object's ECI position at TCA")
    b_plane: BPlane | None = Field(description="null for boundary and impulse minima")


class ViewProtected(BaseModel):
    name: str
    nominal_km: list[list[float]] = Field(description="(T, 3) ECI positions without a maneuver")
    maneuvered_km: list[list[float]] | None = Field(description="(T, 3) with the plan; null without one")


class ViewObject(BaseModel):
    name: str
    positions_km: list[list[float]] = Field(description="(T, 3) ECI positions")


class ViewBurn(BaseModel):
    t_s: float
    position_km: list[float]
    dv_rtn_mps: list[float]


class DistanceCurve(BaseModel):
    name: str
    nominal_m: list[float]
    maneuvered_m: list[float] | None


class Distances(BaseModel):
    times_s: list[float]
    objects: list[DistanceCurve]


class View(BaseModel):
    """What the 3D and 2D views draw (spacenav.web.views.build_view)."""

    name: str
    start_mjd2000: float
    duration_s: float
    threshold_pc: float
    times_s: list[float] = Field(description="(T,) s from the start: even samples plus every burn and TCA")
    protected: ViewProtected
    objects: list[ViewObject]
    burns: list[ViewBurn]
    conjunctions: list[ViewConjunction] = Field(description="with the plan (without one: as conjunctions_nominal)")
    conjunctions_nominal: list[ViewConjunction]
    distance: Distances


class SimulateResult(BaseModel):
    run_id: str
    name: str
    situation: str = Field(description="the situation's key: a hash of its content (GET /runs?situation=...)")
    plan: list[Impulse]
    outcome: Outcome
    outcome_without_maneuver: Outcome = Field(description="the outcome without a maneuver")
    warnings: list[str] = Field(description="close approaches whose 2D Pc is not to be trusted (spacenav.planning."
                                "validity_warnings)")
    view: View
    wall_s: float


class JobCreated(BaseModel):
    id: str
    situation: str = Field(description="the key of the situation the plan is made for (as /simulate gives it)")


class Progress(BaseModel):
    iteration: int = Field(description="iterations so far, over all runs of the agent (CE agents run twice)")
    best_reward: float | None
    evaluations: int = Field(description="plans evaluated so far")


class RunSummary(BaseModel):
    id: str
    kind: RunKind
    name: str
    situation: str | None = Field(description="the key of the situation the run was made for")
    agent: str | None
    seed: int | None
    status: RunStatus
    error: str | None
    created: str
    finished: str | None
    total_pc: float | None
    reward: float | None
    fuel_mps: float | None


class Runs(BaseModel):
    runs: list[RunSummary] = Field(description="newest first")


class Job(BaseModel):
    """A run's state; the result fields are set when the status is done."""

    id: str
    kind: RunKind
    status: RunStatus
    agent: str | None
    seed: int | None
    maneuvers: int | None
    name: str
    situation: str | None = Field(description="the key of the situation the run was made for")
    progress: Progress
    error: str | None
    created: str = Field(description="ISO-8601 UTC")
    started: str | None
    finished: str | None
    plan: list[Impulse] | None = None
    outcome: Outcome | None = None
    rescreen: dict[str, Any] | None = Field(None, description="with a catalog: the last re-screen of the plan "
                                            "(spacenav.rescreen.RescreenedPlan.to_dict: approaches, rounds, "
                                            "added_objects)")
    verdict: dict[str, Any] | None = Field(None, description="whether the plan mitigates the situation "
                                           "(spacenav.verdict: status, threshold_pc, total_pc, above_threshold, "
                                           "reasons, line); the run's status is 'unmitigated' when it does not")
    outcome_without_maneuver: Outcome | None = Field(None, description="the outcome without a maneuver")
    view: View | None = None
    wall_s: float | None = None
    message: str | None = None
    evaluations: int | None = None
    reward: float | None = None
    objective: str | None = Field(None, description="reward or min-dv")
    pc_max: float | None = Field(None, description="the situation's Pc threshold")
    stopped: dict[str, Any] | None = Field(None, description="why the search stopped (spacenav.agents.OptimizeResult."
                                           "stopped, e.g. {\"iterations\": 30})")
    confirmation: dict[str, Any] | None = Field(None, description="numerical propagator: the plan's outcome is by "
                                                "full integration; the batch model's figures "
                                                "(spacenav.agents.OptimizeResult.confirmation)")


class RunDetail(Job):
    scenario: dict[str, Any] = Field(description="the situation the run was made on, native schema")


# ----------------------------------------------------------------------------- multipart form fields

class ScenarioForm(BaseModel):
    """Form fields beside the ``file`` parts of a multipart upload."""

    model_config = ConfigDict(extra="forbid")
    hbr_m: float | None = Field(None, ge=0, description="hard-body radius (m) for CDMs that give none "
                                "(spacenav cdm --hbr)")


class SimulateForm(ScenarioForm):
    plan: str | None = Field(None, description="plan JSON text (as POST /api/simulate's JSON plan); a plan file "
                             "(.json, .csv, an action table) may be sent as a file part named 'plan' instead")


Duplicates = Literal["error", "latest", "keep"]


class CatalogForm(BaseModel):
    """How a TLE/OMM catalog upload is read."""

    model_config = ConfigDict(extra="forbid")
    duplicates: Duplicates = Field("error", description="a catalog with several element sets of one NORAD id (a TLE "
                                   "history): 'error', 'latest' (the newest set of each object) or 'keep' (all); "
                                   "spacenav optimize --duplicates")


class ScenarioUploadForm(ScenarioForm, CatalogForm):
    """Form fields of POST /api/scenario: hbr_m for CDMs, duplicates for a TLE set."""


class OptimizeForm(OptimizeOptions, ScenarioForm, CatalogForm):
    """Form fields of a multipart POST /api/optimize; with a file part ``catalog`` (TLE/OMM) the plan is
    re-screened against it and planned again while it meets a dangerous object outside the situation."""

    rescreen_km: float = Field(10.0, ge=0.01, description="screening distance of the re-screen, km "
                               "(spacenav optimize --rescreen-km)")
    max_rounds: int = Field(3, ge=1, le=10, description="most plans made while re-screening finds new dangerous "
                            "objects (spacenav optimize --max-rounds)")
