"""The numbers behind the report, all from the engine: no Pc or encounter geometry is recomputed here.

:func:`collect` runs the evaluations a report needs (the unmaneuvered case and the plan in one
``evaluate`` call, the distance curves, the encounter planes and the maneuver trade space) and
returns them as one :class:`ReportData`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..agents import Danger, assess_danger, max_dv
from ..constants import SECONDS_PER_DAY
from ..engine import SAME_PASS_S, EncounterPlane, Environment, Outcome, OutcomeBatch, PlanBatch
from ..model import ManeuverPlan
from ..verdict import Verdict, verdict

#: Encounter-plane panels: at most this many passes, the highest Pc (before or after) first.
MAX_ENCOUNTER_PANELS = 6
#: Distance panels: at most this many objects.
MAX_DISTANCE_PANELS = 8
#: Uniform samples of the distance curves per second of situation, and their bounds.
DISTANCE_SAMPLE_STEP_S = 20.0
DISTANCE_SAMPLES = (500, 20_000)
#: Extra distance samples on each side of every TCA, log-spaced in time offset (s), so the
#: narrow minima (objects closing at ~10 km/s) show at their depth.
TCA_OFFSETS_S = np.logspace(-4.0, np.log10(600.0), 60)


@dataclass(frozen=True)
class EncounterPair:
    """One pass seen in its encounter plane without and with the maneuver (same axes, see
    :meth:`Environment.encounter_planes`). ``before`` / ``after`` is None when that case has no
    approach within the screening distance for this pass."""

    before: EncounterPlane | None
    after: EncounterPlane | None

    @property
    def object(self) -> str:
        return (self.before or self.after).conjunction.object

    @property
    def tca_mjd2000(self) -> float:
        return (self.before or self.after).conjunction.tca_mjd2000

    @property
    def max_pc(self) -> float:
        return max(p.conjunction.pc for p in (self.before, self.after) if p is not None)


@dataclass(frozen=True)
class TradeSpace:
    """Total Pc of single along-track burns over a grid of burn epochs and dv (NASA CARA's
    maneuver trade space).

    epoch_mjd2000 : (E,) burn epochs, ascending: the maneuver window's start up to (not including)
        the first dangerous TCA, or to the window's end when no conjunction is dangerous (plus the
        plan's burn epochs, so its burns are grid points).
    dv_t_mps : (D,) along-track dv (the T of RTN, m/s), ascending and symmetric, with 0 (no
        maneuver) and the plan's along-track components among them.
    total_pc : (E, D) total Pc of the burn (epoch_mjd2000[i], (0, dv_t_mps[j], 0)).
    danger_tca_mjd2000 : (K,) TCAs of the dangerous conjunctions without a maneuver, ascending.
    pc_threshold : the situation's Pc threshold (None when Pc has none).
    """

    epoch_mjd2000: np.ndarray
    dv_t_mps: np.ndarray
    total_pc: np.ndarray
    danger_tca_mjd2000: np.ndarray
    pc_threshold: float | None


@dataclass(frozen=True)
class ReportData:
    """Everything a report shows. ``plan`` is None for a report of the unmaneuvered case only (no
    plan, or a plan of no impulse); then ``after`` and ``distances_after_m`` are None too.

    outcomes : the batch [no maneuver] or [no maneuver, plan].
    times_s : (T,) s from the situation start, where the distances are sampled.
    distances_before_m, distances_after_m : (N objects, T) m.
    encounters : the passes of the encounter-plane panels, in TCA order.
    """

    environment: Environment
    plan: ManeuverPlan | None
    outcomes: OutcomeBatch
    before: Outcome
    after: Outcome | None
    times_s: np.ndarray
    distances_before_m: np.ndarray
    distances_after_m: np.ndarray | None
    encounters: list[EncounterPair]
    trade: TradeSpace
    #: mitigated or not, for the plan (or doing nothing): :func:`spacenav.verdict.verdict`
    verdict: Verdict


def collect(environment: Environment, plan: ManeuverPlan | None) -> ReportData:
    """Evaluate what a report of ``plan`` (None: no plan) in ``environment`` shows."""
    if plan is not None and not plan.impulses:
        plan = None
    plans = [ManeuverPlan()] if plan is None else [ManeuverPlan(), plan]
    outcomes = environment.evaluate(plans)
    before = outcomes[0]
    after = None if plan is None else outcomes[1]
    tcas = [c.tca_mjd2000 for o in (before, after) if o is not None for c in o.conjunctions]
    times = sample_times(environment, tcas)
    planes_before = environment.encounter_planes(outcomes, 0)
    planes_after = None if plan is None else environment.encounter_planes(outcomes, 1)
    return ReportData(
        environment=environment,
        plan=plan,
        outcomes=outcomes,
        before=before,
        after=after,
        times_s=times,
        distances_before_m=environment.relative_distances(None, times),
        distances_after_m=None if plan is None else environment.relative_distances(plan, times),
        encounters=pair_encounters(planes_before, planes_after),
        trade=trade_space(environment, plan),
        verdict=verdict(environment.situation, before if after is None else after, plan),
    )


def sample_times(environment: Environment, tca_mjd2000: list[float]) -> np.ndarray:
    """Times (T,) in s from the situation start for the distance curves: a uniform grid plus
    :data:`TCA_OFFSETS_S` around each TCA (MJD2000) and the TCAs themselves; sorted, unique."""
    duration = environment.duration_s
    n = int(np.clip(duration / DISTANCE_SAMPLE_STEP_S, *DISTANCE_SAMPLES))
    tca_s = (np.asarray(tca_mjd2000, dtype=float) - environment.situation.start_mjd2000) * SECONDS_PER_DAY
    offsets = np.concatenate([-TCA_OFFSETS_S[::-1], [0.0], TCA_OFFSETS_S])
    near = (tca_s[:, None] + offsets[None, :]).ravel()
    times = np.concatenate([np.linspace(0.0, duration, n), near])
    return np.unique(times[(times >= 0.0) & (times <= duration)])


def pair_encounters(before: list[EncounterPlane], after: list[EncounterPlane] | None,
                    count: int = MAX_ENCOUNTER_PANELS) -> list[EncounterPair]:
    """Match each pass before the maneuver with the same pass after it (same object, TCAs within
    :data:`SAME_PASS_S`, nearest first); passes only one case has stay alone. Returns the
    ``count`` pairs of highest Pc (before or after), in TCA order. ``after`` None: no plan."""
    unmatched = list(after or [])
    pairs = []
    for plane in before:
        c = plane.conjunction
        candidates = [p for p in unmatched if p.conjunction.object == c.object
                      and abs(p.conjunction.tca_mjd2000 - c.tca_mjd2000) * SECONDS_PER_DAY < SAME_PASS_S]
        match = min(candidates, key=lambda p: abs(p.conjunction.tca_mjd2000 - c.tca_mjd2000), default=None)
        if match is not None:
            unmatched.remove(match)
        pairs.append(EncounterPair(plane, match))
    pairs += [EncounterPair(None, plane) for plane in unmatched]
    kept = sorted(pairs, key=lambda p: -p.max_pc)[:count]
    return sorted(kept, key=lambda p: p.tca_mjd2000)


def trade_space(environment: Environment, plan: ManeuverPlan | None = None, *, n_epochs: int = 60,
                n_dv: int = 41, dv_span_mps: float | None = None) -> TradeSpace:
    """Total Pc of one along-track burn over burn epoch x dv, evaluated in one batch.

    The dv axis spans +-``dv_span_mps`` (m/s) in ``n_dv`` (odd) points with exactly 0 in the middle,
    plus the plan's along-track components. Default span: :func:`along_track_span`, widened to 1.25
    times the plan's largest along-track component and rounded up to 1, 2, 2.5 or 5 x 10^n. The
    epochs: see :class:`TradeSpace`.
    """
    sit = environment.situation
    lo, hi = sit.maneuver_window
    danger = assess_danger(environment)
    later = danger.tca_mjd2000[danger.tca_mjd2000 > lo]
    end = min(float(later[0]), hi) if later.size else hi
    epochs = lo + (end - lo) * np.arange(n_epochs) / n_epochs
    impulses = plan.impulses if plan is not None else ()
    plan_epochs = [i.epoch_mjd2000 for i in impulses if lo <= i.epoch_mjd2000 <= hi]
    epochs = np.unique(np.concatenate([epochs, plan_epochs]))

    plan_t = np.array([i.dv_rtn_mps[1] for i in impulses])
    if dv_span_mps is None:
        dv_span_mps = _round_up(max(along_track_span(environment, danger), 1.25 * np.max(np.abs(plan_t), initial=0.0)))
    half = n_dv // 2
    dv_t = np.unique(np.concatenate([dv_span_mps * np.arange(-half, half + 1) / half, plan_t]))

    e_grid, t_grid = np.meshgrid(epochs, dv_t, indexing="ij")
    batch = environment.evaluate(_along_track_burns(e_grid.ravel(), t_grid.ravel()))
    return TradeSpace(epochs, dv_t, batch.total_pc.reshape(e_grid.shape), danger.tca_mjd2000,
                      sit.requirements.thresholds.get("pc"))


def along_track_span(environment: Environment, danger: Danger) -> float:
    """The dv scale (m/s) of the trade space: 3 times the smallest along-track dv that brings the total
    Pc to the threshold with a burn at the maneuver window's start (the earliest, cheapest burn), the
    larger of the two directions, so the threshold contour shows over most of the window. Searched on
    31 log-spaced values up to the situation's dv scale (:func:`spacenav.agents.max_dv`). 1 m/s (or
    that scale if smaller) when nothing is dangerous or no burn there reaches the threshold."""
    limit = max_dv(environment)
    fallback = min(1.0, limit)
    if not danger.any:
        return fallback
    scan = limit * np.logspace(-3.0, 0.0, 31)
    dv = np.concatenate([scan, -scan])
    batch = environment.evaluate(_along_track_burns(np.full(dv.size, environment.situation.maneuver_window[0]), dv))
    below = (batch.total_pc <= danger.pc_threshold).reshape(2, -1)
    needs = [scan[np.argmax(b)] for b in below if b.any()]
    return min(3.0 * max(needs), limit) if needs else fallback


def _along_track_burns(epoch_mjd2000: np.ndarray, dv_t_mps: np.ndarray) -> PlanBatch:
    """Single-burn plans (P,) at the epochs with dv (0, dv_t, 0) RTN."""
    dv_rtn = np.zeros((epoch_mjd2000.size, 1, 3))
    dv_rtn[:, 0, 1] = dv_t_mps
    return PlanBatch(epoch_mjd2000.reshape(-1, 1), dv_rtn)


def _round_up(x: float) -> float:
    """The smallest of 1, 2, 2.5, 5 times a power of ten that is >= x (> 0)."""
    if x <= 0:
        return 1.0
    power = 10.0 ** np.floor(np.log10(x))
    return float(next(m * power for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * power >= x * (1 - 1e-12)))
