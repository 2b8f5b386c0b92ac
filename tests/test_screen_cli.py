"""`spacenav screen`: the command over the real CelesTrak catalog, its JSON, and the situation it writes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from spacenav.catalog import load_catalog
from spacenav.catalog_screening import screen
from spacenav.cli.main import app
from spacenav.engine import Environment
from spacenav.io.scenario import read_scenario

CATALOG = Path(__file__).parent / "data" / "catalog" / "celestrak_active_omm_2026-07-10.csv"


@pytest.fixture(scope="module")
def iss_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("screen") / "iss.toml"
    result = CliRunner().invoke(app, ["screen", "--catalog", str(CATALOG), "--protected", "25544", "--days", "1",
                                      "--threshold-km", "10", "--out", str(out), "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout), out


def test_screen_json_lists_the_libraries_approaches(iss_run):
    data, _ = iss_run
    assert data["protected"] == {"norad": 25544, "name": "ISS (ZARYA)"}
    catalog = load_catalog(CATALOG)
    index = catalog.index_of(25544)
    direct = screen(catalog, index, float(catalog.epoch_mjd2000[index]), 1.0, threshold_m=10_000.0)
    assert [a["norad"] for a in data["approaches"]] == [a.norad for a in direct.approaches]
    assert data["approaches"], "the ISS has an approach under 10 km in this catalog's day"
    for row, a in zip(data["approaches"], direct.approaches, strict=True):
        assert set(row) == {"norad", "name", "tca_mjd2000", "tca_utc", "miss_distance_m", "relative_speed_mps"}
        assert row["tca_mjd2000"] == a.tca_mjd2000
        assert row["miss_distance_m"] == pytest.approx(a.miss_m) and row["miss_distance_m"] < 10_000.0
    assert len(data["colocated"]) == 10  # the ISS modules and docked vehicles share its elements


def test_written_situation_reproduces_each_approach(iss_run):
    data, out = iss_run
    situation = read_scenario(out)
    outcome = Environment(situation).evaluate(None)[0]
    for row in data["approaches"]:
        name = f"{row['name']} ({row['norad']})"
        conj = min((c for c in outcome.conjunctions if c.object == name),
                   key=lambda c: abs(c.miss_distance_m - row["miss_distance_m"]))
        assert conj.miss_distance_m == pytest.approx(row["miss_distance_m"], abs=0.1)
        assert conj.relative_speed_mps == pytest.approx(row["relative_speed_mps"], abs=0.01)
    assert all(o.uncertainty is not None for o in situation.objects)


def test_unknown_protected_object_is_a_one_line_error():
    result = CliRunner().invoke(app, ["screen", "--catalog", str(CATALOG), "--protected", "99999999"])
    assert result.exit_code == 2
    assert "99999999" in result.stderr and "\n" not in result.stderr.strip()


def test_bad_sigma_option():
    result = CliRunner().invoke(app, ["screen", "--catalog", str(CATALOG), "--protected", "25544",
                                      "--sigma-rtn-m", "1,2"])
    assert result.exit_code == 2 and "--sigma-rtn-m" in result.stderr


def test_a_tle_history_needs_and_gets_the_duplicates_option():
    """Issue 14, item 5: a TLE history (the Falcon 9 stage's 25 element sets) was refused with a message
    naming a Python keyword (duplicates='latest'), with no command-line way around it. The message now
    names --duplicates, and --duplicates latest screens the newest set."""
    history = Path(__file__).parent / "data" / "catalog" / "f9_upper_stage_62878_decay_2025-02.txt"
    runner = CliRunner()
    refused = runner.invoke(app, ["screen", "--catalog", str(history), "--protected", "62878", "--days", "0.01"])
    assert refused.exit_code == 2
    assert "--duplicates latest" in refused.stderr and "duplicates='" not in refused.stderr
    latest = runner.invoke(app, ["screen", "--catalog", str(history), "--protected", "62878", "--days", "0.01",
                                 "--duplicates", "latest", "--json"])
    assert latest.exit_code == 0, latest.output
    data = json.loads(latest.stdout)
    newest = load_catalog(history, duplicates="latest")
    assert data["objects"] == 1 and data["start_mjd2000"] == pytest.approx(float(newest.epoch_mjd2000[0]))
    wrong = runner.invoke(app, ["screen", "--catalog", str(history), "--protected", "62878", "--duplicates", "newest"])
    assert wrong.exit_code == 2 and "'--duplicates', value 'newest'" in wrong.stderr



def test_an_empty_screening_says_there_is_no_approach():
    """Issue 14, item 12: a screening that finds nothing printed an empty table; it now says "no approach
    within X km" (the Falcon 9 stage's newest element set, alone in its file)."""
    history = Path(__file__).parent / "data" / "catalog" / "f9_upper_stage_62878_decay_2025-02.txt"
    res = CliRunner().invoke(app, ["screen", "--catalog", str(history), "--protected", "62878", "--days", "0.01",
                                   "--duplicates", "latest", "--threshold-km", "5"])
    assert res.exit_code == 0, res.output
    assert "no approach within 5 km in 0.01 day(s)" in res.stdout and "NORAD" not in res.stdout
