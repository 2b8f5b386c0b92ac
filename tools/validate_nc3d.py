"""Run every 3D-Pc test vector and CDM through ``nc3d`` and the 2D-validity check; print the docs tables.

    .venv/bin/python tools/validate_nc3d.py

Table 1: Hall's Nc3D (``spacenav.collision.nc3d``) against NASA CARA's ``Pc3D_Hall``
(unit tests, examples, the Alfano 2009 cases with CARA's time windows) and, for the
real CARA CDMs, the Nc3D column of CARA_PcMethod_Test_Conjunctions.xlsx quoted in
tests/data/cdm/SOURCES.md. The tolerance is the source's (RelTol 1e-3; 5e-3 against
Alfano's Monte Carlo; Example 2 states none, the Omitron 08 test of the same event
uses 1e-3).

Then one fast LEO encounter with a near-retrograde-equatorial orbit (no CARA value; Foster's 2D Pc and a
Monte Carlo are the references).

Table 2: the 2D-Pc usage check (``check_2d_validity``) on every distinct conjunction
of the vectors with 6x6 covariances and on the CDMs, with the 2D Foster Pc and Nc3D
for comparison.
"""

from __future__ import annotations

import statistics
import sys
import time
import warnings
from pathlib import Path

import numba

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.test_pc_3d import (  # noqa: E402
    NEAR_RETROGRADE,
    OMITRON08_CDM,
    OMITRON08_HBR,
    TERRA_CDM,
    THREE_D,
    WORLDVIEW_CDM,
    cdm_args,
    load_vector,
    near_retrograde_args,
    sources_value,
    vectors,
)

from spacenav.collision import pc  # noqa: E402
from spacenav.collision.nc3d import nc3d_single  # noqa: E402
from spacenav.collision.validity import check_2d_validity  # noqa: E402

CDMS = {
    "CDM TERRA vs IRIDIUM 33 DEB (11 km/s)": (TERRA_CDM, None),
    "CDM WORLDVIEW 2 vs FENGYUN 1C DEB (54 m/s)": (WORLDVIEW_CDM, None),
    "CDM Omitron 08 METOP-A vs FENGYUN 1C DEB (67 m/s)": (OMITRON08_CDM, OMITRON08_HBR),
}


def fmt(x: float) -> str:
    return "NaN" if x != x else f"{x:.8g}"


def main() -> None:
    warnings.simplefilter("ignore")
    data = vectors()
    # compile the kernels before timing
    nc3d_single(*load_vector(data["CARA_Example1_Pc3D_Hall"])[0])
    seconds: list[float] = []
    print(f"Nc3D (Hall 2021) vs NASA CARA Pc3D_Hall ({numba.get_num_threads()} threads; time per conjunction "
          f"includes the whole adaptive integration)\n")
    print("| vector | expected | ours | relative error | tolerance | verdict | rate evaluations | sphere rule "
          "| time (s) |")
    print("|---|---:|---:|---:|---:|---|---:|---|---:|")
    rows = []
    for name in THREE_D:
        vec = data[name]
        args, window = load_vector(vec)
        tol = vec["tolerance_used_by_source"].get("value", 1e-3)
        rows.append((name, vec["expected_pc"], args, window, tol))
    for label, (cdm, hbr) in CDMS.items():
        expected = sources_value(cdm, "Nc3D") if cdm != OMITRON08_CDM else data["Omitron08_3DNc_Pc3D_Hall"][
            "expected_pc"]
        rows.append((label, expected, cdm_args(cdm, hbr), None, 1e-3))
    for name, expected, args, window, tol in rows:
        start = time.perf_counter()
        res = nc3d_single(*args, window_s=window)
        elapsed = time.perf_counter() - start
        seconds.append(elapsed)
        err = abs(res.nc - expected) / expected
        verdict = "pass" if err <= tol else "**FAIL**"
        print(f"| {name} | {fmt(expected)} | {fmt(res.nc)} | {err:.2e} | {tol:g} | {verdict} "
              f"| {res.n_evaluations} | {res.sphere_rule} | {elapsed:.3f} |")
    print(f"\nTime per conjunction: median {statistics.median(seconds):.3f} s, "
          f"mean {statistics.mean(seconds):.3f} s, max {max(seconds):.3f} s over {len(seconds)} conjunctions.")
    example1 = nc3d_single(*load_vector(data["CARA_Example1_Pc3D_Hall"])[0]).nc
    print(f"CARA_Example1: ours {fmt(example1)}; the value printed in CARA's Pc3D_Hall_Example1.m is "
          f"{fmt(data['CARA_Example1_Pc3D_Hall']['other_expected']['Pc3D (comment in Pc3D_Hall_Example1.m)'])}.")
    print("\nResiduals above 1e-5: CARA integrates dNc/dt by trapezoid sums on a grid it refines non-uniformly "
          "(error O(h^2)); ours is adaptive Simpson converged to 1e-6. Re-summing our own rates on CARA's "
          "refinement grid (a validation-time check, not shipped) reproduced CARA's Example 1, Example 2, "
          "Omitron 08, Alfano 2 and both CDM values to <= 1.5e-6. Alfano 6: CARA sets the inward speed to "
          "max(0, -u.v) where the conditional velocity variance rounds to <= 0; we keep the continuous limit "
          "max(0, -nu0). AlfanoCDM07's reference is Alfano's 1e8-trial Monte Carlo, not Pc3D_Hall.")

    near = nc3d_single(*near_retrograde_args())
    print(f"\nFast LEO encounter with a near-retrograde-equatorial orbit (i = 179.48 deg, 4.2 km/s; "
          f"tests NEAR_RETROGRADE): Nc3D {fmt(near.nc)} vs Foster {fmt(NEAR_RETROGRADE['foster'])} "
          f"(relative difference {abs(near.nc / NEAR_RETROGRADE['foster'] - 1):.1e}; frame rotated: "
          f"{near.reoriented}); a two-body Monte Carlo gives 1.07e-4 [9.31e-5, 1.22e-4].")

    print("\n2D-Pc usage check (check_2d_validity; thresholds: duration/period > 0.02, offset/period > 0.01, "
          "inaccuracy > 0.02)\n")
    print("| case | flagged? | rel. speed (m/s) | duration / period | offset / period | inaccuracy (estimate) "
          "| Pc2D (Foster) | Nc3D | why |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---|")
    groups: dict[tuple, list[str]] = {}
    for name, vec in data.items():
        if vec["input_type"] in ("eci_state_6x6cov", "cdm_state_rtn6x6cov"):
            groups.setdefault((tuple(vec["r1"]), tuple(vec["r2"]), vec["HBR"]), []).append(name)
    cases = []
    for names in groups.values():
        label = names[0] if len(names) == 1 else f"{names[0]} (+{len(names) - 1} same-state vectors)"
        cases.append((label, load_vector(data[names[0]])[0], False))
    cases += [(label, cdm_args(cdm, hbr), True) for label, (cdm, hbr) in CDMS.items()]
    for name, args, compare in cases:
        check = check_2d_validity(*args, compare_nc3d=compare)
        pc2d = pc(*args, method="foster")
        nc = check.nc3d if compare else nc3d_single(*args).nc
        why = "; ".join(check.reasons) if check.reasons else "-"
        est = "NaN" if check.inaccuracy != check.inaccuracy else f"{check.inaccuracy:.2g}"
        print(f"| {name} | {'**yes**' if not check.valid else 'no'} | {check.relative_speed:.4g} "
              f"| {check.duration_ratio:.2g} | {check.offset_ratio:.2g} | {est} | {pc2d:.4g} | {nc:.4g} | {why} |")
    print("\nCDM rows use compare_nc3d=True (the measured Nc3D/Pc2D ratio replaces the small-HBR estimate); "
          "vector rows use the estimate only. Nc3D in table 2 uses the default (automatic) time window.")


if __name__ == "__main__":
    main()
