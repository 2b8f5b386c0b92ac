"""spacenav report: the HTML page and its figures, the trade-space numbers against evaluate, the command."""

from __future__ import annotations

import base64
import html
import re
from dataclasses import replace
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
from typer.testing import CliRunner

from spacenav.cli.main import app
from spacenav.engine import SAME_PASS_S, Environment
from spacenav.epochs import mjd2000_to_iso
from spacenav.io.plans import read_plan
from spacenav.io.scenario import read_scenario
from spacenav.model import Impulse, ManeuverPlan
from spacenav.report import FIGURES, collect, trade_space, write_report

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "examples" / "five_debris.toml"
PLAN = ROOT / "examples" / "five_debris_plan.json"
PNG_URI = "data:image/png;base64,"


@pytest.fixture(scope="module")
def env() -> Environment:
    return Environment(read_scenario(SCENARIO))


@pytest.fixture(scope="module")
def plan(env) -> ManeuverPlan:
    return read_plan(PLAN, env)


@pytest.fixture(scope="module")
def report(env, plan, tmp_path_factory) -> Path:
    return write_report(env, plan, tmp_path_factory.mktemp("report"), title="five_debris")


def _check_png(path: Path) -> None:
    image = matplotlib.image.imread(path)
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 300
    rgb = np.round(image[..., :3] * 255).astype(np.uint32)
    colours = np.unique((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2])
    assert colours.size > 50  # drawn, not a blank canvas


def test_writes_html_and_every_figure(report):
    assert report.name == "report.html" and report.is_file()
    for name in FIGURES:
        _check_png(report.parent / f"{name}.png")


def test_html_is_self_contained(report):
    page = report.read_text(encoding="utf-8")
    assert "http://" not in page and "https://" not in page
    for tag in ("<script", "<link", "<iframe", "@import", "url("):
        assert tag not in page
    sources = re.findall(r'src="([^"]*)"', page)
    assert len(sources) == len(FIGURES) and all(s.startswith(PNG_URI) for s in sources)
    embedded = {base64.b64decode(s[len(PNG_URI):]) for s in sources}
    assert embedded == {(report.parent / f"{name}.png").read_bytes() for name in FIGURES}


def test_html_holds_the_plan_and_every_conjunction(report, env, plan):
    page = report.read_text(encoding="utf-8")
    before, after = env.evaluate([ManeuverPlan(), plan])
    (impulse,) = plan.impulses
    for value in (f"{impulse.epoch_mjd2000:.7f}", mjd2000_to_iso(impulse.epoch_mjd2000), f"{impulse.dv_norm:.4f}",
                  *(f"{x:+.4f}" for x in impulse.dv_rtn_mps)):
        assert f">{value}</td>" in page, value
    for outcome, heading in ((before, "Conjunctions without maneuver"), (after, "Conjunctions with the plan")):
        section = page.split(f"<h2>{heading}</h2>")[1].split("<h2>")[0]
        assert section.count("<tr") == len(outcome.conjunctions) + 1  # header row
        for c in outcome.conjunctions:
            assert f"<td>{c.object}</td>" in section
            assert f">{c.pc:.4g}</td>" in section and f">{mjd2000_to_iso(c.tca_mjd2000)}</td>" in section
        assert f">{outcome.total_pc:.4g}</td>" in page and f">{outcome.reward:.4f}</td>" in page


def test_report_is_deterministic(report, env, plan, tmp_path):
    again = write_report(env, plan, tmp_path, title="five_debris")
    for name in ["report.html", *(f"{n}.png" for n in FIGURES)]:
        assert (again.parent / name).read_bytes() == (report.parent / name).read_bytes(), name


def test_encounter_pairs_match_passes_before_and_after(env, plan):
    data = collect(env, plan)
    after_objects = {c.object for c in data.after.conjunctions}
    # the fixed plan moves DEBRIS1 and DEBRIS0 beyond the gate and keeps three passes inside it;
    # the two it moved past the gate are still followed, so every pass has its after-state
    assert len(data.encounters) == len(data.before.conjunctions) == 5
    assert {p.object for p in data.encounters if p.after is not None} == after_objects == {
        "DEBRIS0", "DEBRIS1", "DEBRIS2", "DEBRIS3", "DEBRIS4"}
    assert sorted(c.object for c in data.after.conjunctions if c.miss_distance_m > 2000.0) == ["DEBRIS0", "DEBRIS1"]
    for pair in data.encounters:
        assert pair.before is not None
        if pair.after is not None:
            assert pair.after.conjunction.object == pair.before.conjunction.object
            assert abs(pair.after.conjunction.tca_mjd2000 - pair.before.conjunction.tca_mjd2000) * 86400 < SAME_PASS_S
            # the maneuver moved the miss point away from the hard-body disc
            assert np.hypot(*pair.after.miss_m) > 100 * np.hypot(*pair.before.miss_m)
    assert [p.tca_mjd2000 for p in data.encounters] == sorted(p.tca_mjd2000 for p in data.encounters)


def test_trade_space_agrees_with_evaluate(env):
    burn = ManeuverPlan((Impulse(6600.95, (0.0, 0.05, 0.0)),))  # along-track: a point of the trade space
    trade = trade_space(env, burn)
    nominal, planned = env.evaluate([ManeuverPlan(), burn]).total_pc
    zero = np.nonzero(trade.dv_t_mps == 0.0)[0]
    assert zero.size == 1
    np.testing.assert_allclose(trade.total_pc[:, zero[0]], nominal, rtol=1e-12)
    i = np.nonzero(trade.epoch_mjd2000 == 6600.95)[0]
    j = np.nonzero(trade.dv_t_mps == 0.05)[0]
    assert i.size == 1 and j.size == 1
    np.testing.assert_allclose(trade.total_pc[i[0], j[0]], planned, rtol=1e-12)
    assert trade.total_pc[i[0], j[0]] < 0.1 * nominal  # 5 cm/s two hours early does avoid
    # burns from the window's start up to the first dangerous TCA
    lo, _ = env.situation.maneuver_window
    assert trade.epoch_mjd2000[0] == lo and trade.epoch_mjd2000[-1] < trade.danger_tca_mjd2000[0]
    # the dv range shows the threshold crossing: the largest burns at the earliest epoch avoid
    thr = trade.pc_threshold
    assert trade.total_pc[0, 0] < thr and trade.total_pc[0, -1] < thr and trade.total_pc.max() > thr
    assert trade.dv_t_mps[0] == -trade.dv_t_mps[-1]


def test_report_without_plan_and_with_hostile_names(env, tmp_path):
    # object names come from user files: HTML must escape them, matplotlib must not read "$...$" as math
    name = "DEB$\\foo$ <b>&\"x\""
    sit = env.situation
    hostile = Environment(replace(sit, objects=(replace(sit.objects[0], name=name), *sit.objects[1:])))
    path = write_report(hostile, None, tmp_path, title="<script>")
    page = path.read_text(encoding="utf-8")
    assert html.escape(name) in page and name not in page
    assert "<script>" not in page and "&lt;script&gt;" in page
    assert "Conjunctions with the plan" not in page and "No maneuver" in page
    for name_ in FIGURES:
        _check_png(tmp_path / f"{name_}.png")
    assert collect(hostile, ManeuverPlan()).after is None  # a plan of no impulse is no plan


def test_cli_report(tmp_path):
    runner = CliRunner()
    out = tmp_path / "out"
    result = runner.invoke(app, ["report", str(SCENARIO), "--plan", str(PLAN), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert (out / "report.html").is_file() and all((out / f"{n}.png").is_file() for n in FIGURES)
    both = runner.invoke(app, ["report", str(SCENARIO), "--plan", str(PLAN), "--agent", "gs", "--out", str(out)])
    assert both.exit_code == 2
