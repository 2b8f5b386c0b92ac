"""The registry of collision-probability methods.

Two kinds of method exist, by what they need:

- ``"encounter-plane"``: ``function(miss, cov, hbr, **options) -> Pc`` with the
  miss vector ``miss`` (..., 2) in m, the combined covariance ``cov`` (..., 2, 2)
  in m^2 and the hard-body radius ``hbr`` (...) in m, all in the encounter plane
  (perpendicular to the relative velocity). The short-encounter (2D) methods.
- ``"states"``: ``function(r1, v1, cov1, r2, v2, cov2, hbr, **options) -> Pc``
  with both inertial states at TCA, (..., 3) in m and m/s, and their 6x6 state
  covariances (..., 6, 6) in m^2, m^2/s, m^2/s^2 (same frame). Methods that follow
  the motion over time (Monte Carlo, 3D / curvilinear).

Every entry documents its source, its domain of validity and, for the
encounter-plane approximations, its worst relative error against ``foster``
inside that domain (checked by ``tests/test_pc_registry.py``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

PcFunction = Callable[..., np.ndarray]
PcInputs = Literal["encounter-plane", "states"]


@dataclass(frozen=True)
class PcMethod:
    """A registered Pc method.

    Attributes
    ----------
    name : registry key (CLI and scenario name).
    function : the method, called as described in the module docstring.
    inputs : ``"encounter-plane"`` or ``"states"``.
    summary : one line for tables and ``--help``.
    source : the publication the method implements.
    validity : where the method is valid, in words.
    accuracy : documented worst relative error against ``foster`` inside
        ``validity`` (None for the reference and for methods that are not
        approximations of the 2D integral).
    domain : for the approximations, ``domain(u1, u2, s1, s2, hbr) -> bool``
        array: where ``accuracy`` holds, in the encounter plane's principal axes
        (miss components u1, u2 along the major and minor axes, sigmas s1 >= s2,
        all in m; see :func:`spacenav.collision.principal_axes`).
    """

    name: str
    function: PcFunction
    inputs: PcInputs = "encounter-plane"
    summary: str = ""
    source: str = ""
    validity: str = ""
    accuracy: float | None = None
    domain: Callable[..., np.ndarray] | None = None


PC_METHODS: dict[str, PcMethod] = {}


def register_pc_method(name: str, function: PcFunction, summary: str = "", source: str = "", *,
                       inputs: PcInputs = "encounter-plane", validity: str = "",
                       accuracy: float | None = None, domain: Callable[..., np.ndarray] | None = None) -> None:
    """Add a Pc method to the registry under ``name`` (replaces an existing one)."""
    if inputs not in ("encounter-plane", "states"):
        raise ValueError(f"inputs must be 'encounter-plane' or 'states', got {inputs!r}")
    PC_METHODS[name] = PcMethod(name, function, inputs, summary, source, validity, accuracy, domain)
