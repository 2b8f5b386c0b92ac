"""The Pc validation table of docs/collision-probability.md, from the published vectors.

    python tools/pc_validation_table.py [--mc-trials 200000]

One row per vector group: how many vectors, the method checked, the worst relative
error against the published value (absolute where the expectation is 0 or NaN),
the source's own tolerance, and whether every vector passed it. Run from the
repository root; prints markdown.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.pc_vectors import select, vectors

from spacenav import collision


def _rel(got: float, expected: float) -> float:
    if math.isnan(expected):
        return 0.0 if math.isnan(got) else math.inf
    if expected == 0:
        return abs(got)
    return abs(got - expected) / abs(expected)


def _row(group: str, items: list, method: str, compute, tolerance: str, limit: float) -> str:
    errors = [_rel(compute(v), v.expected) for v in items]
    worst = max(errors)
    ok = "yes" if worst <= limit else "**no**"
    return f"| {group} | {len(items)} | {method} | {worst:.2g} | {tolerance} | {ok} |"


def _pc(method):
    return lambda v: collision.pc(v.r1, v.v1, v.cov1, v.r2, v.v2, v.cov2, v.hbr, method)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.parse_args(argv)
    warnings.simplefilter("ignore")
    two_d = [v for v in vectors() if v.raw["input_type"] != "chen_bai_state_and_NTW_sigmas"
             and not any(k in v.name for k in ("Pc3D", "MonteCarlo", "MC_Kep", "Dilution", "Frisbee", "Pc_max",
                                               "square"))]
    groups = {
        "Alfano 2009 cases 1-12, 2D": [v for v in two_d if v.name.startswith("Alfano2009")],
        "Omitron 01/02, PcCircle/PcElrod/Pc2D_Foster": [v for v in two_d if v.name.startswith("Omitron0")
                                                         and "NPD" not in v.name and "3DNc" not in v.name],
        "PcCircle multi-HBR (0 to inf)": [v for v in two_d if "multiHBR" in v.name],
        "non-positive-definite (remediated / NaN)": [v for v in two_d if "NPD" in v.name or "WithConj" in v.name],
        "CARA examples and sample CDMs, 2D": [v for v in two_d if v.name.startswith("CARA_") or "3DNc" in v.name],
    }
    print("| vector group | count | method | worst rel. error | source tolerance | all within |")
    print("|---|---|---|---|---|---|")
    for group, items in groups.items():
        print(_row(group, items, "foster", _pc("foster"), "RelTol 1e-3 (1e-10 regressions: see note)", 1e-3))
        print(_row(group, items, "elrod", _pc("elrod"), "RelTol 1e-3", 1e-3))
    circle = select("Omitron01_Pc2D_Foster_circle")[0]
    circle_pc = _pc("foster")(circle)
    squares = select("Omitron01_Pc2D_Foster_square")
    print(_row("Omitron 01 square HBR (small-disc limit: x 4/pi, x 1)", squares, "foster x area ratio",
               lambda v: circle_pc * (4 / np.pi if v.name.endswith("square") else 1.0), "RelTol 1e-3", 1e-3))
    (book,) = select("ChenBai")
    i = book.raw["chen_bai_inputs"]
    sigma1 = [i["sigma_1N"], i["sigma_1T"], i["sigma_1W"]]
    sigma2 = [i["sigma_2N"], i["sigma_2T"], i["sigma_2W"]]
    print(_row("Chen-Bai book p. 177", [book], "pc_chen_bai_ntw",
               lambda v: collision.pc_chen_bai_ntw(v.r1, v.v1, v.r2, v.v2, sigma1, sigma2, i["cs_r1"] + i["cs_r2"]),
               "abs 5e-8 (= rel 1e-3)", 1e-4))

    def alfriend(v):
        miss, cov = collision.project_to_encounter_plane(v.r2 - v.r1, v.v2 - v.v1, v.cov1 + v.cov2)
        return collision.pc_max_alfriend(miss, cov, v.hbr)

    print(_row("Armellin/ESA, Alfriend 1999 max Pc", select("Pc_max"), "pc_max_alfriend", alfriend,
               "mean rel 2.5e-10 (Orekit)", 1e-8))
    print(_row("CARA DilutionMaxPc (Omitron 01-05)", select("Dilution"), "dilution_max_pc",
               lambda v: collision.dilution_max_pc(v.r1, v.v1, v.cov1, v.r2, v.v2, v.cov2, v.hbr).pc_max,
               "RelTol 5e-3", 5e-3))
    print(_row("CARA FrisbeeMaxPc (secondary unknown)", select("Frisbee"), "frisbee_max_pc",
               lambda v: collision.frisbee_max_pc(v.r1, v.v1, v.cov1, v.r2, v.v2, np.zeros((6, 6)), v.hbr),
               "AbsTol 5e-7 (rel ~1e-2)", 1.2e-2))
    for extra in ("validate_monte_carlo", "validate_nc3d"):
        path = Path(__file__).with_name(f"{extra}.py")
        if path.exists():
            print(f"\n(see `python tools/{extra}.py` for the {extra.split('_', 1)[1].replace('_', ' ')} vectors)")


if __name__ == "__main__":
    main()
