"""The web application's REST API (spacenav.web), through FastAPI's test client.

Each test gets its own SQLite file. Numbers are checked against the engine called directly
(Environment, read_scenario, read_plan), error messages against the command line's.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from spacenav.engine import Environment
from spacenav.io.plans import plan_from_json_data, read_plan, write_plan
from spacenav.io.scenario import read_scenario, situation_from_dict
from spacenav.web import MAX_REQUEST_BYTES, create_app
from spacenav.web.store import INTERRUPTED, RunStore

with warnings.catch_warnings():  # starlette's note about httpx 2 (FastAPI's TestClient still uses httpx)
    warnings.filterwarnings("ignore", message="Using `httpx` with `starlette.testclient`")
    from fastapi.testclient import TestClient

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
FIVE = EXAMPLES / "five_debris.toml"
FIVE_PLAN = EXAMPLES / "five_debris_plan.json"
SSO = EXAMPLES / "sun_synchronous_covariance.toml"
STARLINK = ROOT / "src" / "spacenav" / "data" / "examples" / "starlink_1008_screen.toml"
TERRA = ROOT / "tests" / "data" / "cdm" / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"
ENV_FILE = ROOT / "tests" / "data" / "original" / "examples" / "test.env"
CDM_DIR = ROOT / "tests" / "data" / "cdm"
CATALOG_DIR = ROOT / "tests" / "data" / "catalog"
STATIONS = CATALOG_DIR / "stations.tle"  # 90 objects, 3-line TLEs
F9_HISTORY = CATALOG_DIR / "f9_upper_stage_62878_decay_2025-02.txt"  # 25 TLEs of one object, two of one epoch


@pytest.fixture
def db(tmp_path: Path) -> Path:
    return tmp_path / "runs.sqlite"


@pytest.fixture
def client(db: Path):
    with TestClient(create_app(db)) as c:
        yield c


def upload(path: Path, name: str | None = None) -> dict:
    return {"file": (name or path.name, path.read_bytes())}


def wait_for(client: TestClient, job_id: str, timeout_s: float = 30.0) -> dict:
    """Poll a job until it is done, unmitigated or failed."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        job = client.get(f"/api/jobs/{job_id}").json()
        if job["status"] in ("done", "unmitigated", "failed"):
            return job
        time.sleep(0.05)
    raise AssertionError(f"job {job_id} did not finish in {timeout_s} s: {job}")


def scenario_of(client: TestClient, name: str) -> dict:
    return client.get(f"/api/examples/{name}").json()["scenario"]


# ----------------------------------------------------------------------------- small endpoints

def test_health_agents_and_the_page(client):
    from spacenav import __version__
    from spacenav.agents import AGENTS, DEFAULT_AGENT

    assert client.get("/api/health").json() == {"status": "ok", "version": __version__}
    assert client.get("/api/agents").json() == {"agents": list(AGENTS), "default": DEFAULT_AGENT} == {
        "agents": list(AGENTS), "default": "auto"}
    page = client.get("/")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert "SpaceNav" in page.text


def test_openapi_documents_every_endpoint_and_both_body_types(client):
    spec = client.get("/openapi.json").json()
    paths = spec["paths"]
    for path in ("/api/health", "/api/agents", "/api/examples", "/api/examples/{name}", "/api/generate",
                 "/api/scenario", "/api/simulate", "/api/optimize", "/api/jobs/{run_id}", "/api/runs",
                 "/api/runs/{run_id}", "/api/runs/{run_id}/plan.json", "/api/runs/{run_id}/plan.opm"):
        assert path in paths, path
    for path in ("/api/simulate", "/api/optimize"):
        content = paths[path]["post"]["requestBody"]["content"]
        assert {"multipart/form-data", "application/json"} <= set(content)
        assert "file" in content["multipart/form-data"]["schema"]["properties"]
    assert "agent" in paths["/api/optimize"]["post"]["requestBody"]["content"]["multipart/form-data"]["schema"][
        "properties"]
    assert "202" in paths["/api/optimize"]["post"]["responses"]
    assert {"View", "Job", "Outcome", "RunDetail"} <= set(spec["components"]["schemas"])


def test_examples_are_bundled_and_read_as_native_scenarios(client):
    listed = client.get("/api/examples").json()["examples"]
    assert {e["name"] for e in listed} == {"five_debris", "sun_synchronous_covariance", "starlink_1008_screen"}
    assert all(e["title"] for e in listed)
    for name, path in (("five_debris", FIVE), ("sun_synchronous_covariance", SSO), ("starlink_1008_screen", STARLINK)):
        body = client.get(f"/api/examples/{name}").json()
        assert body["name"] == name
        assert situation_from_dict(body["scenario"]) == read_scenario(path)
    starlink = client.get("/api/examples/starlink_1008_screen").json()["scenario"]
    assert starlink["model"]["propagator"] == "sgp4" and starlink["protected"]["norad"] == 44714
    missing = client.get("/api/examples/nope")
    assert missing.status_code == 404 and "five_debris" in missing.json()["detail"]


def test_generate_is_the_generator_s_situation(client):
    from spacenav.generator import generate_situations

    body = client.post("/api/generate", json={"seed": 3, "objects": 4}).json()
    assert situation_from_dict(body["scenario"]) == generate_situations(3, 1, 4)[0]
    assert len(body["scenario"]["objects"]) == 4
    bad = client.post("/api/generate", json={"seed": 0, "objects": 0})
    assert bad.status_code == 422 and bad.json()["detail"].startswith("field 'objects', value 0:")


def test_scenario_upload_turns_files_into_the_native_schema(client):
    toml = client.post("/api/scenario", files=upload(SSO)).json()
    assert toml["name"] == "sun_synchronous_covariance"
    assert situation_from_dict(toml["scenario"]) == read_scenario(SSO)
    env = client.post("/api/scenario", files=upload(ENV_FILE)).json()  # the original's format, named by its file
    assert env["name"] == "test" and env["scenario"]["model"]["pc_method"] == "chen-bai"
    cdm = client.post("/api/scenario", files=upload(TERRA)).json()
    assert cdm["name"].startswith("TERRA (25994)")
    (secondary,) = cdm["scenario"]["objects"]
    assert secondary["radius_m"] == 15.0  # the CDM's HBR comment, carried by the secondary


# ----------------------------------------------------------------------------- simulate

def test_simulate_multipart_toml_with_plan_equals_the_engine(client):
    response = client.post("/api/simulate", files=upload(FIVE), data={"plan": FIVE_PLAN.read_text()})
    assert response.status_code == 200, response.text
    body = response.json()
    env = Environment(read_scenario(FIVE))
    plan = read_plan(FIVE_PLAN, env)
    assert body["name"] == "five_debris"
    assert body["outcome"] == env.evaluate(plan)[0].to_json_dict()
    assert body["outcome_without_maneuver"] == env.evaluate(None)[0].to_json_dict()
    assert plan_from_json_data(body["plan"]) == plan
    assert body["outcome"]["total_pc"] < body["outcome_without_maneuver"]["total_pc"]

    # the same plan as a CSV file part gives the same numbers
    csv = client.post("/api/simulate", files={**upload(FIVE), "plan": ("plan.csv", (EXAMPLES / "five_debris_plan.csv")
                                                                       .read_bytes())}).json()
    assert csv["outcome"]["total_pc"] == pytest.approx(body["outcome"]["total_pc"], rel=1e-9)


def test_simulate_json_body_bare_and_with_plan(client):
    scenario = scenario_of(client, "sun_synchronous_covariance")
    env = Environment(read_scenario(SSO))
    bare = client.post("/api/simulate", json=scenario).json()
    assert bare["outcome"] == bare["outcome_without_maneuver"] == env.evaluate(None)[0].to_json_dict()
    assert bare["plan"] == [] and bare["view"]["protected"]["maneuvered_km"] is None

    impulses = [{"epoch_mjd2000": 9500.2, "dv_rtn_mps": [0.0, -0.03, 0.0]}]
    body = client.post("/api/simulate", json={"scenario": scenario, "plan": impulses}).json()
    assert body["outcome"] == env.evaluate(plan_from_json_data(impulses))[0].to_json_dict()
    assert body["outcome"]["fuel_mps"] == pytest.approx(0.03)


def test_view_is_consistent(client):
    body = client.post("/api/simulate", files=upload(FIVE), data={"plan": FIVE_PLAN.read_text()}).json()
    view = body["view"]
    t = np.array(view["times_s"])
    assert 400 <= t.size <= 800 + len(view["burns"]) + len(view["conjunctions"]) + len(view["conjunctions_nominal"])
    assert np.all(np.diff(t) > 0) and t[0] == 0.0 and t[-1] == pytest.approx(view["duration_s"])
    nominal = np.array(view["protected"]["nominal_km"])
    maneuvered = np.array(view["protected"]["maneuvered_km"])
    objects = {o["name"]: np.array(o["positions_km"]) for o in view["objects"]}
    assert nominal.shape == maneuvered.shape == (t.size, 3)
    assert all(p.shape == (t.size, 3) for p in objects.values()) and len(objects) == 5
    for positions in (nominal, maneuvered):
        radius = np.linalg.norm(positions, axis=1)
        assert np.all((radius > 6500) & (radius < 8000))  # LEO, km
    for positions in objects.values():  # the debris orbits are eccentric (e up to 0.15), none below the ground
        assert np.all(np.linalg.norm(positions, axis=1) > 6378.137)
    assert view["distance"]["times_s"] == view["times_s"]
    for curve in view["distance"]["objects"]:
        expected = np.linalg.norm(objects[curve["name"]] - maneuvered, axis=1) * 1e3
        np.testing.assert_allclose(curve["maneuvered_m"], expected, atol=1.0)
        assert len(curve["nominal_m"]) == t.size

    (burn,) = view["burns"]
    env = Environment(read_scenario(FIVE))
    plan = read_plan(FIVE_PLAN, env)
    assert burn["t_s"] in view["times_s"] and burn["dv_rtn_mps"] == list(plan.impulses[0].dv_rtn_mps)
    assert burn["t_s"] == pytest.approx((plan.impulses[0].epoch_mjd2000 - 6600.9) * 86400.0)

    for key, outcome in (("conjunctions", "outcome"), ("conjunctions_nominal", "outcome_without_maneuver")):
        assert [c["miss_m"] for c in view[key]] == [c["miss_distance_m"] for c in body[outcome]["conjunctions"]]
    for conj, trajectory in [(c, maneuvered) for c in view["conjunctions"]] + [(c, nominal) for c in
                                                                                view["conjunctions_nominal"]]:
        k = view["times_s"].index(conj["tca_s"])  # every TCA is a sample
        np.testing.assert_allclose(conj["position_km"], trajectory[k], atol=1e-9)  # protected at TCA
        miss = np.linalg.norm(objects[conj["object"]][k] - trajectory[k]) * 1e3
        assert miss == pytest.approx(conj["miss_m"], abs=0.5)  # positions are rounded to 0.1 m
        assert conj["dangerous"] == (conj["pc"] > view["threshold_pc"])
        plane = conj["b_plane"]
        assert conj["kind"] == "tca" and plane is not None
        assert np.linalg.norm(plane["miss_m"]) == pytest.approx(conj["miss_m"], rel=1e-6, abs=1e-6)
        cov = np.array(plane["cov_m2"])
        assert cov.shape == (2, 2) and np.all(np.linalg.eigvalsh((cov + cov.T) / 2) > 0)
    assert all(c["dangerous"] for c in view["conjunctions_nominal"])  # the example's five threats
    assert not any(c["dangerous"] for c in view["conjunctions"])


def test_view_of_an_sgp4_situation(client):
    body = client.post("/api/simulate", files=upload(STARLINK)).json()
    view = body["view"]
    radius = np.linalg.norm(np.array(view["protected"]["nominal_km"]), axis=1)
    assert np.all((radius > 6700) & (radius < 6900))  # STARLINK-1008: 15.53 rev/day, ~410 km altitude
    assert len(view["conjunctions_nominal"]) == len(body["outcome_without_maneuver"]["conjunctions"]) == 9
    assert view["conjunctions"] == view["conjunctions_nominal"]  # no plan


# ----------------------------------------------------------------------------- optimize and jobs

def test_optimize_job_lifecycle_multipart(client):
    created = client.post("/api/optimize", files=upload(FIVE), data={"agent": "gs", "seed": "0"})
    assert created.status_code == 202, created.text
    job = wait_for(client, created.json()["id"])
    assert job["status"] == "done", job["error"]
    assert job["kind"] == "optimize" and job["agent"] == "gs" and job["seed"] == 0 and job["name"] == "five_debris"
    assert job["error"] is None and job["created"] <= job["started"] <= job["finished"]
    assert job["progress"]["iteration"] >= 1 and job["progress"]["evaluations"] == job["evaluations"] > 1
    assert job["progress"]["best_reward"] == job["outcome"]["reward"]
    env = Environment(read_scenario(FIVE))
    plan = plan_from_json_data(job["plan"])
    assert len(plan.impulses) == 1
    assert job["outcome"] == env.evaluate(plan)[0].to_json_dict()  # the stored plan reproduces its outcome
    assert job["outcome_without_maneuver"] == env.evaluate(None)[0].to_json_dict()
    assert job["outcome"]["total_pc"] < 1e-4 < job["outcome_without_maneuver"]["total_pc"]
    assert len(job["view"]["burns"]) == 1 and job["wall_s"] > 0
    assert client.get("/api/jobs/0123456789abcdef").status_code == 404


def test_optimize_json_is_deterministic_and_jobs_queue(client):
    body = {"scenario": scenario_of(client, "sun_synchronous_covariance"), "agent": "ce-out-of-plane-auto", "seed": 7}
    first = client.post("/api/optimize", json=body)
    second = client.post("/api/optimize", json=body)
    assert first.status_code == second.status_code == 202
    assert client.get(f"/api/jobs/{second.json()['id']}").json()["status"] == "queued"  # one job at a time
    a, b = wait_for(client, first.json()["id"]), wait_for(client, second.json()["id"])
    assert a["status"] == b["status"] == "done"
    assert a["plan"] == b["plan"] and a["outcome"] == b["outcome"]  # same scenario, agent and seed: same plan
    assert a["plan"] and a["outcome"]["reward"] > a["outcome_without_maneuver"]["reward"]


def test_optimize_rejects_an_unknown_agent_and_bad_settings(client):
    bad = client.post("/api/optimize", files=upload(FIVE), data={"agent": "gradient-descent"})
    assert bad.status_code == 422
    assert "'gradient-descent'" in bad.json()["detail"] and "ce-out-of-plane-auto" in bad.json()["detail"]
    too_many = client.post("/api/optimize", json={"scenario": scenario_of(client, "five_debris"), "maneuvers": 11})
    assert too_many.status_code == 422 and "maneuvers" in too_many.json()["detail"]
    assert client.get("/api/runs").json()["runs"] == []  # nothing stored for rejected requests


# ----------------------------------------------------------------------------- runs and exports

def test_runs_list_show_and_filter(client):
    sim = client.post("/api/simulate", files=upload(FIVE), data={"plan": FIVE_PLAN.read_text()}).json()
    client.post("/api/simulate", files=upload(SSO))
    job = wait_for(client, client.post("/api/optimize", files=upload(FIVE), data={"agent": "gs"}).json()["id"])
    runs = client.get("/api/runs").json()["runs"]
    assert runs[0]["id"] == job["id"] and len(runs) == 3  # newest first
    assert [r["kind"] for r in runs] == ["optimize", "simulate", "simulate"]
    latest = runs[0]
    assert latest["status"] == "done" and latest["agent"] == "gs"
    assert latest["total_pc"] == job["outcome"]["total_pc"] and latest["reward"] == job["outcome"]["reward"]
    assert latest["fuel_mps"] == job["outcome"]["fuel_mps"]
    five = client.get("/api/runs", params={"name": "five_debris"}).json()["runs"]
    assert {r["id"] for r in five} == {job["id"], sim["run_id"]}
    detail = client.get(f"/api/runs/{sim['run_id']}").json()
    assert detail["kind"] == "simulate" and detail["status"] == "done" and detail["outcome"] == sim["outcome"]
    assert situation_from_dict(detail["scenario"]) == read_scenario(FIVE)
    assert client.get("/api/runs/nope").status_code == 404


def test_plan_exports_read_back(client, tmp_path):
    import ccsds_ndm

    job = wait_for(client, client.post("/api/optimize", files=upload(FIVE), data={"agent": "gs"}).json()["id"])
    plan = plan_from_json_data(job["plan"])
    exported = client.get(f"/api/runs/{job['id']}/plan.json")
    assert exported.status_code == 200 and "five_debris-plan.json" in exported.headers["content-disposition"]
    write_plan(plan, tmp_path / "expected.json")
    assert exported.text == (tmp_path / "expected.json").read_text()  # the file write_plan writes
    assert plan_from_json_data(json.loads(exported.text)) == plan

    opm = client.get(f"/api/runs/{job['id']}/plan.opm")
    assert opm.status_code == 200 and opm.headers["content-type"].startswith("text/plain")
    message = ccsds_ndm.Opm.from_str(opm.text)
    (block,) = message.segment.data.maneuver_parameters
    np.testing.assert_allclose([block.man_dv_1, block.man_dv_2, block.man_dv_3],
                               np.array(plan.impulses[0].dv_rtn_mps) / 1e3, rtol=1e-12, atol=1e-18)
    assert message.segment.metadata.object_name == "PROTECTED"


def test_exports_of_an_unfinished_run_are_refused(client, db):
    store: RunStore = client.app.state.store
    run_id = store.create(kind="optimize", name="x", scenario=scenario_of(client, "five_debris"), agent="gs", seed=0,
                          maneuvers=1)
    store.fail(run_id, "something broke")
    refused = client.get(f"/api/runs/{run_id}/plan.opm")
    assert refused.status_code == 409 and "failed: something broke" in refused.json()["detail"]


# ----------------------------------------------------------------------------- bad input

def test_bad_uploads_get_4xx_with_the_cli_message_and_the_server_keeps_serving(client, tmp_path):
    wrong = client.post("/api/simulate", files={"file": ("five_debris.yaml", b"a: 1")})
    assert wrong.status_code == 415
    assert wrong.json()["detail"].startswith("five_debris.yaml: ") and ".toml" in wrong.json()["detail"]

    text = FIVE.read_text()
    assert text.count("e = 0.14889210324889154") == 1
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("e = 0.14889210324889154", "e = 1.2"))
    response = client.post("/api/simulate", files=upload(bad))
    assert response.status_code == 422
    cli = subprocess.run([sys.executable, "-m", "spacenav.cli.main", "simulate", "bad.toml"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=120)
    assert cli.returncode == 2
    assert cli.stderr.strip() == f"spacenav: error: {response.json()['detail']}"  # the CLI's own words
    assert "field 'objects[0].elements.e', value 1.2" in response.json()["detail"]

    broken_env = client.post("/api/scenario", files={"file": ("broken.env", b"6600.9, 6601.1\nosc\nSAT\n")})
    assert broken_env.status_code == 422 and broken_env.json()["detail"].startswith("broken.env: ")  # no temp path

    not_toml = client.post("/api/simulate", files={"file": ("x.toml", b"a = [")})
    assert not_toml.status_code == 422 and not_toml.json()["detail"].startswith("x.toml: not valid TOML")
    nan = client.post("/api/simulate", content=b'{"start_mjd2000": NaN}', headers={"content-type": "application/json"})
    assert nan.status_code == 422 and "NaN" in nan.json()["detail"]
    outside = client.post("/api/simulate", files=upload(FIVE),
                          data={"plan": '[{"epoch_mjd2000": 7000.0, "dv_rtn_mps": [0, 0.1, 0]}]'})
    assert outside.status_code == 422 and "outside the situation interval" in outside.json()["detail"]
    text_body = client.post("/api/simulate", content=b"hello", headers={"content-type": "text/plain"})
    assert text_body.status_code == 415

    big = client.post("/api/simulate", files={"file": ("big.toml", b"#" * (MAX_REQUEST_BYTES + 1))})
    assert big.status_code == 413 and "5 MB" in big.json()["detail"]

    def chunks():  # no Content-Length: counted while read
        for _ in range(6):
            yield b" " * 1_000_000
    streamed = client.post("/api/simulate", content=chunks(), headers={"content-type": "application/json"})
    assert streamed.status_code == 413

    assert client.get("/api/health").status_code == 200
    good = client.post("/api/simulate", files=upload(FIVE))
    assert good.status_code == 200 and good.json()["name"] == "five_debris"
    assert len(client.get("/api/runs").json()["runs"]) == 1  # only the good request was stored


def test_cdm_uploads_simulate(client):
    body = client.post("/api/simulate", files=upload(TERRA)).json()
    without = body["outcome_without_maneuver"]
    assert without["total_pc"] == pytest.approx(0.021173811560368256, rel=1e-5)  # as tests/test_cdm.py
    no_hbr = client.post("/api/scenario", files=upload(ROOT / "tests" / "data" / "cdm" / "orekit_CDMExample1.txt"))
    assert no_hbr.status_code == 422 and "hard-body radius" in no_hbr.json()["detail"]
    with_hbr = client.post("/api/scenario", files=upload(ROOT / "tests" / "data" / "cdm" / "orekit_CDMExample1.txt"),
                           data={"hbr_m": "10"})
    assert with_hbr.status_code == 200 and with_hbr.json()["scenario"]["objects"][0]["radius_m"] == 10.0


def test_cdm_upload_shows_what_spacenav_cdm_shows(client):
    """Issue 14, item 9: the web app showed a CDM's situation without the CDM's own Pc, the source of
    the hard-body radius or the 2D-validity flag that ``spacenav cdm`` prints. The upload now lists
    each CDM's assessment, the CLI's JSON row (spacenav.io.cdm.assess)."""
    from spacenav.io.cdm import assess, read_cdm

    terra = client.post("/api/scenario", files=upload(TERRA)).json()
    assert terra["kind"] == "scenario"
    (row,) = terra["cdm"]
    expected = assess(read_cdm(TERRA), "foster").to_json_dict()
    assert row == {**expected, "file": TERRA.name}
    assert row["cdm_pc"] is not None and row["pc"] == pytest.approx(0.021173811560368256, rel=1e-5)
    assert row["hbr_source"] == "COMMENT HBR" and row["pc_2d_valid"] in (True, False)

    no_hbr = CDM_DIR / "orekit_CDMExample1.txt"  # a CDM without an HBR: the upload's hbr_m gives it
    given = client.post("/api/scenario", files=upload(no_hbr), data={"hbr_m": "7.5"}).json()
    (row,) = given["cdm"]
    assert row["hbr_m"] == 7.5 and row["hbr_source"] == "--hbr"
    assert given["scenario"]["objects"][0]["radius_m"] == 7.5
    assert client.post("/api/scenario", files=upload(FIVE)).json()["cdm"] == []  # no CDM, no rows


def test_a_tle_set_uploaded_as_txt_is_read_as_a_catalog(client):
    """Issue 14, item 12: a TLE ``.txt`` file uploaded in the web app was rejected as "not a valid CDM".
    It is read as a TLE set (a catalog to re-screen plans against); a ``.txt`` CDM is still a CDM."""
    stations = client.post("/api/scenario", files=upload(STATIONS, "stations.txt"))
    assert stations.status_code == 200, stations.text
    body = stations.json()
    assert body["kind"] == "catalog" and body["scenario"] is None and body["name"] == "stations.txt"
    assert body["catalog"]["objects"] == 90 and body["catalog"]["file"] == "stations.txt"
    assert body["catalog"]["sample"][0] == {"norad": 25544, "name": "ISS (ZARYA)"}
    first, last = body["catalog"]["first_epoch_utc"], body["catalog"]["last_epoch_utc"]
    assert first.startswith("2017-11") and last >= first
    cdm_txt = client.post("/api/scenario", files=upload(CDM_DIR / "orekit_CDMExample1.txt"), data={"hbr_m": "5"})
    assert cdm_txt.json()["kind"] == "scenario"
    mixed = client.post("/api/scenario", files=[("file", ("stations.txt", STATIONS.read_bytes())),
                                                ("file", (TERRA.name, TERRA.read_bytes()))])
    assert mixed.status_code == 422 and "TLE set alone" in mixed.json()["detail"]


def test_catalog_uploads_offer_the_duplicates_choice(client):
    """Issue 14, item 5: a TLE history (several element sets of one NORAD id) could not be read in the
    web app; the CLI has --duplicates. Both catalog uploads take ``duplicates`` (error | latest | keep)."""
    refused = client.post("/api/scenario", files=upload(F9_HISTORY))
    assert refused.status_code == 422
    assert refused.json()["detail"].startswith(F9_HISTORY.name) and "duplicates" in refused.json()["detail"]
    counts = {}
    for mode in ("latest", "keep"):
        for endpoint in ("/api/scenario", "/api/catalog"):
            answer = client.post(endpoint, files=upload(F9_HISTORY), data={"duplicates": mode})
            assert answer.status_code == 200, answer.text
            summary = answer.json()["catalog"] if endpoint == "/api/scenario" else answer.json()
            assert summary["duplicates"] == mode
            counts[mode, endpoint] = summary["objects"]
    assert counts == {("latest", "/api/scenario"): 1, ("latest", "/api/catalog"): 1,
                      ("keep", "/api/scenario"): 25, ("keep", "/api/catalog"): 25}
    bad = client.post("/api/catalog", files=upload(F9_HISTORY), data={"duplicates": "newest"})
    assert bad.status_code == 422 and "duplicates" in bad.json()["detail"]
    wrong = client.post("/api/catalog", files={"file": ("x.toml", b"a = 1")})
    assert wrong.status_code == 415


def test_optimize_takes_the_earliest_burn(client):
    """Issue 14, item 9: the web optimize form lacked the CLI's earliest maneuver epoch (spacenav cdm
    --earliest). ``earliest`` (UTC or MJD2000) opens the maneuver window there: the burn follows it."""
    five = scenario_of(client, "five_debris")
    earliest = "2018-01-26T23:30:00"
    job = wait_for(client, client.post("/api/optimize", json={"scenario": five, "agent": "gs",
                                                               "earliest": earliest}).json()["id"])
    assert job["status"] in ("done", "unmitigated"), job["error"]
    from spacenav.epochs import iso_to_mjd2000

    opens = iso_to_mjd2000(earliest)
    stored = client.get(f"/api/runs/{job['id']}").json()["scenario"]
    assert stored["requirements"]["maneuver_window_mjd2000"][0] == pytest.approx(opens)
    assert all(i["epoch_mjd2000"] >= opens - 1e-9 for i in job["plan"]) and job["plan"]
    free = wait_for(client, client.post("/api/optimize", json={"scenario": five, "agent": "gs"}).json()["id"])
    assert free["plan"][0]["epoch_mjd2000"] < opens  # without it the grid search burns earlier
    assert free["situation"] == job["situation"]  # a plan of the situation shown, whatever its settings
    outside = client.post("/api/optimize", json={"scenario": five, "agent": "gs", "earliest": "2030-01-01T00:00:00"})
    assert outside.status_code == 422 and "field 'earliest'" in outside.json()["detail"]
    garbage = client.post("/api/optimize", files=upload(FIVE), data={"agent": "gs", "earliest": "soon"})
    assert garbage.status_code == 422 and "is not an epoch" in garbage.json()["detail"]


def test_optimize_with_a_catalog_rescreens_the_plan(client, tmp_path):
    """Issue 14, item 9: the CLI re-screens a plan against a catalog (--catalog, --duplicates,
    --rescreen-km, --max-rounds); the web optimize now takes a ``catalog`` file part and those fields, and
    the job records the re-screen (spacenav.rescreen.optimize_rescreened)."""
    from spacenav.catalog import load_catalog, write_omm_csv

    starlink = read_scenario(STARLINK)
    full = load_catalog(CATALOG_DIR / "celestrak_active_omm_2026-07-10.csv")
    ids = [starlink.protected.norad] + [o.norad for o in starlink.objects]
    small = write_omm_csv(full.subset([full.index_of(n) for n in ids]), tmp_path / "neighbours.csv")
    files = {"file": (STARLINK.name, STARLINK.read_bytes()), "catalog": (small.name, small.read_bytes())}
    created = client.post("/api/optimize", files=files, data={"agent": "gs", "rescreen_km": "20", "max_rounds": "2"})
    assert created.status_code == 202, created.text
    job = wait_for(client, created.json()["id"], timeout_s=120)
    assert job["status"] in ("done", "unmitigated"), job["error"]
    rescreen = job["rescreen"]
    assert rescreen["catalog"] == "neighbours.csv" and rescreen["protected_norad"] == starlink.protected.norad
    assert rescreen["threshold_m"] == 20e3 and 1 <= rescreen["rounds"] <= 2 and rescreen["approaches"]
    plain = wait_for(client, client.post("/api/optimize", files=upload(STARLINK), data={"agent": "gs"}).json()["id"])
    assert plain["rescreen"] is None

    stations = {"file": (STARLINK.name, STARLINK.read_bytes()), "catalog": ("stations.tle", STATIONS.read_bytes())}
    unrelated = client.post("/api/optimize", files=stations, data={"agent": "gs"})
    assert unrelated.status_code == 422, unrelated.text  # checked before the job: the protected object is missing
    assert unrelated.json()["detail"].startswith("stations.tle") and "44714" in unrelated.json()["detail"]


# ----------------------------------------------------------------------------- persistence

def test_history_survives_a_restart(db):
    with TestClient(create_app(db)) as first:
        sim = first.post("/api/simulate", files=upload(FIVE)).json()
        job = wait_for(first, first.post("/api/optimize", files=upload(FIVE), data={"agent": "gs"}).json()["id"])
    with TestClient(create_app(db)) as second:
        assert [r["id"] for r in second.get("/api/runs").json()["runs"]] == [job["id"], sim["run_id"]]
        again = second.get(f"/api/jobs/{job['id']}").json()
        assert again["status"] == "done" and again["plan"] == job["plan"] and again["outcome"] == job["outcome"]
        assert second.get(f"/api/runs/{sim['run_id']}").json()["view"] == sim["view"]


def test_a_job_cut_off_by_a_restart_is_marked_failed(db):
    first = create_app(db)
    store: RunStore = first.state.store
    running = store.create(kind="optimize", name="five_debris", scenario={"name": "five_debris"}, agent="gs", seed=0,
                           maneuvers=1)
    store.start(running)
    queued = store.create(kind="optimize", name="five_debris", scenario={"name": "five_debris"}, agent="gs", seed=0,
                          maneuvers=1)
    # no lifespan (no `with`): the first server "crashes" without its shutdown marking the jobs
    assert TestClient(first).get(f"/api/jobs/{running}").json()["status"] == "running"
    with TestClient(create_app(db)) as c:
        for run_id in (running, queued):
            job = c.get(f"/api/jobs/{run_id}").json()
            assert job["status"] == "failed" and job["error"] == INTERRUPTED and job["finished"] is not None


def test_shutdown_never_leaves_a_job_queued_or_running(db):
    with TestClient(create_app(db)) as c:
        body = {"scenario": scenario_of(c, "sun_synchronous_covariance"), "agent": "ce-out-of-plane-auto"}
        ids = [c.post("/api/optimize", json={**body, "seed": seed}).json()["id"] for seed in range(3)]
    store = RunStore(db)
    records = [store.get(run_id) for run_id in ids]
    assert all(r["status"] in ("done", "failed") for r in records)
    assert all(r["error"] == INTERRUPTED for r in records if r["status"] == "failed")
    assert records[-1]["status"] == "failed"  # still queued behind two jobs when the server stopped


def test_unexpected_errors_are_one_line_and_never_lose_a_job(db, monkeypatch):
    import spacenav.web.app as web_app
    import spacenav.web.jobs as web_jobs

    def broken(*args, **kwargs):
        raise RuntimeError("boom\nsecond line")

    monkeypatch.setattr(web_app, "generate_situations", broken)
    monkeypatch.setattr(web_jobs, "optimize", broken)
    with TestClient(create_app(db), raise_server_exceptions=False) as c:
        response = c.post("/api/generate", json={})
        assert response.status_code == 500 and response.json() == {"detail": "internal error (RuntimeError): boom "
                                                                              "second line"}
        job = wait_for(c, c.post("/api/optimize", files=upload(FIVE), data={"agent": "gs"}).json()["id"])
        assert job["status"] == "failed" and job["error"] == "internal error (RuntimeError): boom second line"
        assert c.get("/api/health").status_code == 200


def test_runs_are_matched_to_a_situation_by_its_content_not_its_name(client):
    """Issue 14, bug 1: two situations of one name (seed 0 with 10 and with 20 objects, both gen-0-0;
    five_debris with another Pc threshold) have different keys; a plan is listed only for the key it
    was made for, the min-dv objective's plan included (made for the situation as submitted)."""
    ten = client.post("/api/generate", json={"seed": 0, "objects": 10}).json()["scenario"]
    twenty = client.post("/api/generate", json={"seed": 0, "objects": 20}).json()["scenario"]
    assert ten["name"] == twenty["name"] == "gen-0-0"
    key_ten = client.post("/api/simulate", json={"scenario": ten}).json()["situation"]
    key_twenty = client.post("/api/simulate", json={"scenario": twenty}).json()["situation"]
    assert key_ten != key_twenty
    created = client.post("/api/optimize", json={"scenario": ten, "agent": "gs", "seed": 0}).json()
    assert created["situation"] == key_ten
    assert wait_for(client, created["id"])["situation"] == key_ten
    min_dv = client.post("/api/optimize", json={"scenario": ten, "agent": "gs", "seed": 0, "objective": "min-dv",
                                                "pc_max": 1e-5}).json()
    assert min_dv["situation"] == key_ten
    wait_for(client, min_dv["id"])

    def plans(key: str) -> set[str]:
        runs = client.get("/api/runs", params={"situation": key}).json()["runs"]
        assert all(r["situation"] == key for r in runs)
        return {r["id"] for r in runs if r["kind"] == "optimize"}

    assert plans(key_ten) == {created["id"], min_dv["id"]}
    assert plans(key_twenty) == set()
    # by name the two are one (the old matching): that listing still holds both situations' runs
    assert len(client.get("/api/runs", params={"name": "gen-0-0"}).json()["runs"]) == 4
    # the same content, whatever the way it came, is the same situation
    assert client.post("/api/simulate", json={"scenario": ten}).json()["situation"] == key_ten
    five = scenario_of(client, "five_debris")
    stricter = json.loads(json.dumps(five))
    stricter["requirements"]["thresholds"]["pc"] = 1e-6
    keys = {client.post("/api/simulate", json={"scenario": s}).json()["situation"] for s in (five, stricter)}
    assert len(keys) == 2


def test_a_version_1_run_file_gains_the_situation_key(tmp_path):
    """A run file of schema 1 (before the key) opens: each run gets the key of its stored scenario."""
    import sqlite3

    from spacenav.web.store import situation_key

    path = tmp_path / "old.sqlite"
    old = sqlite3.connect(path)
    old.executescript("""
        CREATE TABLE runs (id TEXT PRIMARY KEY, kind TEXT NOT NULL, name TEXT NOT NULL, agent TEXT, seed INTEGER,
            maneuvers INTEGER, status TEXT NOT NULL, progress TEXT, error TEXT, created TEXT NOT NULL, started TEXT,
            finished TEXT, scenario TEXT NOT NULL, result TEXT, total_pc REAL, reward REAL, fuel_mps REAL);
        PRAGMA user_version = 1;
    """)
    scenario = {"name": "five_debris", "objects": [1, 2]}
    old.execute("INSERT INTO runs (id, kind, name, status, created, scenario) VALUES "
                "('a', 'simulate', 'five_debris', 'done', '2026-12-01T00:00:00.000Z', ?)", (json.dumps(scenario),))
    old.commit()
    old.close()
    store = RunStore(path)
    (run,) = store.runs(situation=situation_key(scenario))
    assert run["id"] == "a" and run["situation"] == situation_key(scenario)
    assert store._query("PRAGMA user_version")[0][0] == 2
    # the rebuilt table takes the new status (a CHECK constraint SQLite cannot alter in place)
    new = store.create(kind="optimize", name="five_debris", scenario=scenario, agent="gs", seed=0, maneuvers=1)
    store.finish(new, {"outcome": {"total_pc": 0.02}}, status="unmitigated")
    assert store.get(new)["status"] == "unmitigated" and len(store.runs()) == 2
    store.close()
    assert len(RunStore(path).runs()) == 2  # and opens again as version 2


def test_a_plan_that_leaves_the_situation_dangerous_is_recorded_unmitigated(client):
    """Issue 14, bug 2: with a 1 mm/s dv cap no plan clears five_debris; the job was "done" like any
    other. Its status is now "unmitigated", its verdict names the conjunctions above the threshold and
    the dv cap; the plan can still be exported (it is the best there is), and is listed."""
    capped = scenario_of(client, "five_debris")
    capped["requirements"]["max_dv_per_impulse_mps"] = 0.001
    job = wait_for(client, client.post("/api/optimize", json={"scenario": capped, "agent": "gs"}).json()["id"])
    assert job["status"] == "unmitigated", job.get("error")
    assert job["verdict"]["mitigated"] is False and len(job["verdict"]["above_threshold"]) == 5
    assert any("dv cap" in r for r in job["verdict"]["reasons"])
    assert client.get(f"/api/runs/{job['id']}/plan.json").status_code == 200
    listed = client.get("/api/runs", params={"situation": job["situation"]}).json()["runs"]
    assert [r["status"] for r in listed if r["id"] == job["id"]] == ["unmitigated"]
    ok = wait_for(client, client.post("/api/optimize", json={"scenario": scenario_of(client, "five_debris"),
                                                             "agent": "gs"}).json()["id"])
    assert ok["status"] == "done" and ok["verdict"]["mitigated"] is True


# ----------------------------------------------------------------------------- issue 15: load, faults, crash classes

def test_a_full_job_queue_answers_429_with_retry_after(db, monkeypatch):
    """Issue 15, item 4: the job queue grew without bound. At most ``max_queued_jobs`` wait behind the
    running job; one more is a 429 (JSON, Retry-After) and stores nothing; once the queue drains,
    jobs are accepted again."""
    import threading

    import spacenav.web.jobs as web_jobs

    release = threading.Event()
    real_optimize = web_jobs.optimize

    def held(*args, **kwargs):  # the running job waits until the test lets it go
        release.wait(timeout=20)
        return real_optimize(*args, **kwargs)

    monkeypatch.setattr(web_jobs, "optimize", held)
    with TestClient(create_app(db, max_queued_jobs=2)) as c:
        def start():
            return c.post("/api/optimize", files=upload(FIVE), data={"agent": "gs"})

        running = start().json()["id"]
        deadline = time.monotonic() + 10
        while c.get(f"/api/jobs/{running}").json()["status"] != "running" and time.monotonic() < deadline:
            time.sleep(0.02)
        queued = [start() for _ in range(2)]
        assert [q.status_code for q in queued] == [202, 202]
        refused = start()
        assert refused.status_code == 429, refused.text
        assert refused.json() == {"detail": "the job queue is full (2 jobs waiting): try again in "
                                            f"{refused.headers['retry-after']} s"}
        assert 1 <= int(refused.headers["retry-after"]) <= 60
        assert len(c.get("/api/runs").json()["runs"]) == 3  # the refused job was not stored
        release.set()
        for job_id in [running] + [q.json()["id"] for q in queued]:
            assert wait_for(c, job_id)["status"] == "done"
        assert start().status_code == 202


def _free_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def test_a_server_killed_mid_job_restarts_with_every_finished_run_kept(db, tmp_path):
    """Issue 15, item 4: ``spacenav serve`` (a real process) is killed with SIGKILL while a job runs and
    another waits. On restart on the same SQLite file (WAL mode), every finished run is there with its
    result, the cut-off jobs are failed ("interrupted"), and ``PRAGMA integrity_check`` is ok."""
    import os
    import signal
    import sqlite3
    import urllib.request

    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    log = (tmp_path / "server.log").open("w")
    env = {key: value for key, value in os.environ.items() if key != "SPACENAV_TOKEN"}  # an open loopback server
    command = [sys.executable, "-m", "spacenav.cli.main", "serve", "--port", str(port), "--db", str(db)]
    server = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env)
    try:
        def call(path: str, body: dict | None = None) -> dict:
            request = urllib.request.Request(base + path, data=None if body is None else json.dumps(body).encode(),
                                             headers={"Content-Type": "application/json"})
            with urllib.request.urlopen(request, timeout=30) as answer:
                return json.load(answer)

        deadline = time.monotonic() + 60
        while True:
            assert server.poll() is None and time.monotonic() < deadline, (tmp_path / "server.log").read_text()
            try:
                call("/api/health")
                break
            except OSError:
                time.sleep(0.1)
        five = call("/api/examples/five_debris")["scenario"]
        simulated = call("/api/simulate", five)
        finished = call("/api/optimize", {"scenario": five, "agent": "gs"})["id"]
        while call(f"/api/jobs/{finished}")["status"] not in ("done", "failed"):
            time.sleep(0.05)
        big = call("/api/generate", {"seed": 0, "objects": 200})["scenario"]  # a job of a few seconds
        slow = {"scenario": big, "agent": "ce-out-of-plane-auto", "maneuvers": 3}
        cut = [call("/api/optimize", {**slow, "seed": seed})["id"] for seed in range(2)]
        while call(f"/api/jobs/{cut[0]}")["progress"]["iteration"] < 1:
            assert time.monotonic() < deadline + 30
            time.sleep(0.02)
        server.send_signal(signal.SIGKILL)
        server.wait(timeout=10)
    finally:
        if server.poll() is None:
            server.kill()
            server.wait(timeout=10)
        log.close()
    with sqlite3.connect(db) as raw:
        assert raw.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        statuses = dict(raw.execute("SELECT id, status FROM runs").fetchall())
    assert statuses[cut[0]] == "running" and statuses[cut[1]] == "queued"  # as the kill left them

    with TestClient(create_app(db)) as c:
        runs = {r["id"]: r for r in c.get("/api/runs").json()["runs"]}
        assert set(runs) == {simulated["run_id"], finished, *cut}
        kept = c.get(f"/api/runs/{simulated['run_id']}").json()
        assert kept["status"] == "done" and kept["outcome"] == simulated["outcome"]
        job = c.get(f"/api/jobs/{finished}").json()
        assert job["status"] == "done" and job["plan"]
        for run_id in cut:
            assert runs[run_id]["status"] == "failed" and runs[run_id]["error"] == INTERRUPTED
    with sqlite3.connect(db) as raw:
        assert raw.execute("PRAGMA integrity_check").fetchall() == [("ok",)]


def test_an_upload_with_a_file_name_over_255_bytes_is_read(client):
    """Fuzzing found: a file name of 256 bytes or more was a 500 (OSError: File name too long), the
    temporary copy for a path-taking reader being named after the upload. Such uploads are read, by
    every reader that takes a path; messages still name the upload by its own name."""
    long_stem = "a" * 300
    env = client.post("/api/scenario", files={"file": (long_stem + ".env", ENV_FILE.read_bytes())})
    assert env.status_code == 200, env.text
    plan_csv = (EXAMPLES / "five_debris_plan.csv").read_bytes()
    plan = client.post("/api/simulate", files={**upload(FIVE), "plan": (long_stem + ".csv", plan_csv)})
    assert plan.status_code == 200, plan.text
    catalog = client.post("/api/catalog", files={"file": ("é" * 200 + ".tle", STATIONS.read_bytes())})
    assert catalog.status_code == 200, catalog.text
    assert catalog.json()["file"] == "é" * 200 + ".tle" and catalog.json()["objects"] == 90
    bad = client.post("/api/catalog", files={"file": (long_stem + ".tle", b"not a TLE\n")})
    assert bad.status_code == 422 and bad.json()["detail"].startswith(long_stem + ".tle")
    assert "/tmp" not in bad.json()["detail"] and "upload.tle" not in bad.json()["detail"]


def _panicking_cdm() -> bytes:
    """Orekit's example CDM 2 without its first CDRG_R row: part of the optional drag covariance rows,
    on which the ccsds-ndm parser panics (pyo3_runtime.PanicException, a BaseException)."""
    lines = (CDM_DIR / "orekit_CDMExample2.txt").read_text().splitlines(keepends=True)
    first = next(k for k, line in enumerate(lines) if line.startswith("CDRG_R"))
    return "".join(lines[:first] + lines[first + 1:]).encode()


class _ExtensionPanic(BaseException):
    """Stands for pyo3's PanicException: a BaseException, not an Exception."""


def test_a_parser_panic_is_a_one_line_4xx_and_other_base_exceptions_a_json_500(db, monkeypatch):
    """Fuzzing found: the CDM parser's PanicException (a BaseException, raised when part of the optional
    drag/SRP covariance rows is present) escaped every handler: a plain-text 500. A reader's crash on
    an upload is now a JSON 422 naming the file; a BaseException anywhere else a one-line JSON 500, and
    one in a job fails the job (it was left "running")."""
    import spacenav.web.app as web_app
    import spacenav.web.jobs as web_jobs

    with TestClient(create_app(db), raise_server_exceptions=False) as c:
        for endpoint in ("/api/scenario", "/api/simulate"):  # read (the CDM reader copes) or refused, never a 500
            answer = c.post(endpoint, files={"file": ("partial.txt", _panicking_cdm())}, data={"hbr_m": "5"})
            assert answer.status_code in (200, 422), answer.text
            assert answer.headers["content-type"] == "application/json"
            if answer.status_code == 422:
                assert answer.json()["detail"].startswith("partial.txt") and "\n" not in answer.json()["detail"]

        def panic(*args, **kwargs):
            raise _ExtensionPanic("called `Option::unwrap()` on a `None` value")

        monkeypatch.setattr(web_app, "situation_from_files", panic)  # whatever the reader does about it
        answer = c.post("/api/simulate", files=upload(FIVE))
        assert answer.status_code == 422
        assert answer.json() == {"detail": "five_debris.toml: cannot be read: the parser failed (_ExtensionPanic: "
                                           "called `Option::unwrap()` on a `None` value)"}
        monkeypatch.setattr(web_app, "generate_situations", panic)
        internal = c.post("/api/generate", json={})
        assert internal.status_code == 500 and internal.headers["content-type"] == "application/json"
        assert internal.json() == {"detail": "internal error (_ExtensionPanic): called `Option::unwrap()` on a "
                                             "`None` value"}
        monkeypatch.setattr(web_jobs, "optimize", panic)
        job = wait_for(c, c.post("/api/optimize", json={"scenario": scenario_of(c, "five_debris"),
                                                         "agent": "gs"}).json()["id"])
        assert job["status"] == "failed" and job["error"].startswith("internal error (_ExtensionPanic)")
        assert c.get("/api/health").status_code == 200


def _nested_too_deeply(answer, named: str) -> bool:
    """A one-line 422 that names ``named`` (a field or file) first and says the nesting is too deep."""
    detail = answer.json()["detail"]
    return (answer.status_code == 422 and "nested too deeply" in detail and "\n" not in detail
            and named in detail.split(":")[0])


def test_deeply_nested_json_is_a_4xx_naming_the_field(client, monkeypatch):
    """Fuzzing found: JSON nested a few thousand levels deep (``"[" * 5000``) in the ``plan`` field, a JSON
    body or a scenario file was a 500 (RecursionError). It is a 422 naming the field or the file, whether
    the library's reader says so (spacenav.io.scenario.parse_json) or lets the RecursionError through."""
    import spacenav.io.inputs as inputs
    import spacenav.web.app as web_app

    deep = "[" * 5000

    def check() -> None:
        assert _nested_too_deeply(client.post("/api/simulate", files=upload(FIVE), data={"plan": deep}), "plan")
        for endpoint in ("/api/simulate", "/api/optimize"):
            body = client.post(endpoint, content=deep.encode(), headers={"content-type": "application/json"})
            assert _nested_too_deeply(body, "request body"), body.text
        for name, text in (("deep.json", deep), ("deep.toml", "a = " + deep)):
            assert _nested_too_deeply(client.post("/api/scenario", files={"file": (name, text.encode())}), name)
        generate = client.post("/api/generate", content=deep.encode(), headers={"content-type": "application/json"})
        assert 400 <= generate.status_code < 500 and generate.json()["detail"]

    check()

    def raw_json(text: str, source: str):  # the reader before the library's fix: json.loads' RecursionError
        return json.loads(text)

    monkeypatch.setattr(web_app, "parse_json", raw_json)
    monkeypatch.setattr(inputs, "parse_json", raw_json)
    check()
    assert client.get("/api/runs").json()["runs"] == []


def test_an_uploaded_env_is_named_after_the_uploaded_file(client):
    """The .env reader takes the text and the upload's name (spacenav.io.original.loads_env): the
    situation is named after the uploaded file, and a bad field's message names that file."""
    scenario = client.post("/api/scenario", files={"file": ("mine.env", ENV_FILE.read_bytes())})
    assert scenario.status_code == 200, scenario.text
    assert scenario.json()["name"] == "mine" and scenario.json()["scenario"]["name"] == "mine"
    simulated = client.post("/api/simulate", files={"file": ("mine.env", ENV_FILE.read_bytes())})
    assert simulated.status_code == 200 and simulated.json()["name"] == "mine"
    lines = ENV_FILE.read_text().splitlines()
    bad = "\n".join([*lines[:6], "ten", *lines[7:]]) + "\n"  # the protected object's fuel
    refused = client.post("/api/scenario", files={"file": ("mine.env", bad.encode())})
    assert refused.status_code == 422
    assert refused.json()["detail"].startswith("mine.env, field 'protected (PROTECTED, lines 3-7).protected fuel', "
                                               "value 'ten': line 7: not a finite number")
    latin = client.post("/api/scenario", files={"file": ("mine.env", b"6600.9, 6601.1\nosc\n\xff\n")})
    assert latin.status_code == 422
    assert latin.json()["detail"] == "mine.env: not a text file (cannot decode it as UTF-8)"


def test_uploads_and_exports_write_no_temporary_file(client, monkeypatch):
    """Uploads are read from their bytes by the text readers and exports are the writers' text: with
    every tempfile function and Path.write_bytes / write_text failing, each upload and export works,
    and the readers' messages name the upload."""
    import pathlib
    import tempfile

    def no_file(*args, **kwargs):
        raise AssertionError("a temporary file was written")

    for name in ("TemporaryDirectory", "NamedTemporaryFile", "TemporaryFile", "mkstemp", "mkdtemp"):
        monkeypatch.setattr(tempfile, name, no_file)
    monkeypatch.setattr(pathlib.Path, "write_bytes", no_file)
    monkeypatch.setattr(pathlib.Path, "write_text", no_file)
    for path in (FIVE, EXAMPLES / "five_debris.json", ENV_FILE, TERRA, STATIONS):
        answer = client.post("/api/scenario", files=upload(path))
        assert answer.status_code == 200, answer.text
    assert client.post("/api/scenario", files=upload(STATIONS)).json()["catalog"]["objects"] == 90
    for path, mode in ((STATIONS, "error"), (F9_HISTORY, "latest")):
        answer = client.post("/api/catalog", files=upload(path), data={"duplicates": mode})
        assert answer.status_code == 200, answer.text
    history = client.post("/api/catalog", files=upload(F9_HISTORY))
    assert history.status_code == 422
    assert history.json()["detail"].startswith(f"{F9_HISTORY.name}:3, field 'NORAD_CAT_ID', value 62878: ")
    table = ROOT / "tests" / "data" / "original" / "retimed" / "in-plane_all_obj_act.csv"
    for scenario, plan in ((FIVE, FIVE_PLAN), (FIVE, EXAMPLES / "five_debris_plan.csv"), (ENV_FILE, table)):
        answer = client.post("/api/simulate", files={**upload(scenario), "plan": (plan.name, plan.read_bytes())})
        assert answer.status_code == 200, answer.text
        assert answer.json()["plan"]
    broken = client.post("/api/simulate", files={**upload(FIVE), "plan": ("mine.csv", b"a,b\n")})
    assert broken.status_code == 422 and broken.json()["detail"].startswith("mine.csv, field 'header'")
    run_id = answer.json()["run_id"]
    exported = client.get(f"/api/runs/{run_id}/plan.json")
    assert exported.status_code == 200 and plan_from_json_data(json.loads(exported.text))
    opm = client.get(f"/api/runs/{run_id}/plan.opm")
    assert opm.status_code == 200 and opm.text.startswith("CCSDS_OPM_VERS")
    assert client.get(f"/api/runs/{run_id}/plan.opm", params={"mass_kg": "-1"}).status_code == 422


def test_the_api_schema_lists_the_engines_violation_codes():
    import typing

    from spacenav.engine import VIOLATION_CODES
    from spacenav.web import schemas

    assert typing.get_args(schemas.Violation.model_fields["code"].annotation) == VIOLATION_CODES


def test_simulate_gives_the_libraries_2d_validity_warnings(client, tmp_path):
    """The web's simulate answers what spacenav.planning.simulate (and `spacenav simulate`) says of a
    slow encounter: its 2D Pc may be wrong."""
    from spacenav.io.scenario import write_scenario
    from spacenav.planning import simulate
    from tests.test_tca_bruteforce import crossing, protected, situation

    prot, s0 = protected()
    slow = crossing("SLOW", s0, 3000.0, offset_rtn=(40.0, 0.0, 0.0), theta=np.radians(0.02))
    path = tmp_path / "slow.toml"
    write_scenario(situation(prot, [slow], 0.2, 5000.0), path)
    body = client.post("/api/simulate", files=upload(path)).json()
    expected = simulate(Environment(read_scenario(path))).warnings
    assert expected and body["warnings"] == expected


def test_optimize_with_the_nn_agent(client):
    """The learning agent through the web app: listed, planned with, the stored plan reproducing its outcome."""
    assert "nn" in client.get("/api/agents").json()["agents"]
    job = wait_for(client, client.post("/api/optimize", files=upload(FIVE), data={"agent": "nn", "seed": "0"})
                   .json()["id"])
    assert job["status"] == "done", job["error"]
    assert job["agent"] == "nn"
    env = Environment(read_scenario(FIVE))
    assert job["outcome"] == env.evaluate(plan_from_json_data(job["plan"]))[0].to_json_dict()
    assert job["outcome"]["reward"] >= job["outcome_without_maneuver"]["reward"]
