"""Checks of the numeric inputs shared by every Pc entry point, and the shape of their results."""

from __future__ import annotations

import numpy as np

from ..errors import SpaceNavError


def check_array(value, name: str, tail: tuple[int, ...] = ()) -> np.ndarray:
    """``value`` as a float array of shape (..., *tail) with finite entries.

    Raises SpaceNavError naming ``name`` (the argument) and the value otherwise.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise SpaceNavError("must be a number or an array of numbers", field=name, value=value) from None
    if arr.ndim < len(tail) or arr.shape[arr.ndim - len(tail):] != tail:
        shape = "(..., " + ", ".join(map(str, tail)) + ")" if tail else "a number or (...)"
        raise SpaceNavError(f"must have shape {shape}, got {arr.shape}", field=name, value=value)
    if not np.all(np.isfinite(arr)):
        raise SpaceNavError("must be finite (found NaN or inf)", field=name, value=value)
    return arr


def check_hbr(value, *, allow_inf: bool = True) -> np.ndarray:
    """The combined hard-body radius (m): a number or array, >= 0 (inf allowed unless ``allow_inf=False``)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise SpaceNavError("hard-body radius must be a number (m)", field="hbr", value=value) from None
    if np.isnan(arr).any() or (arr < 0).any() or (not allow_inf and np.isinf(arr).any()):
        limit = ">= 0 m (inf allowed)" if allow_inf else "finite and >= 0 m"
        raise SpaceNavError(f"hard-body radius must be {limit}", field="hbr", value=value)
    return arr


def scalar_or_array(out) -> float | np.ndarray:
    """A result as a float for scalar input (0-d), else the float array itself."""
    out = np.asarray(out, dtype=float)
    return float(out) if out.ndim == 0 else out
