"""Keeping strangers out of the web application (issue 15, item 5): the access token, the loopback
rule of ``spacenav serve``, run-id validation, no CORS, and the security headers (CSP & co.).

The UI under its Content-Security-Policy (no violation, the token prompt) is checked in Chromium by
tests/test_web_e2e.py.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import pytest

from spacenav.web import create_app
from spacenav.web.security import check_exposure, inline_script_hashes, is_loopback

with warnings.catch_warnings():  # starlette's note about httpx 2 (FastAPI's TestClient still uses httpx)
    warnings.filterwarnings("ignore", message="Using `httpx` with `starlette.testclient`")
    from fastapi.testclient import TestClient

ROOT = Path(__file__).resolve().parents[1]
FIVE = ROOT / "examples" / "five_debris.toml"
TOKEN = "s3cret-token-for-tests"
INDEX = ROOT / "src" / "spacenav" / "web" / "static" / "index.html"


@pytest.fixture
def open_client(tmp_path: Path):
    with TestClient(create_app(tmp_path / "runs.sqlite")) as c:
        yield c


@pytest.fixture
def guarded(tmp_path: Path):
    with TestClient(create_app(tmp_path / "runs.sqlite", token=TOKEN)) as c:
        yield c


def bearer(token: str = TOKEN) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


def directives(policy: str) -> dict[str, list[str]]:
    """A Content-Security-Policy as {directive: [sources]}."""
    out = {}
    for part in policy.split(";"):
        name, *sources = part.split()
        out[name] = sources
    return out


# ----------------------------------------------------------------------------- the token

#: One request per /api route (an unknown run id is fine: the token is checked first).
API_REQUESTS = [
    ("GET", "/api/health"), ("GET", "/api/agents"), ("GET", "/api/examples"), ("GET", "/api/examples/five_debris"),
    ("POST", "/api/generate"), ("POST", "/api/scenario"), ("POST", "/api/catalog"), ("POST", "/api/simulate"),
    ("POST", "/api/optimize"), ("GET", "/api/jobs/" + "0" * 32), ("GET", "/api/runs"), ("GET", "/api/runs/" + "0" * 32),
    ("GET", "/api/runs/" + "0" * 32 + "/plan.json"), ("GET", "/api/runs/" + "0" * 32 + "/plan.opm"),
    ("GET", "/api/nonexistent"),
]


def test_with_a_token_every_api_route_needs_it(guarded):
    for method, path in API_REQUESTS:
        for headers in ({}, bearer("wrong"), {"Authorization": TOKEN}, {"Authorization": f"Basic {TOKEN}"}):
            answer = guarded.request(method, path, headers=headers)
            assert answer.status_code == 401, (method, path, headers, answer.text)
            assert answer.headers["www-authenticate"] == "Bearer"
            assert "Authorization: Bearer" in answer.json()["detail"]
    assert guarded.get("/api/health", headers=bearer()).json()["status"] == "ok"
    simulated = guarded.post("/api/simulate", files={"file": (FIVE.name, FIVE.read_bytes())}, headers=bearer())
    assert simulated.status_code == 200
    run_id = simulated.json()["run_id"]
    assert guarded.get(f"/api/runs/{run_id}", headers=bearer()).status_code == 200
    assert guarded.get(f"/api/runs/{run_id}").status_code == 401
    assert guarded.get(f"/api/runs/{run_id}/plan.json").status_code == 401


def test_with_a_token_the_page_and_its_assets_load_without_it(guarded, open_client):
    for path in ("/", "/static/app.js", "/static/style.css", "/docs", "/openapi.json"):
        assert guarded.get(path).status_code == 200, path
    spec = guarded.get("/openapi.json").json()  # /docs offers the token (its Authorize button)
    assert spec["components"]["securitySchemes"] == {"HTTPBearer": {"type": "http", "scheme": "bearer"}}
    assert spec["paths"]["/api/runs"]["get"]["security"] == [{"HTTPBearer": []}]
    assert "securitySchemes" not in open_client.get("/openapi.json").json().get("components", {})


def test_without_a_token_the_api_stays_open(open_client):
    assert open_client.get("/api/health").status_code == 200
    assert open_client.get("/api/runs").status_code == 200


def test_serve_refuses_a_non_loopback_address_without_a_token(tmp_path):
    from typer.testing import CliRunner

    from spacenav.cli.main import app

    for host in ("127.0.0.1", "::1", "localhost", "127.0.0.2"):
        assert is_loopback(host) and check_exposure(host, None) is None
    for host in ("0.0.0.0", "::", "192.168.1.10", "example.org"):
        assert not is_loopback(host)
        check_exposure(host, TOKEN)  # with a token: allowed
    runner = CliRunner()
    db = tmp_path / "runs.sqlite"
    refused = runner.invoke(app, ["serve", "--host", "0.0.0.0", "--db", str(db)], env={"SPACENAV_TOKEN": None})
    assert refused.exit_code == 2
    lines = refused.stderr.strip().splitlines()
    assert lines == ["spacenav: error: field '--host', value '0.0.0.0': serving beyond this machine needs an access "
                     "token: give --token or set SPACENAV_TOKEN"]
    blank = runner.invoke(app, ["serve", "--host", "0.0.0.0", "--db", str(db)], env={"SPACENAV_TOKEN": "a b"})
    assert blank.exit_code == 2 and "--token" in blank.stderr
    assert not db.exists()  # refused before anything was opened


# ----------------------------------------------------------------------------- ids

BAD_IDS = ["nope", "0" * 31, "0" * 33, "0" * 31 + "G", ("A" * 32), "..%2F..%2Fetc%2Fpasswd", "%2E%2E",
           "' OR '1'='1", "0%27%20OR%201%3D1%20--", "%00", "x" * 5000]


def test_every_route_taking_a_run_id_refuses_a_malformed_one(open_client):
    simulated = open_client.post("/api/simulate", files={"file": (FIVE.name, FIVE.read_bytes())}).json()
    good = simulated["run_id"]
    assert re.fullmatch(r"[0-9a-f]{32}", good)
    templates = ("/api/jobs/{}", "/api/runs/{}", "/api/runs/{}/plan.json", "/api/runs/{}/plan.opm")
    for template in templates:
        assert open_client.get(template.format(good)).status_code == 200, template
        for bad in BAD_IDS:
            answer = open_client.get(template.format(bad))
            assert answer.status_code in (404, 422), (template, bad, answer.status_code)
            assert answer.headers["content-type"] == "application/json"
            detail = answer.json()["detail"]
            assert len(detail) < 200 and "\n" not in detail
            assert "etc/passwd" not in detail or "32 lowercase hex digits" in detail
    assert open_client.get(f"/api/runs/{'0' * 32}").status_code == 404  # well formed, unknown
    bad_key = open_client.get("/api/runs", params={"situation": "' OR 1=1 --"})
    assert bad_key.status_code == 422 and "situation" in bad_key.json()["detail"]
    assert len(open_client.get("/api/runs").json()["runs"]) == 1


# ----------------------------------------------------------------------------- CORS and headers

def test_no_cors_headers_are_sent(open_client):
    evil = {"Origin": "http://evil.example"}
    for answer in (open_client.get("/api/runs", headers=evil), open_client.get("/", headers=evil),
                   open_client.options("/api/simulate", headers={**evil, "Access-Control-Request-Method": "POST"}),
                   open_client.post("/api/generate", json={}, headers=evil)):
        assert not [h for h in answer.headers if h.lower().startswith("access-control-")], answer.headers


def test_the_page_static_files_and_api_answers_carry_a_strict_policy(open_client):
    page = open_client.get("/")
    (importmap,) = inline_script_hashes(INDEX.read_text())  # the page's one inline script, by its hash
    for answer in (page, open_client.get("/static/app.js"), open_client.get("/static/style.css"),
                   open_client.get("/api/health"), open_client.get("/api/runs/nope"),
                   open_client.post("/api/simulate", content=b"x", headers={"content-type": "text/plain"})):
        assert answer.headers["x-content-type-options"] == "nosniff"
        assert answer.headers["x-frame-options"] == "DENY"
        assert answer.headers["referrer-policy"] == "no-referrer"
        policy = directives(answer.headers["content-security-policy"])
        assert policy["default-src"] == ["'self'"] and policy["connect-src"] == ["'self'"]
        assert policy["script-src"] == ["'self'", importmap]
        assert policy["style-src"] == ["'self'"] and policy["img-src"] == ["'self'", "data:"]
        assert policy["frame-ancestors"] == ["'none'"] and policy["object-src"] == ["'none'"]
        assert not any("unsafe" in s for sources in policy.values() for s in sources)
    # the page's inline code is only the import map; styles and scripts are files
    assert page.text.count("<script") == 2 and 'type="importmap"' in page.text
    assert "<style" not in page.text and " style=" not in page.text
    assert not re.search(r"\son[a-z]+=", page.text)  # no inline event handlers


def test_the_api_docs_get_their_own_policy(open_client):
    for path in ("/docs", "/redoc", "/docs/oauth2-redirect"):
        answer = open_client.get(path)
        policy = directives(answer.headers["content-security-policy"])
        hashes = inline_script_hashes(answer.text)
        assert policy["script-src"] == ["'self'", *hashes], path  # inline scripts by hash, never unsafe-inline
        assert policy["default-src"] == ["'self'"] and policy["frame-ancestors"] == ["'none'"]
        assert answer.headers["x-frame-options"] == "DENY"
    assert len(inline_script_hashes(open_client.get("/docs").text)) == 1  # Swagger UI's start-up script
