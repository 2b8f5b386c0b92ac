"""Our engine against what the original project printed (tests/data/original/, see PROVENANCE.md).

For every row of ``reference_outputs.csv`` the scenario is read with
:func:`spacenav.io.original.read_env` (the original's model: Chen-Bai Pc, 2 km gate,
its thresholds); rows with an action table use the *retimed* table of the same
name (burns at the epochs the original actually burned at, docs/design.md, Burn timing).

The original sampled the distance every 1e-6 day (0.0864 s) and had no TCA
solver, so its miss distances are upper bounds of the true minimum and its
epochs are those of the nearest sample. We require:

- every pass it lists is found (same object, TCA within 1e-4 day; and, as its
  nearest sample is at most half a step from the true TCA, within 0.05 s);
- our miss distance <= its + 0.01 m, and its value is what sampling our pass
  half a step off our TCA could give at most (sqrt(miss^2 + (v step/2)^2));
- per-pass Pc, total Pc, total reward and the Pc/fuel reward components within
  1 % (absolute only where the reference is exactly 0);
- fuel and the a, e, i, raan, argp deviations equal to its printed precision.
  The mean-anomaly deviation is not compared: it is known to differ from the
  original's, and having no threshold it does not enter the reward.

Passes we find that it did not list are allowed (a pass shorter than its step
could go unseen) but are printed and recorded as the ``extra_passes`` property.
"""

from __future__ import annotations

import csv
import hashlib
import math
import re
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest

from spacenav.constants import ELEMENT_NAMES
from spacenav.engine import Environment
from spacenav.io.original import read_action_table, read_env

DATA = Path(__file__).resolve().parent / "data" / "original"
SAMPLE_STEP_DAYS = 1e-6  # the original's distance sampling step
TCA_MATCH_DAYS = 1e-4
REL = 0.01

with (DATA / "reference_outputs.csv").open(newline="") as fh:
    ROWS = list(csv.DictReader(fh))

DEV_NAMES = ELEMENT_NAMES[:5]  # a, e, i, raan, argp; mean anomaly not compared


def _decimals(text: str) -> int:
    return max(0, -Decimal(text).as_tuple().exponent)


#: Printed precision of each deviation column: the most decimals it shows in any row
#: (a: 3, the angles and e: 6), so "0" in a column printed to 1e-6 means |dev| < 5e-7.
DEV_DECIMALS = {
    name: max(_decimals(row["dev"].split(";")[k]) for row in ROWS)
    for k, name in enumerate(ELEMENT_NAMES)
}


def _parse_conj(text: str) -> list[tuple[str, float, float, float]]:
    out = []
    for item in filter(None, text.split(";")):
        m = re.fullmatch(r"(.+)@([-+0-9.eE]+):d=([-+0-9.eE]+):p=([-+0-9.eE]+)", item)
        assert m, f"cannot parse conjunction {item!r}"
        out.append((m[1], float(m[2]), float(m[3]), float(m[4])))
    return out


def _row_id(row: dict) -> str:
    return row["env"] + (f"+{Path(row['table']).name}" if row["table"] else "")


def _close(ours: float, ref: float, what: str, rel: float = REL, abs_if_zero: float = 1e-12) -> None:
    if ref == 0.0:
        assert abs(ours) <= abs_if_zero, f"{what}: ours {ours!r}, reference exactly 0"
    else:
        assert abs(ours - ref) <= rel * abs(ref), f"{what}: ours {ours!r}, reference {ref!r}"


def _evaluate(row: dict):
    sit = read_env(DATA / row["env"])
    env = Environment(sit)
    plan = None
    if row["table"]:
        table = read_action_table(DATA / "retimed" / Path(row["table"]).name)
        assert table, "the retimed table has no burns"
        plan = env.plan_from_eci([(sit.start_mjd2000 + off, dv) for off, dv in table])
    return sit, env.evaluate(plan)[0]


def test_reference_data_is_complete():
    assert len(ROWS) == 34
    assert sum(bool(r["table"]) for r in ROWS) == 3
    for row in ROWS:
        assert (DATA / row["env"]).is_file(), row["env"]
        if row["table"]:
            assert (DATA / "retimed" / Path(row["table"]).name).is_file(), row["table"]
        assert int(row["n_conj"]) == len(_parse_conj(row["conj"])), _row_id(row)
    assert DEV_DECIMALS["a"] == 3 and all(DEV_DECIMALS[n] == 6 for n in DEV_NAMES[1:])


def test_copies_match_provenance_checksums():
    text = (DATA / "PROVENANCE.md").read_text()
    sums = re.findall(r"^([0-9a-f]{64})  (\S+)$", text, flags=re.MULTILINE)
    listed = {path for _, path in sums}
    present = {str(p.relative_to(DATA)) for p in DATA.rglob("*") if p.is_file() and p.name != "PROVENANCE.md"}
    assert listed == present
    for digest, path in sums:
        assert hashlib.sha256((DATA / path).read_bytes()).hexdigest() == digest, path


@pytest.mark.parametrize("row", ROWS, ids=[_row_id(r) for r in ROWS])
def test_against_original_outputs(row, record_property):
    sit, outcome = _evaluate(row)
    ours = list(outcome.conjunctions)
    matched: set[int] = set()
    for name, epoch, miss, pc in _parse_conj(row["conj"]):
        cands = [k for k, c in enumerate(ours)
                 if c.object == name and abs(c.tca_mjd2000 - epoch) <= TCA_MATCH_DAYS and k not in matched]
        assert cands, f"their pass {name}@{epoch} (d={miss} m) not found; ours: {ours}"
        k = min(cands, key=lambda j: abs(ours[j].tca_mjd2000 - epoch))
        matched.add(k)
        c = ours[k]
        label = f"{name}@{epoch}"
        # Its epoch is the sample nearest the true TCA (half a step away at most), printed to 1e-7 day.
        dt_s = (c.tca_mjd2000 - epoch) * 86400
        assert abs(dt_s) <= (0.5 * SAMPLE_STEP_DAYS + 0.5e-7) * 86400 + 1e-3, f"{label}: our TCA {dt_s:+.4f} s off"
        assert c.miss_distance_m <= miss + 0.01, f"{label}: our miss {c.miss_distance_m} m > theirs {miss} m"
        half_step_s = 0.5 * SAMPLE_STEP_DAYS * 86400
        bound = math.hypot(c.miss_distance_m, c.relative_speed_mps * half_step_s)
        assert miss <= bound * (1 + 1e-6) + 0.001, f"{label}: their sampled miss {miss} m above {bound} m"
        _close(c.pc, pc, f"{label} Pc")
    extra = [c for k, c in enumerate(ours) if k not in matched]
    if extra:
        text = "; ".join(f"{c.object}@{c.tca_mjd2000:.7f}:d={c.miss_distance_m:.3f}:p={c.pc:.6g}" for c in extra)
        print(f"{_row_id(row)}: passes the original did not list: {text}")
        record_property("extra_passes", text)
    nominal = Environment(sit).evaluate(None)[0].conjunctions
    for c in extra:  # within the gate, or an unmaneuvered pass the plan moved past it (still followed)
        followed = any(n.object == c.object and abs(n.tca_mjd2000 - c.tca_mjd2000) * 86400 < 600 for n in nominal)
        assert c.miss_distance_m <= sit.model.screening_distance_m or (followed and c.pc < 1e-9), c

    _close(outcome.total_pc, float(row["coll_prob"]), "total Pc")
    _close(outcome.reward, float(row["reward"]), "total reward", abs_if_zero=1e-9)
    _close(outcome.reward_components["pc"], float(row["r_coll_prob"]), "Pc reward", abs_if_zero=1e-9)
    _close(outcome.reward_components["fuel"], float(row["r_fuel"]), "fuel reward", abs_if_zero=1e-9)
    assert outcome.fuel_mps == pytest.approx(float(row["fuel"]), rel=1e-6, abs=1e-12)

    if row["table"]:
        ref_dev = row["dev"].split(";")
        for k, name in enumerate(ELEMENT_NAMES):
            if name not in DEV_NAMES:
                continue
            # Half a unit of the last printed digit (the original's value was rounded), with 2 %
            # slack: in-track argp is -0.00065050008 here, printed -0.000651, i.e. on the tie.
            tol = 0.5 * 10.0 ** -DEV_DECIMALS[name] * 1.02
            ours_dev = outcome.deviations[name]
            assert abs(ours_dev - float(ref_dev[k])) <= tol, (
                f"deviation {name}: ours {ours_dev!r}, printed {ref_dev[k]}")
        # Trajectory reward components: printed to 4 decimals; 1 % where not ~0.
        ref_r = [float(x) for x in row["r_traj_dev"].split(";")]
        for k, name in enumerate(DEV_NAMES):
            assert abs(outcome.reward_components[name] - ref_r[k]) <= max(REL * abs(ref_r[k]), 0.5e-4), name
    else:
        # No maneuver: the orbit is the nominal one.
        assert all(abs(outcome.deviations[n]) < 1e-9 for n in DEV_NAMES)


@pytest.mark.parametrize("name", sorted({Path(r["table"]).name for r in ROWS if r["table"]}))
def test_retimed_tables_only_move_burns_earlier(name):
    """The retimed tables keep the original's dv and only move each burn 0-26 min earlier."""
    original = read_action_table(DATA / "vr" / "examples" / "training" / name)
    retimed = read_action_table(DATA / "retimed" / name)
    assert len(original) == len(retimed) >= 1
    for (off_o, dv_o), (off_r, dv_r) in zip(original, retimed, strict=True):
        np.testing.assert_allclose(dv_r, dv_o, rtol=1e-8)
        early_min = (off_o - off_r) * 1440.0
        assert 0.0 <= early_min <= 26.0, early_min


def test_plan_from_eci_reproduces_the_table_dv():
    """The imported plan (dv stored in RTN) flies the table's ECI dv at the table's epochs."""
    row = next(r for r in ROWS if r["table"])
    sit = read_env(DATA / row["env"])
    env = Environment(sit)
    table = read_action_table(DATA / "retimed" / Path(row["table"]).name)
    plan = env.plan_from_eci([(sit.start_mjd2000 + off, dv) for off, dv in table])
    assert [imp.epoch_mjd2000 for imp in plan.impulses] == pytest.approx(
        [sit.start_mjd2000 + off for off, _ in table], abs=1e-12)
    for got, (_, want) in zip(env.impulses_eci(plan), table, strict=True):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
