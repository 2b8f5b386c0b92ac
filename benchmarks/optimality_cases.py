"""The cases of the optimality benchmark and the file of their best-known optima.

Cases (issue 13): the original project's 20 ``generated_sample_1_day`` scenarios
(``tests/data/original/data/environments/generated_sample_1_day/``) and 100 situations of the
paper's generator with seed 0 (``spacenav.generator.generate_situations(0, 100)``, 10 objects:
the situations of ``spacenav benchmark``'s Table 3), each for M = 1, 2 and 3 impulses.

``benchmarks/data/best_known.json`` keeps, per case and M, the best reward any run has found
(a long independent search, ``benchmarks/best_known.py``, or an agent in
``benchmarks/bench_optimality.py``), its plan (RTN impulses) and where it came from. The plan is
re-evaluated when the file is read, so a stored optimum is a fact of today's engine, not a
number copied from an earlier one. The best for M is never below the best for M - 1 (an
(M - 1)-impulse plan is an M-impulse plan with one zero impulse).
"""

from __future__ import annotations

import fcntl
import json
from pathlib import Path

from spacenav.engine import Environment
from spacenav.generator import generate_situations
from spacenav.io.original import read_env
from spacenav.io.plans import plan_from_json_data, plan_to_json_data
from spacenav.model import ManeuverPlan, Situation

ROOT = Path(__file__).resolve().parents[1]
ORIGINAL = ROOT / "tests" / "data" / "original" / "data" / "environments" / "generated_sample_1_day"
BEST_KNOWN = ROOT / "benchmarks" / "data" / "best_known.json"
GENERATED_SEED = 0
GENERATED_COUNT = 100
MANEUVERS = (1, 2, 3)


#: the repository's real CDMs (tests/data/cdm) whose Pc is above 1e-4, and the leads of the ``cdm`` cases:
#: burns allowed from half an orbit, 1.5 orbits or a day before TCA (as benchmarks/bench_min_dv.py)
CDM_DIR = ROOT / "tests" / "data" / "cdm"
CDM_LEADS = {"0.5orbit": 0.5, "1.5orbits": 1.5, "1day": None}


def cdm_cases() -> list[tuple[str, Situation]]:
    """The ``cdm`` cases (out of the learning agents' training distribution: real conjunctions): each
    red CDM (Foster Pc above 1e-4, the 2D method valid) at each lead of ``CDM_LEADS``, planned for the
    paper's reward (thresholds of Table 2), burns from the lead to one second before TCA."""
    import warnings

    from spacenav.core.kepler import orbital_period, rv_to_elements
    from spacenav.io.cdm import assess, read_cdm, situation_from_cdms
    from spacenav.model import MU_EARTH

    out = []
    for path in sorted(CDM_DIR.iterdir()):
        if path.suffix not in (".cdm", ".txt"):
            continue
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                assessment = assess(read_cdm(path), "foster", None)
        except Exception:  # a CDM without a hard-body radius
            continue
        if not (assessment.pc > 1e-4 and assessment.valid_2d):
            continue
        conj = assessment.conjunction
        a = rv_to_elements(conj.primary.r_eci_m[None], conj.primary.v_eci_mps[None], MU_EARTH)[0, 0]
        period_d = float(orbital_period(a, MU_EARTH)) / 86400.0
        for label, lead in CDM_LEADS.items():
            lead_d = 1.0 if lead is None else lead * period_d
            situation = situation_from_cdms([conj], lead_days=lead_d + 1e-3, earliest_mjd2000=conj.tca_mjd2000 - lead_d)
            out.append((f"cdm/{path.stem}/{label}", situation))
    return out


def cases(which: str = "all", limit: int | None = None) -> list[tuple[str, Situation]]:
    """(case name, situation) pairs: ``original``, ``generated``, ``all`` (both) or ``cdm``
    (:func:`cdm_cases`); ``limit`` per set."""
    out: list[tuple[str, Situation]] = []
    if which == "cdm":
        return cdm_cases()[:limit]
    if which in ("all", "original"):
        files = sorted(ORIGINAL.glob("collision_*.env"), key=lambda p: int(p.stem.split("_")[1]))[:limit]
        out += [(f"original/{p.stem}", read_env(p)) for p in files]
    if which in ("all", "generated"):
        count = GENERATED_COUNT if limit is None else min(limit, GENERATED_COUNT)
        situations = generate_situations(GENERATED_SEED, GENERATED_COUNT)[:count]
        out += [(f"generated-seed{GENERATED_SEED}/{k:03d}", s) for k, s in enumerate(situations)]
    return out


def load_best_known(path: Path = BEST_KNOWN) -> dict:
    """The file's content ({"cases": {name: {M: entry}}, "commands": [...]}), empty if absent."""
    if not path.is_file():
        return {"about": __doc__.strip().splitlines()[0], "commands": [], "cases": {}}
    return json.loads(path.read_text())


def save_best_known(data: dict, path: Path = BEST_KNOWN) -> None:
    """Write ``data`` merged with the file as it is now (another run may have stored optima
    since ``data`` was read): per case and M the better entry wins; commands are united."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        current = load_best_known(path)
        for case, entries in current["cases"].items():
            mine = data["cases"].setdefault(case, {})
            for m, entry in entries.items():
                if m not in mine or entry["reward"] > mine[m]["reward"]:
                    mine[m] = entry
        data["commands"] = current["commands"] + [c for c in data["commands"] if c not in current["commands"]]
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
        tmp.replace(path)


def stored_plan(entry: dict) -> ManeuverPlan:
    return plan_from_json_data(entry["plan"], source="best_known.json")


def offer(data: dict, case: str, maneuvers: int, env: Environment, plan: ManeuverPlan, source: str,
          evaluations: int = 0) -> bool:
    """Keep ``plan`` as the best known for (case, M) if its reward (re-evaluated) beats the
    stored one; True if it did. Feasible plans only."""
    outcome = env.evaluate(plan)[0]
    if outcome.violations or len(plan.impulses) > maneuvers:
        return False
    entries = data["cases"].setdefault(case, {})
    key = str(maneuvers)
    old = entries.get(key)
    if old is not None and old["reward"] >= outcome.reward:
        return False
    entries[key] = {"reward": float(outcome.reward), "total_pc": float(outcome.total_pc),
                    "fuel_mps": float(outcome.fuel_mps), "plan": plan_to_json_data(plan), "source": source,
                    "evaluations": int(evaluations)}
    return True


def best_reward(data: dict, case: str, maneuvers: int) -> float | None:
    """The best-known reward for (case, M): the best stored for any M' <= M."""
    entries = data["cases"].get(case, {})
    values = [e["reward"] for m, e in entries.items() if int(m) <= maneuvers]
    return max(values) if values else None
