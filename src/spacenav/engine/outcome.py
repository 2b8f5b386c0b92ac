"""Outcomes of simulating plans: conjunctions, totals, deviations and rewards."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..constants import ELEMENT_NAMES, NONSINGULAR_NAMES, SECONDS_PER_DAY
from ..epochs import mjd2000_to_iso
from ..model import ManeuverPlan
from ..strict_json import finite_or_none

#: How a close approach was found (``Conjunction.kind``).
APPROACH_KINDS = ("tca", "start", "end", "impulse")


#: The hard restrictions a plan may break (``Violation.code``): a burn outside the maneuver window,
#: an impulse above the dv cap, the fuel budget exceeded, a burn onto an escape orbit (e >= 1; the
#: plan is then not simulated and its values are NaN).
VIOLATION_CODES = ("window", "max_dv", "budget", "escape")


@dataclass(frozen=True)
class Violation:
    """A hard restriction a plan breaks: ``code`` (one of :data:`VIOLATION_CODES`) for programs,
    ``message`` (a sentence with the limit) for people."""

    code: str
    message: str

    def __str__(self) -> str:
        return self.message

    def to_json_dict(self) -> dict[str, str]:
        """``{"code": ..., "message": ...}``."""
        return {"code": self.code, "message": self.message}


#: Two close approaches of one object with TCAs closer than this (s) are the same pass, e.g. before
#: and after a maneuver: an avoidance burn moves a TCA by seconds to a minute, while two passes of
#: one object are a large fraction of an orbit (tens of minutes) apart.
SAME_PASS_S = 600.0


@dataclass(frozen=True)
class Conjunction:
    """One close approach of the protected object with another object.

    kind : "tca" for a true local minimum of distance; "start" / "end" when the
        minimum inside the interval is at its boundary (distance increasing at the
        start or still decreasing at the end); "impulse" for a kink minimum at a
        burn epoch.
    """

    object: str
    tca_mjd2000: float
    miss_distance_m: float
    relative_speed_mps: float
    pc: float
    kind: str = "tca"

    def to_json_dict(self, danger_pc: float | None = None) -> dict[str, Any]:
        """JSON-ready form; with the situation's Pc threshold ``danger_pc``, also whether the
        conjunction is dangerous (Pc above it) and the threshold itself."""
        out = {
            "object": self.object,
            "tca_mjd2000": self.tca_mjd2000,
            "tca_utc": mjd2000_to_iso(self.tca_mjd2000),
            "miss_distance_m": self.miss_distance_m,
            "relative_speed_mps": self.relative_speed_mps,
            "pc": self.pc,
            "kind": self.kind,
        }
        if danger_pc is not None:
            out |= {"dangerous": bool(self.pc > danger_pc), "pc_threshold": danger_pc}
        return out


@dataclass(frozen=True)
class Outcome:
    """The result of one plan (see :class:`OutcomeBatch` for the batch form)."""

    conjunctions: tuple[Conjunction, ...]
    total_pc: float
    fuel_mps: float
    deviations: dict[str, float]
    reward: float
    reward_components: dict[str, float]
    violations: tuple[Violation, ...] = ()
    plan: ManeuverPlan | None = field(default=None, compare=False)
    #: the situation's Pc threshold: a conjunction above it is dangerous
    danger_pc: float | None = None

    def to_json_dict(self) -> dict[str, Any]:
        """JSON-ready form; a NaN value (e.g. after an escape burn) becomes null. Each conjunction
        carries its UTC TCA and, when the threshold is known, its danger flag and the threshold."""
        return finite_or_none({
            "conjunctions": [c.to_json_dict(self.danger_pc) for c in self.conjunctions],
            "total_pc": self.total_pc,
            "fuel_mps": self.fuel_mps,
            "deviations": dict(self.deviations),
            "reward": self.reward,
            "reward_components": dict(self.reward_components),
            "violations": [v.to_json_dict() for v in self.violations],
        })

    def breaks(self, code: str) -> bool:
        """Whether the plan breaks the restriction ``code`` (:data:`VIOLATION_CODES`)."""
        return any(v.code == code for v in self.violations)


@dataclass
class OutcomeBatch:
    """Outcomes of P plans as arrays (leading plan axis) plus a flat approach table.

    Approach arrays have one row per close approach; ``approach_plan`` gives the
    plan index, rows are sorted by plan then TCA.
    """

    object_names: tuple[str, ...]
    start_mjd2000: float
    total_pc: np.ndarray  #: (P,)
    fuel_mps: np.ndarray  #: (P,)
    deviations: np.ndarray  #: (P, 6) a (m), e, i, raan, argp, M (rad); maneuvered minus nominal
    reward: np.ndarray  #: (P,)
    reward_components: dict[str, np.ndarray]  #: name -> (P,) scores
    violations: list[tuple[Violation, ...]]  #: per plan, the hard restrictions it breaks
    approach_plan: np.ndarray  #: (C,) int
    approach_object: np.ndarray  #: (C,) int, index into object_names
    approach_tca_s: np.ndarray  #: (C,) s from start
    approach_miss_m: np.ndarray  #: (C,)
    approach_speed_mps: np.ndarray  #: (C,)
    approach_pc: np.ndarray  #: (C,)
    approach_kind: np.ndarray  #: (C,) int, index into APPROACH_KINDS
    approach_states: np.ndarray | None = None  #: (C, 2, 6) protected and object state at TCA, ECI (m, m/s)
    #: (C, 2, 6, 6) both objects' ECI covariances at TCA when they vary (a covariance given at an epoch,
    #: an execution error); None: each object's fixed one (``Uncertainty``)
    approach_covariances: np.ndarray | None = None
    plans: list[ManeuverPlan] | None = None
    #: (P, 2) change of the eccentricity vector and of the mean argument of latitude (rad)
    #: (spacenav.core.kepler.nonsingular_deviations)
    nonsingular_deviations: np.ndarray | None = None
    #: the situation's Pc threshold (Situation.danger_pc)
    danger_pc: float | None = None

    def __len__(self) -> int:
        return int(self.total_pc.shape[0])

    @classmethod
    def concatenate(cls, parts: list[OutcomeBatch], plans: list[ManeuverPlan] | None = None) -> OutcomeBatch:
        """One batch from consecutive batches of the same situation (plan order kept)."""
        offsets = np.cumsum([0] + [len(p) for p in parts[:-1]])
        first = parts[0]
        return cls(
            object_names=first.object_names,
            start_mjd2000=first.start_mjd2000,
            total_pc=np.concatenate([p.total_pc for p in parts]),
            fuel_mps=np.concatenate([p.fuel_mps for p in parts]),
            deviations=np.concatenate([p.deviations for p in parts]),
            reward=np.concatenate([p.reward for p in parts]),
            reward_components={k: np.concatenate([p.reward_components[k] for p in parts])
                               for k in first.reward_components},
            violations=[v for p in parts for v in p.violations],
            approach_plan=np.concatenate([p.approach_plan + off for p, off in zip(parts, offsets, strict=True)]),
            approach_object=np.concatenate([p.approach_object for p in parts]),
            approach_tca_s=np.concatenate([p.approach_tca_s for p in parts]),
            approach_miss_m=np.concatenate([p.approach_miss_m for p in parts]),
            approach_speed_mps=np.concatenate([p.approach_speed_mps for p in parts]),
            approach_pc=np.concatenate([p.approach_pc for p in parts]),
            approach_kind=np.concatenate([p.approach_kind for p in parts]),
            approach_states=None if any(p.approach_states is None for p in parts)
            else np.concatenate([p.approach_states for p in parts]),
            approach_covariances=None if any(p.approach_covariances is None for p in parts)
            else np.concatenate([p.approach_covariances for p in parts]),
            plans=plans,
            nonsingular_deviations=None if any(p.nonsingular_deviations is None for p in parts)
            else np.concatenate([p.nonsingular_deviations for p in parts]),
            danger_pc=first.danger_pc,
        )

    def __getitem__(self, i: int) -> Outcome:
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        i %= len(self)
        rows = np.nonzero(self.approach_plan == i)[0]
        conj = tuple(
            Conjunction(
                object=self.object_names[self.approach_object[r]],
                tca_mjd2000=float(self.start_mjd2000 + self.approach_tca_s[r] / SECONDS_PER_DAY),
                miss_distance_m=float(self.approach_miss_m[r]),
                relative_speed_mps=float(self.approach_speed_mps[r]),
                pc=float(self.approach_pc[r]),
                kind=APPROACH_KINDS[self.approach_kind[r]],
            )
            for r in rows
        )
        return Outcome(
            conjunctions=conj,
            total_pc=float(self.total_pc[i]),
            fuel_mps=float(self.fuel_mps[i]),
            deviations={n: float(self.deviations[i, k]) for k, n in enumerate(ELEMENT_NAMES)}
            | ({} if self.nonsingular_deviations is None else
               {n: float(self.nonsingular_deviations[i, k]) for k, n in enumerate(NONSINGULAR_NAMES)}),
            reward=float(self.reward[i]),
            reward_components={n: float(v[i]) for n, v in self.reward_components.items()},
            violations=self.violations[i],
            plan=None if self.plans is None else self.plans[i],
            danger_pc=self.danger_pc,
        )

    def __iter__(self):
        return (self[i] for i in range(len(self)))
