"""spacenav report: the HTML page and its figures, the trade-space numbers against evaluate, the command."""

from __future__ import annotations

import base64
import hashlib
import html
import re
from dataclasses import replace
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.patches import Ellipse
from typer.testing import CliRunner

from spacenav.cli.main import app
from spacenav.engine import SAME_PASS_S, Environment
from spacenav.epochs import mjd2000_to_iso
from spacenav.errors import SpaceNavError
from spacenav.io.cdm import read_cdm, situation_from_cdms
from spacenav.io.plans import read_plan
from spacenav.io.scenario import read_scenario
from spacenav.model import Impulse, ManeuverPlan
from spacenav.report import FIGURES, collect, gather_provenance, trade_space, write_report
from spacenav.report.figures import encounter_plane_figure

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "examples" / "five_debris.toml"
PLAN = ROOT / "examples" / "five_debris_plan.json"
CDM_DIR = ROOT / "tests" / "data" / "cdm"
TERRA_CDM = CDM_DIR / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"
CREATED = "2030-01-02T03:04:05Z"
PNG_URI = "data:image/png;base64,"


@pytest.fixture(scope="module")
def env() -> Environment:
    return Environment(read_scenario(SCENARIO))


@pytest.fixture(scope="module")
def plan(env) -> ManeuverPlan:
    return read_plan(PLAN, env)


@pytest.fixture(scope="module")
def report(env, plan, tmp_path_factory) -> Path:
    provenance = gather_provenance([SCENARIO], env, plan_file=PLAN, created_utc=CREATED)
    return write_report(env, plan, tmp_path_factory.mktemp("report"), title="five_debris", provenance=provenance)


@pytest.fixture(scope="module")
def terra_env() -> Environment:
    """The TERRA vs IRIDIUM 33 DEB CDM as ``spacenav cdm`` builds its situation (one pass, HBR 15 m)."""
    return Environment(situation_from_cdms([read_cdm(TERRA_CDM)]))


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


def test_report_is_deterministic_but_for_its_creation_time(report, env, plan, tmp_path):
    provenance = gather_provenance([SCENARIO], env, plan_file=PLAN, created_utc="2031-05-06T07:08:09Z")
    again = write_report(env, plan, tmp_path, title="five_debris", provenance=provenance)
    for name in FIGURES:
        assert (again.parent / f"{name}.png").read_bytes() == (report.parent / f"{name}.png").read_bytes(), name
    first, second = report.read_text(encoding="utf-8"), again.read_text(encoding="utf-8")
    assert first != second and first.replace(CREATED, "2031-05-06T07:08:09Z") == second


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


def _drawn_encounter_planes(data):
    fig = encounter_plane_figure(data)
    FigureCanvasAgg(fig).draw()
    return fig


def _axes(fig, label: str) -> list:
    return [ax for ax in fig.get_axes() if ax.get_label() == label]


@pytest.mark.parametrize("case", ["terra", "five_debris"])
def test_encounter_figure_keeps_legend_and_zooms_inside_and_off_the_ellipses(case, terra_env, env, plan):
    data = collect(terra_env, None) if case == "terra" else collect(env, plan)
    fig = _drawn_encounter_planes(data)
    page = fig.bbox
    (legend,) = fig.legends
    box = legend.get_window_extent()
    assert page.x0 <= box.x0 and box.x1 <= page.x1 and page.y0 <= box.y0 and box.y1 <= page.y1, (box, page)
    planes, zooms = _axes(fig, "encounter plane"), _axes(fig, "hard-body zoom")
    assert len(planes) == len(data.encounters) and len(zooms) == len(data.encounters)  # every disc here is tiny
    for ax in planes + zooms:  # tick labels and titles too
        tight = ax.get_tightbbox()
        assert page.x0 <= tight.x0 and tight.x1 <= page.x1 and page.y0 <= tight.y0 and tight.y1 <= page.y1
    ellipses = [p.get_window_extent() for ax in planes for p in ax.patches if isinstance(p, Ellipse)]
    assert ellipses
    for zoom in zooms:
        assert not any(zoom.get_window_extent().overlaps(e) for e in ellipses)


def test_encounter_zoom_shows_the_disc_and_the_miss_point(terra_env):
    data = collect(terra_env, None)
    (pair,) = data.encounters
    miss_x, miss_y = pair.before.miss_m  # (-5, -107) m: 7 hard-body radii (15 m) from the origin
    (zoom,) = _axes(_drawn_encounter_planes(data), "hard-body zoom")
    (x0, x1), (y0, y1) = zoom.get_xlim(), zoom.get_ylim()
    assert x0 < miss_x < x1 and y0 < miss_y < y1
    assert x1 - x0 <= 25.0 * pair.before.hbr_m  # still a zoom: the disc is at least 1/25 of its width


def _section(page: str, heading: str) -> str:
    return page.split(f"<h2>{heading}</h2>")[1].split("<h2>")[0]


def _rows(section: str) -> list[list[str]]:
    """The cells' text of every table row of an HTML section."""
    return [[html.unescape(c) for c in re.findall(r"<t[dh][^>]*>(.*?)</t[dh]>", row)]
            for row in re.findall(r"<tr[^>]*>(.*?)</tr>", section)]


def test_html_states_its_provenance(report, env):
    from spacenav import __version__

    page = report.read_text(encoding="utf-8")
    section = _section(page, "Provenance")
    rows = _rows(section)
    for role, path in (("scenario", SCENARIO), ("plan", PLAN)):
        assert [role, path.name, hashlib.sha256(path.read_bytes()).hexdigest()] in rows
    assert f"Created {CREATED} by SpaceNav {__version__}" in section and CREATED in page.split("<h2>")[0]
    assert "not re-screened against a catalog" in section
    settings = {r[0]: r[1] for r in rows if len(r) == 2}
    assert settings["propagator"] == "kepler" and settings["Pc method"] == "chen-bai"
    assert settings["plan"] == "the plan file five_debris_plan.json"
    assert "pc 0.0001, fuel 10, a 100" in settings["reward"]
    assert settings["screening distance"] == "2000 m"
    assert settings["screening grid step"].startswith(f"{env.grid_step_s:.6g} s")
    assert settings["maneuver window"].startswith(mjd2000_to_iso(env.situation.maneuver_window[0]))
    objects = {r[0]: r[1:] for r in rows if len(r) == 4}
    assert len(objects) == 2 + len(env.object_names)  # the protected object, the others and the header row
    sit = env.situation
    assert objects["PROTECTED"] == ["-", f"scenario file: radius {sit.protected.radius_m:g} m",
                                    "scenario file: sigma R, T, N = 50, 50, 50 m"]
    for k, obj in enumerate(sit.objects):
        hbr, hbr_source, _ = objects[obj.name]
        assert float(hbr) == pytest.approx(env.hard_body_radius_m[k], rel=1e-5)
        assert hbr_source == f"scenario file: radii {sit.protected.radius_m:g} m (protected) + {obj.radius_m:g} m"


def test_provenance_of_cdms_names_each_hbr_and_covariance_source(terra_env):
    area_pc = CDM_DIR / "orekit_CDMExample2.txt"  # no HBR comment: the radius comes from AREA_PC
    no_hbr = CDM_DIR / "orekit_CDMExample1.txt"  # neither: --hbr gives it
    cases = [(TERRA_CDM, None, "the CDM's COMMENT HBR"), (area_pc, None, "the CDM's AREA_PC of both objects"),
             (no_hbr, 5.0, "the --hbr option")]
    for path, hbr, expected in cases:
        cdm = read_cdm(path)
        env = terra_env if path == TERRA_CDM else Environment(situation_from_cdms([cdm], hbr_m=hbr))
        provenance = gather_provenance([path], env, cdms=[cdm], hbr_option_m=hbr, created_utc=CREATED)
        assert [(f.role, f.name) for f in provenance.inputs] == [("CDM", path.name)]
        protected, other = provenance.objects
        assert protected.covariance_source.startswith("none")
        assert other.hbr_source.startswith(expected) and other.hbr_m == env.hard_body_radius_m[0]
        assert other.covariance_source == f"CDM RTN covariances of both objects, combined ({path.name})"


def test_provenance_of_an_unreadable_input_names_the_file(env, tmp_path):
    missing = tmp_path / "gone.toml"
    with pytest.raises(SpaceNavError, match=r"gone\.toml: cannot read the file"):
        gather_provenance([missing], env)


def test_cli_report_of_cdms(tmp_path):
    runner = CliRunner()
    out = tmp_path / "terra"
    result = runner.invoke(app, ["report", str(TERRA_CDM), "--out", str(out)])
    assert result.exit_code == 0, result.output
    page = (out / "report.html").read_text(encoding="utf-8")
    rows = _rows(_section(page, "Provenance"))
    assert ["CDM", TERRA_CDM.name, hashlib.sha256(TERRA_CDM.read_bytes()).hexdigest()] in rows
    (iridium,) = [r for r in rows if r[0] == "IRIDIUM 33 DEB (37558)"]
    assert iridium[1:3] == ["15", f"the CDM's COMMENT HBR ({TERRA_CDM.name})"]
    assert "IRIDIUM 33 DEB (37558)" in _section(page, "Conjunctions without maneuver")
    # the cdm command's options and messages: --hbr for a CDM that gives no radius, --earliest
    no_hbr = CDM_DIR / "orekit_CDMExample1.txt"
    missing = runner.invoke(app, ["report", str(no_hbr), "--out", str(tmp_path / "x")])
    assert missing.exit_code == 2 and "orekit_CDMExample1.txt" in missing.output and "--hbr" in missing.output
    given = runner.invoke(app, ["report", str(no_hbr), "--hbr", "5", "--method", "chen-bai", "--out",
                                str(tmp_path / "hbr")])
    assert given.exit_code == 0, given.output
    settings = _rows(_section((tmp_path / "hbr" / "report.html").read_text(encoding="utf-8"), "Provenance"))
    assert ["Pc method", "chen-bai"] in settings and any(r[2:3] == ["the --hbr option"] for r in settings)
    late = runner.invoke(app, ["report", str(TERRA_CDM), "--earliest", "2030-01-01T00:00:00", "--out",
                               str(tmp_path / "x")])
    assert late.exit_code == 2 and "--earliest" in late.output and "--lead-days" in late.output


def test_cli_report_rejects_mixed_inputs_and_cdm_options_for_a_scenario(tmp_path):
    runner = CliRunner()
    out = str(tmp_path / "x")
    mixed = runner.invoke(app, ["report", str(SCENARIO), str(TERRA_CDM), "--out", out])
    assert mixed.exit_code == 2 and "INPUTS" in mixed.output and "CCSDS CDM files" in mixed.output
    hbr = runner.invoke(app, ["report", str(SCENARIO), "--hbr", "3", "--out", out])
    assert hbr.exit_code == 2 and "--hbr" in hbr.output and "CDM inputs only" in hbr.output
    assert not (tmp_path / "x").exists()


def test_a_report_of_a_plan_gives_its_verdict_and_exit_status(tmp_path):
    """Issue 14, item 2: a report of a plan says whether it mitigates, in the page and on the
    terminal, and exits 3 when it does not (a 1 mm/s dv cap leaves five_debris dangerous)."""
    example = ROOT / "examples" / "five_debris.toml"
    capped = tmp_path / "capped.toml"
    capped.write_text("\n".join("max_dv_per_impulse_mps = 0.001" if line.startswith("max_dv_per_impulse_mps")
                                else line for line in example.read_text().splitlines()) + "\n")
    for scenario, status, words in ((example, 0, "verdict: mitigated"), (capped, 3, "verdict: NOT mitigated")):
        out = tmp_path / scenario.stem
        result = CliRunner().invoke(app, ["report", str(scenario), "--agent", "gs", "--out", str(out)])
        assert result.exit_code == status, result.output
        assert words in result.stdout
        assert words in html.unescape((out / "report.html").read_text())
