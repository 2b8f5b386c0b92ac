"""Re-screening of maneuver plans against a whole catalog, and planning until no new danger.

A maneuver that avoids the known conjunctions can fly into an object nobody warned about. So
before a plan is returned, the maneuvered trajectory is screened against every object of a
catalog (:func:`rescreen_plan`), and :func:`optimize_rescreened` plans in rounds: when the
re-screen finds a dangerous approach (Pc above the situation's threshold) whose Pc is not in the
plan's reward, every approach of the plan that is not counted and whose Pc exceeds 1 % of the
threshold goes into the situation, where its Pc enters the reward, and the agent plans again.
The rounds stop when every dangerous approach is counted, when nothing changed, or after
``max_rounds``; the last re-screen is reported either way.

An approach is *modelled* when the situation reproduces it: in the situation's own dynamics with
the plan, an object of the same NORAD id is at the re-screened miss distance at its TCA (within
100 m or 5 %); it is *counted* when it is also among the situation's conjunctions (inside its
screening distance). In an "sgp4" situation (objects from the catalog) every pass of every object
it holds is modelled. In a two-body situation (CDM secondaries placed at their TCA) the passes
near each placement's TCA are; a later pass of the same object, where two-body motion has
drifted from SGP4's by kilometres, is not. Uncounted approaches are added as new objects (an
"sgp4" situation: the catalog elements; a two-body one: a placement at that TCA, like a CDM
secondary) or, when modelled but beyond the screening distance, by widening that distance.

The maneuvered trajectory in the catalog's own dynamics is the protected object's SGP4
trajectory (its catalog element set) plus the plan's deviation as the situation's propagator
computes it, turned into the SGP4 trajectory's RTN axes
(:func:`spacenav.propagation.sgp4.add_two_body_deviation`; for an "sgp4" situation built from
the same elements this is the situation's own trajectory). The protected object's catalog
entry is thus needed (its NORAD id), and its epoch must be near the situation's.

Pc of a re-screened approach: every catalog object, the protected one included, gets the RTN
sigmas ``sigma_rtn_m`` (TLE-level accuracy, :data:`spacenav.catalog_screening.DEFAULT_SIGMA_RTN_M`)
and the pair the hard-body radius ``hbr_m``; the method is the situation's.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from .catalog import Catalog
from .catalog_screening import DEFAULT_HBR_M, DEFAULT_SIGMA_RTN_M, Approach, screen
from .constants import SECONDS_PER_DAY
from .engine.outcome import SAME_PASS_S
from .epochs import JD_MJD2000
from .errors import ScenarioError
from .model import ManeuverPlan, MeanElements, Situation, SpaceObject, Uncertainty
from .propagation.sgp4 import TemeRotation, add_two_body_deviation, sgp4_eme2000

__all__ = ["ManeuveredSatrec", "RescreenApproach", "RescreenReport", "RescreenedPlan", "optimize_rescreened",
           "protected_catalog_index", "rescreen_plan"]

#: Largest gap (days) between the protected object's catalog epoch and the situation.
MAX_ELEMENT_AGE_DAYS = 30.0
#: Default screening distance of the re-screen (m).
DEFAULT_RESCREEN_DISTANCE_M = 10_000.0
#: A re-screened approach is modelled when, in the situation's dynamics, an object of the same NORAD
#: id is at the re-screened miss distance at its TCA, within MATCH_M or MATCH_FRACTION of it ...
MATCH_M = 100.0
MATCH_FRACTION = 0.05
#: ... and counted (its Pc is in the reward) when the situation's outcome has that conjunction
#: within this many seconds of its TCA (not, e.g., beyond the situation's screening distance).
MATCH_S = 1.0
#: Unmodelled approaches whose Pc exceeds this fraction of the threshold are added to the situation.
ADD_FRACTION = 0.01


class ManeuveredSatrec:
    """The protected object's catalog trajectory with a plan's deviation, in ``Satrec``'s form.

    ``sgp4_array(jd, fr)`` and ``sgp4(jd, fr)`` return ``(error, r, v)`` in TEME (km, km/s) like
    ``sgp4.api.Satrec``, so :func:`spacenav.catalog_screening.screen` takes it as ``protected_motion``.
    States: ``s_sgp4(t) + Q_sgp4^T Q_env (s_env,plan(t) - s_env,none(t))`` (module text).
    """

    def __init__(self, satrec: Any, environment: Any, plan: ManeuverPlan) -> None:
        self.satrec = satrec
        self.environment = environment
        self.plan = plan
        self.start_mjd2000 = environment.situation.start_mjd2000
        #: one TEME <-> EME2000 rotation for both ways (the screener calls this thousands of times)
        self.rotation = TemeRotation(self.start_mjd2000, environment.situation.duration_s)

    def states_eme2000(self, t_s: np.ndarray) -> np.ndarray:
        """(T, 6) EME2000 states (m, m/s) at t (T,) s from the situation start."""
        t_s = np.asarray(t_s, dtype=float)
        reference = sgp4_eme2000([self.satrec], self.start_mjd2000, t_s, ["the protected object"], self.rotation)[0]
        if not self.plan.impulses:
            return reference
        env = self.environment
        return add_two_body_deviation(reference, env.protected_states(None, t_s), env.protected_states(self.plan, t_s))

    def sgp4_array(self, jd: np.ndarray, fr: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        jd = np.asarray(jd, dtype=float)
        fr = np.asarray(fr, dtype=float)
        t_s = ((jd - JD_MJD2000 - self.start_mjd2000) + fr) * SECONDS_PER_DAY
        states = self.states_eme2000(t_s.ravel())
        m = self.rotation(t_s.ravel())
        r = np.einsum("tji,tj->ti", m, states[:, :3]) / 1000.0  # EME2000 -> TEME: the transpose
        v = np.einsum("tji,tj->ti", m, states[:, 3:]) / 1000.0
        return np.zeros(t_s.size, dtype=np.int32), r.reshape(*jd.shape, 3), v.reshape(*jd.shape, 3)

    def sgp4(self, jd: float, fr: float) -> tuple[int, tuple, tuple]:
        err, r, v = self.sgp4_array(np.array([jd]), np.array([fr]))
        return int(err[0]), tuple(r[0]), tuple(v[0])


@dataclass(frozen=True)
class RescreenApproach(Approach):
    """A close approach of the maneuvered trajectory with a catalog object: the screener's
    :class:`~spacenav.catalog_screening.Approach` and what the re-screen found of it.

    pc : its Pc (the re-screen's uncertainties and hard-body radius).
    pc_without_maneuver : Pc of the same pass without the maneuver (the unmaneuvered approach of this object
        within :data:`spacenav.engine.SAME_PASS_S` of the TCA; 0 when there is none within the screening distance).
    in_situation : the situation holds an object with this NORAD id.
    modelled : the situation reproduces this approach (same miss distance at the TCA in its own
        dynamics).
    counted : modelled and among the situation's conjunctions of the plan: its Pc is in the
        reward (a modelled approach beyond the situation's screening distance is not counted).
    dangerous : pc above the situation's Pc threshold.
    created : dangerous, but not without the maneuver: the plan created it.
    """

    pc: float
    pc_without_maneuver: float
    in_situation: bool
    modelled: bool
    counted: bool
    dangerous: bool
    created: bool

    def to_json_dict(self) -> dict[str, Any]:
        return {"norad": self.norad, "name": self.name, "tca_utc": self.tca_utc, "miss_distance_m": self.miss_m,
                "relative_speed_mps": self.relative_speed_mps, "pc": self.pc,
                "pc_without_maneuver": self.pc_without_maneuver, "in_situation": self.in_situation,
                "modelled": self.modelled, "counted": self.counted, "dangerous": self.dangerous,
                "created_by_maneuver": self.created}


@dataclass
class RescreenReport:
    """The re-screen of one plan against a catalog.

    total_pc : 1 - prod(1 - pc) over the re-screened approaches (catalog dynamics, the
        re-screen's uncertainties), beside the situation's own total.
    """

    catalog: str | None
    protected_norad: int
    n_objects: int
    threshold_m: float
    pc_threshold: float
    approaches: list[RescreenApproach]
    without_maneuver: list[Approach] = field(repr=False)
    maneuvered: list[Approach] = field(repr=False)

    @property
    def uncounted_dangerous(self) -> list[RescreenApproach]:
        """Dangerous approaches whose Pc is not in the plan's reward."""
        return [a for a in self.approaches if a.dangerous and not a.counted]

    @property
    def total_pc(self) -> float:
        return float(1.0 - np.prod([1.0 - a.pc for a in self.approaches]))

    def to_json_dict(self) -> dict[str, Any]:
        return {"catalog": self.catalog, "protected_norad": self.protected_norad, "objects": self.n_objects,
                "threshold_m": self.threshold_m, "pc_threshold": self.pc_threshold, "total_pc": self.total_pc,
                "approaches": [a.to_json_dict() for a in self.approaches],
                "uncounted_dangerous": len(self.uncounted_dangerous)}


def protected_catalog_index(situation: Situation, catalog: Catalog, protected_norad: int | None = None) -> int:
    """The catalog row of the protected object (NORAD id ``protected_norad``, default the situation's
    ``protected.norad``); a ScenarioError when it has no id, is not in the catalog, or the catalog's
    elements of it are more than :data:`MAX_ELEMENT_AGE_DAYS` from the situation's start."""
    norad = protected_norad if protected_norad is not None else situation.protected.norad
    if norad is None:
        raise ScenarioError("the protected object has no NORAD id: re-screening needs its catalog entry "
                            "(give 'norad' in the scenario's protected table)", field="protected.norad",
                            has_value=False)
    index = catalog.index_of(norad)
    age = abs(float(catalog.epoch_mjd2000[index]) - situation.start_mjd2000)
    if age > MAX_ELEMENT_AGE_DAYS:
        raise ScenarioError(f"the catalog's elements of the protected object ({norad}) are {age:.1f} days from the "
                            f"situation start (at most {MAX_ELEMENT_AGE_DAYS:g}): re-screen with a catalog of the "
                            "situation's days", field="catalog", value=catalog.source)
    return index


def _pc(approach: Approach, sigma_rtn_m: Sequence[float], hbr_m: float, method: str) -> float:
    from .collision import pc

    sigma = Uncertainty(sigma_rtn_m=tuple(float(x) for x in sigma_rtn_m))
    c1 = sigma.position_covariance_eci(approach.r_protected_m, approach.v_protected_mps)
    c2 = sigma.position_covariance_eci(approach.r_object_m, approach.v_object_mps)
    return float(pc(approach.r_protected_m, approach.v_protected_mps, c1, approach.r_object_m,
                    approach.v_object_mps, c2, hbr_m, method=method))


def rescreen_plan(environment: Any, plan: ManeuverPlan, catalog: Catalog, *, protected_norad: int | None = None,
                  threshold_m: float = DEFAULT_RESCREEN_DISTANCE_M,
                  sigma_rtn_m: Sequence[float] = DEFAULT_SIGMA_RTN_M, hbr_m: float = DEFAULT_HBR_M,
                  workers: int = 1, without_maneuver: Sequence[Approach] | None = None) -> RescreenReport:
    """Screen the protected object's trajectory with ``plan`` (and without it) against ``catalog``
    over the situation's interval.

    Parameters
    ----------
    environment : the :class:`~spacenav.engine.Environment` of the situation the plan is for.
    plan : the plan to check.
    catalog : every object to screen against (the protected object must be in it).
    protected_norad : the protected object's NORAD id; default the situation's ``protected.norad``.
    threshold_m : screening distance (m).
    sigma_rtn_m, hbr_m : uncertainty of every catalog object and the pair's hard-body radius.
    workers : processes for the screening's coarse stage.
    without_maneuver : the unmaneuvered orbit's approaches when already screened (same catalog, interval
        and distance: :attr:`RescreenReport.without_maneuver` of an earlier re-screen of this situation).

    Raises
    ------
    ScenarioError when the protected object is not in the catalog (or has no NORAD id), or its
    catalog epoch is more than 30 days from the situation.
    """
    situation = environment.situation
    index = protected_catalog_index(situation, catalog, protected_norad)
    days = situation.duration_s / SECONDS_PER_DAY
    start = situation.start_mjd2000
    if without_maneuver is None:
        without_maneuver = screen(catalog, index, start, days, threshold_m=threshold_m, workers=workers).approaches
    without_maneuver = list(without_maneuver)
    maneuvered = without_maneuver
    burn = plan.impulses[0].epoch_mjd2000 if plan.impulses else situation.end_mjd2000
    if situation.end_mjd2000 - burn > 1e-6:  # before the first burn the trajectory is the unmaneuvered one
        after = screen(catalog, index, burn, situation.end_mjd2000 - burn, threshold_m=threshold_m,
                       workers=workers, protected_motion=ManeuveredSatrec(catalog.satrecs[index], environment, plan))
        maneuvered = [a for a in without_maneuver if a.tca_mjd2000 < burn] + after.approaches
    method = situation.model.pc_method
    threshold = situation.danger_pc
    modelled = _modelled(environment, plan, maneuvered)
    norad_of = {o.name: o.norad for o in situation.objects if o.norad is not None}
    counted_tcas: dict[int, list[float]] = {}
    for c in environment.evaluate([plan])[0].conjunctions:
        if c.object in norad_of:
            counted_tcas.setdefault(norad_of[c.object], []).append(c.tca_mjd2000)
    passes_without_maneuver: dict[int, list[tuple[float, float]]] = {}
    for a in without_maneuver:
        passes_without_maneuver.setdefault(a.norad, []).append((a.tca_mjd2000, _pc(a, sigma_rtn_m, hbr_m, method)))
    rows = []
    for a, same in zip(maneuvered, modelled, strict=True):
        p = _pc(a, sigma_rtn_m, hbr_m, method)
        before = max((pc for t, pc in passes_without_maneuver.get(a.norad, ())
                      if abs(t - a.tca_mjd2000) * SECONDS_PER_DAY < SAME_PASS_S), default=0.0)
        counted = same and any(abs(t - a.tca_mjd2000) * SECONDS_PER_DAY < MATCH_S
                               for t in counted_tcas.get(a.norad, ()))
        rows.append(RescreenApproach(**{f.name: getattr(a, f.name) for f in fields(Approach)}, pc=p,
                                     pc_without_maneuver=before, in_situation=a.norad in norad_of.values(),
                                     modelled=same, counted=counted, dangerous=p > threshold,
                                     created=p > threshold and before <= threshold))
    return RescreenReport(catalog.source, int(catalog.norad[index]), len(catalog), float(threshold_m),
                          float(threshold), rows, without_maneuver, maneuvered)


def _modelled(environment: Any, plan: ManeuverPlan, approaches: Sequence[Approach]) -> list[bool]:
    """Per approach: the situation holds the object and, in the situation's own dynamics with
    ``plan``, one of its objects with that NORAD id is at the approach's miss distance (within
    :data:`MATCH_M` or :data:`MATCH_FRACTION` of it) at the approach's TCA."""
    situation = environment.situation
    rows = {n: [k for k, o in enumerate(situation.objects) if o.norad == n] for n in {a.norad for a in approaches}}

    def counts_then(k: int, a: Approach) -> bool:  # inside the object's pass window, if it has one
        w = situation.objects[k].pass_window_mjd2000
        return w is None or w[0] <= a.tca_mjd2000 <= w[1]

    pairs = [(j, k) for j, a in enumerate(approaches) for k in rows[a.norad] if counts_then(k, a)]
    out = [False] * len(approaches)
    if not pairs:
        return out
    t = np.array([(approaches[j].tca_mjd2000 - situation.start_mjd2000) * SECONDS_PER_DAY for j, _ in pairs])
    protected = environment.protected_states(plan, t)
    objects = environment.propagator.object_states_at(np.array([k for _, k in pairs]), t)
    distance = np.linalg.norm(objects[:, :3] - protected[:, :3], axis=1)
    for (j, _), d in zip(pairs, distance, strict=True):
        miss = approaches[j].miss_m
        out[j] = out[j] or bool(abs(d - miss) <= max(MATCH_M, MATCH_FRACTION * miss))
    return out


def add_catalog_objects(environment: Any, catalog: Catalog, approaches: Sequence[RescreenApproach],
                        sigma_rtn_m: Sequence[float] = DEFAULT_SIGMA_RTN_M, hbr_m: float = DEFAULT_HBR_M,
                        protected_norad: int | None = None) -> Situation:
    """The situation with the catalog objects of ``approaches`` added.

    In an "sgp4" situation whose protected object has mean elements, each object it does not
    hold yet is added once, with its catalog elements (every pass of it is then modelled).
    Otherwise each approach gets an object placed, like a CDM's secondary, by its SGP4 state
    relative to the protected object's unmaneuvered SGP4 state at the approach's TCA, turned into
    the situation trajectory's RTN axes (:func:`spacenav.io.cdm.objects_around`); a second pass
    of one object is a second placement ("NAME (NORAD) #2"). Each gets the RTN sigmas
    ``sigma_rtn_m`` (and, when the situation's protected object has no covariance, the protected
    object's share too) and a radius that makes the pair's hard-body radius ``hbr_m``. The
    situation's screening distance grows to 1.5 x the largest added miss distance + 1 km (as
    for CDMs) when it is smaller.
    """
    from .io.cdm import Encounter, objects_around

    situation = environment.situation
    known = {o.norad for o in situation.objects if o.norad is not None}
    names = {situation.protected.name, *(o.name for o in situation.objects)}
    radius = 0.0 if situation.model.hard_body_radius_m is not None else max(hbr_m - situation.protected.radius_m, 0.0)
    sigma = Uncertainty(sigma_rtn_m=tuple(float(x) for x in sigma_rtn_m))

    def unique(name: str) -> str:
        label, k = name, 2
        while label in names:
            label, k = f"{name} #{k}", k + 1
        names.add(label)
        return label

    added: list[SpaceObject] = []
    if situation.model.propagator == "sgp4" and isinstance(situation.protected.state, MeanElements):
        for a in sorted(approaches, key=lambda a: a.tca_mjd2000):
            if a.norad in known:
                continue
            known.add(a.norad)
            elements = MeanElements.from_satrec(catalog.satrecs[a.index], a.norad, a.name)
            added.append(SpaceObject.from_mean_elements(unique(f"{a.name or 'object'} ({a.norad})"), elements,
                                                        radius, sigma))
    elif approaches:
        chosen = sorted(approaches, key=lambda a: a.tca_mjd2000)
        index = protected_catalog_index(situation, catalog, protected_norad)
        t = np.array([(a.tca_mjd2000 - situation.start_mjd2000) * SECONDS_PER_DAY for a in chosen])
        protected_sgp4 = sgp4_eme2000([catalog.satrecs[index]], situation.start_mjd2000, t)[0]
        protected_has_none = situation.protected.uncertainty is not None and not np.any(
            situation.protected.uncertainty.position_covariance())
        encounters = []
        for k, a in enumerate(chosen):
            p = protected_sgp4[k]
            o = sgp4_eme2000([catalog.satrecs[a.index]], situation.start_mjd2000, t[k:k + 1])[0, 0]
            own = sigma.state_covariance_eci(o[:3], o[3:])
            if protected_has_none:  # a CDM situation: each secondary carries the pair's covariance
                own = own + sigma.state_covariance_eci(p[:3], p[3:])
            encounters.append(Encounter(unique(f"{a.name or 'object'} ({a.norad})"), a.tca_mjd2000, p[:3], p[3:],
                                        o[:3], o[3:], own, hbr_m, a.norad))
        added = objects_around(environment.protected_states(None, t), encounters, radius_m=radius,
                               mu=situation.model.mu)
    # the situation must see each added approach: widen its screening distance as for CDMs
    gate = max([situation.model.screening_distance_m, *(1.5 * a.miss_m + 1000.0 for a in approaches)])
    return Situation(situation.protected, (*situation.objects, *added), situation.start_mjd2000,
                     situation.end_mjd2000, situation.requirements,
                     replace(situation.model, screening_distance_m=gate), situation.name)


@dataclass
class RescreenedPlan:
    """The outcome of :func:`optimize_rescreened`.

    environment : the Environment of the final situation (with the added objects).
    result : the agent's result on it.
    reports : the re-screen of each round's plan (the last one is the returned plan's).
    added : names of the catalog objects added to the situation, per round.
    """

    environment: Any
    result: Any
    reports: list[RescreenReport]
    added: list[list[str]]

    @property
    def report(self) -> RescreenReport:
        return self.reports[-1]

    def to_json_dict(self) -> dict[str, Any]:
        return {**self.report.to_json_dict(), "rounds": len(self.reports), "added_objects": self.added}


def optimize_rescreened(environment: Any, catalog: Catalog, optimize: Callable[[Any], Any], *,
                        protected_norad: int | None = None, threshold_m: float = DEFAULT_RESCREEN_DISTANCE_M,
                        sigma_rtn_m: Sequence[float] = DEFAULT_SIGMA_RTN_M, hbr_m: float = DEFAULT_HBR_M,
                        max_rounds: int = 3, workers: int = 1,
                        on_round: Callable[[int, RescreenReport, list[str]], None] | None = None) -> RescreenedPlan:
    """Plan, re-screen the plan against ``catalog``, and plan again with the approaches the
    situation did not model until no dangerous one is left (at most ``max_rounds`` plans).

    Parameters
    ----------
    environment : Environment of the starting situation.
    catalog : the catalog to re-screen against.
    optimize : ``optimize(environment) -> result`` with ``result.plan`` (e.g. a closure over
        :func:`spacenav.agents.optimize` with the agent, seed and options).
    on_round : called after each re-screen with (round, report, names added).
    Other parameters as :func:`rescreen_plan`.
    """
    from .engine import Environment

    if not isinstance(max_rounds, int) or max_rounds < 1:
        raise ScenarioError("must be a positive integer", field="max_rounds", value=max_rounds)
    protected_catalog_index(environment.situation, catalog, protected_norad)  # a wrong catalog fails before any work
    reports: list[RescreenReport] = []
    added: list[list[str]] = []
    env = environment
    while True:
        result = optimize(env)
        report = rescreen_plan(env, result.plan, catalog, protected_norad=protected_norad, threshold_m=threshold_m,
                               sigma_rtn_m=sigma_rtn_m, hbr_m=hbr_m, workers=workers,
                               without_maneuver=reports[0].without_maneuver if reports else None)
        reports.append(report)
        names: list[str] = []
        situation = env.situation
        if report.uncounted_dangerous and len(reports) < max_rounds:
            significant = [a for a in report.approaches if not a.counted and a.pc > ADD_FRACTION * report.pc_threshold]
            situation = add_catalog_objects(env, catalog, [a for a in significant if not a.modelled], sigma_rtn_m,
                                            hbr_m, protected_norad)
            names = [o.name for o in situation.objects if o.name not in {o.name for o in env.situation.objects}]
            beyond = [a.miss_m for a in significant if a.modelled]  # modelled, but beyond the screening distance
            gate = max([situation.model.screening_distance_m, *(1.5 * m + 1000.0 for m in beyond)])
            if gate > situation.model.screening_distance_m:
                situation = situation.with_model(screening_distance_m=gate)
                names.append(f"(screening distance {gate:.0f} m)")
        if on_round is not None:
            on_round(len(reports), report, names)
        if situation is env.situation:
            return RescreenedPlan(env, result, reports, added)
        added.append(names)
        env = Environment(situation, env.reward_function)
