"""Conjunction screening of one catalog object against a whole SGP4 catalog.

>>> from spacenav.catalog import load_catalog
>>> from spacenav.catalog_screening import screen
>>> cat = load_catalog("gp.csv")
>>> res = screen(cat, cat.index_of(25544), start_mjd2000=9687.0, days=1.0)
>>> [(a.norad, a.tca_utc, round(a.miss_m)) for a in res.approaches]

Every local minimum of the distance between the protected object and another
catalog object inside the window and below ``threshold_m`` is reported, with the
time of closest approach (TCA) refined on SGP4 itself to well under a millisecond.
Nothing is sampled and hoped for; each stage only rejects what it can prove is
farther than the threshold:

1. **Radial filter.** An object whose radius can never come within the threshold
   of the protected object's radius range cannot meet it. The protected range is
   sampled every 10 s over the window (+1 km). For the others SGP4's own secular
   mean elements (drag and deep-space secular terms included) are taken at the
   window's ends and at least daily in between; their perigee/apogee radii are
   widened by a margin for SGP4's periodic terms (40 km, 75 km for e >= 0.01,
   max(150 km, 1 % of a) in deep space), calibrated on the real catalog plus
   eccentric synthetic orbits (``benchmarks/calibrate_screen.py``: at least 2.4x
   the largest excursion seen).
2. **Coarse grid.** Both objects are propagated on a grid of ``step_s`` (600 s by
   default). Over each step the relative motion is replaced by the cubic Hermite
   curve through the two end states. That curve is a Bezier curve and lies in the
   box of its four control points, so a step whose box stays farther than
   ``threshold + e_P + e_S`` from the origin is rejected, ``e`` being a bound on
   each object's interpolation error (:func:`hermite_error_bound`): the Hermite
   remainder theorem, h^4/384 times the largest fourth derivative per axis, with
   the two-body maximum of that derivative, ``mu^2 (1 + 3e) / r_p^5`` (reached at
   perigee), at the lowest perigee radius the object can have, times sqrt(3) for
   three axes and 1.2 for SGP4's perturbations (measured errors stay below 0.47 of
   the bound), plus ``h dv / 4`` because SGP4's velocity is not exactly the
   derivative of its position (:func:`velocity_error_bound`; dv is measured at six
   probe epochs per object). Co-located objects (within the threshold at every
   grid point: docked vehicles, other element sets of the protected object) are
   reported separately and not screened.
3. **Pieces.** Surviving steps are cut into 16 pieces, each tested the same way on
   its own control-point box; consecutive surviving pieces form a window.
4. **Refinement on SGP4.** In each window ``g(t) = dr . d(dr)/dt`` is sampled
   every 10 s, the derivative being a central difference (+-0.1 s) of SGP4
   *positions*, so that the TCA is the minimum of the distance between the
   positions SGP4 gives (its velocities can be off by metres per second, which
   would move a slow encounter's TCA by seconds). Where the relative speed is
   provably too high for ``g`` to turn back (``g' = |v|^2 + dr . da > 0`` with
   ``|da| <= 2.5 n^2 |dr| + 1e-4 m/s^2``) every sign change from - to + is a
   distance minimum; slower windows are sampled every second. Each sign change is
   refined by Newton steps kept inside the bracket (bisection otherwise) until it
   is below a microsecond.

The result does not depend on ``step_s``; the speed does: the error bound grows
as ``h^4``, so steps beyond ~1200 s in LEO leave long windows to refine.

Minima at the window's ends (distance still decreasing at the end) are not close
approaches in the window and are not reported. Objects SGP4 cannot propagate
(decay, eccentricity out of range) are listed in :attr:`ScreenResult.skipped`
with SGP4's message; approaches before the failure are still reported.

All states are SGP4's TEME (distances and speeds are frame independent); the
reported state vectors are converted to EME2000 with
:func:`spacenav.core.frames.teme_to_eme2000` (TT = UTC + 69.184 s). Epochs are
UTC; MJD2000 counts 86,400 s days as :mod:`spacenav.epochs` does.
"""

from __future__ import annotations

import math
import multiprocessing
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from sgp4.api import SGP4_ERRORS, SatrecArray

from .catalog import Catalog
from .constants import SECONDS_PER_DAY
from .core.frames import TT_MINUS_UTC_S, teme_to_eme2000
from .epochs import JD_MJD2000, julian_date_split, mjd2000_to_iso
from .errors import ScenarioError

__all__ = ["DEFAULT_STEP_S", "Approach", "ColocatedObject", "ScreenResult", "SkippedObject", "screen"]

MU_WGS72 = 398600.8e9  #: m^3/s^2, the gravity model of SGP4 element sets
DEFAULT_STEP_S = 600.0  #: coarse grid step (s)
N_PIECES = 16  #: pieces per surviving grid step
FAST_SAMPLE_S = 10.0  #: SGP4 sampling of f in a window (s)
SLOW_SAMPLE_S = 1.0  #: SGP4 sampling of f in windows where f may turn back (s)
TCA_TOL_S = 1e-6  #: bracket width at which the TCA refinement stops (s)
PROTECTED_SAMPLE_S = 10.0  #: sampling of the protected object's radius range (s)

FD_TAU_S = 0.1  #: half-width of the central difference giving d(dr)/dt from SGP4 positions (s)
N_PROBES = 6  #: epochs per window where SGP4's velocity inconsistency is measured
PROBE_TAU_S = 0.5  #: half-width of the central difference at the probes (s)

# Interpolation error bound (hermite_error_bound): sqrt(3) for the three axes, 1.2 for SGP4's
# perturbations over two-body motion. SGP4 velocities that are off by dv add h dv / 4.
HERMITE_SAFETY = math.sqrt(3.0) * 1.2
DEEP_SPACE_VELOCITY_ERROR_M_S = 20.0  #: floor of |v_sgp4 - dr/dt| for deep-space objects (m/s)
# Radial margins (m) for SGP4's periodic terms around the secular mean-element perigee/apogee
# (benchmarks/calibrate_screen.py: at most 11 km near Earth, 0.42 % of a in deep space).
RADIAL_MARGIN_CIRCULAR_M = 40e3  #: e < 0.01
RADIAL_MARGIN_ECCENTRIC_M = 75e3  #: e >= 0.01
RADIAL_MARGIN_DEEP_SPACE_M = 150e3  #: deep space (period >= 225 min): at least this ...
RADIAL_MARGIN_DEEP_SPACE_FRACTION = 0.01  #: ... and at least this fraction of the semi-major axis
_CHUNK_ELEMENTS = 160_000  #: objects x grid points propagated at once (memory ~40 MB)


# ----------------------------------------------------------------------------- results


@dataclass(frozen=True)
class Approach:
    """One close approach (a local minimum of the distance below the threshold).

    Attributes
    ----------
    index, norad, name : the other object (catalog position, NORAD id, name).
    tca_mjd2000 : time of closest approach, MJD2000 days (UTC).
    tca_utc : the same as an ISO-8601 UTC string with microseconds.
    miss_m : distance at TCA (m).
    relative_speed_mps : relative speed at TCA (m/s).
    r_protected_m, v_protected_mps : (3,) EME2000 state of the protected object at TCA (m, m/s).
    r_object_m, v_object_mps : (3,) EME2000 state of the other object at TCA (m, m/s).
    """

    index: int
    norad: int
    name: str
    tca_mjd2000: float
    tca_utc: str
    miss_m: float
    relative_speed_mps: float
    r_protected_m: np.ndarray = field(repr=False)
    v_protected_mps: np.ndarray = field(repr=False)
    r_object_m: np.ndarray = field(repr=False)
    v_object_mps: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class SkippedObject:
    """An object SGP4 could not propagate over (part of) the window.

    ``first_error_mjd2000`` is the first epoch that failed (on the coarse grid);
    approaches before it are still screened and reported.
    """

    index: int
    norad: int
    name: str
    code: int
    message: str
    first_error_mjd2000: float


@dataclass(frozen=True)
class ColocatedObject:
    """An object within the threshold at every grid point of the window (docked,
    formation flying, or another element set of the protected object): no
    distinct close approaches, so it is listed here instead of screened."""

    index: int
    norad: int
    name: str
    min_distance_m: float
    max_distance_m: float


@dataclass
class ScreenResult:
    """Everything :func:`screen` found.

    Attributes
    ----------
    protected_index, protected_norad, protected_name : the protected object.
    start_mjd2000, days : the window (UTC MJD2000 days, duration in days).
    threshold_m : screening distance (m).
    step_s : coarse grid step used (s).
    approaches : close approaches, by TCA.
    skipped : objects with SGP4 errors in the window.
    colocated : co-located objects.
    n_objects : catalog size.
    n_after_radial : objects left by the radial filter (the protected one excluded).
    n_windows : windows refined on SGP4.
    timings_s : wall time of each stage (s).
    """

    protected_index: int
    protected_norad: int
    protected_name: str
    start_mjd2000: float
    days: float
    threshold_m: float
    step_s: float
    approaches: list[Approach]
    skipped: list[SkippedObject]
    colocated: list[ColocatedObject]
    n_objects: int
    n_after_radial: int
    n_windows: int
    timings_s: dict[str, float]

    def to_json_dict(self, *, states: bool = False) -> dict[str, Any]:
        """JSON-ready form (what ``spacenav screen --json`` prints): the protected object, the window,
        the threshold, the catalog counts, each approach (NORAD id, name, TCA in MJD2000 and UTC,
        miss distance, relative speed; with ``states`` also the EME2000 states at TCA), the skipped
        and co-located objects, the stage timings."""
        def approach(a: Approach) -> dict[str, Any]:
            row = {"norad": a.norad, "name": a.name, "tca_mjd2000": a.tca_mjd2000, "tca_utc": a.tca_utc,
                   "miss_distance_m": a.miss_m, "relative_speed_mps": a.relative_speed_mps}
            if states:
                row.update({key: [float(x) for x in getattr(a, key)]
                            for key in ("r_protected_m", "v_protected_mps", "r_object_m", "v_object_mps")})
            return row

        return {"protected": {"norad": self.protected_norad, "name": self.protected_name},
                "start_mjd2000": self.start_mjd2000, "days": self.days, "threshold_m": self.threshold_m,
                "step_s": self.step_s, "objects": self.n_objects, "objects_after_radial_filter": self.n_after_radial,
                "windows": self.n_windows, "approaches": [approach(a) for a in self.approaches],
                "skipped": [asdict(k) for k in self.skipped], "colocated": [asdict(c) for c in self.colocated],
                "timings_s": dict(self.timings_s)}


# ----------------------------------------------------------------------------- bounds


def hermite_error_bound(perigee_radius_m: np.ndarray, eccentricity: np.ndarray, step_s: float,
                        velocity_error_mps: np.ndarray | float = 0.0) -> np.ndarray:
    """Bound (m) on the distance between an SGP4 trajectory and the cubic Hermite
    interpolant of its grid states over any grid step of ``step_s`` seconds.

    Parameters
    ----------
    perigee_radius_m : (N,) lowest perigee radius the object can have (m).
    eccentricity : (N,) largest eccentricity.
    step_s : grid step h (s).
    velocity_error_mps : (N,) bound on |v_sgp4 - dr/dt| (m/s), see
        :func:`velocity_error_bound`.

    Returns
    -------
    (N,) ``HERMITE_SAFETY h^4/384 mu^2 (1 + 3e) / r_p^5 + h dv / 4`` in m: the
    remainder theorem with the two-body maximum of the fourth derivative of
    position (reached at perigee), plus the effect of end velocities off by dv
    (the Hermite velocity basis functions sum to at most 1/4 in absolute value).
    """
    rp = np.maximum(np.asarray(perigee_radius_m, dtype=float), 6.0e6)
    e = np.clip(np.asarray(eccentricity, dtype=float), 0.0, 1.0)
    two_body = HERMITE_SAFETY * step_s**4 / 384.0 * MU_WGS72**2 * (1.0 + 3.0 * e) / rp**5
    return two_body + 0.25 * step_s * np.asarray(velocity_error_mps, dtype=float)


def velocity_error_bound(measured_mps: np.ndarray, deep_space: np.ndarray) -> np.ndarray:
    """Bound (m/s) on SGP4's velocity inconsistency |v_sgp4 - dr/dt| over a window.

    SGP4's velocity is not exactly the derivative of its position: ~0.01 m/s for
    most near-Earth objects, metres per second for old element sets with strong
    drag (4.4 m/s for ICEYE-X21 16 days after epoch) and for deep-space objects,
    where it varies along the orbit by up to 10x (the rates of the lunisolar
    periodic terms are left out). ``measured_mps`` is the largest value at a few
    probe epochs; near-Earth objects get ``2 x measured + 0.05``, deep-space
    objects ``max(4 x measured, 20 m/s)`` (``benchmarks/calibrate_screen.py``).
    """
    m = np.nan_to_num(np.asarray(measured_mps, dtype=float), nan=0.0)
    return np.where(deep_space, np.maximum(4.0 * m, DEEP_SPACE_VELOCITY_ERROR_M_S), 2.0 * m + 0.05)


def radial_margin(eccentricity: np.ndarray, deep_space: np.ndarray, semi_major_axis_m: np.ndarray) -> np.ndarray:
    """Margin (m) between SGP4's secular mean perigee/apogee and the radius it can reach.

    Parameters
    ----------
    eccentricity : (N,) mean eccentricity.
    deep_space : (N,) bool, orbital period >= 225 min (SGP4's deep-space branch).
    semi_major_axis_m : (N,) mean semi-major axis (m).
    """
    e = np.asarray(eccentricity, dtype=float)
    m = np.where(e < 0.01, RADIAL_MARGIN_CIRCULAR_M, RADIAL_MARGIN_ECCENTRIC_M)
    deep = np.maximum(RADIAL_MARGIN_DEEP_SPACE_M, RADIAL_MARGIN_DEEP_SPACE_FRACTION * np.asarray(semi_major_axis_m))
    return np.where(deep_space, np.maximum(m, deep), m)


def secular_radius_bounds(catalog: Catalog, jd0: float, fr0: float, span_s: float
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Lowest perigee and highest apogee radius (m) of each object over a window,
    from SGP4's secular mean elements at the window's ends and at least daily
    between, widened by :func:`radial_margin`.

    Parameters
    ----------
    catalog : the objects.
    jd0, fr0 : window start as a two-part UTC Julian date.
    span_s : window length (s).

    Returns
    -------
    (q_lo, q_hi, e_max, deep, ok) : (N,) arrays. q_lo/q_hi in m (-inf/inf where SGP4
    failed at a sample: such objects are never filtered out); e_max the largest mean
    eccentricity; deep True for deep-space objects; ok False where SGP4 failed.
    """
    n_samples = max(2, math.ceil(span_s / SECONDS_PER_DAY) + 1)
    frs = fr0 + np.linspace(0.0, span_s, n_samples) / SECONDS_PER_DAY
    n = len(catalog)
    q = np.full((n, n_samples), np.nan)
    big_q = np.full((n, n_samples), np.nan)
    ecc = np.full((n, n_samples), np.nan)
    for i, sat in enumerate(catalog.satrecs):
        radius = sat.radiusearthkm * 1000.0
        for j, fr in enumerate(frs):
            err, _, _ = sat.sgp4(jd0, fr)
            if err:
                break
            am, em = sat.am * radius, sat.em
            q[i, j] = am * (1.0 - em)
            big_q[i, j] = am * (1.0 + em)
            ecc[i, j] = em
    ok = np.isfinite(q).all(axis=1)
    deep = np.array([s.method == "d" for s in catalog.satrecs], dtype=bool)
    q_min = np.where(ok, np.where(ok[:, None], q, 0.0).min(axis=1), 0.0)
    big_q_max = np.where(ok, np.where(ok[:, None], big_q, 0.0).max(axis=1), 0.0)
    e_max = np.where(ok, np.where(ok[:, None], ecc, 0.0).max(axis=1), 0.99)
    margin = radial_margin(e_max, deep, 0.5 * (q_min + big_q_max))
    q_lo = np.where(ok, q_min - margin, -np.inf)
    q_hi = np.where(ok, big_q_max + margin, np.inf)
    return q_lo, q_hi, e_max, deep, ok


def probe_offsets(span_s: float) -> np.ndarray:
    """(3 N_PROBES,) times (s from the start) where SGP4's velocity inconsistency is
    measured: N_PROBES epochs spread over the window, minus, at and plus PROBE_TAU_S."""
    t = np.linspace(0.0, span_s, N_PROBES)
    return np.concatenate([t - PROBE_TAU_S, t, t + PROBE_TAU_S])


def velocity_inconsistency(r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Largest |v - (r(t + tau) - r(t - tau)) / 2 tau| (m/s) over the probes.

    Parameters
    ----------
    r, v : (N, 3 P, 3) SGP4 states (m, m/s) at :func:`probe_offsets` (P probes).

    Returns
    -------
    (N,) m/s (0 where SGP4 failed).
    """
    n = r.shape[1] // 3
    fd = (r[:, 2 * n:] - r[:, :n]) / (2.0 * PROBE_TAU_S)
    diff = fd - v[:, n:2 * n]
    d = np.sqrt(np.einsum("npi,npi->np", diff, diff))
    return np.where(np.isnan(d), 0.0, d).max(axis=1)


# ----------------------------------------------------------------------------- coarse stage

_JOB: dict[str, Any] = {}  # shared with forked workers (set before the pool starts)


def _coarse_chunk(indices: np.ndarray) -> tuple[list[np.ndarray], list[tuple[int, int, int]],
                                                 list[tuple[int, float, float]]]:
    """Propagate objects ``indices`` on the grid and keep the pieces that may come
    within reach. Returns (pieces, errors, colocated):

    - pieces: [object indices (m,), global piece numbers (m,)] of surviving pieces;
    - errors: (object, SGP4 code, first failing grid point);
    - colocated: (object, min distance, max distance) in m.
    """
    job = _JOB
    sats = job["satrecs"]
    jd, fr, rp, vp, h, dist = job["jd"], job["fr"], job["rp"], job["vp"], job["h"], job["dist"]
    n_grid = len(rp)
    err, r, v = SatrecArray([sats[i] for i in indices]).sgp4(jd, fr)  # the grid, then the probes
    r = r * 1000.0
    v = v * 1000.0
    failed = err != 0
    r[failed] = np.nan
    v[failed] = np.nan
    dv_err = velocity_error_bound(velocity_inconsistency(r[:, n_grid:], v[:, n_grid:]), job["deep"][indices])
    reach_n = dist + job["eps_p"] + hermite_error_bound(job["q_lo"][indices], job["e_max"][indices], h, dv_err)
    bad = failed[:, :n_grid]
    errors: list[tuple[int, int, int]] = []
    if bad.any():
        for j in np.nonzero(bad.any(axis=1))[0]:
            k = int(np.argmax(bad[j]))
            errors.append((int(indices[j]), int(err[j, k]), k))
    dr = r[:, :n_grid] - rp  # (n, K, 3) m
    dv = (v[:, :n_grid] - vp) * h  # m per unit of the step parameter s in [0, 1]
    d = np.sqrt(np.einsum("nki,nki->nk", dr, dr))
    colocated: list[tuple[int, float, float]] = []
    coloc = ~bad.any(axis=1) & (d.max(axis=1) < dist)
    for j in np.nonzero(coloc)[0]:
        colocated.append((int(indices[j]), float(d[j].min()), float(d[j].max())))
    # Bezier control points of each step: p0, p0 + m0/3, p1 - m1/3, p1
    p0, p1 = dr[:, :-1], dr[:, 1:]
    c1 = p0 + dv[:, :-1] / 3.0
    c2 = p1 - dv[:, 1:] / 3.0
    lo = np.minimum(np.minimum(p0, p1), np.minimum(c1, c2))
    hi = np.maximum(np.maximum(p0, p1), np.maximum(c1, c2))
    gap = np.maximum(lo, 0.0) + np.maximum(-hi, 0.0)
    hit = np.einsum("nki,nki->nk", gap, gap) < (reach_n**2)[:, None]  # NaN (SGP4 error) -> False
    hit &= ~coloc[:, None]
    ii, kk = np.nonzero(hit)
    if len(ii) == 0:
        return [np.empty(0, np.int64), np.empty(0, np.int64)], errors, colocated
    # cubic a0 + a1 s + a2 s^2 + a3 s^3 of the survivors, then the control-point box of each piece
    a0 = p0[ii, kk]
    a1 = dv[ii, kk]
    b0 = p1[ii, kk]
    b1 = dv[ii, kk + 1]
    a2 = 3.0 * (b0 - a0) - 2.0 * a1 - b1
    a3 = 2.0 * (a0 - b0) + a1 + b1
    s = np.linspace(0.0, 1.0, N_PIECES + 1)[None, :, None]
    pos = a0[:, None] + s * (a1[:, None] + s * (a2[:, None] + s * a3[:, None]))  # (m, P+1, 3)
    der = (a1[:, None] + s * (2.0 * a2[:, None] + 3.0 * s * a3[:, None])) / (3.0 * N_PIECES)
    q0, q1 = pos[:, :-1], pos[:, 1:]
    e1 = q0 + der[:, :-1]
    e2 = q1 - der[:, 1:]
    lo = np.minimum(np.minimum(q0, q1), np.minimum(e1, e2))
    hi = np.maximum(np.maximum(q0, q1), np.maximum(e1, e2))
    gap = np.maximum(lo, 0.0) + np.maximum(-hi, 0.0)
    keep = np.einsum("mpi,mpi->mp", gap, gap) < (reach_n[ii] ** 2)[:, None]
    mm, pp = np.nonzero(keep)
    obj = indices[ii[mm]].astype(np.int64)
    piece = kk[mm].astype(np.int64) * N_PIECES + pp
    return [obj, piece], errors, colocated


def _run_coarse(chunks: list[np.ndarray], workers: int,
                on_chunk: Callable[[int, int], None] | None = None) -> list[tuple]:
    """The coarse stage of every chunk of objects, in chunk order; ``on_chunk(done, total)`` after each."""
    def collect(parts: Iterable[tuple]) -> list[tuple]:
        out = []
        for part in parts:
            out.append(part)
            if on_chunk is not None:
                on_chunk(len(out), len(chunks))
        return out

    if workers > 1 and len(chunks) > 1 and "fork" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("fork")
        with ctx.Pool(min(workers, len(chunks))) as pool:
            return collect(pool.imap(_coarse_chunk, chunks, chunksize=1))
    return collect(_coarse_chunk(c) for c in chunks)


# ----------------------------------------------------------------------------- refinement


def _states(sat: Any, jd0: float, fr: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """SGP4 states (n, 3) in m and m/s at ``jd0 + fr``; rows with errors are NaN."""
    err, r, v = sat.sgp4_array(np.full(fr.shape, jd0), fr)
    r = np.asarray(r) * 1000.0
    v = np.asarray(v) * 1000.0
    r[err != 0] = np.nan
    v[err != 0] = np.nan
    return err, r, v


def _relative(p_sat: Any, s_sat: Any, jd0: float, fr0: float, t: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Relative motion (object - protected) at ``t`` (n,) s after ``jd0 + fr0``.

    Returns (dr, drdt, da), each (n, 3): the relative position (m), its time
    derivative (m/s) by a central difference of SGP4 positions over +-FD_TAU_S
    (SGP4's own velocity is not exactly dr/dt, see :func:`velocity_error_bound`),
    and the two-body relative acceleration (m/s^2). SGP4 errors give NaN rows.
    """
    tt = np.concatenate([t - FD_TAU_S, t, t + FD_TAU_S])
    fr = fr0 + tt / SECONDS_PER_DAY
    _, r1, _ = _states(p_sat, jd0, fr)
    _, r2, _ = _states(s_sat, jd0, fr)
    n = len(t)
    dr = r2 - r1
    drdt = (dr[2 * n:] - dr[:n]) / (2.0 * FD_TAU_S)
    a, b = r1[n:2 * n], r2[n:2 * n]
    na = np.linalg.norm(a, axis=1, keepdims=True)
    nb = np.linalg.norm(b, axis=1, keepdims=True)
    da = -MU_WGS72 * (b / nb**3 - a / na**3)
    return dr[n:2 * n], drdt, da


def _refine(p_sat: Any, s_sat: Any, jd0: float, fr0: float, lo: float, hi: float, g_lo: float,
            g_hi: float) -> float | None:
    """Zero of g = dr . d(dr)/dt in [lo, hi] (g_lo < 0 <= g_hi): Newton steps kept
    inside the bracket, bisection when Newton would leave it. None on SGP4 errors."""
    if g_hi == 0.0:
        return hi
    t = lo + (hi - lo) * (-g_lo / (g_hi - g_lo))
    for _ in range(200):
        dr, drdt, da = _relative(p_sat, s_sat, jd0, fr0, np.array([t]))
        g = float(dr[0] @ drdt[0])
        if not math.isfinite(g):
            return None
        if g == 0.0:
            return t
        if g < 0.0:
            lo = t
        else:
            hi = t
        gp = float(drdt[0] @ drdt[0] + dr[0] @ da[0])
        t_new = t - g / gp if gp > 0.0 else 0.5 * (lo + hi)
        if not lo < t_new < hi:
            t_new = 0.5 * (lo + hi)
        if abs(t_new - t) < 0.25 * TCA_TOL_S or hi - lo < TCA_TOL_S:
            return t_new
        t = t_new
    return 0.5 * (lo + hi)


def _window_minima(p_sat: Any, s_sat: Any, jd0: float, fr0: float, ta: float, tb: float,
                   n_max: float) -> list[float]:
    """TCAs (s) of every distance minimum strictly inside [ta, tb]."""
    def sample(step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        t = np.linspace(ta, tb, max(2, math.ceil((tb - ta) / step) + 1))
        dr, drdt, _ = _relative(p_sat, s_sat, jd0, fr0, t)
        return t, dr, drdt, np.einsum("ni,ni->n", dr, drdt), np.isfinite(dr).all(axis=1)

    t, dr, drdt, g, ok = sample(FAST_SAMPLE_S)
    if not ok.any():
        return []
    # is g monotonic here? g' >= |v|^2 - |dr| |da| with |da| <= 2.5 n^2 |dr| + 1e-4 m/s^2
    dt = t[1] - t[0]
    speed = np.sqrt(np.einsum("ni,ni->n", drdt, drdt))
    dist = np.sqrt(np.einsum("ni,ni->n", dr, dr))
    d_hi = np.nanmax(dist) + np.nanmax(speed) * dt
    a_hi = 2.5 * n_max**2 * d_hi + 1e-4
    v_lo = np.nanmin(speed) - a_hi * dt
    if not (ok.all() and v_lo > 0.0 and v_lo**2 > 1.5 * d_hi * a_hi):
        t, dr, drdt, g, ok = sample(SLOW_SAMPLE_S)
    out = []
    for j in np.nonzero((g[:-1] < 0.0) & (g[1:] >= 0.0))[0]:
        tca = _refine(p_sat, s_sat, jd0, fr0, float(t[j]), float(t[j + 1]), float(g[j]), float(g[j + 1]))
        if tca is not None and ta < tca < tb:
            out.append(tca)
    return out


# ----------------------------------------------------------------------------- entry point


@dataclass(frozen=True)
class _ProtectedMotion:
    """The protected object over the window, as every stage of :func:`screen` needs it.

    Attributes
    ----------
    sat : its SGP4 trajectory (``Satrec.sgp4_array``'s signature, TEME km, km/s).
    jd0, fr0 : window start as a two-part UTC Julian date.
    span_s : window length (s).
    probe_r, probe_v : (3 F, 3) states (m, m/s) every PROTECTED_SAMPLE_S s (F epochs), minus, at
        and plus PROBE_TAU_S, as :func:`velocity_inconsistency` takes them.
    radius_lo, radius_hi : its radius range over the window, widened by 1 km (m).
    t_grid : (K,) coarse grid, s from the start.
    r_grid, v_grid : (K, 3) states on the grid (m, m/s).
    step_s : grid step h (s).
    """

    sat: Any
    jd0: float
    fr0: float
    span_s: float
    probe_r: np.ndarray
    probe_v: np.ndarray
    radius_lo: float
    radius_hi: float
    t_grid: np.ndarray
    r_grid: np.ndarray
    v_grid: np.ndarray
    step_s: float


def _checked_arguments(n_obj: int, protected_index: Any, start_mjd2000: Any, days: Any, threshold_m: Any,
                       step_s: Any, workers: Any) -> tuple[int, float]:
    """:func:`screen`'s arguments checked: (protected position, largest grid step in s);
    ScenarioError for the first bad one."""
    if isinstance(protected_index, bool) or not isinstance(protected_index, int | np.integer) \
            or not 0 <= int(protected_index) < n_obj:
        raise ScenarioError(f"must be an object position in the catalog (0..{n_obj - 1}); use "
                            "catalog.index_of(norad)", field="protected_index", value=protected_index)
    pi = int(protected_index)
    for name, value in (("start_mjd2000", start_mjd2000), ("days", days), ("threshold_m", threshold_m)):
        if not isinstance(value, int | float | np.floating | np.integer) or not math.isfinite(value):
            raise ScenarioError("must be a finite number", field=name, value=value)
    if days <= 0:
        raise ScenarioError("must be positive", field="days", value=days)
    if threshold_m <= 0:
        raise ScenarioError("must be positive", field="threshold_m", value=threshold_m)
    h_max = DEFAULT_STEP_S if step_s is None else step_s
    if not isinstance(h_max, int | float | np.floating) or not math.isfinite(h_max) or h_max <= 0:
        raise ScenarioError("must be a positive number of seconds", field="step_s", value=step_s)
    if not isinstance(workers, int) or workers < 1:
        raise ScenarioError("must be a positive integer", field="workers", value=workers)
    return pi, h_max


def _protected_motion(p_sat: Any, jd0: float, fr0: float, span: float, h_max: float, start_mjd2000: float,
                      pi: int, source: Any) -> _ProtectedMotion:
    """The protected object's radius range, velocity probes and grid states over a window of
    ``span`` s (grid step at most ``h_max`` s); ScenarioError where SGP4 cannot propagate it."""
    tf = np.linspace(0.0, span, math.ceil(span / PROTECTED_SAMPLE_S) + 1)
    err, r, v = _states(p_sat, jd0, fr0 + np.concatenate([tf - PROBE_TAU_S, tf, tf + PROBE_TAU_S]) / SECONDS_PER_DAY)
    if err.any():
        k = int(np.argmax(err != 0)) % len(tf)
        code = int(err[err != 0][0])
        raise ScenarioError(f"SGP4 cannot propagate the protected object over the window: error {code} "
                            f"({SGP4_ERRORS.get(code, 'unknown')}) near "
                            f"{mjd2000_to_iso(start_mjd2000 + tf[k] / SECONDS_PER_DAY)}", field="protected_index",
                            value=pi, source=source)
    n_f = len(tf)
    radius = np.sqrt(np.einsum("ni,ni->n", r[n_f:2 * n_f], r[n_f:2 * n_f]))
    rp_lo = float(radius.min()) - 1000.0  # 10 s sampling misses extremes by < 0.2 km
    rp_hi = float(radius.max()) + 1000.0
    n_steps = max(1, math.ceil(span / h_max))
    tg = np.linspace(0.0, span, n_steps + 1)
    _, rp, vp = _states(p_sat, jd0, fr0 + tg / SECONDS_PER_DAY)
    return _ProtectedMotion(sat=p_sat, jd0=jd0, fr0=fr0, span_s=span, probe_r=r, probe_v=v, radius_lo=rp_lo,
                            radius_hi=rp_hi, t_grid=tg, r_grid=rp, v_grid=vp, step_s=span / n_steps)


def _radial_filter(catalog: Catalog, prot: _ProtectedMotion, pi: int, dist: float
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Stage 1: the objects whose secular radius range comes within ``dist`` m of the protected
    one's. Returns (candidates (M,) catalog positions, and q_lo, e_max, deep (N,) of
    :func:`secular_radius_bounds` for the whole catalog)."""
    q_lo, q_hi, e_max, deep, _ = secular_radius_bounds(catalog, prot.jd0, prot.fr0, prot.span_s)
    keep = (q_lo <= prot.radius_hi + dist) & (q_hi >= prot.radius_lo - dist)
    keep[pi] = False
    return np.nonzero(keep)[0], q_lo, e_max, deep


def _coarse_stage(catalog: Catalog, prot: _ProtectedMotion, pi: int, cand: np.ndarray, q_lo: np.ndarray,
                  e_max: np.ndarray, deep: np.ndarray, dist: float, workers: int,
                  progress: Callable[[str, int, int], None] | None
                  ) -> tuple[np.ndarray, np.ndarray, list[tuple[int, int, int]], list[tuple[int, float, float]]]:
    """Stages 2-3, coarse grid and pieces, for the candidates ``cand`` (M,) (q_lo, e_max, deep
    (N,) as :func:`secular_radius_bounds` gives them). Returns (objects (m,), global piece numbers
    (m,)) of the surviving pieces, the SGP4 errors and the co-located objects, as
    :func:`_coarse_chunk` does."""
    h = prot.step_s
    dv_p = velocity_error_bound(velocity_inconsistency(prot.probe_r[None], prot.probe_v[None]), deep[pi:pi + 1])
    eps_p = float(hermite_error_bound(q_lo[pi:pi + 1], e_max[pi:pi + 1], h, dv_p)[0])
    t_all = np.concatenate([prot.t_grid, probe_offsets(prot.span_s)])
    _JOB.update(satrecs=catalog.satrecs, jd=np.full(t_all.shape, prot.jd0), fr=prot.fr0 + t_all / SECONDS_PER_DAY,
                rp=prot.r_grid, vp=prot.v_grid, h=h, dist=dist, eps_p=eps_p, q_lo=q_lo, e_max=e_max, deep=deep)
    size = max(64, min(2048, _CHUNK_ELEMENTS // len(t_all)))
    if workers > 1:  # several chunks per worker so that they finish together
        size = max(16, min(size, -(-len(cand) // (4 * workers))))
    chunks = [cand[i:i + size] for i in range(0, len(cand), size)]
    try:
        parts = _run_coarse(chunks, workers, None if progress is None else
                            lambda done, total: progress("coarse", done, total))
    finally:
        _JOB.clear()
    objs = np.concatenate([p[0][0] for p in parts]) if parts else np.empty(0, np.int64)
    pieces = np.concatenate([p[0][1] for p in parts]) if parts else np.empty(0, np.int64)
    errors = [e for p in parts for e in p[1]]
    coloc = [c for p in parts for c in p[2]]
    return objs, pieces, errors, coloc


def _piece_windows(objs: np.ndarray, pieces: np.ndarray, prot: _ProtectedMotion) -> list[tuple[int, float, float]]:
    """Windows of consecutive surviving pieces (objs, pieces (m,) as :func:`_coarse_stage` gives
    them): (object, start, end) in s from the window start, by object then time."""
    order = np.lexsort((pieces, objs))
    objs, pieces = objs[order], pieces[order]
    new = np.ones(len(objs), bool)
    new[1:] = (objs[1:] != objs[:-1]) | (pieces[1:] != pieces[:-1] + 1)
    starts = np.nonzero(new)[0]
    ends = np.append(starts[1:], len(objs)) - 1 if len(objs) else starts
    hp = prot.step_s / N_PIECES
    return [(int(objs[a]), max(0.0, pieces[a] * hp), min(prot.span_s, (pieces[b] + 1) * hp))
            for a, b in zip(starts, ends, strict=True)]


def _refine_windows(catalog: Catalog, prot: _ProtectedMotion, windows: list[tuple[int, float, float]],
                    progress: Callable[[str, int, int], None] | None) -> list[tuple[int, float]]:
    """Stage 4: (object, TCA in s) of every distance minimum inside the windows (object, start s,
    end s), refined on SGP4; ``progress("refine", k, len(windows))`` after each window."""
    n_max = math.sqrt(MU_WGS72 / max(prot.radius_lo - 100e3, 6.0e6) ** 3)  # mean motion at the lowest radius met
    found: list[tuple[int, float]] = []
    for k, (i, ta, tb) in enumerate(windows, start=1):
        for tca in _window_minima(prot.sat, catalog.satrecs[i], prot.jd0, prot.fr0, ta, tb, n_max):
            found.append((i, tca))
        if progress is not None:
            progress("refine", k, len(windows))
    return found


def _close_approaches(catalog: Catalog, prot: _ProtectedMotion, found: list[tuple[int, float]],
                      start_mjd2000: float, dist: float) -> list[Approach]:
    """The :class:`Approach` of each (object, TCA in s) in ``found`` with a miss below ``dist`` m,
    by TCA, with both states converted to EME2000."""
    approaches = []
    for i, tca in sorted(found, key=lambda x: x[1]):
        fr = np.array([prot.fr0 + tca / SECONDS_PER_DAY])
        _, r1, v1 = _states(prot.sat, prot.jd0, fr)
        _, r2, v2 = _states(catalog.satrecs[i], prot.jd0, fr)
        miss = float(np.linalg.norm(r2[0] - r1[0]))
        if not miss < dist:
            continue
        tca_mjd = start_mjd2000 + tca / SECONDS_PER_DAY
        jd_tt = JD_MJD2000 + tca_mjd + TT_MINUS_UTC_S / SECONDS_PER_DAY
        (rp_e, r2_e), (vp_e, v2_e) = teme_to_eme2000(np.concatenate([r1, r2]), np.concatenate([v1, v2]), jd_tt)
        approaches.append(Approach(index=i, norad=int(catalog.norad[i]), name=catalog.names[i],
                                   tca_mjd2000=float(tca_mjd), tca_utc=mjd2000_to_iso(tca_mjd, digits=6),
                                   miss_m=miss, relative_speed_mps=float(np.linalg.norm(v2[0] - v1[0])),
                                   r_protected_m=rp_e, v_protected_mps=vp_e, r_object_m=r2_e, v_object_mps=v2_e))
    return approaches


def _skipped_and_colocated(catalog: Catalog, errors: list[tuple[int, int, int]],
                           coloc: list[tuple[int, float, float]], start_mjd2000: float, t_grid: np.ndarray
                           ) -> tuple[list[SkippedObject], list[ColocatedObject]]:
    """The coarse stage's SGP4 errors (object, code, grid point of ``t_grid`` (K,) s) and co-located
    objects (object, min, max distance in m) as result records, by object."""
    skipped = [SkippedObject(index=i, norad=int(catalog.norad[i]), name=catalog.names[i], code=code,
                             message=SGP4_ERRORS.get(code, f"SGP4 error {code}"),
                             first_error_mjd2000=float(start_mjd2000 + t_grid[k] / SECONDS_PER_DAY))
               for i, code, k in sorted(errors)]
    colocated = [ColocatedObject(index=i, norad=int(catalog.norad[i]), name=catalog.names[i], min_distance_m=lo,
                                 max_distance_m=hi) for i, lo, hi in sorted(coloc)]
    return skipped, colocated


def screen(catalog: Catalog, protected_index: int, start_mjd2000: float, days: float,
           threshold_m: float = 10_000.0, step_s: float | None = None, workers: int = 1,
           protected_motion: Any = None, progress: Callable[[str, int, int], None] | None = None) -> ScreenResult:
    """Every close approach of one catalog object with all the others.

    Parameters
    ----------
    catalog : the objects (:func:`spacenav.catalog.load_catalog`).
    protected_index : position of the protected object in ``catalog``
        (``catalog.index_of(norad)``).
    start_mjd2000 : window start, MJD2000 days (UTC).
    days : window length (days).
    threshold_m : report distance minima below this (m).
    step_s : coarse grid step (s), default :data:`DEFAULT_STEP_S`. Any step gives
        the same approaches (the error bound scales with it); it only changes the
        speed.
    workers : processes for the coarse stage (forked; 1 = this process; where the
        platform cannot fork, the screen runs in this process).
    protected_motion : the protected object's trajectory when it is not the catalog's
        element set, e.g. after a maneuver (:class:`spacenav.rescreen.ManeuveredSatrec`):
        any object with ``Satrec.sgp4_array``'s signature and units (TEME, km, km/s).
        The protected object's catalog entry is still left out of the screen.
    progress : called as ``progress(stage, done, total)``: stage "coarse" after each chunk of
        objects on the coarse grid, "refine" after each candidate window refined on SGP4.

    Returns
    -------
    ScreenResult

    Raises
    ------
    ScenarioError
        For bad arguments, or when SGP4 cannot propagate the protected object over
        the window.
    """
    timings: dict[str, float] = {}
    t_start = time.perf_counter()
    n_obj = len(catalog)
    pi, h_max = _checked_arguments(n_obj, protected_index, start_mjd2000, days, threshold_m, step_s, workers)
    span = float(days) * SECONDS_PER_DAY
    dist = float(threshold_m)
    jd0, fr0 = julian_date_split(start_mjd2000)
    p_sat = catalog.satrecs[pi] if protected_motion is None else protected_motion
    prot = _protected_motion(p_sat, jd0, fr0, span, h_max, start_mjd2000, pi, catalog.source)

    t0 = time.perf_counter()
    cand, q_lo, e_max, deep = _radial_filter(catalog, prot, pi, dist)
    timings["radial_filter"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    objs, pieces, errors, coloc = _coarse_stage(catalog, prot, pi, cand, q_lo, e_max, deep, dist, workers, progress)
    timings["coarse"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    windows = _piece_windows(objs, pieces, prot)
    found = _refine_windows(catalog, prot, windows, progress)
    approaches = _close_approaches(catalog, prot, found, start_mjd2000, dist)
    timings["refine"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - t_start

    skipped, colocated = _skipped_and_colocated(catalog, errors, coloc, start_mjd2000, prot.t_grid)
    return ScreenResult(protected_index=pi, protected_norad=int(catalog.norad[pi]), protected_name=catalog.names[pi],
                        start_mjd2000=float(start_mjd2000), days=float(days), threshold_m=dist, step_s=prot.step_s,
                        approaches=approaches, skipped=skipped, colocated=colocated, n_objects=n_obj,
                        n_after_radial=len(cand), n_windows=len(windows), timings_s=timings)


# ----------------------------------------------------------------------------- situations

#: Default position uncertainty of catalog objects, which carry no covariance (RTN sigmas, m):
#: the order of a fresh TLE's error in LEO (a few hundred metres radially and cross-track, about a
#: kilometre along-track). Used for every object, the protected one included; override per run.
DEFAULT_SIGMA_RTN_M = (200.0, 1000.0, 200.0)
#: Default hard-body radius (m): catalogs carry no sizes.
DEFAULT_HBR_M = 10.0


def situation_from_screen(result: ScreenResult, catalog: Catalog, *,
                          sigma_rtn_m: tuple[float, float, float] = DEFAULT_SIGMA_RTN_M,
                          hbr_m: float = DEFAULT_HBR_M, lead_days: float | None = None, requirements=None):
    """The SGP4 :class:`~spacenav.model.Situation` of the objects that came within the threshold.

    The protected object and every object with an approach in ``result`` keep their mean
    elements from ``catalog`` (the catalog that was screened) and move by SGP4
    (``propagator = "sgp4"``, :mod:`spacenav.propagation.sgp4`), so the engine finds the
    screening's approaches again, and a maneuver's new ones. The situation covers the screening
    window (or starts ``lead_days`` before the first TCA); its screening distance is the
    screening threshold. Every object, the protected one included, gets the RTN sigmas
    ``sigma_rtn_m`` (catalogs carry no covariance) and each pair the hard-body radius ``hbr_m``.
    """
    from .model import MeanElements, ModelSettings, Requirements, Situation, SpaceObject, Uncertainty

    if not result.approaches:
        raise ScenarioError(f"no object comes within {result.threshold_m:g} m: no situation to write",
                            field="approaches", has_value=False)
    first_tca = {}
    for a in result.approaches:
        first_tca.setdefault(a.index, a.tca_mjd2000)
    uncertainty = Uncertainty(sigma_rtn_m=tuple(float(x) for x in sigma_rtn_m))

    def member(i: int) -> SpaceObject:
        elements = MeanElements.from_satrec(catalog.satrecs[i], int(catalog.norad[i]), catalog.names[i])
        return SpaceObject.from_mean_elements(f"{catalog.names[i] or 'object'} ({int(catalog.norad[i])})",
                                              elements, uncertainty=uncertainty)

    objects = tuple(member(i) for i in sorted(first_tca, key=first_tca.get))
    start = result.start_mjd2000 if lead_days is None else min(first_tca.values()) - float(lead_days)
    end = result.start_mjd2000 + result.days
    model = ModelSettings(propagator="sgp4", screening_distance_m=result.threshold_m, hard_body_radius_m=float(hbr_m))
    return Situation(member(result.protected_index), objects, start, end,
                     requirements=requirements if requirements is not None else Requirements(), model=model,
                     name=f"screen of {result.protected_name} ({result.protected_norad})")
