"""The min-dv objective against an independent minimum (issue 13, item 6), on the red
conjunctions of the repository's real CDMs (``tests/data/cdm``, Pc above the limit).

For each CDM, limit X and lead (burns allowed from half an orbit, 1.5 orbits or a day before TCA,
until 1 s before it), SpaceNav plans ``cdm FILE --optimize --objective min-dv --pc-max X
--earliest ...`` with the given agent (deviation limits off: the independent minimum has none);
the reference is ``tests/min_dv_reference.minimum_burn`` (two-body + variational equations with
scipy's DOP853, the linear encounter, the Pc = X curve by bisection, the minimum-norm burn to
it, every 10 s of the window), checked by brute force; both plans are re-scored without
linearization (``nonlinear_pc``).

    python benchmarks/bench_min_dv.py [--pc-max 1e-4,1e-5] [--agent auto] [--seed 0]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.min_dv_reference import Encounter, brute_force_check, minimum_burn, nonlinear_pc  # noqa: E402

from spacenav.agents import optimize  # noqa: E402
from spacenav.core.kepler import orbital_period, rv_to_elements  # noqa: E402
from spacenav.engine import Environment  # noqa: E402
from spacenav.io.cdm import assess, read_cdm, situation_from_cdms  # noqa: E402
from spacenav.model import REWARD_COMPONENTS  # noqa: E402

CDM_DIR = ROOT / "tests" / "data" / "cdm"
LEADS = {"0.5 orbit": 0.5, "1.5 orbits": 1.5, "1 day": None}


def red_cdms(pc_max: float) -> list:
    """The CDMs whose (2D-valid) Pc is above ``pc_max``."""
    out = []
    for path in sorted(CDM_DIR.iterdir()):
        if path.suffix not in (".cdm", ".txt"):
            continue
        try:
            a = assess(read_cdm(path), "foster", None)
        except Exception:
            continue
        if a.pc > pc_max and a.valid_2d:
            out.append(a.conjunction)
    return out


def lead_seconds(conj, lead: float | None) -> float:
    if lead is None:
        return 86400.0
    a = rv_to_elements(conj.primary.r_eci_m[None], conj.primary.v_eci_mps[None], 3.986004418e14)[0, 0]
    return lead * float(orbital_period(a, 3.986004418e14))


def spacenav_plan(conj, lead_s: float, pc_max: float, agent: str, seed: int):
    """SpaceNav's min-dv plan: (epoch s from TCA, ECI dv, |dv|, engine Pc, seconds)."""
    situation = situation_from_cdms([conj], lead_days=lead_s / 86400.0 + 1e-3,
                                    earliest_mjd2000=conj.tca_mjd2000 - lead_s / 86400.0)
    no_limits = {k: None for k in REWARD_COMPONENTS if k not in ("pc", "fuel")}
    situation = situation.with_requirements(thresholds={**situation.requirements.thresholds, **no_limits})
    situation = situation.with_objective("min-dv", pc_max)
    env = Environment(situation)
    t0 = time.perf_counter()
    result = optimize(env, agent, seed=seed, maneuvers=1)
    wall = time.perf_counter() - t0
    if not result.plan.impulses:
        return None, np.zeros(3), 0.0, result.outcome.total_pc, wall
    imp = result.plan.impulses[0]
    dv_eci = np.asarray(env.impulses_eci(result.plan)[0])
    return (imp.epoch_mjd2000 - conj.tca_mjd2000) * 86400.0, dv_eci, imp.dv_norm, result.outcome.total_pc, wall


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pc-max", default="1e-4,1e-5")
    parser.add_argument("--agent", default="auto")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    print(f"| CDM | X | lead | reference dv (m/s) | at (orbits before TCA) | brute force | {args.agent} dv (m/s) "
          "| gap | at | its Pc re-scored | s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    gaps = []
    for pc_max in (float(x) for x in args.pc_max.split(",")):
        for conj in red_cdms(pc_max):
            enc = Encounter.from_cdm(conj)
            period = lead_seconds(conj, 1.0)
            for label, lead in LEADS.items():
                lead_s = lead_seconds(conj, lead)
                ref = minimum_burn(enc, pc_max, -lead_s, -1.0)
                brute = brute_force_check(enc, ref, pc_max, rng)
                t_s, dv_eci, dv, pc_engine, wall = spacenav_plan(conj, lead_s, pc_max, args.agent, args.seed)
                pc_check = nonlinear_pc(enc, t_s, dv_eci) if t_s is not None else enc.pc()
                gap = dv / ref.dv_mps - 1.0
                gaps.append(gap)
                at = "-" if t_s is None else f"{-t_s / period:.2f}"
                print(f"| {conj.primary.name} / {conj.secondary.name} | {pc_max:g} | {label} | {ref.dv_mps:.5f} | "
                      f"{-ref.t_s / period:.2f} | {brute:.3f} | {dv:.5f} | {100 * gap:+.1f} % | {at} | "
                      f"{pc_check:.3g} (engine {pc_engine:.3g}) | {wall:.2f} |", flush=True)
    gaps_a = np.array(gaps)
    print(f"\n{np.sum(gaps_a <= 0.05)} of {gaps_a.size} plans within 5 % of the reference; "
          f"worst {100 * gaps_a.max():+.1f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
