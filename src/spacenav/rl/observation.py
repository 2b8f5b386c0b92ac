"""A situation as a fixed-size vector of numbers: what a learning agent sees.

:func:`observe` encodes one plan's outcome (the unmaneuvered one for the one-decision form) at a
moment ``now`` (the window's start, or a decision epoch of the sequential form) into
:data:`OBSERVATION_SIZE` float32 numbers, each clipped into [-:data:`CLIP`, :data:`CLIP`]:

- **globals** (:data:`GLOBAL_NAMES`): the Pc threshold and the total Pc (log10), the protected
  orbit's size, shape and inclination, the time left in the maneuver window, the dv scale
  (:func:`spacenav.agents.space.max_dv`) and the hard limits against it, the reward's thresholds,
  whether the objective is min-dv, and for the sequential form the fuel spent, the impulses left
  and the deviations the plan so far leaves (over their thresholds);
- **conjunctions** (:data:`CONJUNCTION_NAMES`, :data:`CONJUNCTIONS` slots): the passes still to
  come with the highest Pc, in TCA order, each by its time from ``now`` (orbits, and its phase),
  its Pc, the miss and relative velocity in the protected object's RTN frame at TCA, the
  encounter-plane covariance (principal sigmas, their orientation, the miss in them, the
  Mahalanobis distance), the hard-body radius, and the **whitened gains**: how far (in sigmas of
  the encounter plane) a radial, transverse and normal burn of one dv scale moves the miss, for a
  burn now and for the latest burn an odd number of half orbits before TCA (Clohessy-Wiltshire's
  linear relative motion about the circular orbit of the protected object's semi-major axis:
  W. H. Clohessy and R. S. Wiltshire, "Terminal guidance system for satellite rendezvous",
  J. Aerospace Sci. 27 (1960) 653-658, eq. 7 solved for an impulse; Vallado, *Fundamentals of
  Astrodynamics and Applications*, 4th ed., sec. 6.8, eq. 6-66). Empty slots are zero with their
  ``present`` flag 0.

Units are chosen so a typical value is of order one: times in orbital periods, distances in km,
speeds in 10 km/s, probabilities and positive scales as log10. The encoding uses only NumPy and
the outcome's arrays (no propagation): ~2-3 ms a situation (NumPy on 4 small rows: benchmarks/bench_learning.py).
"""

from __future__ import annotations

import numpy as np

from ..agents.space import max_dv
from ..collision.encounter import principal_axes, radial_encounter_basis
from ..constants import SECONDS_PER_DAY
from ..core import frames, kepler
from ..engine.environment import Environment
from ..engine.outcome import APPROACH_KINDS, OutcomeBatch

#: conjunction slots of the observation
CONJUNCTIONS = 4
#: every feature is clipped into [-CLIP, CLIP] (the observation space's box)
CLIP = 10.0
#: log10 floor of probabilities (a Pc of 0 reads as 1e-30)
LOG_PC_FLOOR = -30.0
#: orbits a "time" feature is divided by (a day of LEO orbits: 16)
ORBITS_SCALE = 16.0
#: the reward thresholds encoded, and the typical value each is divided by before its log10
THRESHOLD_SCALES = {"a": 200.0, "e": 0.01, "i": 0.01, "raan": 0.01, "argp": 0.01, "mean_anomaly": 0.01}
#: deviations the sequential form reports (over their thresholds)
DEVIATION_NAMES = ("a", "e", "i", "raan", "argp")

GLOBAL_NAMES = (
    "log10_pc_threshold", "log10_total_pc", "altitude_1000km", "eccentricity_x100", "cos_inclination",
    "sin_inclination", "window_left_orbits", "window_start_orbits", "log10_dv_scale", "max_dv_over_scale",
    "budget_over_scale", "log10_fuel_threshold_over_scale",
    *(f"{name}_threshold_set" for name in THRESHOLD_SCALES),
    *(f"log10_{name}_threshold" for name in THRESHOLD_SCALES),
    "min_dv_objective", "fuel_used_over_scale", "impulses_left_fraction",
    *(f"{name}_deviation_over_threshold" for name in DEVIATION_NAMES),
    "conjunctions_above_threshold",
)
CONJUNCTION_NAMES = (
    "present", "tca_orbits", "cos_tca_phase", "sin_tca_phase", "log10_pc", "log10_pc_over_threshold",
    "miss_r_km", "miss_t_km", "miss_n_km", "rel_v_r", "rel_v_t", "rel_v_n",
    "log10_sigma_major_km", "log10_sigma_minor_km", "cos_2theta", "sin_2theta", "miss_major_sigmas",
    "miss_minor_sigmas", "mahalanobis_miss", "log10_hbr_m",
    *(f"gain_now_{axis}{dv}" for axis in "xy" for dv in "rtn"),
    *(f"gain_half_{axis}{dv}" for axis in "xy" for dv in "rtn"),
    "half_lead_orbits",
)
OBSERVATION_NAMES = GLOBAL_NAMES + tuple(f"c{k}_{name}" for k in range(CONJUNCTIONS) for name in CONJUNCTION_NAMES)
OBSERVATION_SIZE = len(OBSERVATION_NAMES)


def _log10(x: float, floor: float = LOG_PC_FLOOR) -> float:
    return float(np.log10(x)) if x > 10.0**floor else floor


def _squash(x: np.ndarray) -> np.ndarray:
    """sign(x) log10(1 + |x|): gains span 1e-3..1e3 sigmas per dv scale."""
    return np.sign(x) * np.log10(1.0 + np.abs(x))


def cw_position_gain(n_rad_s: float, lead_s: np.ndarray) -> np.ndarray:
    """Position change per impulse (..., 3, 3) in the RTN frame (m per m/s), ``lead_s`` (...) after
    the impulse, for relative motion about a circular orbit of mean motion ``n_rad_s``
    (Clohessy-Wiltshire): columns radial, transverse, normal dv; rows R, T, N displacement."""
    t = np.asarray(lead_s, dtype=float)
    n = n_rad_s
    s, c = np.sin(n * t), np.cos(n * t)
    gain = np.zeros((*t.shape, 3, 3))
    gain[..., 0, 0] = gain[..., 2, 2] = s / n
    gain[..., 0, 1] = 2.0 * (1.0 - c) / n
    gain[..., 1, 0] = -gain[..., 0, 1]
    gain[..., 1, 1] = (4.0 * s - 3.0 * n * t) / n
    return gain


class Observer:
    """The fixed parts of one situation's observation (built once per environment).

    Parameters
    ----------
    env : the situation's Environment.
    maneuvers : the impulses a plan may have (the "impulses left" feature's denominator).
    """

    def __init__(self, env: Environment, maneuvers: int = 1) -> None:
        self.env = env
        self.maneuvers = int(maneuvers)
        sit = env.situation
        mu = sit.model.mu
        state0 = env.propagator.protected_state0
        elements = kepler.rv_to_elements(state0[None, :3], state0[None, 3:], mu)[0]
        self.a_m, self.e = float(elements[0]), float(elements[1])
        self.inclination = float(elements[2])
        self.period_s = float(kepler.orbital_period(self.a_m, mu))
        self.mean_motion = 2.0 * np.pi / self.period_s
        self.dv_scale = max_dv(env)
        lo, hi = sit.maneuver_window
        self.window_s = ((lo - sit.start_mjd2000) * SECONDS_PER_DAY, (hi - sit.start_mjd2000) * SECONDS_PER_DAY)
        self.thresholds = dict(sit.requirements.thresholds)
        self.danger_pc = float(sit.danger_pc)
        req = sit.requirements
        limit = 10.0
        self._fixed = {
            "log10_pc_threshold": _log10(self.danger_pc) / 10.0,
            "altitude_1000km": (self.a_m - 6378137.0) / 1e6,
            "eccentricity_x100": 100.0 * self.e,
            "cos_inclination": np.cos(self.inclination),
            "sin_inclination": np.sin(self.inclination),
            "log10_dv_scale": np.log10(self.dv_scale),
            "max_dv_over_scale": min(req.max_dv_per_impulse_mps / self.dv_scale, limit)
            if req.max_dv_per_impulse_mps else limit,
            "budget_over_scale": min(req.fuel_budget_mps / self.dv_scale, limit) if req.fuel_budget_mps else limit,
            "log10_fuel_threshold_over_scale": np.log10(self.thresholds["fuel"] / self.dv_scale)
            if self.thresholds.get("fuel") else 0.0,
            "min_dv_objective": float(sit.model.reward == "min-dv"),
        }
        for name, scale in THRESHOLD_SCALES.items():
            value = self.thresholds.get(name)
            self._fixed[f"{name}_threshold_set"] = float(bool(value))
            self._fixed[f"log10_{name}_threshold"] = np.log10(value / scale) if value else 0.0
        self._global_index = {name: k for k, name in enumerate(GLOBAL_NAMES)}

    def observe(self, batch: OutcomeBatch | None = None, plan: int = 0, now_s: float | None = None,
                fuel_used_mps: float = 0.0, impulses_left: int | None = None) -> np.ndarray:
        """The observation (OBSERVATION_SIZE,) float32 of plan ``plan`` of ``batch`` (default: the
        unmaneuvered outcome) at ``now_s`` (s from the situation's start; default the window's
        start), with ``fuel_used_mps`` spent and ``impulses_left`` (default all) to come."""
        if batch is None:
            batch = self.env.evaluate(None)
        now = self.window_s[0] if now_s is None else float(now_s)
        left = self.maneuvers if impulses_left is None else int(impulses_left)
        g = np.zeros(len(GLOBAL_NAMES))
        index = self._global_index
        for name, value in self._fixed.items():
            g[index[name]] = value
        g[index["log10_total_pc"]] = _log10(float(batch.total_pc[plan])) / 10.0
        g[index["window_left_orbits"]] = (self.window_s[1] - now) / self.period_s / ORBITS_SCALE
        g[index["window_start_orbits"]] = max(self.window_s[0] - now, 0.0) / self.period_s / ORBITS_SCALE
        g[index["fuel_used_over_scale"]] = fuel_used_mps / self.dv_scale
        g[index["impulses_left_fraction"]] = left / max(self.maneuvers, 1)
        for name, k in zip(DEVIATION_NAMES, range(5), strict=True):
            threshold = self.thresholds.get(name)
            if threshold:
                g[index[f"{name}_deviation_over_threshold"]] = abs(float(batch.deviations[plan, k])) / threshold
        rows = np.nonzero((batch.approach_plan == plan) & (batch.approach_kind == APPROACH_KINDS.index("tca"))
                          & (batch.approach_tca_s > now))[0]
        g[index["conjunctions_above_threshold"]] = np.count_nonzero(batch.approach_pc[rows] > self.danger_pc) / 4.0
        rows = rows[np.argsort(-batch.approach_pc[rows], kind="stable")[:CONJUNCTIONS]]
        rows = rows[np.argsort(batch.approach_tca_s[rows], kind="stable")]
        c = np.zeros((CONJUNCTIONS, len(CONJUNCTION_NAMES)))
        if rows.size:
            c[: rows.size] = self._conjunctions(batch, rows, now)
        out = np.concatenate([g, c.ravel()])
        return np.clip(np.nan_to_num(out, nan=0.0), -CLIP, CLIP).astype(np.float32)

    def _conjunctions(self, batch: OutcomeBatch, rows: np.ndarray, now: float) -> np.ndarray:
        """The CONJUNCTION_NAMES features (R, F) of approach rows (R,), all rows at once."""
        inputs = [self.env._approach_inputs(batch, row) for row in rows]
        p_state = np.array([x[0] for x in inputs])
        o_state = np.array([x[1] for x in inputs])
        cov = np.array([x[2][:3, :3] + x[3][:3, :3] for x in inputs])
        hbr = np.array([x[4] for x in inputs])
        dr, dv = o_state[:, :3] - p_state[:, :3], o_state[:, 3:] - p_state[:, 3:]
        q = frames.rtn_basis(p_state[:, :3], p_state[:, 3:])  # (R, 3, 3)
        lead = batch.approach_tca_s[rows] - now
        phase = 2.0 * np.pi * lead / self.period_s
        log_pc = np.log10(np.maximum(batch.approach_pc[rows], 10.0**LOG_PC_FLOOR))
        basis = radial_encounter_basis(dr, dv, p_state[:, :3])  # (R, 2, 3) ECI rows
        miss = np.einsum("rij,rj->ri", basis, dr)
        cov2 = basis @ cov @ basis.transpose(0, 2, 1)
        u1, u2, s1, s2 = principal_axes(miss, cov2)
        theta2 = np.arctan2(2.0 * cov2[:, 0, 1], cov2[:, 0, 0] - cov2[:, 1, 1])
        s1, s2 = np.maximum(s1, 1e-3), np.maximum(s2, 1e-3)
        whitening = np.linalg.inv(np.linalg.cholesky(cov2))  # sigmas of the encounter plane per m
        plane_rtn = basis @ q.transpose(0, 2, 1)  # encounter-plane axes per RTN displacement at TCA (R, 2, 3)
        half = self.period_s * (np.floor(lead / self.period_s - 0.5) + 0.5)
        half_lead = np.where(lead >= 0.5 * self.period_s, half, lead)
        gains = [_squash(whitening @ plane_rtn @ cw_position_gain(self.mean_motion, t) * self.dv_scale)
                 .reshape(len(rows), 6) for t in (lead, half_lead)]
        return np.column_stack([
            np.ones(len(rows)), lead / self.period_s / ORBITS_SCALE, np.cos(phase), np.sin(phase),
            log_pc / 10.0, (log_pc - np.log10(self.danger_pc)) / 5.0,
            np.einsum("rij,rj->ri", q, dr) / 1e3, np.einsum("rij,rj->ri", q, dv) / 1e4,
            np.log10(s1 / 1e3), np.log10(s2 / 1e3), np.cos(theta2), np.sin(theta2), u1 / s1 / 10.0, u2 / s2 / 10.0,
            np.hypot(u1 / s1, u2 / s2) / 10.0, np.log10(np.maximum(hbr, 1e-3)),
            *gains, half_lead / self.period_s / ORBITS_SCALE,
        ])


def observe(env: Environment, maneuvers: int = 1) -> np.ndarray:
    """The one-decision observation (OBSERVATION_SIZE,) of a situation: its unmaneuvered outcome
    seen from the start of its maneuver window (see :class:`Observer`)."""
    return Observer(env, maneuvers).observe()


__all__ = ["CONJUNCTIONS", "OBSERVATION_NAMES", "OBSERVATION_SIZE", "Observer", "cw_position_gain", "observe"]
