"""Print the figures of docs/validation.md from the checks against outside references.

    .venv/bin/python tools/validation_summary.py

Runs the same comparisons as the tests (it imports their helpers) and prints, per
reference, how many cases were compared and the worst agreement seen.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import test_original_reference as orig  # noqa: E402
import test_propagation_dop853 as dop  # noqa: E402
from spacenav.core import kepler  # noqa: E402
from spacenav.engine import Environment  # noqa: E402
from spacenav.io.original import read_action_table, read_env  # noqa: E402


def dop853_rows() -> None:
    print("## Two-body propagation vs scipy DOP853 (rtol 1e-13), one day, every 10 min")
    print("| orbit | max position error (m) | max velocity error (m/s) |")
    print("|---|---:|---:|")
    for name, el in dop.ORBITS.items():
        r, v = kepler.elements_to_rv(np.array(el), dop.MU)
        s0 = np.concatenate([r, v])
        ref = dop._dop853(s0, dop.T_OUT)
        ours = kepler.propagate(s0[None], dop.T_OUT[None], dop.MU)[0]
        pos = np.linalg.norm(ours[:, :3] - ref[:, :3], axis=1).max()
        vel = np.linalg.norm(ours[:, 3:] - ref[:, 3:], axis=1).max()
        print(f"| {name} | {pos:.2e} | {vel:.2e} |")


def original_rows() -> None:
    data = orig.DATA
    with open(data / "reference_outputs.csv") as fh:
        rows = list(csv.DictReader(fh))
    worst = {"pc": 0.0, "reward": 0.0, "conj_pc": 0.0, "dtca_day": 0.0, "miss_below": np.inf}
    n_conj = 0
    for row in rows:
        sit = read_env(data / row["env"])
        env = Environment(sit)
        plan = None
        if row["table"]:
            table = data / "retimed" / Path(row["table"]).name
            plan = env.plan_from_eci([(sit.start_mjd2000 + off, dv) for off, dv in read_action_table(table)])
        out = env.evaluate(plan)[0]
        ref_pc, ref_r = float(row["coll_prob"]), float(row["reward"])
        if ref_pc:
            worst["pc"] = max(worst["pc"], abs(out.total_pc - ref_pc) / ref_pc)
        if ref_r:
            worst["reward"] = max(worst["reward"], abs(out.reward - ref_r) / abs(ref_r))
        for item in filter(None, row["conj"].split(";")):
            name, rest = item.split("@")
            epoch, d, p = rest.split(":")
            epoch, d, p = float(epoch), float(d[2:]), float(p[2:])
            match = min((c for c in out.conjunctions if c.object == name), key=lambda c: abs(c.tca_mjd2000 - epoch))
            n_conj += 1
            worst["dtca_day"] = max(worst["dtca_day"], abs(match.tca_mjd2000 - epoch))
            worst["miss_below"] = min(worst["miss_below"], d - match.miss_distance_m)
            if p:
                worst["conj_pc"] = max(worst["conj_pc"], abs(match.pc - p) / p)
    print("\n## The original project's printed outputs (reference_outputs.csv)")
    print(f"- {len(rows)} rows ({sum(1 for r in rows if r['table'])} with action tables), {n_conj} conjunctions")
    print(f"- worst relative difference: total Pc {worst['pc']:.1e}, total reward {worst['reward']:.1e}, "
          f"per-conjunction Pc {worst['conj_pc']:.1e} (their Pc printed to 6 digits)")
    print(f"- worst TCA difference {worst['dtca_day'] * 86400:.3f} s ({worst['dtca_day']:.1e} day); "
          f"our miss distance is below theirs by at least {worst['miss_below']:.3f} m")


if __name__ == "__main__":
    dop853_rows()
    original_rows()
