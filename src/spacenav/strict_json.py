"""Strict JSON out (RFC 8259): no NaN, no Infinity, in anything SpaceNav prints or writes.

Python's ``json.dumps`` writes ``NaN`` and ``Infinity`` by default, which strict parsers (and
other languages' JSON libraries) refuse. Every ``--json`` output, results file and JSON export goes
through :func:`dumps`: a value that is not a finite number becomes ``null`` (the producer says why
in a neighbouring field where it matters, e.g. ``pc_2d_reasons`` or a ``warnings`` list), and
``allow_nan=False`` makes a forgotten one an error here instead of invalid JSON downstream.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np


def finite_or_none(value: Any) -> Any:
    """``value`` with every non-finite float (Python or numpy) replaced by None, in nested dicts,
    lists and tuples (tuples become lists, numpy scalars Python numbers)."""
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    if isinstance(value, np.generic):  # numpy scalars as Python numbers
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def dumps(value: Any, **kwargs: Any) -> str:
    """``json.dumps`` of :func:`finite_or_none` ``(value)``, strict (``allow_nan=False``)."""
    return json.dumps(finite_or_none(value), allow_nan=False, **kwargs)
