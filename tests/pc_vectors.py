"""Loader of the published collision-probability test vectors (tests/data/pc/).

Converts every vector to SI and to one inertial frame: positions m, velocities
m/s, covariances m^2 (ECI; RTN covariances rotated with each object's own state,
block-wise as CARA's RIC2ECI), HBR m. The provenance of each vector (repository,
path, commit, the source's tolerance) is in the file itself; see
tests/data/pc/PROVENANCE.md.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from spacenav.core.frames import covariance_rtn_to_eci

VECTORS_FILE = Path(__file__).parent / "data" / "pc" / "pc_test_vectors.json"


@dataclass(frozen=True)
class Vector:
    """One published case, in SI units and ECI."""

    name: str
    r1: np.ndarray
    v1: np.ndarray
    cov1: np.ndarray | None
    r2: np.ndarray
    v2: np.ndarray
    cov2: np.ndarray | None
    hbr: float
    expected: float
    raw: dict

    @property
    def tolerance(self) -> dict:
        return self.raw["tolerance_used_by_source"]


def _number(value) -> float:
    return math.nan if value in ("NaN", None) else float(value)


def _convert(raw: dict) -> Vector:
    units = raw["units"]
    length = 1000.0 if units.get("position") == "km" else 1.0
    speed = 1000.0 if units.get("velocity") == "km/s" else 1.0
    cov_text = units.get("covariance", "")
    cov_scale = 1e6 if cov_text.startswith("km^2") else 1.0
    hbr_scale = 1000.0 if units.get("HBR") == "km" else 1.0
    r1, v1 = np.array(raw["r1"]) * length, np.array(raw["v1"]) * speed
    r2, v2 = np.array(raw["r2"]) * length, np.array(raw["v2"]) * speed
    covs = []
    for cov, r, v in ((raw["C1"], r1, v1), (raw["C2"], r2, v2)):
        if cov is None:
            covs.append(None)
            continue
        c = np.array(cov, dtype=float) * cov_scale
        if (raw.get("covariance_frame") or "").startswith("RTN"):
            c = covariance_rtn_to_eci(c, r, v)
        covs.append(c)
    hbr = _number(raw["HBR"]) * hbr_scale if raw["HBR"] is not None else math.nan
    return Vector(raw["name"], r1, v1, covs[0], r2, v2, covs[1], hbr, _number(raw["expected_pc"]), raw)


@cache
def vectors() -> tuple[Vector, ...]:
    """Every vector of the file, converted."""
    return tuple(_convert(raw) for raw in json.loads(VECTORS_FILE.read_text()))


def select(*words: str) -> list[Vector]:
    """Vectors whose name contains every one of ``words``."""
    return [v for v in vectors() if all(w in v.name for w in words)]
