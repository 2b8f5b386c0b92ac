"""Whether a plan mitigates its situation, and if not, which conjunctions stay dangerous and why.

A plan **mitigates** the situation when its total Pc is at or below the situation's Pc threshold
(:attr:`spacenav.model.Situation.danger_pc`; the total, 1 - prod(1 - p), is at least every
conjunction's Pc, so each is within the threshold too). Otherwise the verdict lists the
conjunctions whose Pc stays above the threshold and the reasons that can be told from the
requirements: a conjunction whose TCA comes before the maneuver window opens, an impulse at the dv
cap, the whole fuel budget spent, no plan found at all. Every command that plans prints
:meth:`Verdict.line` and exits with :data:`EXIT_NOT_MITIGATED` when the plan does not mitigate;
``batch`` and the web app record the status ``unmitigated``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .engine.outcome import Conjunction, Outcome
from .epochs import mjd2000_to_iso
from .model import ManeuverPlan, Situation

#: exit status of a command whose plan leaves the situation dangerous (0: mitigated, 2: bad input)
EXIT_NOT_MITIGATED = 3
#: a limit is "reached" within this relative tolerance (the agents stop on a limit's boundary)
_AT_LIMIT = 1e-3
#: conjunctions named in the verdict line at most
_NAMED = 3


@dataclass(frozen=True)
class Verdict:
    """The verdict on one plan: ``mitigated``, the Pc threshold and total Pc, the conjunctions above
    the threshold (most probable first) and the reasons known (empty when mitigated)."""

    mitigated: bool
    threshold_pc: float
    total_pc: float
    above: tuple[Conjunction, ...] = ()
    reasons: tuple[str, ...] = ()

    @property
    def status(self) -> str:
        """``"mitigated"`` or ``"unmitigated"``."""
        return "mitigated" if self.mitigated else "unmitigated"

    def line(self) -> str:
        """One line for a person: the verdict, the conjunctions that stay dangerous, why."""
        if self.mitigated:
            return f"verdict: mitigated: total Pc {self.total_pc:.3g} <= threshold {self.threshold_pc:.3g}"
        text = f"verdict: NOT mitigated: total Pc {self.total_pc:.3g} > threshold {self.threshold_pc:.3g}"
        if self.above:
            named = ", ".join(f"{c.object} (TCA {mjd2000_to_iso(c.tca_mjd2000, 0)}, Pc {c.pc:.3g})"
                              for c in self.above[:_NAMED])
            more = f" and {len(self.above) - _NAMED} more" if len(self.above) > _NAMED else ""
            count = len(self.above)
            text += f"; {count} conjunction{'s' if count > 1 else ''} above it: {named}{more}"
        else:
            text += "; no single conjunction is above it, their sum is"
        if self.reasons:
            text += "; why: " + "; ".join(self.reasons)
        return text

    def to_json_dict(self) -> dict[str, Any]:
        return {"status": self.status, "mitigated": self.mitigated, "threshold_pc": self.threshold_pc,
                "total_pc": self.total_pc, "above_threshold": [c.to_json_dict() for c in self.above],
                "reasons": list(self.reasons), "line": self.line()}


def verdict(situation: Situation, outcome: Outcome, plan: ManeuverPlan | None = None) -> Verdict:
    """The verdict on ``plan`` (None or no impulses: no maneuver) whose simulation is ``outcome``."""
    threshold = situation.danger_pc
    if outcome.total_pc <= threshold:
        return Verdict(True, threshold, float(outcome.total_pc))
    above = tuple(sorted((c for c in outcome.conjunctions if c.pc > threshold), key=lambda c: -c.pc))
    return Verdict(False, threshold, float(outcome.total_pc), above, _reasons(situation, outcome, plan, above))


def _reasons(situation: Situation, outcome: Outcome, plan: ManeuverPlan | None,
             above: tuple[Conjunction, ...]) -> tuple[str, ...]:
    req = situation.requirements
    opens, closes = situation.maneuver_window
    impulses = plan.impulses if plan is not None else ()
    out = []
    early = [c for c in above if c.tca_mjd2000 <= opens]
    if early:
        out.append(f"{', '.join(c.object for c in early)}: TCA before the maneuver window opens "
                   f"({mjd2000_to_iso(opens, 0)}, requirements.maneuver_window_mjd2000)")
    cap = req.max_dv_per_impulse_mps
    if cap is not None and any(sum(x * x for x in i.dv_rtn_mps) ** 0.5 >= cap * (1 - _AT_LIMIT) for i in impulses):
        out.append(f"an impulse is at the dv cap per impulse, {cap:g} m/s (requirements.max_dv_per_impulse_mps)")
    budget = req.fuel_budget_mps
    if budget is not None and impulses and outcome.fuel_mps >= budget * (1 - _AT_LIMIT):
        out.append(f"the plan spends the whole fuel budget, {budget:g} m/s (requirements.fuel_budget_mps)")
    if not impulses:
        limits = []
        if cap is not None:
            limits.append(f"dv cap {cap:g} m/s per impulse")
        if budget is not None:
            limits.append(f"fuel budget {budget:g} m/s")
        limits.append(f"maneuver window {mjd2000_to_iso(opens, 0)} to {mjd2000_to_iso(closes, 0)}")
        out.append("no plan found that lowers the Pc under the requirements (" + ", ".join(limits) + ")")
    return tuple(out)


__all__ = ["EXIT_NOT_MITIGATED", "Verdict", "verdict"]
