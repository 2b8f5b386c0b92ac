"""Collision probability (Pc): encounter-plane geometry and a registry of methods."""

from __future__ import annotations

import numpy as np

from ..errors import SpaceNavError
from .encounter import encounter_basis, principal_axes, project_to_encounter_plane
from .methods import PC_METHODS, PcMethod, pc_chen_bai, pc_foster, register_pc_method

__all__ = [
    "PC_METHODS",
    "PcMethod",
    "encounter_basis",
    "pc",
    "pc_2d",
    "pc_chen_bai",
    "pc_foster",
    "principal_axes",
    "project_to_encounter_plane",
    "register_pc_method",
]


def _method(name: str) -> PcMethod:
    try:
        return PC_METHODS[name]
    except KeyError:
        raise SpaceNavError(f"unknown Pc method (known: {', '.join(sorted(PC_METHODS))})",
                            field="method", value=name) from None


def pc_2d(miss, cov, hbr, method: str = "foster"):
    """Pc from the encounter-plane miss (..., 2) m, covariance (..., 2, 2) m^2, HBR (...) m."""
    out = _method(method).function(np.asarray(miss, float), np.asarray(cov, float), np.asarray(hbr, float))
    return float(out) if np.ndim(out) == 0 else out


def pc(r1, v1, cov1, r2, v2, cov2, hbr, method: str = "foster"):
    """Pc of two objects from their inertial states at TCA.

    r, v: (..., 3) in m, m/s; cov: (..., 3, 3) position or (..., 6, 6) state
    covariances in m^2 (same frame); hbr: combined hard-body radius (m). The
    covariances are assumed uncorrelated and add.
    """
    c1 = np.asarray(cov1, float)[..., :3, :3]
    c2 = np.asarray(cov2, float)[..., :3, :3]
    dr = np.asarray(r2, float) - np.asarray(r1, float)
    dv = np.asarray(v2, float) - np.asarray(v1, float)
    miss, cov = project_to_encounter_plane(dr, dv, c1 + c2)
    return pc_2d(miss, cov, hbr, method)
