"""SGP4 states of mean elements in EME2000: the ``sgp4`` library's TEME output rotated to EME2000.

Below the domain model (``spacenav.model.MeanElements`` takes its osculating state from here)
and the SGP4 propagator plug-in (:mod:`spacenav.propagation.sgp4`), so neither imports the other.
The rotation is :func:`spacenav.core.frames.teme_to_eme2000_matrix` (IAU-76/80 precession and
nutation, TT = UTC + 69.184 s).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from sgp4.api import SGP4_ERRORS, SatrecArray

from .constants import SECONDS_PER_DAY
from .core.frames import TT_MINUS_UTC_S, teme_to_eme2000_matrix
from .epochs import julian_date_split, mjd2000_to_iso
from .errors import ScenarioError

__all__ = ["TemeRotation", "sgp4_eme2000"]


class TemeRotation:
    """TEME -> EME2000 rotation matrices at times t (s) after ``start_mjd2000`` (UTC), from a table
    every :attr:`STEP_S` over the interval (plus a day either side) interpolated linearly.

    The exact matrix (:func:`spacenav.core.frames.teme_to_eme2000_matrix`: the IAU-80 nutation
    series, 106 terms) costs ~2 µs per time; the engine needs it at every grid time of every call.
    Interpolation error: the fastest large nutation term (0.23", 13.66-day period) curves the
    matrix by A w^2 h^2 / 8 ~ 1.4e-12 rad over 600 s, 0.01 mm at LEO radius (``tests/
    test_sgp4_propagator.py`` checks < 1e-11 against the exact matrix). Times outside the table
    get the exact matrix.
    """

    STEP_S = 600.0

    def __init__(self, start_mjd2000: float, span_s: float, margin_s: float = SECONDS_PER_DAY) -> None:
        self.start_mjd2000 = float(start_mjd2000)
        self.t0_s = -float(margin_s)
        n = math.ceil((float(span_s) + 2.0 * margin_s) / self.STEP_S) + 1
        self.table = self._exact(self.t0_s + np.arange(n) * self.STEP_S)

    def _exact(self, t_s: np.ndarray) -> np.ndarray:
        jd0, fr0 = julian_date_split(self.start_mjd2000)
        jd_tt = jd0 + (fr0 + (t_s + TT_MINUS_UTC_S) / SECONDS_PER_DAY)
        return teme_to_eme2000_matrix(jd_tt)

    def __call__(self, t_s: np.ndarray) -> np.ndarray:
        """(T, 3, 3) matrices for times t (T,) s."""
        t_s = np.asarray(t_s, dtype=float)
        x = (t_s - self.t0_s) / self.STEP_S
        k = np.floor(x).astype(np.int64)
        inside = (k >= 0) & (k < len(self.table) - 1)
        k = np.clip(k, 0, len(self.table) - 2)
        w = (x - k)[:, None, None]
        out = self.table[k] * (1.0 - w) + self.table[k + 1] * w
        if not inside.all():
            out[~inside] = self._exact(t_s[~inside])
        return out


def sgp4_eme2000(satrecs: Sequence[Any], start_mjd2000: float, t_s: np.ndarray,
                 names: Sequence[str] | None = None, rotation: TemeRotation | None = None) -> np.ndarray:
    """EME2000 states of N element sets at T times.

    Parameters
    ----------
    satrecs : N initialized ``sgp4.api.Satrec``.
    start_mjd2000 : time origin, MJD2000 days (UTC).
    t_s : (T,) seconds after ``start_mjd2000``.
    names : N names for error messages.
    rotation : a :class:`TemeRotation` for ``start_mjd2000`` (faster); default the exact matrices.

    Returns
    -------
    (N, T, 6) positions (m) and velocities (m/s), EME2000.

    Raises
    ------
    ScenarioError naming the object, the epoch and SGP4's message when SGP4 cannot
    propagate an object to one of the times (e.g. it has decayed).
    """
    t_s = np.asarray(t_s, dtype=float)
    jd0, fr0 = julian_date_split(start_mjd2000)
    fr = fr0 + t_s / SECONDS_PER_DAY
    err, r, v = SatrecArray(list(satrecs)).sgp4(np.full(t_s.shape, jd0), fr)
    if err.any():
        n, k = (int(x) for x in np.argwhere(err != 0)[0])
        code = int(err[n, k])
        label = names[n] if names is not None else f"element set {n}"
        when = mjd2000_to_iso(start_mjd2000 + t_s[k] / SECONDS_PER_DAY)
        raise ScenarioError(f"SGP4 cannot propagate {label} to {when}: error {code} "
                            f"({SGP4_ERRORS.get(code, 'unknown')})", field="state", value=label)
    m = rotation(t_s) if rotation is not None else teme_to_eme2000_matrix(jd0 + fr + TT_MINUS_UTC_S / SECONDS_PER_DAY)
    out = np.empty((*r.shape[:2], 6))
    out[..., :3] = np.einsum("tij,ntj->nti", m, r) * 1000.0
    out[..., 3:] = np.einsum("tij,ntj->nti", m, v) * 1000.0
    return out
