"""Maneuver plans as JSON or CSV (and the original project's action tables).

JSON: a list of impulses ``[{"epoch_mjd2000": 6600.1, "dv_rtn_mps": [r, t, n]}]``
(or an object with a ``"plan"`` list, as ``spacenav optimize --json`` prints).
An impulse may give ``"dv_eci_mps": [x, y, z]`` instead; it is rotated into the
RTN frame of the pre-burn state, which needs the situation.

CSV: header ``epoch_mjd2000,dv_r_mps,dv_t_mps,dv_n_mps`` (RTN) or
``epoch_mjd2000,dv_x_mps,dv_y_mps,dv_z_mps`` (ECI). A file starting with the
original's header ``# dVx,dVy,dVz,time to request`` is read as an action table.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path, PurePath
from typing import TYPE_CHECKING, Any

from ..errors import FormatError, PlanError, SpaceNavError
from ..model import Impulse, ManeuverPlan, check_number, check_vector
from .files import parse_number, read_text, write_text
from .original import loads_action_table
from .scenario import parse_json

if TYPE_CHECKING:
    from ..engine import Environment

RTN_COLUMNS = ("epoch_mjd2000", "dv_r_mps", "dv_t_mps", "dv_n_mps")
ECI_COLUMNS = ("epoch_mjd2000", "dv_x_mps", "dv_y_mps", "dv_z_mps")


def _build(rows: list[tuple[str, float, list[float]]], environment: Environment | None, source: str) -> ManeuverPlan:
    """rows: (frame 'rtn'|'eci', epoch, dv); ECI rows need the situation's environment."""
    try:
        if any(frame == "eci" for frame, _, _ in rows):
            if environment is None:
                raise PlanError("ECI impulses need the situation to convert them to RTN", field="dv_eci_mps",
                                has_value=False)
            return environment.plan_from_frames([(epoch, dv, frame) for frame, epoch, dv in rows])
        return ManeuverPlan(tuple(Impulse(epoch, tuple(dv)) for _, epoch, dv in rows))
    except SpaceNavError as err:
        raise err.with_source(source) from None


def plan_from_json_data(data: Any, environment: Environment | None = None, *, source: str = "<json>") -> ManeuverPlan:
    """Plan from parsed JSON (list of impulses or ``{"plan": [...]}``)."""
    if isinstance(data, dict) and "plan" in data:
        data = data["plan"]
    if not isinstance(data, list):
        raise PlanError("a plan must be a list of impulses", field="plan", value=data, source=source)
    rows = []
    for k, imp in enumerate(data):
        where = f"[{k}]"
        if not isinstance(imp, dict):
            raise PlanError("an impulse must be an object", field=where, value=imp, source=source)
        unknown = set(imp) - {"epoch_mjd2000", "dv_rtn_mps", "dv_eci_mps"}
        if unknown:
            key = sorted(unknown)[0]
            raise PlanError("unknown field (allowed: epoch_mjd2000, dv_rtn_mps, dv_eci_mps)",
                            field=f"{where}.{key}", value=imp[key], source=source)
        if "epoch_mjd2000" not in imp:
            raise PlanError("is missing (required)", field=f"{where}.epoch_mjd2000", source=source, has_value=False)
        try:
            epoch = check_number(imp["epoch_mjd2000"], f"{where}.epoch_mjd2000", cls=PlanError)
        except SpaceNavError as err:
            raise err.with_source(source) from None
        if ("dv_rtn_mps" in imp) == ("dv_eci_mps" in imp):
            raise PlanError("give exactly one of dv_rtn_mps or dv_eci_mps", field=f"{where}.dv_rtn_mps",
                            source=source, has_value=False)
        key = "dv_rtn_mps" if "dv_rtn_mps" in imp else "dv_eci_mps"
        try:
            dv = list(check_vector(imp[key], f"{where}.{key}", 3, cls=PlanError))
        except SpaceNavError as err:
            raise err.with_source(source) from None
        rows.append(("rtn" if key == "dv_rtn_mps" else "eci", epoch, dv))
    return _build(rows, environment, source)


def plan_from_csv_text(text: str, environment: Environment | None = None, *, source: str = "<csv>") -> ManeuverPlan:
    """A plan from plan CSV text (RTN or ECI header; not an action table: :func:`loads_plan` tells them apart)."""
    reader = csv.reader(io.StringIO(text))
    try:
        lines = [(k + 1, row) for k, row in enumerate(reader) if row and any(c.strip() for c in row)]
    except csv.Error as err:  # e.g. a field beyond the csv module's size limit, a stray carriage return
        raise FormatError(f"line {reader.line_num}: not a valid CSV file ({err})", source=source) from None
    if not lines:
        raise FormatError("plan file is empty", source=source)
    header = tuple(c.strip() for c in lines[0][1])
    if header == RTN_COLUMNS:
        frame = "rtn"
    elif header == ECI_COLUMNS:
        frame = "eci"
    else:
        raise FormatError(f"line 1: header must be {','.join(RTN_COLUMNS)} or {','.join(ECI_COLUMNS)}",
                          field="header", value=",".join(header), source=source)
    rows = []
    for lineno, row in lines[1:]:
        if len(row) != 4:
            raise FormatError(f"line {lineno}: expected 4 columns, got {len(row)}", field="row",
                              value=",".join(row), source=source)
        vals = [parse_number(cell, field=name, lineno=lineno, source=source)
                for name, cell in zip(header, row, strict=True)]
        rows.append((frame, vals[0], vals[1:]))
    return _build(rows, environment, source)


def read_plan(path: str | Path, environment: Environment | None = None) -> ManeuverPlan:
    """Read a plan file (.json or .csv, or an original action table) for a situation:
    :func:`loads_plan` of the file's text.

    ``environment`` is needed for ECI impulses and for action tables (whose
    times count from the situation start).
    """
    return loads_plan(read_text(path), str(path), environment)


def loads_plan(text: str, source: str, environment: Environment | None = None, *,
               fmt: str | None = None) -> ManeuverPlan:
    """A plan from its text: JSON, CSV or (CSV text starting with ``#``) an original action table,
    chosen by the extension of ``source`` (the file's name, which messages name) unless ``fmt``
    ("json" or "csv") says. ``environment``: as for :func:`read_plan`."""
    suffix = PurePath(source).suffix
    kind = fmt if fmt is not None else suffix.lower().lstrip(".")
    if kind == "json":
        return plan_from_json_data(parse_json(text, source), environment, source=source)
    if kind == "csv":
        if text.lstrip().startswith("#"):
            if environment is None:
                raise PlanError("an action table needs the situation (its times count from the start)",
                                field="table", source=source, has_value=False)
            start = environment.situation.start_mjd2000
            rows = [("eci", start + off, list(dv)) for off, dv in loads_action_table(text, source)]
            return _build(rows, environment, source)
        return plan_from_csv_text(text, environment, source=source)
    if fmt is not None:
        raise FormatError("unknown plan format (use json or csv)", field="fmt", value=fmt, source=source)
    raise FormatError("unknown plan extension (use .json or .csv)", field="extension", value=suffix,
                      source=source)


def plan_to_json_data(plan: ManeuverPlan, environment: Environment | None = None) -> list[dict[str, Any]]:
    """JSON form of a plan; with an environment the ECI dv is added for reference."""
    eci = environment.impulses_eci(plan) if environment is not None and len(plan) else []
    out = []
    for k, imp in enumerate(plan.impulses):
        item: dict[str, Any] = {"epoch_mjd2000": imp.epoch_mjd2000, "dv_rtn_mps": list(imp.dv_rtn_mps)}
        if eci:
            item["dv_eci_mps"] = [float(x) for x in eci[k]]
        out.append(item)
    return out


def dumps_plan(plan: ManeuverPlan, fmt: str = "json") -> str:
    """The text of a plan file, ``fmt`` "json" or "csv" (RTN dv), as :func:`write_plan` writes it."""
    if fmt == "json":
        return json.dumps(plan_to_json_data(plan), indent=2) + "\n"
    if fmt == "csv":
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(RTN_COLUMNS)
        for imp in plan.impulses:
            writer.writerow([repr(imp.epoch_mjd2000)] + [repr(x) for x in imp.dv_rtn_mps])
        return buf.getvalue()
    raise FormatError("can write json or csv plans", field="fmt", value=fmt)


def write_plan(plan: ManeuverPlan, path: str | Path) -> None:
    """Write a plan as JSON (RTN) or CSV (RTN), chosen by extension: :func:`dumps_plan` written to ``path``."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".json", ".csv"):
        raise FormatError("can write .json or .csv plans", field="extension", value=path.suffix, source=str(path))
    write_text(path, dumps_plan(plan, suffix[1:]))
