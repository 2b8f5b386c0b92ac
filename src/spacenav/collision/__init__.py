"""Collision probability (Pc): a registry of methods validated against published vectors.

The flat entry points:

- :func:`pc` — Pc of two objects from their inertial states at TCA;
- :func:`pc_2d` — Pc from the miss vector and covariance in the encounter plane.

Methods (``PC_METHODS``; each documents its source and domain of validity):
``foster`` (the exact 2D integral, the reference), ``elrod``, ``chan``,
``chen-bai`` (the paper's), ``max`` (maximum over covariance scaling),
``monte-carlo`` (two-body Monte Carlo) and ``nc3d`` (Hall's 3D expected number
of collisions, for slow encounters). ``check_2d_validity`` says when the 2D
assumption breaks. See docs/collision-probability.md.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import SpaceNavError, registered
from .covariance import (
    CovarianceWarning,
    PcWarning,
    clip_eigenvalues,
    combined_covariance,
    frame_to_rtn,
    inertial_velocity,
    remediate_2x2,
    rtn_sigmas,
    rtn_to_frame,
    sigmas,
)
from .encounter import encounter_basis, principal_axes, project_to_encounter_plane
from .inputs import check_array, check_hbr, scalar_or_array
from .maximum import DilutionPc, dilution_max_pc, frisbee_max_pc, pc_max, pc_max_alfriend
from .methods import pc_chan, pc_chen_bai, pc_chen_bai_ntw, pc_elrod, pc_foster
from .monte_carlo import MonteCarloPc, clopper_pearson, monte_carlo_window, pc_monte_carlo
from .nc3d import Nc3DResult, nc3d_single, pc_nc3d
from .registry import PC_METHODS, PcMethod, register_pc_method
from .validity import Validity2D, check_2d_validity

__all__ = [
    "PC_METHODS",
    "CovarianceWarning",
    "DilutionPc",
    "MonteCarloPc",
    "Nc3DResult",
    "PcMethod",
    "PcWarning",
    "Validity2D",
    "check_2d_validity",
    "clip_eigenvalues",
    "clopper_pearson",
    "combined_covariance",
    "dilution_max_pc",
    "encounter_basis",
    "frame_to_rtn",
    "frisbee_max_pc",
    "get_pc_method",
    "inertial_velocity",
    "monte_carlo_window",
    "nc3d_single",
    "pc",
    "pc_2d",
    "pc_chan",
    "pc_chen_bai",
    "pc_chen_bai_ntw",
    "pc_elrod",
    "pc_foster",
    "pc_max",
    "pc_max_alfriend",
    "pc_monte_carlo",
    "pc_nc3d",
    "principal_axes",
    "project_to_encounter_plane",
    "register_pc_method",
    "remediate_2x2",
    "rtn_sigmas",
    "rtn_to_frame",
    "sigmas",
]


def get_pc_method(name: str, field: str = "pc_method") -> PcMethod:
    """The Pc method registered as ``name``; a SpaceNavError naming ``field``, the known methods and
    the closest one otherwise."""
    return registered(PC_METHODS, name, "Pc method", field)


def _covariance(value, name: str, sizes: tuple[int, ...], used: int) -> np.ndarray:
    """Checked covariance; only its leading ``used`` x ``used`` block must be symmetric.

    A block asymmetric by at most 1e-3 of sqrt(C_ii C_jj) (published data carry
    such round-off) is symmetrized with a CovarianceWarning; more is an error.
    """
    arr = np.asarray(value, dtype=float) if not isinstance(value, np.ndarray) else value.astype(float)
    size = arr.shape[-1] if arr.ndim >= 2 else None
    if size not in sizes:
        shapes = " or ".join(f"(..., {n}, {n})" for n in sizes)
        raise SpaceNavError(f"must have shape {shapes}, got {arr.shape}", field=name, value=value)
    arr = check_array(arr, name, (size, size))
    block = arr[..., :used, :used]
    diag = np.abs(np.diagonal(block, axis1=-2, axis2=-1))
    scale = np.sqrt(diag[..., :, None] * diag[..., None, :])
    asymmetry = np.abs(block - np.swapaxes(block, -1, -2))
    if np.any(asymmetry > 1e-3 * scale + 1e-300):
        raise SpaceNavError("covariance must be symmetric", field=name, value=value)
    if np.any(asymmetry > 0):
        if np.any(asymmetry > 1e-9 * scale):
            worst = float(np.max(asymmetry / np.maximum(scale, 1e-300)))
            warnings.warn(f"{name}: covariance slightly asymmetric (at most {worst:.2g} of sqrt(C_ii C_jj)); "
                          "symmetrized", CovarianceWarning, stacklevel=3)
        arr = arr.copy()
        arr[..., :used, :used] = 0.5 * (block + np.swapaxes(block, -1, -2))
    return arr


def pc_2d(miss, cov, hbr, method: str = "foster", **options):
    """Pc in the encounter plane.

    Parameters
    ----------
    miss : (..., 2) array, m — miss vector in the encounter plane.
    cov : (..., 2, 2) array, m^2 — combined covariance in the same axes.
    hbr : (...) array, m — combined hard-body radius (inf allowed: Pc 1).
    method : an ``"encounter-plane"`` method of ``PC_METHODS``.
    options : passed to the method (e.g. ``terms`` for ``chan``).

    Returns
    -------
    Pc with the broadcast batch shape (a float for scalar input). A covariance
    with a negative eigenvalue is remediated as CARA does (warning), or gives
    NaN when it cannot be.
    """
    entry = get_pc_method(method, field="method")
    if entry.inputs != "encounter-plane":
        raise SpaceNavError("needs both objects' states and 6x6 covariances: use spacenav.collision.pc()",
                            field="method", value=method)
    miss = check_array(miss, "miss", (2,))
    cov = _covariance(cov, "cov", (2,), 2)
    hbr = check_hbr(hbr)
    batch = np.broadcast_shapes(miss.shape[:-1], cov.shape[:-2], hbr.shape)
    cov = remediate_2x2(np.broadcast_to(cov, (*batch, 2, 2)), np.broadcast_to(hbr, batch))
    return scalar_or_array(entry.function(miss, cov, hbr, **options))


def pc(r1, v1, cov1, r2, v2, cov2, hbr, method: str = "foster", **options):
    """Pc of two objects from their inertial states at TCA.

    Parameters
    ----------
    r1, v1, r2, v2 : (..., 3) arrays, m and m/s — states at TCA, one inertial frame.
    cov1, cov2 : (..., 3, 3) position or (..., 6, 6) state covariances in that
        frame (m^2, m^2/s, m^2/s^2); uncorrelated between the objects.
    hbr : (...) array, m — combined hard-body radius.
    method : name in ``PC_METHODS``. Encounter-plane methods project the miss
        vector and the combined position covariance on the plane perpendicular
        to the relative velocity; ``"states"`` methods (monte-carlo, nc3d) need
        6x6 covariances.
    options : passed to the method (e.g. ``seed`` for monte-carlo).

    Returns
    -------
    Pc with the broadcast batch shape (a float for scalar input).
    """
    entry = get_pc_method(method, field="method")
    sizes, used = ((3, 6), 3) if entry.inputs == "encounter-plane" else ((6,), 6)
    r1, v1, r2, v2 = (check_array(a, n, (3,)) for a, n in ((r1, "r1"), (v1, "v1"), (r2, "r2"), (v2, "v2")))
    c1, c2 = _covariance(cov1, "cov1", sizes, used), _covariance(cov2, "cov2", sizes, used)
    hbr = check_hbr(hbr)
    if entry.inputs == "states":
        return scalar_or_array(entry.function(r1, v1, c1, r2, v2, c2, hbr, **options))
    dv = v2 - v1
    still = np.linalg.norm(dv, axis=-1) == 0
    if np.any(still):
        warnings.warn(f"{int(np.sum(still))} conjunction(s) with zero relative velocity: no encounter plane, "
                      "2D Pc is NaN (use a states method such as nc3d)", PcWarning, stacklevel=2)
        dv = np.where(still[..., None], np.array([1.0, 0.0, 0.0]), dv)
    miss, cov = project_to_encounter_plane(r2 - r1, dv, combined_covariance(c1, c2))
    batch = np.broadcast_shapes(miss.shape[:-1], cov.shape[:-2], hbr.shape)
    cov = remediate_2x2(np.broadcast_to(cov, (*batch, 2, 2)), np.broadcast_to(hbr, batch))
    out = np.asarray(entry.function(miss, cov, hbr, **options), dtype=float)
    return scalar_or_array(np.where(still, np.nan, out))
