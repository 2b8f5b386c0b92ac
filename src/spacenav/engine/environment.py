"""The environment simulator: evaluate a batch of maneuver plans in one call.

Pipeline for P plans (docs/design.md, Pipeline and Performance):

1. the other objects' ephemerides on a coarse grid are computed once per
   situation (they do not depend on the plan);
2. the protected object is propagated segment by segment: each impulse is
   applied at its epoch, its RTN dv rotated with the state just before the burn;
3. a compiled screening kernel brackets every local distance minimum on the grid
   (:mod:`spacenav.core.distance_minima`); grid steps before a plan's first burn are
   not screened again: the unmaneuvered approaches there are reused;
4. each bracket is refined to the exact TCA by safeguarded Newton iteration on
   f(t) = dr . dv (f' = |dv|^2 + dr . da), vectorized over all brackets (a
   bracket the interpolation misplaced is found again by sampling the true f);
5. Pc per approach, total Pc = 1 - prod(1 - p), fuel, element deviations,
   reward components and total reward.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..collision import (
    PcMethod,
    Validity2D,
    check_2d_validity,
    get_pc_method,
    principal_axes,
    project_to_encounter_plane,
)
from ..collision.covariance import execution_covariance, propagate_covariance
from ..collision.encounter import radial_encounter_basis
from ..constants import ELEMENT_NAMES, NONSINGULAR_NAMES, SECONDS_PER_DAY
from ..core import distance_minima, frames, kepler
from ..core import tca as tca_kernel
from ..errors import PlanError, ScenarioError
from ..model import Impulse, ManeuverPlan, ModelSettings, Situation
from ..propagation import Propagator, get_propagator
from ..reward import RewardFunction, get_reward
from .outcome import APPROACH_KINDS, Conjunction, OutcomeBatch, Violation

#: Grid step as a fraction of the shortest orbital period in the situation.
GRID_STEPS_PER_PERIOD = 32
#: Bound factor on |d^4 r / dt^4| in units of mu^2 / r_p^5 (for the Hermite margin);
#: 1 for a circular orbit, a few for the eccentric debris of the paper's generator.
_FOURTH_DERIVATIVE_FACTOR = 4.0
_TCA_TOLERANCE_S = 1e-7
#: Larger batches are evaluated in chunks of this many plans (memory ~ 25 kB per plan
#: and grid point row: a 1-day LEO situation needs ~30 MB per 1,000 plans).
MAX_PLANS_PER_CALL = 4096
#: Share of the screening margin a propagator's screening grid may spend on its own model's error
#: (:meth:`Propagator.screening_states`; the TCAs are refined without it).
SCREENING_MODEL_SHARE = 0.1
#: Most screening grid steps in one situation (e.g. ~90 days of LEO at 1/32 period).
MAX_GRID_STEPS = 50_000


@dataclass(frozen=True)
class EncounterPlane:
    """One conjunction seen in its encounter plane (see :meth:`Environment.encounter_planes`).

    miss_m : (2,) the other object's position relative to the protected one at TCA (m).
    covariance_m2 : (2, 2) the combined position covariance projected on the plane (m^2).
    hbr_m : the hard-body radius (m): a collision is the miss point inside this disc.
    """

    conjunction: Conjunction
    miss_m: np.ndarray
    covariance_m2: np.ndarray
    hbr_m: float


@dataclass(frozen=True)
class PlanBatch:
    """P plans with M impulses each as arrays (pad shorter plans with zero dv).

    epoch_mjd2000 : (P, M), ascending along M.
    dv_rtn_mps : (P, M, 3).
    """

    epoch_mjd2000: np.ndarray
    dv_rtn_mps: np.ndarray

    @classmethod
    def from_plans(cls, plans: Sequence[ManeuverPlan], pad_epoch_mjd2000: float) -> PlanBatch:
        m = max((len(p) for p in plans), default=0)
        epochs = np.full((len(plans), m), float(pad_epoch_mjd2000))
        dv = np.zeros((len(plans), m, 3))
        for i, plan in enumerate(plans):
            for j, imp in enumerate(plan.impulses):
                epochs[i, j] = imp.epoch_mjd2000
                dv[i, j] = imp.dv_rtn_mps
        return cls(epochs, dv)

    def __len__(self) -> int:
        return int(self.epoch_mjd2000.shape[0])

    def plan(self, i: int) -> ManeuverPlan:
        """Plan ``i`` as a :class:`ManeuverPlan` (zero-dv padding dropped)."""
        return ManeuverPlan(tuple(
            Impulse(float(e), tuple(float(x) for x in d))
            for e, d in zip(self.epoch_mjd2000[i], self.dv_rtn_mps[i], strict=True)
            if np.any(d != 0)
        ))


PlanInput = ManeuverPlan | Sequence[ManeuverPlan] | PlanBatch | None


def deviation_values(deviations: np.ndarray, reference: np.ndarray) -> dict[str, np.ndarray]:
    """The element deviations (P, 6) under their names, and the non-singular ones
    (:func:`spacenav.core.kepler.nonsingular_deviations`) as ``e_vector`` and ``arg_latitude``,
    from the reference elements (6,) or (P, 6) they are measured from."""
    values = {name: deviations[:, k] for k, name in enumerate(ELEMENT_NAMES)}
    nonsingular = kepler.nonsingular_deviations(np.asarray(reference, dtype=float), deviations)
    values.update({name: nonsingular[:, k] for k, name in enumerate(NONSINGULAR_NAMES)})
    return values


def reward_values(approach_plan: np.ndarray, approach_pc: np.ndarray, fuel_mps: np.ndarray,
                  deviations: np.ndarray, reference: np.ndarray) -> dict[str, np.ndarray]:
    """The reward function's inputs per plan: total Pc = 1 - prod(1 - p) over the plan's
    approaches (approach_plan (C,) plan index, approach_pc (C,)), fuel (P,) m/s and the
    element deviations (P, 6) from the reference elements (6,) (:func:`deviation_values`)."""
    n_plans = fuel_mps.shape[0]
    log_survive = np.bincount(approach_plan, weights=np.log1p(-np.minimum(approach_pc, 1.0 - 1e-16)),
                              minlength=n_plans)
    values = {"pc": -np.expm1(log_survive) + 0.0, "fuel": fuel_mps}  # + 0.0: no negative zero
    values.update(deviation_values(deviations, reference))
    return values


def _first_of_duplicates(plan: np.ndarray, obj: np.ndarray, tca: np.ndarray) -> np.ndarray:
    """Mask keeping one of several candidates that converged to the same minimum (TCAs within
    1 ms for one plan and object)."""
    keep = np.ones(len(tca), dtype=bool)
    if len(tca) < 2:
        return keep
    pair = plan * (int(obj.max()) + 1) + obj
    if np.bincount(pair).max() < 2:  # one candidate per plan and object: nothing to merge
        return keep
    order = np.lexsort((tca, pair))
    same = (np.diff(pair[order]) == 0) & (np.diff(tca[order]) < 1e-3)
    keep[order[1:][same]] = False
    return keep


def _norms(x: np.ndarray) -> np.ndarray:
    """Euclidean norms (C,) of rows x (C, 3) (np.linalg.norm's value, in half its time)."""
    return np.sqrt(np.einsum("ij,ij->i", x, x))


def _encounter_velocity(dr: np.ndarray, dv: np.ndarray, kind: np.ndarray) -> np.ndarray:
    """Relative velocity that defines each approach's encounter plane.

    At a true TCA dv is perpendicular to dr. At a kink minimum (a burn reverses
    the range rate) dv has a large component along dr that the linear encounter
    model would read as a near-zero projected miss; its component perpendicular
    to dr is used instead, so the Pc is that of the actual closest distance.
    """
    kink = kind == distance_minima.KIND_IMPULSE
    if not kink.any():
        return dv
    out = dv.copy()
    r_hat = dr[kink] / np.linalg.norm(dr[kink], axis=1, keepdims=True)
    perp = dv[kink] - np.einsum("ij,ij->i", dv[kink], r_hat)[:, None] * r_hat
    usable = np.linalg.norm(perp, axis=1) > 1e-9 * np.linalg.norm(dv[kink], axis=1)
    out[np.nonzero(kink)[0][usable]] = perp[usable]
    return out


def model_plugins(model: ModelSettings) -> tuple[Callable[[Situation], Propagator], PcMethod, RewardFunction]:
    """The propagator factory, Pc method and reward that ``model`` names, each looked up in its
    registry: a SpaceNavError naming the field (``propagator``, ``pc_method``, ``reward``), the known
    names and the closest one when one is not registered. The names are checked here, where they are
    looked up, so the registries never import the domain model."""
    return get_propagator(model.propagator), get_pc_method(model.pc_method), get_reward(model.reward)


class Environment:
    """Simulator of one :class:`~spacenav.model.Situation`.

    >>> env = Environment(situation)
    >>> batch = env.evaluate([plan_a, plan_b])   # OutcomeBatch, arrays over plans
    >>> batch[0].total_pc, batch[0].conjunctions

    Parameters
    ----------
    situation : the situation to simulate.
    reward : optional reward callable (see :mod:`spacenav.reward`); default the
        situation's registered reward.
    """

    def __init__(self, situation: Situation, reward: RewardFunction | None = None) -> None:
        self.situation = situation
        model = situation.model
        propagator, self.pc_method, situation_reward = model_plugins(model)
        self.propagator = propagator(situation)
        self.reward_function: RewardFunction = reward or situation_reward
        self.gate = model.screening_distance_m
        self.duration_s = situation.duration_s
        self.object_names = tuple(o.name for o in situation.objects)
        #: per object, the window (s from start) in which its approaches count (pass_window_mjd2000)
        self._window_s = np.array([((o.pass_window_mjd2000[0] - situation.start_mjd2000) * SECONDS_PER_DAY,
                                    (o.pass_window_mjd2000[1] - situation.start_mjd2000) * SECONDS_PER_DAY)
                                   if o.pass_window_mjd2000 is not None else (-np.inf, np.inf)
                                   for o in situation.objects]).reshape(-1, 2)
        self._init_uncertainty()
        self._init_grid()
        self.propagator.prepare_grid(self.t_grid)
        self.n_objects = len(situation.objects)
        self.object_grid = self.propagator.object_states(self.t_grid)
        self.nominal_grid = self.propagator.propagate(self.propagator.protected_state0[None], np.zeros(1),
                                                      self.t_grid[None])[0]
        nominal_end = self.propagator.propagate(self.propagator.protected_state0[None], np.zeros(1),
                                                np.array([[self.duration_s]]))[0, 0]
        #: lower bounds (K - 1, N) of the unmaneuvered distance over each grid step, and their minimum
        #: over the objects: the maneuvered screening examines only the steps a burn can reach
        self._step_lower = np.ascontiguousarray(distance_minima.step_distance_bounds(
            self.t_grid, self.nominal_grid, self.object_grid, self.slow_speed_mps).T)
        self._step_lower_min = self._step_lower.min(axis=1) if self.n_objects else np.full(self.t_grid.size - 1,
                                                                                            np.inf)
        self._step_order = np.argsort(self._step_lower_min, kind="stable")
        #: approaches of the unmaneuvered trajectory (reused before each plan's first burn)
        self._nominal: dict[str, np.ndarray] | None = None
        none = np.zeros((1, 0))
        seg_state, seg_t, pre, post = self._segments(none, np.zeros((1, 0, 3)))
        self._nominal = self._approaches(self.nominal_grid[None], none, pre, post,
                                         np.zeros((1, 0, self.n_objects, 6)), seg_state, seg_t,
                                         np.zeros(1, dtype=np.int64))
        self._nominal_end_elements = kepler.rv_to_elements(nominal_end[:3], nominal_end[3:], model.mu)

    # ------------------------------------------------------------------ set-up

    def _init_uncertainty(self) -> None:
        sit = self.situation
        everyone = [("protected", sit.protected)] + [(f"objects[{k}]", o) for k, o in enumerate(sit.objects)]
        for label, obj in everyone:
            if obj.uncertainty is None:
                raise ScenarioError("is missing: Pc needs a position uncertainty (give sigma_rtn_m or covariance)",
                                    field=f"{label}.uncertainty", has_value=False)
        #: uncertainties of the protected object (index 0) and the others (1..N), their position
        #: covariances (N + 1, 3, 3) in their own frames and whether each turns with the state (RTN)
        self._uncertainty = [obj.uncertainty for _, obj in everyone]
        self._position_covariance = np.array([u.position_covariance() for u in self._uncertainty])
        self._covariance_rotates = np.array([u.position_covariance_rotates for u in self._uncertainty])
        #: ECI 6x6 covariances at the epoch of the objects whose covariance is given there (index as
        #: _uncertainty), carried to each TCA by the propagator's transition matrices
        self._epoch_covariance = {}
        for k, (_, obj) in enumerate(everyone):
            if obj.uncertainty.propagated:
                state = obj.state_vector(sit.model.mu)
                self._epoch_covariance[k] = obj.uncertainty.state_covariance_eci(state[:3], state[3:])
        execution = sit.requirements.execution_error
        #: the burns' execution error as (magnitude fraction, pointing rad), or None
        self._execution = (None if execution is None or execution.magnitude_percent == execution.pointing_deg == 0.0
                           else (execution.magnitude_sigma, execution.pointing_sigma_rad))
        #: whether the covariances at a TCA depend on its time or the plan (else the fixed ones apply)
        self._covariances_vary = bool(self._epoch_covariance) or self._execution is not None
        hbr = sit.model.hard_body_radius_m
        self.hard_body_radius_m = np.array(
            [hbr if hbr is not None else sit.protected.radius_m + o.radius_m for o in sit.objects])

    def _init_grid(self) -> None:
        sit = self.situation
        mu = sit.model.mu
        states = [self.propagator.protected_state0, *list(self.propagator.object_states0)]
        elements = kepler.rv_to_elements(np.array([s[:3] for s in states]), np.array([s[3:] for s in states]), mu)
        periods = kepler.orbital_period(elements[:, 0], mu)
        step = sit.model.grid_step_s or float(np.min(periods)) / GRID_STEPS_PER_PERIOD
        n_steps = max(1, int(np.ceil(self.duration_s / step)))
        if n_steps > MAX_GRID_STEPS:
            field = "model.grid_step_s" if sit.model.grid_step_s else "end_mjd2000"
            raise ScenarioError(f"the interval ({self.duration_s / SECONDS_PER_DAY:.6g} days) would need {n_steps} "
                                f"screening steps of {step:.3g} s (at most {MAX_GRID_STEPS}): shorten it, or check "
                                "the orbits (shortest period {:.3g} s)".format(float(np.min(periods))),
                                field=field, value=sit.model.grid_step_s or sit.end_mjd2000)
        self.t_grid = np.linspace(0.0, self.duration_s, n_steps + 1)
        self.grid_step_s = self.duration_s / n_steps
        perigee = float(np.min(elements[:, 0] * (1.0 - elements[:, 1])))
        fourth = _FOURTH_DERIVATIVE_FACTOR * mu**2 / perigee**5
        hermite_error = 2.0 * fourth * self.grid_step_s**4 / 384.0
        #: distance added to the gate when deciding which grid steps to refine (m)
        self.screening_margin_m = 3.0 * hermite_error + 100.0
        # Below this relative speed a minimum-maximum pair may hide inside one grid
        # step (see spacenav.core.distance_minima): those steps are sampled.
        n_max = np.sqrt(mu / perigee**3)
        reach = self.gate + self.screening_margin_m
        self.slow_speed_mps = 2.0 * (2.5 * n_max * reach + 4.0 * n_max**2 * reach * self.grid_step_s)

    # ------------------------------------------------------------------ plans

    def as_plan_batch(self, plans: PlanInput) -> tuple[PlanBatch, list[ManeuverPlan] | None]:
        """Normalize the accepted plan inputs to a :class:`PlanBatch`."""
        end = self.situation.end_mjd2000
        if plans is None:
            plans = [ManeuverPlan()]
        if isinstance(plans, ManeuverPlan):
            plans = [plans]
        if isinstance(plans, PlanBatch):
            return plans, None
        plans = list(plans)
        for i, plan in enumerate(plans):
            if not isinstance(plan, ManeuverPlan):
                raise PlanError("must be a ManeuverPlan", field=f"plans[{i}]", value=plan)
        return PlanBatch.from_plans(plans, end), plans

    def _check_batch(self, batch: PlanBatch) -> tuple[np.ndarray, np.ndarray]:
        epochs = np.asarray(batch.epoch_mjd2000, dtype=float)
        dv = np.asarray(batch.dv_rtn_mps, dtype=float)
        if epochs.ndim != 2 or dv.shape != (*epochs.shape, 3):
            raise PlanError("epochs must be (P, M) and dv (P, M, 3)", field="plans",
                            value=f"{epochs.shape} / {dv.shape}")
        sit = self.situation
        bad = ~np.isfinite(epochs) | (epochs < sit.start_mjd2000 - 1e-9) | (epochs > sit.end_mjd2000 + 1e-9)
        if bad.any():
            i, j = (int(x) for x in np.argwhere(bad)[0])
            raise PlanError(f"impulse epoch is outside the situation interval "
                            f"[{sit.start_mjd2000}, {sit.end_mjd2000}]",
                            field=f"plans[{i}].impulses[{j}].epoch_mjd2000", value=float(epochs[i, j]))
        if not np.all(np.isfinite(dv)):
            i, j, _ = (int(x) for x in np.argwhere(~np.isfinite(dv))[0])
            raise PlanError("dv must be finite", field=f"plans[{i}].impulses[{j}].dv_rtn_mps",
                            value=dv[i, j].tolist())
        if epochs.shape[1] > 1 and np.any(np.diff(epochs, axis=1) < 0):
            i, j = (int(x) for x in np.argwhere(np.diff(epochs, axis=1) < 0)[0])
            raise PlanError("impulses must be in time order", field=f"plans[{i}].impulses[{j + 1}].epoch_mjd2000",
                            value=float(epochs[i, j + 1]))
        tau = np.clip((epochs - sit.start_mjd2000) * SECONDS_PER_DAY, 0.0, self.duration_s)
        return tau, dv

    def _segments(self, tau: np.ndarray, dv_rtn: np.ndarray):
        """Initial state and start time of each trajectory segment, and the burn states.

        Returns seg_state (P, M+1, 6), seg_t (P, M+1), pre (P, M, 6), post (P, M, 6).
        """
        n_plans, n_imp = tau.shape
        seg_state = np.empty((n_plans, n_imp + 1, 6))
        seg_t = np.zeros((n_plans, n_imp + 1))
        seg_state[:, 0] = self.propagator.protected_state0
        pre = np.empty((n_plans, n_imp, 6))
        post = np.empty((n_plans, n_imp, 6))
        plans = np.arange(n_plans)
        for j in range(n_imp):  # (the plan so far: a propagator may carry each segment on from the one before)
            state = self.propagator.segment_states(seg_state[:, :j + 1], seg_t[:, :j + 1], plans, np.full(n_plans, j),
                                                   tau[:, j])
            pre[:, j] = state
            dv_eci = frames.rtn_to_eci(dv_rtn[:, j], state[:, :3], state[:, 3:])
            post[:, j] = state
            post[:, j, 3:] += dv_eci
            seg_state[:, j + 1] = post[:, j]
            seg_t[:, j + 1] = tau[:, j]
        return seg_state, seg_t, pre, post

    def _protected_at_reachable_points(self, seg_state, seg_t, tau, pre, post, k_start) -> np.ndarray:
        """Protected states (P, K, 6) by the propagator at the grid points the screening reads (the
        steps the plans' burns can bring within reach, :func:`spacenav.core.distance_minima.reachable_points`,
        with the two-body deviation bound times the propagator's ``deviation_bound_scale``); the
        others are left unset, as the two-body screening's scratch (the kernel reads the same points:
        ``screen_reachable`` marks them by the same stage). A point at or after a burn is on the
        post-burn segment; before the first burn, the unmaneuvered grid."""
        n_plans, n_grid = seg_t.shape[0], self.t_grid.size
        mask = np.zeros((n_plans, n_grid), dtype=np.bool_)
        distance_minima.reachable_points(self.t_grid, tau, pre, post, self.situation.model.mu,
                                         float(self.propagator.deviation_bound_scale), self.gate,
                                         self.screening_margin_m, np.ascontiguousarray(k_start, dtype=np.int64),
                                         self._step_lower, self._step_lower_min, self._step_order, mask)
        grid = np.empty((n_plans, n_grid, 6))
        plan, k = np.nonzero(mask)
        t = self.t_grid[k]
        segment = np.sum(seg_t[plan, 1:] <= t[:, None], axis=1)  # 0: before the first burn
        before = segment == 0
        grid[plan[before], k[before]] = self.nominal_grid[k[before]]
        for s in np.unique(segment[~before]):  # per segment, each plan's points as one row (NaN-padded)
            rows = np.nonzero(segment == s)[0]  # by plan, then time (np.nonzero's order)
            plans, first, counts = np.unique(plan[rows], return_index=True, return_counts=True)
            row_of = np.repeat(np.arange(plans.size), counts)
            column = np.arange(rows.size) - np.repeat(first, counts)
            times = np.full((plans.size, counts.max()), np.nan)
            times[row_of, column] = t[rows]
            states = self.propagator.screening_states(seg_state[plans, s], seg_t[plans, s], times,
                                                      SCREENING_MODEL_SHARE * self.screening_margin_m)
            grid[plan[rows], k[rows]] = states[row_of, column]
        return grid

    def plan_from_eci(self, impulses: Sequence[tuple[float, Sequence[float]]]) -> ManeuverPlan:
        """Plan from impulses given as ``(epoch_mjd2000, dv_eci_mps)``, in time order."""
        return self.plan_from_frames([(epoch, dv, "eci") for epoch, dv in impulses])

    def plan_from_frames(self, impulses: Sequence[tuple[float, Sequence[float], str]]) -> ManeuverPlan:
        """Plan from impulses ``(epoch_mjd2000, dv_mps, frame)`` with frame "rtn" or "eci".

        Each ECI dv is rotated into the RTN frame of the protected state just
        before its burn (after the earlier burns), so the plan flies the same orbit.
        """
        sit = self.situation
        state = self.propagator.protected_state0
        t_state = 0.0
        out = []
        for k, (epoch, dv, frame) in enumerate(impulses):
            t = (float(epoch) - sit.start_mjd2000) * SECONDS_PER_DAY
            if not -1e-6 <= t <= self.duration_s + 1e-6:
                raise PlanError(f"impulse epoch is outside the situation interval "
                                f"[{sit.start_mjd2000}, {sit.end_mjd2000}]",
                                field=f"impulses[{k}].epoch_mjd2000", value=float(epoch))
            if t < t_state:
                raise PlanError("impulses must be in time order", field=f"impulses[{k}].epoch_mjd2000",
                                value=float(epoch))
            pre = self.propagator.propagate(state[None], np.array([t_state]), np.array([[t]]))[0, 0]
            if frame == "eci":
                dv_eci = np.asarray(dv, dtype=float)
                dv_rtn = frames.eci_to_rtn(dv_eci, pre[:3], pre[3:])
            else:
                dv_rtn = np.asarray(dv, dtype=float)
                dv_eci = frames.rtn_to_eci(dv_rtn, pre[:3], pre[3:])
            out.append(Impulse(float(epoch), tuple(float(x) for x in dv_rtn)))
            state = pre.copy()
            state[3:] += dv_eci
            t_state = t
        return ManeuverPlan(tuple(out))

    def burn_states(self, plans: PlanInput) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Protected states just before and just after each burn, ECI (m, m/s).

        Returns (dv_rtn (P, M, 3) m/s as checked, pre (P, M, 6), post (P, M, 6)).
        """
        batch, _ = self.as_plan_batch(plans)
        tau, dv_rtn = self._check_batch(batch)
        _, _, pre, post = self._segments(tau, dv_rtn)
        return dv_rtn, pre, post

    def protected_states(self, plan: ManeuverPlan | None, t_s: np.ndarray) -> np.ndarray:
        """Protected object's ECI states (T, 6) (m, m/s) at times t (T,) s from the situation start,
        the plan's impulses applied (a state exactly at a burn is the post-burn one); ``None`` or an
        empty plan gives the unmaneuvered trajectory."""
        t_s = np.asarray(t_s, dtype=float)
        prop = self.propagator
        if plan is None or not plan.impulses:
            return prop.propagate(prop.protected_state0[None], np.zeros(1), t_s[None])[0]
        _, _, post = self.burn_states([plan])
        burn_t = np.array([(i.epoch_mjd2000 - self.situation.start_mjd2000) * SECONDS_PER_DAY
                           for i in plan.impulses])
        out = np.empty((t_s.size, 6))
        segment = np.searchsorted(burn_t, t_s, side="right") - 1  # -1: before the first burn
        for k in np.unique(segment):
            rows = segment == k
            start_state, start_t = (prop.protected_state0, 0.0) if k < 0 else (post[0, k], burn_t[k])
            out[rows] = prop.propagate(start_state[None], np.array([start_t]), t_s[rows][None])[0]
        return out

    def relative_distances(self, plan: ManeuverPlan | None, t_s: np.ndarray) -> np.ndarray:
        """Distance (N, T) in m from the protected object (with ``plan``; None = unmaneuvered) to
        each other object at times t (T,) s from the situation start (for plots; the conjunctions'
        true minima are in :meth:`evaluate`)."""
        t_s = np.asarray(t_s, dtype=float)
        protected = self.protected_states(plan, t_s)
        objects = self.propagator.object_states(t_s)
        return np.linalg.norm(objects[..., :3] - protected[None, :, :3], axis=-1)

    def impulses_eci(self, plan: ManeuverPlan) -> list[np.ndarray]:
        """The plan's dv vectors (m/s) in ECI, each rotated with its pre-burn state."""
        dv_rtn, pre, _ = self.burn_states([plan])
        return [frames.rtn_to_eci(dv_rtn[0, j], pre[0, j, :3], pre[0, j, 3:]) for j in range(dv_rtn.shape[1])]

    # ------------------------------------------------------------------ evaluate

    def evaluate(self, plans: PlanInput = None) -> OutcomeBatch:
        """Simulate a batch of plans.

        Parameters
        ----------
        plans : a ManeuverPlan, a sequence of them, or a :class:`PlanBatch`
            (None = the unmaneuvered case).

        Returns
        -------
        :class:`~spacenav.engine.outcome.OutcomeBatch` with one entry per plan.
        """
        batch, plan_list = self.as_plan_batch(plans)
        tau, dv_rtn = self._check_batch(batch)
        if len(batch) > MAX_PLANS_PER_CALL:  # bounded memory: evaluate in chunks
            parts = [self.evaluate(PlanBatch(batch.epoch_mjd2000[i:i + MAX_PLANS_PER_CALL],
                                             batch.dv_rtn_mps[i:i + MAX_PLANS_PER_CALL]))
                     for i in range(0, len(batch), MAX_PLANS_PER_CALL)]
            return OutcomeBatch.concatenate(parts, plan_list)
        n_plans, n_imp = tau.shape
        seg_state, seg_t, pre, post = self._segments(tau, dv_rtn)
        if self._two_body_throughout:  # the screening kernel finds the few it needs
            obj_imp = np.empty((n_plans, n_imp, self.n_objects, 6))
        elif n_imp and self.n_objects:
            obj_imp = self.propagator.object_states(tau.ravel()).reshape(self.n_objects, n_plans, n_imp, 6)
            obj_imp = np.ascontiguousarray(obj_imp.transpose(1, 2, 0, 3))
        else:
            obj_imp = np.zeros((n_plans, n_imp, self.n_objects, 6))
        # Before a plan's first burn its trajectory is the unmaneuvered one: the grid
        # steps before it are not screened again, their approaches are reused.
        n_steps = self.t_grid.size - 1
        k_start = (np.searchsorted(self.t_grid, tau[:, 0], side="left") - 1).clip(0, n_steps) if n_imp \
            else np.full(n_plans, n_steps)
        if n_imp:
            # the protected states at the screened points: two-body in the kernel, or by the propagator's
            # compiled expansion there, or the propagator's before the kernel
            prot_grid = expansion = None
            if not self.propagator.protected_two_body:
                expansion = self.propagator.screening_expansion(seg_state, seg_t,
                                                                SCREENING_MODEL_SHARE * self.screening_margin_m)
                if expansion is None:
                    prot_grid = self._protected_at_reachable_points(seg_state, seg_t, tau, pre, post, k_start)
            new = self._approaches(prot_grid, tau, pre, post, obj_imp, seg_state, seg_t, k_start, reachable=True,
                                   expansion=expansion)
        else:
            new = {key: val[:0] for key, val in self._nominal.items()}
        nominal = self._nominal
        reuse_plan, reuse_row = np.nonzero(nominal["step"][None, :] < k_start[:, None])
        if reuse_row.size:
            app = {key: np.concatenate([new[key], nominal[key][reuse_row]]) for key in new}
            app["plan"] = np.concatenate([new["plan"], reuse_plan])
        else:
            app = new
        order = tca_kernel.plan_time_order(np.ascontiguousarray(app["plan"], dtype=np.int64), app["tca"], n_plans)
        app = {key: val[order] for key, val in app.items()}
        pc = app["pc"]

        plan_idx = app["plan"]
        fuel = np.linalg.norm(dv_rtn, axis=2).sum(axis=1) if n_imp else np.zeros(n_plans)
        deviations = self._deviations(seg_state, seg_t)
        values = reward_values(plan_idx, pc, fuel, deviations, self._nominal_end_elements)
        total_pc = values["pc"]
        scores, reward = self.reward_function(values, self.situation.requirements.thresholds)
        return OutcomeBatch(
            object_names=self.object_names,
            start_mjd2000=self.situation.start_mjd2000,
            total_pc=total_pc,
            fuel_mps=fuel,
            deviations=deviations,
            reward=np.asarray(reward, dtype=float),
            reward_components={k: np.asarray(v, dtype=float) for k, v in scores.items()},
            violations=self._violations(tau, dv_rtn, fuel, post),
            nonsingular_deviations=np.stack([values[name] for name in NONSINGULAR_NAMES], axis=1),
            approach_plan=plan_idx,
            approach_object=app["object"],
            approach_tca_s=app["tca"],
            approach_miss_m=app["miss"],
            approach_speed_mps=app["speed"],
            approach_pc=pc,
            approach_kind=app["kind"],
            approach_states=app["states"],
            approach_covariances=app.get("covariances"),
            plans=plan_list,
            danger_pc=self.situation.danger_pc,
        )

    def _approaches(self, prot_grid, tau, pre, post, obj_imp, seg_state, seg_t, k_start,
                    reachable: bool = False, expansion=None) -> dict[str, np.ndarray]:
        """Screen, refine and score: the close approaches from grid step k_start (P,) on (``reachable``
        and prot_grid as :meth:`_screen` takes them).

        Returns arrays over approaches: plan, object, kind, tca (s), miss (m),
        speed (m/s), pc, and step (grid step index holding the approach).
        """
        cand_i, cand_f = self._screen(prot_grid, tau, pre, post, obj_imp, k_start, seg_state, seg_t, reachable,
                                      expansion)
        follow_i, follow_f = self._followed(tau, seg_t, k_start)
        # A followed pass the screening found too is refined once (the screened bracket); the
        # others get the followed bracket. Either way the pass counts whatever its distance.
        found, already = distance_minima.same_passes(cand_i[:, 0], cand_i[:, 1], cand_f[:, 2], follow_i[:, 0],
                                               follow_i[:, 1], follow_f[:, 2], self.grid_step_s)
        follow_i, follow_f = follow_i[~already], follow_f[~already]
        always = np.concatenate([found, np.ones(len(follow_i), dtype=bool)])
        cand_i, cand_f = np.concatenate([cand_i, follow_i]), np.concatenate([cand_f, follow_f])
        tca, p_state, o_state, valid = self._refine(cand_i, cand_f, seg_state, seg_t)
        dr = o_state[:, :3] - p_state[:, :3]
        dv = o_state[:, 3:] - p_state[:, 3:]
        miss = _norms(dr)
        window = self._window_s[cand_i[:, 1]]
        keep = valid & ((miss <= self.gate) | always) & (tca >= window[:, 0]) & (tca <= window[:, 1])
        keep[keep] = _first_of_duplicates(cand_i[keep, 0], cand_i[keep, 1], tca[keep])
        if not keep.all():
            cand_i, cand_f, tca, p_state, o_state, dr, dv, miss = (
                x[keep] for x in (cand_i, cand_f, tca, p_state, o_state, dr, dv, miss))
        covariances = (self._approach_covariances(cand_i[:, 0], cand_i[:, 1], tca, p_state, o_state, tau, pre, post)
                       if self._covariances_vary else None)
        pc = self._pc(cand_i[:, 1], p_state, o_state, dr, _encounter_velocity(dr, dv, cand_i[:, 3]), covariances)
        step = (np.searchsorted(self.t_grid, cand_f[:, 4], side="right") - 1).clip(0, self.t_grid.size - 2)
        out = {"plan": cand_i[:, 0], "object": cand_i[:, 1], "kind": cand_i[:, 3], "tca": tca, "miss": miss,
               "speed": _norms(dv), "pc": pc, "step": step, "states": np.stack([p_state, o_state], axis=1)}
        if covariances is not None:
            out["covariances"] = np.stack(covariances, axis=1)
        return out

    def _followed(self, tau, seg_t, k_start) -> tuple[np.ndarray, np.ndarray]:
        """Candidates (as the screening kernel writes them) that follow every unmaneuvered TCA
        approach on each maneuvered trajectory from grid step k_start (P,) on.

        The gate is a filter that saves screening work, not a boundary of the reward: a pass
        counted without the maneuver stays counted with it, however far the maneuver moves it,
        so no plan can hide a conjunction by pushing it just past the gate. Each bracket is
        one grid step either side of the unmaneuvered TCA, inside the trajectory segment that
        holds it; a pass the maneuver moves further is not the same pass.
        """
        nominal = self._nominal
        if nominal is None or tau.shape[1] == 0:
            return np.zeros((0, 4), dtype=np.int64), np.zeros((0, 6))
        rows = nominal["kind"] == distance_minima.KIND_BRACKET
        return distance_minima.followed_passes(*(np.ascontiguousarray(nominal[key][rows]) for key in
                                           ("tca", "object", "miss", "step")),
                                         np.ascontiguousarray(k_start, dtype=np.int64), tau, seg_t,
                                         self.duration_s, self.grid_step_s)

    @property
    def _two_body_throughout(self) -> bool:
        """Whether the protected object and every other object move on Kepler orbits: then the
        TCAs are refined in one compiled loop and the screening kernel computes the other objects'
        states at the burns itself (only at the burns whose step it examines)."""
        return bool(self.propagator.protected_two_body and self.propagator.objects_two_body)

    def _screen(self, prot_grid, tau, pre, post, obj_imp, k_start, seg_state, seg_t, reachable=False,
                expansion=None):
        """Candidates of the screening kernel: on the steps the plan's burns can bring within reach
        (:func:`spacenav.core.distance_minima.screen_reachable`) when ``reachable``, with the
        protected states computed there when prot_grid is None (a two-body protected orbit) or
        taken from it (P, K, 6) at those points (:meth:`_protected_at_reachable_points`); on the
        whole protected grid prot_grid (P, K, 6) otherwise (the unmaneuvered screening)."""
        n_plans = tau.shape[0]
        # a first guess from the unmaneuvered case; an overflow reruns with the exact count
        known = 0 if self._nominal is None else len(self._nominal["tca"])
        capacity = max(1024, n_plans * (4 * known + 16))
        given = prot_grid is not None
        while True:
            out_i = np.empty((capacity, 4), dtype=np.int64)
            out_f = np.empty((capacity, 6))
            k_first = np.ascontiguousarray(k_start, dtype=np.int64)
            if reachable:
                prot = prot_grid if given else np.empty((1, self.t_grid.size, 6))
                count = distance_minima.screen_reachable(
                    self.t_grid, seg_state, seg_t, self.nominal_grid, self.object_grid, tau, pre, post, obj_imp,
                    not self._two_body_throughout, self.gate, self.screening_margin_m, self.slow_speed_mps,
                    k_first, self._step_lower, self._step_lower_min, self._step_order, self.situation.model.mu,
                    prot, out_i, out_f, given, float(self.propagator.deviation_bound_scale), expansion)
            else:
                count = distance_minima.screen(self.t_grid, prot_grid, self.object_grid, tau, pre, post, obj_imp,
                                               self.gate, self.screening_margin_m, self.slow_speed_mps, k_first,
                                               out_i, out_f)
            if count <= capacity:
                return out_i[:count], out_f[:count]
            capacity = count

    def _states(self, plan, obj, seg, t, seg_state, seg_t):
        p_state = self.propagator.segment_states(seg_state, seg_t, plan, seg, t)
        o_state = self.propagator.object_states_at(obj, t)
        return p_state, o_state

    def _f(self, plan, obj, seg, t, seg_state, seg_t):
        """Range-rate function f = dr . dv, its derivative and the states (protected, other) at t."""
        p_state, o_state = self._states(plan, obj, seg, t, seg_state, seg_t)
        dr = o_state[:, :3] - p_state[:, :3]
        dv = o_state[:, 3:] - p_state[:, 3:]
        da = self.propagator.acceleration(o_state) - self.propagator.acceleration(p_state)
        f = np.einsum("ij,ij->i", dr, dv)
        fp = np.einsum("ij,ij->i", dv, dv) + np.einsum("ij,ij->i", dr, da)
        return f, fp, p_state, o_state

    def _bracket_by_sampling(self, rows, plan, obj, seg, step_a, step_b, guess, lo, hi, seg_state, seg_t,
                             samples: int = tca_kernel.BRACKET_SAMPLES) -> np.ndarray:
        """Sample the true f over each row's step; bracket the upward zero nearest the
        guess in place (lo, hi, guess). Returns a mask of rows where one was found."""
        frac = np.linspace(0.0, 1.0, samples)
        times = step_a[rows, None] + (step_b[rows] - step_a[rows])[:, None] * frac
        rep = np.repeat(rows, samples)
        f = self._f(plan[rep], obj[rep], seg[rep], times.ravel(), seg_state, seg_t)[0]
        f = f.reshape(len(rows), samples)
        up = (f[:, :-1] < 0) & (f[:, 1:] >= 0)
        found = up.any(axis=1)
        centre = 0.5 * (times[:, :-1] + times[:, 1:])
        distance = np.where(up, np.abs(centre - guess[rows, None]), np.inf)
        j = np.argmin(distance, axis=1)
        r = rows[found]
        lo[r] = times[found, j[found]]
        hi[r] = times[found, j[found] + 1]
        guess[r] = centre[found, j[found]]
        return found

    def _refine(self, cand_i, cand_f, seg_state, seg_t):
        """Exact TCA of each candidate: Newton on f = dr . dv.

        The screening kernel brackets each minimum on the interpolant and guesses it. Newton
        steps from the guess, while they stay in the bracket with f' > 0, usually converge in two
        or three; otherwise a safeguarded search takes over from the guess: when the true f does
        not change sign on the bracket (the interpolation error can move a shallow slow minimum by
        seconds) the true f is sampled across the grid step and the upward zero nearest the guess
        is bracketed (when there is none the candidate is dropped), then Newton steps kept inside
        the bracket, bisection when one leaves. Converged: a Newton step below the tolerance (the
        TCA is the point where it was taken) or a bracket narrower than it. Returns the TCA (C,),
        the states there (C, 6) twice (protected, other; m, m/s) and a mask (C,) of candidates that
        converged to a true minimum. With two-body trajectories the same steps run in one compiled
        loop (:mod:`spacenav.core.tca`).
        """
        if self._two_body_throughout:
            return self._refine_two_body(cand_i, cand_f, seg_state, seg_t)
        terms = self.propagator.refinement_terms(seg_state, seg_t, float(cand_f[:, 4].min()),
                                                 float(cand_f[:, 5].max())) if len(cand_i) else None
        if terms is not None:
            return self._refine_expanded(cand_i, cand_f, seg_t, terms)
        n = len(cand_i)
        plan, obj, seg, kind = cand_i.T
        lo = cand_f[:, 0].copy()
        hi = cand_f[:, 1].copy()
        guess = np.clip(cand_f[:, 2], lo, hi)
        t = guess.copy()
        valid = np.ones(n, dtype=bool)
        p_state, o_state = np.full((n, 6), np.nan), np.full((n, 6), np.nan)
        exact = np.nonzero(kind != distance_minima.KIND_BRACKET)[0]
        if exact.size:
            p_state[exact], o_state[exact] = self._states(plan[exact], obj[exact], seg[exact], t[exact], seg_state,
                                                          seg_t)
        active = self._free_newton(np.nonzero(kind == distance_minima.KIND_BRACKET)[0], cand_i, t, lo, hi, p_state,
                                   o_state, seg_state, seg_t)
        t[active] = guess[active]
        # the safeguarded search
        active = self._checked_brackets(active, cand_i, cand_f, t, lo, hi, valid, seg_state, seg_t)
        t = np.clip(t, lo, hi)
        self._bracketed_newton(active, cand_i, t, lo, hi, p_state, o_state, seg_state, seg_t)
        left = np.nonzero(np.isnan(p_state[:, 0]))[0]  # not converged, or dropped: the states at t
        if left.size:
            p_state[left], o_state[left] = self._states(plan[left], obj[left], seg[left], t[left], seg_state, seg_t)
        return t, p_state, o_state, valid

    def _refine_two_body(self, cand_i, cand_f, seg_state, seg_t):
        """:meth:`_refine` when every trajectory is two-body: one compiled loop
        (:func:`spacenav.core.tca.refine_two_body`). Returns the TCA (C,) s, the states there
        (C, 6) twice (protected, other; m, m/s) and the mask (C,) of true minima."""
        cols, (t, p_state, o_state, valid) = self._refinement_arrays(cand_i, cand_f)
        with tca_kernel.quiet_compilation(tca_kernel.refine_two_body):
            tca_kernel.refine_two_body(*cols, seg_state, seg_t, self.t_grid, self.object_grid,
                                       self.situation.model.mu, _TCA_TOLERANCE_S, t, p_state, o_state, valid)
        return t, p_state, o_state, valid

    def _refine_expanded(self, cand_i, cand_f, seg_t, terms):
        """:meth:`_refine` for numerically integrated trajectories: one compiled loop
        (:func:`spacenav.core.tca.refine_expanded`) on the propagator's ``refinement_terms``."""
        cols, (t, p_state, o_state, valid) = self._refinement_arrays(cand_i, cand_f)
        reference, segments, others, step = terms
        with tca_kernel.quiet_compilation(tca_kernel.refine_expanded):
            tca_kernel.refine_expanded(*cols, seg_t.shape[1], reference, segments, others, self.situation.model.mu,
                                       step, _TCA_TOLERANCE_S, t, p_state, o_state, valid)
        return t, p_state, o_state, valid

    @staticmethod
    def _refinement_arrays(cand_i, cand_f):
        """The compiled refinements' inputs and outputs: the candidates' columns (plan, obj, seg,
        kind, lo, hi, guess, step_a, step_b) contiguous, and the TCA (C,), both states (C, 6) and the
        true-minimum mask (C,) to write."""
        n = len(cand_i)
        cols = [np.ascontiguousarray(c) for c in (*cand_i.T, *cand_f[:, [0, 1, 2, 4, 5]].T)]
        return cols, (np.empty(n), np.empty((n, 6)), np.empty((n, 6)), np.empty(n, dtype=bool))

    @staticmethod
    def _keep_converged(p_state, o_state, rows, done, ps, os_):
        """Store the states ps, os_ (R, 6) of the rows (R,) that converged (done (R,)) in p_state,
        o_state (C, 6)."""
        p_state[rows[done]], o_state[rows[done]] = ps[done], os_[done]

    def _free_newton(self, active, cand_i, t, lo, hi, p_state, o_state, seg_state, seg_t):
        """Free Newton steps on f from t (C,) s for the candidates ``active`` (A,), while they stay
        in the bracket [lo, hi] (C,) s with f' > 0 (at most ``FREE_STEPS``): converged ones get
        their TCA in t and states in p_state, o_state (C, 6). Returns the rows (int64) left for
        the safeguarded search."""
        plan, obj, seg, _ = cand_i.T
        safeguarded = []
        for _ in range(tca_kernel.FREE_STEPS):
            if active.size == 0:
                break
            f, fp, ps, os_ = self._f(plan[active], obj[active], seg[active], t[active], seg_state, seg_t)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = f / fp
            done = (fp > 0) & (np.abs(step) < _TCA_TOLERANCE_S)
            self._keep_converged(p_state, o_state, active, done, ps, os_)
            newton = t[active] - step
            going = (fp > 0) & ~done & (newton >= lo[active]) & (newton <= hi[active])
            safeguarded.append(active[~done & ~going])
            t[active[going]] = newton[going]
            active = active[going]
        return np.concatenate([*safeguarded, active]).astype(np.int64)

    def _checked_brackets(self, active, cand_i, cand_f, t, lo, hi, valid, seg_state, seg_t):
        """The brackets [lo, hi] (C,) s of the candidates ``active`` (A,) where the true f does
        not go from - to +: the true f sampled across the (sub-)step (cand_f's step_a, step_b)
        and the upward zero nearest the guess t (C,) s bracketed in place
        (:meth:`_bracket_by_sampling`); where there is none the candidate is marked invalid in
        valid (C,). Returns the rows left to refine."""
        if active.size:
            plan, obj, seg, _ = cand_i.T
            step_a, step_b = cand_f[:, 4], cand_f[:, 5]
            f_lo = self._f(plan[active], obj[active], seg[active], lo[active], seg_state, seg_t)[0]
            f_hi = self._f(plan[active], obj[active], seg[active], hi[active], seg_state, seg_t)[0]
            loose = active[~((f_lo < 0) & (f_hi >= 0))]
            if loose.size:
                found = self._bracket_by_sampling(loose, plan, obj, seg, step_a, step_b, t, lo, hi, seg_state, seg_t)
                valid[loose[~found]] = False
                active = np.setdiff1d(active, loose[~found], assume_unique=True)
        return active

    def _bracketed_newton(self, active, cand_i, t, lo, hi, p_state, o_state, seg_state, seg_t):
        """Newton steps on f from t (C,) s for the candidates ``active`` (A,), kept inside their
        brackets [lo, hi] (C,) s, which shrink as f's sign is seen, bisection when one leaves (at
        most ``MAX_STEPS``). Converged (a Newton step below the tolerance, f = 0 or a bracket
        narrower than the tolerance): the TCA in t, the states in p_state, o_state (C, 6)."""
        plan, obj, seg, _ = cand_i.T
        for _ in range(tca_kernel.MAX_STEPS):
            if active.size == 0:
                break
            ta = t[active]
            f, fp, ps, os_ = self._f(plan[active], obj[active], seg[active], ta, seg_state, seg_t)
            lo_a = np.where(f < 0, ta, lo[active])
            hi_a = np.where(f > 0, ta, hi[active])
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = ta - f / fp
            inside = (fp > 0) & (newton >= lo_a) & (newton <= hi_a)
            done = (inside & (np.abs(newton - ta) < _TCA_TOLERANCE_S)) | (f == 0) | (hi_a - lo_a < _TCA_TOLERANCE_S)
            self._keep_converged(p_state, o_state, active, done, ps, os_)
            t_new = np.where(inside, newton, 0.5 * (lo_a + hi_a))  # bisection when Newton leaves
            lo[active], hi[active] = lo_a, hi_a
            t[active[~done]] = t_new[~done]
            active = active[~done]

    def _approach_covariances(self, plan, obj, tca, p_state, o_state, tau, pre, post):
        """6x6 ECI covariances (C, 6, 6) of the protected object and of the other at C approaches of
        plans ``plan`` (C,) with objects ``obj`` (C,) at times ``tca`` (C,) s, states (C, 6).

        A covariance given at TCA is the same at every approach (turned with the state when given in
        RTN); one given at its object's epoch is carried to the TCA, ``Phi(tca, te) C Phi^T``
        (:meth:`Propagator.epoch_transition`; the protected object's along its unmaneuvered
        trajectory: a burn changes Phi to second order). With an execution error each burn of the
        plan before the TCA adds its velocity covariance carried from the burn,
        ``Phi(tca, tb)[:, 3:] C_dv Phi(tca, tb)[:, 3:]^T`` (:meth:`Propagator.transition` through
        the post-burn state). Burn times ``tau`` (P, M) s, pre- and post-burn states (P, M, 6).
        """
        cov_p = np.empty((obj.size, 6, 6))
        cov_o = np.empty_like(cov_p)
        if 0 in self._epoch_covariance:
            cov_p[:] = propagate_covariance(self._epoch_covariance[0], self.propagator.epoch_transition(0, tca))
        else:
            cov_p[:] = self._uncertainty[0].state_covariance_eci(p_state[:, :3], p_state[:, 3:])
        for k in np.unique(obj):
            rows = np.nonzero(obj == k)[0]
            if k + 1 in self._epoch_covariance:
                phi = self.propagator.epoch_transition(int(k) + 1, tca[rows])
                cov_o[rows] = propagate_covariance(self._epoch_covariance[k + 1], phi)
            else:
                cov_o[rows] = self._uncertainty[k + 1].state_covariance_eci(o_state[rows, :3], o_state[rows, 3:])
        if self._execution is not None and tau.shape[1]:
            dv_eci = post[..., 3:] - pre[..., 3:]
            rows, burn = np.nonzero((tau[plan] < tca[:, None]) & np.any(dv_eci[plan] != 0.0, axis=2))
            if rows.size:
                p = plan[rows]
                phi_v = self.propagator.transition(post[p, burn], tau[p, burn], tca[rows])[:, :, 3:]
                c_dv = execution_covariance(dv_eci[p, burn], *self._execution)
                np.add.at(cov_p, rows, propagate_covariance(c_dv, phi_v))
        return cov_p, cov_o

    def _pc(self, obj, p_state, o_state, dr, dv, covariances=None):
        """Pc of each approach with the situation's method (spacenav.collision).

        Encounter-plane methods get the miss and combined covariance projected on
        the plane perpendicular to ``dv`` (the relative velocity, or its part
        perpendicular to the miss at a kink minimum); states methods get both
        states and 6x6 covariances (zero velocity block for position-only ones).
        ``covariances``: both objects' (C, 6, 6) from :meth:`_approach_covariances` when they
        vary, else None (the fixed ones).
        """
        if obj.size == 0:
            return np.zeros(0)
        hbr = self.hard_body_radius_m[obj]
        if covariances is not None:
            cov_p, cov_o = covariances
            if self.pc_method.inputs != "states":
                miss2, cov2 = project_to_encounter_plane(dr, dv, cov_p[:, :3, :3] + cov_o[:, :3, :3])
                return np.asarray(self.pc_method.function(miss2, cov2, hbr), dtype=float)
            return np.asarray(self.pc_method.function(p_state[:, :3], p_state[:, 3:], cov_p,
                                                      o_state[:, :3], o_state[:, 3:], cov_o, hbr), dtype=float)
        if self.pc_method.inputs != "states":
            pairs = np.zeros(obj.size, dtype=np.int64), np.ascontiguousarray(obj + 1, dtype=np.int64)
            cov = frames.combined_position_covariance(self._position_covariance, self._covariance_rotates, *pairs,
                                                      np.ascontiguousarray(p_state), np.ascontiguousarray(o_state))
            miss2, cov2 = project_to_encounter_plane(dr, dv, cov)
            return np.asarray(self.pc_method.function(miss2, cov2, hbr), dtype=float)
        cov_p = np.empty((obj.size, 6, 6))
        cov_o = np.empty_like(cov_p)
        cov_p[:] = self._uncertainty[0].state_covariance_eci(p_state[:, :3], p_state[:, 3:])
        order = tca_kernel.plan_time_order(obj, np.zeros(obj.size), self.n_objects)  # by object, as slices
        bounds = np.searchsorted(obj[order], np.arange(self.n_objects + 1))
        o_sorted = o_state[order]
        for k in np.nonzero(np.diff(bounds))[0]:
            rows = slice(bounds[k], bounds[k + 1])
            cov_o[order[rows]] = self._uncertainty[k + 1].state_covariance_eci(o_sorted[rows, :3], o_sorted[rows, 3:])
        return np.asarray(self.pc_method.function(p_state[:, :3], p_state[:, 3:], cov_p,
                                                  o_state[:, :3], o_state[:, 3:], cov_o, hbr), dtype=float)

    def check_2d_validity(self, batch: OutcomeBatch, plan: int = 0,
                          min_pc: float = 1e-10) -> list[tuple[Conjunction, Validity2D]]:
        """The 2D (short-encounter) usage check of the TCA approaches of one plan that matter.

        Runs :func:`spacenav.collision.check_2d_validity` on the states at TCA with
        both objects' 6x6 covariances (zero velocity block for position-only
        uncertainties). Returns (conjunction, Validity2D) pairs in TCA order.
        Skipped: boundary and impulse minima (not encounters), and approaches whose
        small-disc 2D Pc and its curved-trajectory estimate (2D Pc times
        exp(log_correction)) are both below ``min_pc``: far passes, where a factor
        of 10^100 between two negligible numbers changes no decision.
        """
        rows = np.nonzero((batch.approach_plan == plan) & (batch.approach_kind == APPROACH_KINDS.index("tca")))[0]
        conjunctions = {c.tca_mjd2000: c for c in batch[plan].conjunctions}
        out = []
        for r in rows:
            p_state, o_state, cov_p, cov_o, hbr = self._approach_inputs(batch, r)
            result = check_2d_validity(p_state[:3], p_state[3:], cov_p, o_state[:3], o_state[3:], cov_o,
                                       hbr, mu=self.situation.model.mu)
            miss, cov = project_to_encounter_plane(o_state[:3] - p_state[:3], o_state[3:] - p_state[3:],
                                                   cov_p[:3, :3] + cov_o[:3, :3])
            u1, u2, s1, s2 = principal_axes(miss, cov)
            with np.errstate(divide="ignore", invalid="ignore"):  # log of the small-disc Pc, no underflow
                log_pc = np.log(hbr**2 / (2 * s1 * s2)) - 0.5 * ((u1 / s1) ** 2 + (u2 / s2) ** 2)
            correction = result.log_correction if np.isfinite(result.log_correction) else 0.0
            if np.isfinite(log_pc) and max(log_pc, log_pc + correction) < np.log(min_pc):
                continue
            tca = float(batch.start_mjd2000 + batch.approach_tca_s[r] / SECONDS_PER_DAY)
            out.append((conjunctions[tca], result))
        return out

    def _approach_inputs(self, batch: OutcomeBatch, row: int):
        """States at TCA (6,), 6x6 ECI covariances of both objects and the hard-body radius of one
        approach row of ``batch``."""
        k = int(batch.approach_object[row])
        p_state, o_state = batch.approach_states[row]
        if batch.approach_covariances is not None:  # carried from the epochs or widened by the burns
            cov_p, cov_o = batch.approach_covariances[row]
        else:
            cov_p = self._uncertainty[0].state_covariance_eci(p_state[:3], p_state[3:])
            cov_o = self._uncertainty[k + 1].state_covariance_eci(o_state[:3], o_state[3:])
        return p_state, o_state, cov_p, cov_o, float(self.hard_body_radius_m[k])

    def encounter_planes(self, batch: OutcomeBatch, plan: int = 0) -> list[EncounterPlane]:
        """The encounter-plane picture of each TCA approach of one plan, in TCA order.

        Axes (:func:`spacenav.collision.encounter.radial_encounter_basis`): x along the protected
        object's radial direction projected on the plane perpendicular to the relative velocity,
        y = z x x; the same axes before and after a maneuver, for plots.
        """
        rows = np.nonzero((batch.approach_plan == plan) & (batch.approach_kind == APPROACH_KINDS.index("tca")))[0]
        conjunctions = {c.tca_mjd2000: c for c in batch[plan].conjunctions}
        out = []
        for r in rows:
            p_state, o_state, cov_p, cov_o, hbr = self._approach_inputs(batch, r)
            basis = radial_encounter_basis(o_state[:3] - p_state[:3], o_state[3:] - p_state[3:], p_state[:3])
            miss = basis @ (o_state[:3] - p_state[:3])
            cov = basis @ (cov_p[:3, :3] + cov_o[:3, :3]) @ basis.T
            tca = float(batch.start_mjd2000 + batch.approach_tca_s[r] / SECONDS_PER_DAY)
            out.append(EncounterPlane(conjunctions[tca], miss, cov, hbr))
        return out

    def _deviations(self, seg_state, seg_t) -> np.ndarray:
        """Final osculating elements minus the unmaneuvered ones at the end, angles wrapped."""
        n_plans, n_seg = seg_t.shape  # (the last segments' terms, as the TCA refinement's)
        final = self.propagator.segment_states(seg_state, seg_t, np.arange(n_plans), np.full(n_plans, n_seg - 1),
                                               np.full(n_plans, self.duration_s))
        return self.end_deviations(final)

    def end_deviations(self, final: np.ndarray) -> np.ndarray:
        """Osculating elements of protected states (P, 6) at the situation's end minus the
        unmaneuvered ones there (P, 6), angles wrapped to (-pi, pi]."""
        return kepler.element_deviations(final, self._nominal_end_elements, self.situation.model.mu)

    def _violations(self, tau, dv_rtn, fuel, post) -> list[tuple[Violation, ...]]:
        """Per plan, the hard restrictions it breaks (window, dv per impulse, fuel budget),
        and whether a burn puts it on an escape orbit (then its values are NaN)."""
        req = self.situation.requirements
        lo, hi = self.situation.maneuver_window
        norms = np.linalg.norm(dv_rtn, axis=2)
        epochs = self.situation.start_mjd2000 + tau / SECONDS_PER_DAY
        checks = [(np.any((norms > 0) & ((epochs < lo - 1e-9) | (epochs > hi + 1e-9)), axis=1),
                   Violation("window", f"impulse outside the maneuver window [{lo}, {hi}]"))]
        if req.max_dv_per_impulse_mps is not None:
            checks.append((np.any(norms > req.max_dv_per_impulse_mps * (1 + 1e-12), axis=1),
                           Violation("max_dv", f"impulse |dv| above the maximum {req.max_dv_per_impulse_mps} m/s")))
        if req.fuel_budget_mps is not None:
            checks.append((fuel > req.fuel_budget_mps * (1 + 1e-12),
                           Violation("budget", f"fuel above the budget {req.fuel_budget_mps} m/s")))
        if post.shape[1]:
            energy = 0.5 * np.sum(post[..., 3:] ** 2, axis=-1) - self.situation.model.mu / np.linalg.norm(
                post[..., :3], axis=-1)
            checks.append((np.any(energy >= 0.0, axis=1),
                           Violation("escape", "a burn puts the protected object on an escape orbit (e >= 1): "
                                               "not simulated, values NaN")))
        out: list[tuple[Violation, ...]] = [()] * tau.shape[0]
        for i in np.nonzero(np.any([c for c, _ in checks], axis=0))[0]:
            out[i] = tuple(violation for c, violation in checks if c[i])
        return out
