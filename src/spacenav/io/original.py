"""The original project's formats (yandexdataschool/satellite-collision-avoidance, 2018).

``.env`` scenario (docs/design.md, The .env scenario format)::

    start, end                      # MJD2000
    osc | eph
    NAME                            # 5 lines per object (6 with eph), first = protected
    element epoch (MJD2000)
    a, e, i, raan, argp, M          # osc: m, rad   | eph: two lines x,y,z / vx,vy,vz
    mu_central, mu_self, radius, safe_radius
    fuel

Action table CSV: header ``# dVx,dVy,dVz,time to request``; dv in ECI (m/s);
row i is applied at start + sum_{j<i} t_j (days); the last time is ``nan``.

Imported ``.env`` situations get the original's model: Chen-Bai Pc with fixed
per-axis sigmas of 50 m (protected) and 300 m (others), collision radius = sum
of the radii, a 2 km gate, its thresholds (Pc 1e-4, fuel 10 m/s, a 100 m,
e/i/raan/argp 0.01) and 10 m/s per impulse; the fuel line of the protected object
becomes the fuel budget.
"""

from __future__ import annotations

import math
from pathlib import Path, PurePath

import numpy as np

from ..errors import FormatError, SpaceNavError
from ..model import (
    ORIGINAL_THRESHOLDS,
    CartesianState,
    KeplerianElements,
    ModelSettings,
    Requirements,
    Situation,
    SpaceObject,
    Uncertainty,
)
from .files import parse_number, read_text

ORIGINAL_SIGMA_PROTECTED_M = 50.0
ORIGINAL_SIGMA_OTHER_M = 300.0
ORIGINAL_MAX_DV_MPS = 10.0
ORIGINAL_GATE_M = 2000.0


def _floats(line: str, n: int, source: str, lineno: int, what: str, allow_nan: bool = False) -> list[float]:
    parts = [p.strip() for p in line.split(",")]
    if len(parts) != n:
        raise FormatError(f"line {lineno}: expected {n} comma-separated numbers ({what}), got {len(parts)}",
                          field=what, value=line.strip(), source=source)
    return [parse_number(p, field=what, lineno=lineno, source=source, allow_nan=allow_nan) for p in parts]


def read_env(path: str | Path) -> Situation:
    """Read an original ``.env`` scenario as a :class:`Situation` (original model settings):
    :func:`loads_env` of the file's text, named after the file."""
    return loads_env(read_text(path), str(path))


def loads_env(text: str, source: str) -> Situation:
    """An original ``.env`` scenario from its text. ``source`` is the file's name: messages name it,
    and the situation is named after its stem (``"mine.env"`` -> ``"mine"``), as :func:`read_env`
    names it after the file.

    Raises
    ------
    FormatError / SpaceNavError naming ``source``, the line and the field.
    """
    lines = [(k + 1, ln) for k, ln in enumerate(text.splitlines()) if ln.strip()]
    if len(lines) < 2:
        raise FormatError("file is empty or truncated (needs 'start, end' and 'osc'/'eph')", source=source)
    (l0, first), (l1, kind) = lines[0], lines[1]
    start, end = _floats(first, 2, source, l0, "start, end")
    kind = kind.strip()
    if kind not in ("osc", "eph"):
        raise FormatError(f"line {l1}: state type must be 'osc' or 'eph'", field="state type", value=kind,
                          source=source)
    per_object = 5 if kind == "osc" else 6
    body = lines[2:]
    if not body or len(body) % per_object:
        raise FormatError(f"expected {per_object} lines per object after line {l1}, got {len(body)} lines "
                          "(truncated file?)", source=source)
    objects: list[SpaceObject] = []
    mus: list[tuple[float, int]] = []
    fuel = None
    try:
        for k in range(0, len(body), per_object):
            block = body[k:k + per_object]
            idx = k // per_object
            label = "protected" if idx == 0 else f"object {idx}"
            name = block[0][1].strip()
            where = f"{label} ({name}, lines {block[0][0]}-{block[-1][0]})"
            epoch = _floats(block[1][1], 1, source, block[1][0], f"{label} epoch")[0]
            try:
                if kind == "osc":
                    el = _floats(block[2][1], 6, source, block[2][0], f"{label} elements a,e,i,W,w,M")
                    state = KeplerianElements(*el)
                    rest = block[3:]
                else:
                    r = _floats(block[2][1], 3, source, block[2][0], f"{label} position x,y,z")
                    v = _floats(block[3][1], 3, source, block[3][0], f"{label} velocity vx,vy,vz")
                    state = CartesianState(tuple(r), tuple(v))
                    rest = block[4:]
                mu, _mu_self, radius, _safe = _floats(rest[0][1], 4, source, rest[0][0],
                                                       f"{label} mu_central,mu_self,radius,safe_radius")
                if not mu > 0 or not math.isfinite(mu):
                    raise FormatError(f"line {rest[0][0]}: mu_central must be a positive number (m^3/s^2)",
                                      field="mu_central", value=mu)
                obj_fuel = _floats(rest[1][1], 1, source, rest[1][0], f"{label} fuel")[0]
                if not obj_fuel >= 0 or not math.isfinite(obj_fuel):
                    raise FormatError(f"line {rest[1][0]}: fuel must be a non-negative number (m/s)", field="fuel",
                                      value=obj_fuel)
                sigma = ORIGINAL_SIGMA_PROTECTED_M if idx == 0 else ORIGINAL_SIGMA_OTHER_M
                objects.append(SpaceObject(name, epoch, state, radius, Uncertainty(sigma_rtn_m=(sigma,) * 3)))
            except SpaceNavError as err:
                raise err.within(where) from None
            mus.append((mu, rest[0][0]))
            if idx == 0:
                fuel = obj_fuel
        mu0 = mus[0][0]
        for mu, lineno in mus[1:]:
            if not math.isclose(mu, mu0, rel_tol=1e-12):
                raise FormatError(f"line {lineno}: all objects must share the central body's mu ({mu0})",
                                  field="mu_central", value=mu, source=source)
        requirements = Requirements(
            thresholds=dict(ORIGINAL_THRESHOLDS),
            max_dv_per_impulse_mps=ORIGINAL_MAX_DV_MPS,
            fuel_budget_mps=fuel if fuel is not None and fuel > 0 else None,
        )
        model = ModelSettings(pc_method="chen-bai", screening_distance_m=ORIGINAL_GATE_M, mu=mu0)
        return Situation(objects[0], tuple(objects[1:]), start, end, requirements, model,
                         name=PurePath(source).stem)
    except SpaceNavError as err:
        raise err.with_source(source) from None


def read_action_table(path: str | Path) -> list[tuple[float, np.ndarray]]:
    """Read an action table as ``[(offset_days_from_start, dv_eci (3,)), ...]``: :func:`loads_action_table`
    of the file's text."""
    return loads_action_table(read_text(path), str(path))


def loads_action_table(text: str, source: str = "<action table>") -> list[tuple[float, np.ndarray]]:
    """An action table from its text as ``[(offset_days_from_start, dv_eci (3,)), ...]`` (``source``:
    the file's name in messages).

    Uses the documented semantics: row i at start + sum_{j<i} time_j. Rows with
    zero dv (waits) are dropped.
    """
    lines = text.splitlines()
    rows = []
    for lineno, line in enumerate(lines, start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        vals = _floats(s, 4, source, lineno, "dVx,dVy,dVz,time to request", allow_nan=True)
        rows.append((lineno, vals))
    if not rows:
        raise FormatError("action table has no rows", source=source)
    out = []
    offset = 0.0
    for k, (lineno, (dx, dy, dz, wait)) in enumerate(rows):
        for name, val in (("dVx", dx), ("dVy", dy), ("dVz", dz)):
            if not math.isfinite(val):
                raise FormatError(f"line {lineno}: dv must be finite", field=name, value=val, source=source)
        if any((dx, dy, dz)):
            out.append((offset, np.array([dx, dy, dz])))
        if k < len(rows) - 1:
            if not math.isfinite(wait) or wait < 0:
                raise FormatError(f"line {lineno}: time to request must be a non-negative number (days)",
                                  field="time to request", value=wait, source=source)
            offset += wait
    return out
