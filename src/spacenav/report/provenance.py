"""Where a report comes from: its input files (name and SHA-256), the SpaceNav version, the model
settings, each object's hard-body radius and covariance source, and the re-screening; made by
:func:`gather_provenance`. Everything but the creation time is a function of the inputs, so two
reports of the same inputs differ only in that line.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from .. import __version__
from ..engine import Environment
from ..epochs import mjd2000_to_iso
from ..errors import SpaceNavError
from ..io.cdm import CdmConjunction, newest_per_secondary
from ..model import SpaceObject, Uncertainty

#: what the report says about catalog re-screening (``spacenav report`` takes no catalog)
NOT_RESCREENED = ("not re-screened against a catalog: only the objects of the inputs are counted "
                  "(spacenav optimize --catalog or spacenav cdm --optimize --catalog re-screen a plan)")


@dataclass(frozen=True)
class InputFile:
    """One input file: its role (``scenario``, ``CDM``, ``plan``), base name and SHA-256 (hex) of its bytes."""

    role: str
    name: str
    sha256: str


@dataclass(frozen=True)
class ObjectSource:
    """Where one object's numbers come from. ``hbr_m`` is the hard-body radius (m) of its pair with
    the protected object (None for the protected object itself)."""

    name: str
    hbr_m: float | None
    hbr_source: str
    covariance_source: str


@dataclass(frozen=True)
class Provenance:
    """When and from what a report was made.

    created_utc : ISO-8601 UTC creation time, the only part that is not a function of the inputs.
    settings : (setting, value) rows: propagator, Pc method, thresholds, interval, window, steps.
    objects : the protected object first, then the others in the situation's order.
    """

    created_utc: str
    spacenav_version: str
    inputs: tuple[InputFile, ...]
    settings: tuple[tuple[str, str], ...]
    objects: tuple[ObjectSource, ...]
    rescreening: str = NOT_RESCREENED


def gather_provenance(situation_files: Sequence[str | Path], environment: Environment, *,
                      plan_file: str | Path | None = None, agent: str | None = None, seed: int | None = None,
                      cdms: Sequence[CdmConjunction] = (), hbr_option_m: float | None = None,
                      created_utc: str | None = None) -> Provenance:
    """The provenance of a report of ``environment``'s situation.

    situation_files : the scenario file, or the CDM files, the situation was read from (none: a
        situation built in Python).
    plan_file : the plan file reported; agent, seed : the agent (and its seed) that made the plan.
    cdms : the conjunctions read from the CDM files (they tell each object's hard-body radius
        source, with ``hbr_option_m``, the ``--hbr`` given in m).
    created_utc : the creation time to state (default: now, to the second).

    Raises SpaceNavError naming the file when an input cannot be read.
    """
    role = "CDM" if cdms else "scenario"
    inputs = [_input_file(role, path) for path in situation_files]
    if plan_file is not None:
        inputs.append(_input_file("plan", plan_file))
        plan = f"the plan file {Path(plan_file).name}"
    elif agent is not None:
        plan = f"optimized by agent {agent}" + ("" if seed is None else f", seed {seed}")
    else:
        plan = "none (the unmaneuvered situation)"
    created = created_utc or datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    origin = "scenario file" if situation_files else "the situation (given in Python)"
    return Provenance(created, __version__, tuple(inputs), _settings(environment, plan),
                      _object_sources(environment, cdms, hbr_option_m, origin))


def _input_file(role: str, path: str | Path) -> InputFile:
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise SpaceNavError(f"cannot read the file for its SHA-256: {err.strerror}", source=str(path),
                            has_value=False) from None
    return InputFile(role, path.name, hashlib.sha256(data).hexdigest())


def _settings(environment: Environment, plan: str) -> tuple[tuple[str, str], ...]:
    """The model settings and the time window and steps behind the report's numbers."""
    sit = environment.situation
    model, req = sit.model, sit.requirements
    lo, hi = sit.maneuver_window
    step_origin = "from the scenario" if model.grid_step_s is not None else "chosen from the shortest orbital period"
    hbr = ("per pair, in the objects' table" if model.hard_body_radius_m is None
           else f"{model.hard_body_radius_m:g} m for every pair")
    thresholds = ", ".join(f"{name} {'none' if value is None else f'{value:g}'}"
                           for name, value in req.thresholds.items())
    limits = (f"per impulse {_or_none(req.max_dv_per_impulse_mps, 'm/s')}, "
              f"fuel budget {_or_none(req.fuel_budget_mps, 'm/s')}")
    return (
        ("plan", plan),
        ("propagator", model.propagator),
        ("Pc method", model.pc_method),
        ("reward", f"{model.reward}; thresholds: {thresholds}"),
        ("dv limits", limits),
        ("interval", f"{_epoch(sit.start_mjd2000)} to {_epoch(sit.end_mjd2000)} ({sit.duration_s / 3600:.4g} h)"),
        ("maneuver window", f"{_epoch(lo)} to {_epoch(hi)}"),
        ("screening distance", f"{model.screening_distance_m:g} m"),
        ("screening grid step", f"{environment.grid_step_s:.6g} s ({step_origin})"),
        ("hard-body radius", hbr),
        ("gravitational parameter", f"{model.mu:.10g} m^3/s^2"),
    )


def _epoch(mjd2000: float) -> str:
    return f"{mjd2000_to_iso(mjd2000)} (MJD2000 {mjd2000:.7f})"


def _or_none(value: float | None, unit: str) -> str:
    return "none" if value is None else f"{value:g} {unit}"


def _object_sources(environment: Environment, cdms: Sequence[CdmConjunction], hbr_option_m: float | None,
                    origin: str) -> tuple[ObjectSource, ...]:
    """The protected object's and every other object's HBR and covariance source; an object not
    from a CDM has them from ``origin`` (the scenario file)."""
    sit = environment.situation
    by_name = {c.secondary.label: c for c in newest_per_secondary(cdms)}
    if cdms:
        protected = ObjectSource(sit.protected.name, None, "-", "none of its own: each CDM's two covariances are "
                                 "combined on its other object")
    else:
        protected = ObjectSource(sit.protected.name, None, f"{origin}: radius {sit.protected.radius_m:g} m",
                                 _scenario_covariance(sit.protected.uncertainty, origin))
    rows = [protected]
    for k, obj in enumerate(sit.objects):
        hbr = float(environment.hard_body_radius_m[k])
        cdm = by_name.get(obj.name)
        if cdm is not None:
            _, origin = cdm.hbr_m(hbr_option_m)
            file = Path(cdm.file).name
            source = "the --hbr option" if origin == "--hbr" else f"the CDM's {origin} ({file})"
            rows.append(ObjectSource(obj.name, hbr, source, f"CDM RTN covariances of both objects, combined ({file})"))
        else:
            rows.append(ObjectSource(obj.name, hbr, _scenario_hbr(environment, obj, origin),
                                     _scenario_covariance(obj.uncertainty, origin)))
    return tuple(rows)


def _scenario_hbr(environment: Environment, obj: SpaceObject, origin: str) -> str:
    sit = environment.situation
    if sit.model.hard_body_radius_m is not None:
        return f"{origin}: model.hard_body_radius_m"
    return f"{origin}: radii {sit.protected.radius_m:g} m (protected) + {obj.radius_m:g} m"


def _scenario_covariance(uncertainty: Uncertainty | None, origin: str) -> str:
    if uncertainty is None or not np.any(uncertainty.position_covariance()):
        return "none (zero)"
    if uncertainty.sigma_rtn_m is not None:
        return f"{origin}: sigma R, T, N = " + ", ".join(f"{s:g}" for s in uncertainty.sigma_rtn_m) + " m"
    n = len(uncertainty.covariance)
    return f"{origin}: {n}x{n} covariance in {uncertainty.frame}"
