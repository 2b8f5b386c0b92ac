"""Is the 2D (short-encounter) Pc valid for this conjunction? A usage check.

The 2D Pc (Foster & Estes 1992; :func:`spacenav.collision.pc`) assumes the
encounter is short: straight-line relative motion with constant covariances over
a span that is a small fraction of the orbit, centred on TCA. This check
quantifies those assumptions with the usage-violation indicators of D. T. Hall
(NASA CARA): "Expected Collision Rates for Tracked Satellites", J. Spacecraft
and Rockets 58(3), 2021 (H21), as implemented in CARA's
``UsageViolationPc2D.m`` (CARA_Analysis_Tools); the conjunction-duration bounds
follow Coppola, "Evaluating the Short Encounter Assumption of the Probability
of Collision Formula", AAS 12-248, 2012.

Quantities (all in the small-HBR limit):

* Straight-line ("rectilinear") encounter: with relative position r, velocity v
  and combined position covariance A at TCA, the Mahalanobis distance
  ``M(t)^2 = (r + v t)^T A^-1 (r + v t)`` is smallest at
  ``T = -r^T A^-1 v / (v^T A^-1 v)`` and the collision rate there has the time
  spread ``sigma_T = (v^T A^-1 v)^-1/2``.
* Curved ("curvilinear") encounter: each object's density follows two-body
  motion as in Nc3D (:mod:`spacenav.collision.nc3d`); the modified distance
  ``Q(t) = M(t)^2 + ln det A(t)`` at the peak-overlap point is minimised near T
  by successive parabola fits, giving its own T, sigma_T (from Q'' = 2 / sigma^2)
  and relative speed V.
* Conjunction bounds ``Ta, Tb = T -/+ sqrt(2) erfcinv(gamma) sigma_T`` with
  gamma = 1e-16 (CARA's ConjDurationGamma; Coppola 2012b).

Indicators and the thresholds applied (CARA's documented cutoffs):

* duration ratio ``(Tb - Ta) / P_min`` > 0.02 ("extended"; CARA recommends 0.01
  to 0.05): the encounter lasts too long for straight-line motion;
* offset ratio ``max(|Ta|, |Tb|) / P_min`` > 0.01: the encounter is too far from TCA;
* inaccuracy ``1 - exp(-|ln(Nc2D_curv / Pc2D_lin)|)`` > 0.02 ("inaccurate",
  CARA recommends 0.01 to 0.10), where
  ``ln(Nc2D_curv / Pc2D_lin) = ln(sigma_c / sigma_l) + ln(V_c / V_l) + (Q_l - Q_c) / 2``
  compares the curved and straight-line small-HBR collision numbers;
* zero relative speed, a curvature Q'' <= 0 (no minimum: an extended encounter),
  or a curvilinear analysis that does not converge also invalidate the 2D Pc.

When the curvilinear analysis converges its values decide (as CARA); otherwise
the rectilinear ones are used and the failure itself is a reason. With
``compare_nc3d=True`` Nc3D and the 2D Foster Pc are computed and their measured
ratio replaces the small-HBR inaccuracy estimate (same 0.02 cutoff; H21's
comparison). The estimate can be pessimistic when the hard-body radius is not
small against a position sigma (e.g. Alfano case 5: estimated 0.04, measured 5e-5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..constants import MU_EARTH
from ..core import nc3d_kernels as kern
from ..errors import SpaceNavError
from . import nc3d
from .encounter import project_to_encounter_plane
from .methods import pc_foster

__all__ = [
    "CONJUNCTION_GAMMA",
    "DURATION_LIMIT",
    "INACCURACY_LIMIT",
    "OFFSET_LIMIT",
    "Validity2D",
    "check_2d_validity",
]

#: Largest acceptable (Tb - Ta) / P_min (CARA UsageViolationPc2D "Extended").
DURATION_LIMIT = 0.02
#: Largest acceptable max(|Ta|, |Tb|) / P_min (CARA "Offset").
OFFSET_LIMIT = 0.01
#: Largest acceptable 1 - exp(-|ln(Nc_curvilinear / Pc_rectilinear)|) (CARA "Inaccurate").
INACCURACY_LIMIT = 0.02
#: Probability mass outside the conjunction bounds (CARA's ConjDurationGamma).
CONJUNCTION_GAMMA = 1e-16

#: sqrt(2) erfcinv(CONJUNCTION_GAMMA), written out so that importing this module does not import
#: scipy.special (~0.1 s at every start-up); tests/test_collision_basic.py checks it against scipy.
_K_GAMMA = 8.304785425194114
# (read-only like the sphere rules, so that the kernels compile for one array type only)
_NO_NODES = np.zeros((1, 3))
_NO_WEIGHTS = np.zeros(1)
_NO_NODES.setflags(write=False)
_NO_WEIGHTS.setflags(write=False)


@dataclass(frozen=True)
class Validity2D:
    """Outcome of :func:`check_2d_validity`. Times in s from TCA, speeds in m/s.

    Attributes
    ----------
    valid : True when no indicator exceeds its threshold (the 2D Pc may be used).
    reasons : plain-English reasons the 2D Pc is not valid (empty when valid).
    relative_speed : |v2 - v1| at TCA.
    period_min : shorter of the two Keplerian periods (s).
    t_linear, sigma_t_linear : time of the straight-line encounter's peak and its spread.
    t_curved, sigma_t_curved : the same for the curved (two-body) encounter (NaN if not converged).
    speed_curved : relative speed at the curved encounter's peak.
    bounds : (Ta, Tb) conjunction bounds used for the ratios.
    duration_ratio : (Tb - Ta) / period_min.
    offset_ratio : max(|Ta|, |Tb|) / period_min.
    log_correction : ln(Nc2D curved / Pc2D straight), small-HBR estimate (NaN if not converged).
    inaccuracy : 1 - exp(-|log_correction|).
    curved_converged : the curvilinear analysis converged.
    nc3d, pc2d : Nc3D and the 2D Foster Pc when ``compare_nc3d`` was requested, else None.
    inaccuracy_nc3d : 1 - min(Nc3D, Pc2D) / max(Nc3D, Pc2D) when compared (it then replaces
        the small-HBR estimate ``inaccuracy`` in the verdict), else NaN.
    """

    valid: bool
    reasons: list[str] = field(default_factory=list)
    relative_speed: float = math.nan
    period_min: float = math.nan
    t_linear: float = math.nan
    sigma_t_linear: float = math.nan
    t_curved: float = math.nan
    sigma_t_curved: float = math.nan
    speed_curved: float = math.nan
    bounds: tuple[float, float] = (math.nan, math.nan)
    duration_ratio: float = math.nan
    offset_ratio: float = math.nan
    log_correction: float = math.nan
    inaccuracy: float = math.nan
    curved_converged: bool = False
    nc3d: float | None = None
    pc2d: float | None = None
    inaccuracy_nc3d: float = math.nan


def _q_curved(problem, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Q(t) = MD^2 + ln det A at the peak-overlap point, and |v_rel| there (NaN where it failed)."""
    rows = problem.evaluate(np.atleast_1d(np.asarray(times, float)), _NO_NODES, _NO_WEIGHTS, flux=False)
    ok = rows[:, 5] == kern.STATUS_OK
    return np.where(ok, rows[:, 1] + rows[:, 2], np.nan), np.where(ok, rows[:, 3], np.nan)


def _parabola(t: np.ndarray, q: np.ndarray) -> tuple[float, float, float]:
    """Least-squares q = c2 (t - t0)^2 + c1 (t - t0) + c0 about t0 = mean(t); returns (vertex, Q'', Q(vertex))."""
    t0 = float(np.mean(t))
    c2, c1, c0 = np.polyfit(t - t0, q, 2)
    if not c2 > 0.0:
        return math.nan, 2.0 * c2, math.nan
    return t0 - c1 / (2.0 * c2), 2.0 * c2, c0 - c1 * c1 / (4.0 * c2)


def _curved_minimum(problem, t_lin: float, sigma_lin: float, half_period: float):
    """Minimise Q(t) near the straight-line peak by successive parabola fits (as CARA's refinement).

    Starts from T_lin + (-1, 0, 1) sigma_lin; each pass fits a parabola to the
    lowest sample and its two nearest neighbours, moves to its vertex (at most 10
    sample spreads away, within half an orbit) and, when the samples are spread
    wider than 4 sigma of the fit, also samples the vertex +- sigma so that the
    curvature is measured on its own scale. Stops when the vertex is within
    0.01 sigma of the lowest sample.

    Returns (T, sigma_T, Q(T), |v_rel|(T)); sigma_T = inf when the curvature is
    not positive (no minimum); None when the peak-overlap iteration fails.
    """
    ts = t_lin + sigma_lin * np.array([-1.0, 0.0, 1.0])
    qs, _ = _q_curved(problem, ts)
    for _ in range(30):
        if np.any(np.isnan(qs)):
            return None
        best = int(np.argmin(qs))
        near = np.argsort(np.abs(ts - ts[best]))[:3]
        t_min, qdd, _ = _parabola(ts[near], qs[near])
        if not qdd > 0.0:
            return float(ts[best]), math.inf, math.nan, math.nan
        sigma = math.sqrt(2.0 / qdd)
        spread = float(np.ptp(ts[near]))
        t_new = float(np.clip(t_min, ts[near].min() - 10.0 * spread, ts[near].max() + 10.0 * spread))
        t_new = float(np.clip(t_new, -half_period, half_period))
        if abs(t_new - ts[best]) < 0.01 * sigma and spread <= 4.0 * sigma:
            q_star, v_star = _q_curved(problem, t_new)
            if np.isnan(q_star[0]):
                return None
            return t_new, sigma, float(q_star[0]), float(v_star[0])
        new = np.array([t_new, t_new - sigma, t_new + sigma] if spread > 4.0 * sigma else [t_new])
        q_new, _ = _q_curved(problem, new)
        ts, qs = np.concatenate([ts, new]), np.concatenate([qs, q_new])
    return None


def _factor_text(log_factor: float) -> str:
    """exp(log_factor) for a message, also beyond the float range (e.g. "10^420")."""
    if log_factor < 700.0:
        return f"{math.exp(log_factor):.3g}"
    return f"10^{log_factor / math.log(10.0):.0f}"


def _straight_line_encounter(dr: np.ndarray, dv: np.ndarray, speed: float, cov_pos: np.ndarray, hbr: float
                             ) -> tuple[float, float, float] | None:
    """Peak of the straight-line encounter: relative position dr (3,) m and velocity dv (3,) m/s
    (|dv| = speed) at TCA, combined position covariance cov_pos (3, 3) m^2 with its eigenvalues
    clipped as in Nc3D (hbr in m). Returns (T, sigma_T) in s and Q(T) = M(T)^2 + ln det A, or None
    when the relative speed is zero."""
    a_inv = np.empty((3, 3))
    logdet, _ = kern.clipped_inverse(np.ascontiguousarray(cov_pos), (nc3d.FCLIP * max(hbr, 1e-3)) ** 2, a_inv)
    vav = float(dv @ a_inv @ dv)
    if not vav > 0.0 or speed <= 1e-10:
        return None
    sigma_lin = 1.0 / math.sqrt(vav)
    t_lin = -float(dr @ a_inv @ dv) / vav
    miss = dr + dv * t_lin
    return t_lin, sigma_lin, float(miss @ a_inv @ miss) + logdet


def _curved_encounter(problem, t_lin: float, sigma_lin: float, q_lin: float, speed: float, period_min: float,
                      reasons: list[str]) -> tuple[tuple[float, float, float, float], tuple[float, float], bool]:
    """The curved (two-body) encounter next to the straight-line one (T, sigma_T in s, Q, speed in
    m/s), the reason appended when it does not confirm the short-encounter assumption.

    Returns ((T, sigma_T, |v_rel| in m/s, ln(Nc2D curved / Pc2D straight)), NaN where it did not
    converge; (centre, spread) in s of the conjunction bounds, the straight-line ones when it did not
    converge; whether it converged with a minimum).
    """
    curved = _curved_minimum(problem, t_lin, sigma_lin, 0.5 * period_min)
    converged = curved is not None and math.isfinite(curved[1])
    t_c = s_c = v_c = log_corr = math.nan
    if curved is None:
        reasons.append("the curved-trajectory (two-body) analysis did not converge, so the short-encounter "
                       "assumption cannot be confirmed")
        t_mid, sigma = t_lin, sigma_lin
    elif not math.isfinite(curved[1]):
        reasons.append("the Mahalanobis distance along the curved trajectories has no minimum near TCA "
                       "(Q'' <= 0): the encounter is extended")
        t_mid, sigma = curved[0], math.inf
    else:
        t_c, s_c, q_c, v_c = curved
        log_corr = math.log(s_c / sigma_lin) + math.log(v_c / speed) + 0.5 * (q_lin - q_c)
        t_mid, sigma = t_c, s_c
    return (t_c, s_c, v_c, log_corr), (t_mid, sigma), converged


def _conjunction_bounds(t_mid: float, sigma: float, period_min: float, reasons: list[str]
                        ) -> tuple[float, float, float, float]:
    """Conjunction bounds T -/+ sqrt(2) erfcinv(gamma) sigma_T (s) about ``t_mid`` (s), and their
    duration and offset ratios to ``period_min`` (s); the reasons appended when a ratio exceeds its
    limit (the ratios are only judged for a finite sigma). Returns (Ta, Tb, duration, offset)."""
    ta, tb = t_mid - _K_GAMMA * sigma, t_mid + _K_GAMMA * sigma
    duration = (tb - ta) / period_min
    offset = max(abs(ta), abs(tb)) / period_min
    if math.isfinite(sigma):
        if duration > DURATION_LIMIT:
            reasons.append(f"the encounter lasts {duration:.3g} of the orbital period (Ta..Tb = {ta:.4g}..{tb:.4g} s), "
                           f"more than the {DURATION_LIMIT:g} allowed for straight-line relative motion")
        if offset > OFFSET_LIMIT:
            reasons.append(f"the encounter reaches {offset:.3g} of the orbital period away from TCA "
                           f"(Ta..Tb = {ta:.4g}..{tb:.4g} s), more than the {OFFSET_LIMIT:g} allowed")
    return ta, tb, duration, offset


def _nc3d_comparison(r1, v1, c1, r2, v2, c2, dr: np.ndarray, dv: np.ndarray, hbr: float, mu: float,
                     reasons: list[str]) -> tuple[float, float, float]:
    """Nc3D and the 2D Foster Pc of the conjunction (as :func:`check_2d_validity` takes it; dr, dv
    (3,) the relative position, m, and velocity, m/s) and their measured inaccuracy 1 - min / max
    (NaN when Nc3D did not converge), the reason appended when it exceeds INACCURACY_LIMIT or Nc3D
    did not converge. Returns (Nc3D, Pc2D, inaccuracy)."""
    measured = math.nan
    nc_value = nc3d.pc_nc3d(r1, v1, c1, r2, v2, c2, hbr, mu=mu)
    miss2, cov2d = project_to_encounter_plane(dr, dv, (c1 + c2)[:3, :3])
    pc_value = float(pc_foster(miss2, cov2d, np.asarray(hbr)))
    if not math.isfinite(nc_value):
        reasons.append("Nc3D did not converge, so it cannot confirm the 2D Pc")
    elif nc_value > 0.0 or pc_value > 0.0:
        ratio = max(nc_value, pc_value) / max(min(nc_value, pc_value), 1e-300)
        measured = 1.0 - 1.0 / ratio
        if measured > INACCURACY_LIMIT:
            reasons.append(f"Nc3D = {nc_value:.4g} and the 2D Pc = {pc_value:.4g} differ by a factor "
                           f"{ratio:.3g} (inaccuracy {measured:.3g} > {INACCURACY_LIMIT:g})")
    else:
        measured = 0.0
    return nc_value, pc_value, measured


def check_2d_validity(r1, v1, cov1, r2, v2, cov2, hbr, *, mu: float = MU_EARTH,
                      compare_nc3d: bool = False) -> Validity2D:
    """Check whether the 2D (short-encounter) Pc is valid for one conjunction.

    Parameters
    ----------
    r1, v1, r2, v2 : (3,) positions (m) and velocities (m/s) at TCA, one inertial frame.
    cov1, cov2 : (6, 6) state covariances (m^2, m^2/s, m^2/s^2), same frame.
    hbr : combined hard-body radius (m), > 0.
    mu : gravitational parameter (m^3/s^2).
    compare_nc3d : also compute Nc3D and the 2D Foster Pc and judge their ratio
        (costs one Nc3D evaluation, ~0.1-0.5 s).

    Returns
    -------
    :class:`Validity2D` with the indicators (module docstring) and the reasons
    for which the 2D Pc should not be used.

    Raises
    ------
    SpaceNavError for wrong shapes (batch axes are not supported here),
    non-finite values, a negative hbr or an unbound orbit.
    """
    shape, (r1, v1, c1, r2, v2, c2, h) = nc3d.validate_states(r1, v1, cov1, r2, v2, cov2, hbr)
    if shape != ():
        raise SpaceNavError("check_2d_validity takes one conjunction (no batch axes)",
                                 field="r1", value=shape)
    hbr = float(h)
    problem = nc3d.prepare(r1, v1, c1, r2, v2, c2, max(hbr, 1e-3), mu)
    period_min = min(nc3d.orbit_period(r1, v1, mu), nc3d.orbit_period(r2, v2, mu))
    dr, dv = r2 - r1, v2 - v1
    speed = float(np.linalg.norm(dv))
    reasons: list[str] = []

    straight = _straight_line_encounter(dr, dv, speed, (c1 + c2)[:3, :3], hbr)
    if straight is None:
        reasons.append("relative speed is zero: the encounter never ends, so the 2D (short-encounter) Pc "
                       "is undefined")
        return Validity2D(False, reasons, relative_speed=speed, period_min=period_min,
                          duration_ratio=math.inf, offset_ratio=math.inf)
    t_lin, sigma_lin, q_lin = straight
    (t_c, s_c, v_c, log_corr), (t_mid, sigma), converged = _curved_encounter(problem, t_lin, sigma_lin, q_lin, speed,
                                                                             period_min, reasons)
    ta, tb, duration, offset = _conjunction_bounds(t_mid, sigma, period_min, reasons)
    inaccuracy = 1.0 - math.exp(-abs(log_corr)) if math.isfinite(log_corr) else math.nan

    nc_value = pc_value = None
    measured = math.nan
    if compare_nc3d:
        nc_value, pc_value, measured = _nc3d_comparison(r1, v1, c1, r2, v2, c2, dr, dv, hbr, mu, reasons)
    elif inaccuracy > INACCURACY_LIMIT:  # the small-HBR estimate stands in for the measured ratio
        reasons.append(f"curved and straight-line trajectories give collision numbers differing by a factor "
                       f"{_factor_text(abs(log_corr))} (estimated inaccuracy {inaccuracy:.3g} > {INACCURACY_LIMIT:g})")
    return Validity2D(valid=not reasons, reasons=reasons, relative_speed=speed, period_min=period_min,
                      t_linear=t_lin, sigma_t_linear=sigma_lin, t_curved=t_c, sigma_t_curved=s_c,
                      speed_curved=v_c, bounds=(ta, tb), duration_ratio=duration, offset_ratio=offset,
                      log_correction=log_corr, inaccuracy=inaccuracy, curved_converged=converged,
                      nc3d=nc_value, pc2d=pc_value, inaccuracy_nc3d=measured)
