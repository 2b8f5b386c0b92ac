"""End-to-end test of the web UI in a real headless Chromium (Debian's package), driven by Playwright.

The real application (``spacenav.web.create_app`` on a temporary SQLite file) runs under uvicorn in a
thread on a free 127.0.0.1 port. The browser loads the page, loads the bundled example, plays the
approach to a dangerous TCA (alert and collision effect), runs an agent as a background job, selects
its plan and checks the after-table, the result values, the 3D canvas (WebGL pixels, software GL) and
the 2D views. Screenshots go to the test's tmp dir, and also to ``$SPACENAV_SCREENSHOTS`` when set
(``SPACENAV_SCREENSHOTS=docs/figures pytest tests/test_web_e2e.py`` makes the figures of docs/ui.md).

Chromium comes from Debian (``apt-get install chromium``: ``make browser``, run by ``make test`` and
``.ci/run``); Playwright's own browser download is not used. Without /usr/bin/chromium the test fails
under CI=true and is skipped elsewhere.
"""

from __future__ import annotations

import base64
import contextlib
import io
import json
import os
import shutil
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = os.environ.get("SPACENAV_CHROMIUM", "/usr/bin/chromium")
#: Closed network: no background or update traffic; software WebGL (SwiftShader) without a GPU.
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]
VIEWPORT = {"width": 1600, "height": 1000}
EXAMPLE = "five_debris"
AGENT = "gs"  # the grid search: well under a second on the example
BACKGROUND = np.array([2, 4, 10]) / 255  # the 3D view's clear colour (#02040a)


def _browser_missing(reason: str) -> None:
    message = f"{reason}: the web UI's end-to-end test needs Debian's Chromium (`make browser` installs it)"
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(message)
    pytest.skip(message)


@pytest.fixture(scope="module")
def sync_playwright():
    if not (Path(CHROMIUM).is_file() and os.access(CHROMIUM, os.X_OK)):
        _browser_missing(f"{CHROMIUM} not found")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _browser_missing("the playwright package is not installed (pip install -e '.[dev]')")
    return sync_playwright


@contextlib.contextmanager
def _serve(app):
    """``app`` under uvicorn on a free loopback port, in a background thread: its base URL."""
    import uvicorn

    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        if not thread.is_alive() or time.monotonic() > deadline:
            raise RuntimeError("the web application did not start")
        time.sleep(0.05)
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join(timeout=15)
        sock.close()


@pytest.fixture(scope="module")
def base_url(tmp_path_factory):
    """The real application (no token) on a free loopback port."""
    from spacenav.web import create_app

    with _serve(create_app(tmp_path_factory.mktemp("web") / "runs.sqlite")) as url:
        yield url


#: Collects the page's Content-Security-Policy violations (the DOM event; Chromium also logs them).
_CSP_WATCH = """
window.__cspViolations = [];
document.addEventListener("securitypolicyviolation", (e) => {
  const where = `${e.sourceFile}:${e.lineNumber}`;
  window.__cspViolations.push(`${e.violatedDirective} blocked ${e.blockedURI || "inline"} (${where})`);
});
"""


def _watch_csp(page) -> list[str]:
    """Record every CSP violation of ``page`` (from now on); read them with :func:`_csp_violations`."""
    logged: list[str] = []
    page.add_init_script(_CSP_WATCH)
    page.on("console", lambda msg: logged.append(msg.text) if "Content Security Policy" in msg.text else None)
    return logged


def _csp_violations(page, logged: list[str]) -> list[str]:
    return logged + page.evaluate("window.__cspViolations || []")


def _wait_for(page, expression: str, timeout: float = 60_000) -> None:
    """Wait until the JavaScript ``expression`` is true in ``page``. Playwright's own
    ``wait_for_function`` compiles its predicate with ``new Function``, which the page's policy
    forbids (no 'unsafe-eval'); ``page.evaluate`` goes through the DevTools protocol instead."""
    deadline = time.monotonic() + timeout / 1000
    while not page.evaluate(expression):
        if time.monotonic() > deadline:
            raise AssertionError(f"not true after {timeout / 1000:g} s: {expression}")
        time.sleep(0.05)


def _png(data: bytes) -> np.ndarray:
    """(H, W, 3) floats in [0, 1] from PNG bytes."""
    import matplotlib.image

    return matplotlib.image.imread(io.BytesIO(data), format="png")[..., :3]


def _canvas_pixels(page) -> np.ndarray:
    """The WebGL drawing buffer of #canvas3d itself (preserveDrawingBuffer), not the DOM above it."""
    url = page.eval_on_selector("#canvas3d", "c => c.toDataURL('image/png')")
    return _png(base64.b64decode(url.split(",", 1)[1]))


def _share_not_background(pixels: np.ndarray) -> float:
    return float((np.abs(pixels - BACKGROUND).max(axis=-1) > 0.06).mean())


def _red_pixels(pixels: np.ndarray) -> int:
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return int(((r > 0.55) & (g < 0.35) & (b < 0.35)).sum())


def _cyan_pixels(pixels: np.ndarray) -> int:
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return int(((r < 0.35) & (g > 0.6) & (b > 0.7)).sum())


def _canvas2d_ink(page, selector: str) -> float:
    """Share of painted pixels of a 2D canvas (its own bitmap: alpha > 0)."""
    url = page.eval_on_selector(selector, "c => c.toDataURL('image/png')")
    import matplotlib.image

    rgba = matplotlib.image.imread(io.BytesIO(base64.b64decode(url.split(",", 1)[1])), format="png")
    return float((rgba[..., 3] > 0).mean())


class Shots:
    """Screenshots into the tmp dir, copied to $SPACENAV_SCREENSHOTS when set."""

    def __init__(self, tmp: Path) -> None:
        self.tmp = tmp
        target = os.environ.get("SPACENAV_SCREENSHOTS")
        self.target = Path(target) if target else None
        if self.target:
            self.target.mkdir(parents=True, exist_ok=True)

    def take(self, page, name: str, selector: str | None = None) -> Path:
        path = self.tmp / f"ui_{name}.png"
        if selector:
            page.locator(selector).screenshot(path=str(path))
        else:
            page.screenshot(path=str(path))
        if self.target:
            shutil.copyfile(path, self.target / path.name)
        return path


def test_ui_end_to_end(sync_playwright, base_url, tmp_path):
    shots = Shots(tmp_path)
    errors: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport=VIEWPORT)
            page.on("pageerror", lambda err: errors.append(f"page error: {err}"))
            page.on("console", lambda msg: errors.append(f"console: {msg.text}") if msg.type == "error" else None)
            page.set_default_timeout(60_000)
            csp = _watch_csp(page)

            # the page, its assets (no CDN: every request goes to our server) and the lists
            requests: list[str] = []
            page.on("request", lambda req: requests.append(req.url))
            page.goto(base_url + "/")
            page.wait_for_selector("body[data-ready=true]")
            assert all(u.startswith((base_url, "data:", "blob:")) for u in requests), requests
            assert page.locator("#webgl-error").is_hidden(), page.locator("#webgl-error").text_content()
            options = page.eval_on_selector_all("#example-select option", "os => os.map(o => o.value)")
            assert EXAMPLE in options
            assert AGENT in page.eval_on_selector_all("#agent-select option", "os => os.map(o => o.value)")

            # load the bundled example: conjunction table, alert banner, 3D scene
            page.select_option("#example-select", EXAMPLE)
            page.click("#load-example")
            page.wait_for_selector(f"body[data-scenario={EXAMPLE}]")
            before = page.locator("#before-table tbody tr[data-object]")
            assert before.count() == 5
            assert page.locator("#before-table tbody tr[data-level=red]").count() == 5
            banner = page.locator("#alert-banner")
            assert banner.is_visible()
            assert banner.get_attribute("data-level") == "danger"
            assert "above the Pc threshold" in banner.text_content()
            assert page.locator("#plans-list li").count() == 1  # the no-maneuver baseline
            page.wait_for_timeout(500)
            pixels = _canvas_pixels(page)
            assert pixels.shape[0] > 300 and pixels.shape[1] > 500
            share = _share_not_background(pixels)
            assert share > 0.15, f"3D canvas nearly blank: {share:.1%} non-background pixels"
            assert len(np.unique((pixels * 15).round().reshape(-1, 3), axis=0)) > 50  # shading, not a flat fill
            red_before = _red_pixels(pixels)
            assert _canvas2d_ink(page, "#distance-plot") > 0.02
            assert _canvas2d_ink(page, "#bplane-plot") > 0.02
            shots.take(page, "situation")

            # playback to the next dangerous TCA: the alert and the collision effect
            page.click("#next-tca")
            alert = page.locator("#tca-alert[data-active=danger]")
            alert.wait_for(state="visible", timeout=30_000)
            text = alert.text_content()
            assert "above threshold" in text and "at TCA" in text, text
            assert page.locator("#view3d").get_attribute("data-collision")
            page.wait_for_timeout(300)
            red_alert = _red_pixels(_canvas_pixels(page))
            assert red_alert > red_before + 200, (red_before, red_alert)
            shots.take(page, "alert")
            page.click("#play-button")  # pause
            assert page.locator("#play-button").get_attribute("data-playing") == "false"

            # an agent as a background job: progress, then the plan in the list
            page.select_option("#agent-select", AGENT)
            page.fill("#seed-input", "0")
            page.click("#run-agent")
            page.wait_for_selector("#jobs-list li[data-status]")
            page.wait_for_selector("#jobs-list li[data-status=done]", timeout=60_000)
            plan_item = page.locator("#plans-list li:not([data-run-id=baseline])")
            plan_item.first.wait_for(state="visible")
            assert plan_item.count() == 1
            plan_item.first.click()
            page.wait_for_selector("#plans-list li.selected:not([data-run-id=baseline])")

            # after-table, result values, burn
            after = page.locator("#after-table tbody tr[data-object]")
            after.first.wait_for(state="visible")
            assert after.count() >= 1
            pc_before = float(page.get_attribute("#result-total-pc-before", "data-value"))
            pc_after = float(page.get_attribute("#result-total-pc-after", "data-value"))
            assert pc_after < pc_before / 100, (pc_before, pc_after)
            threshold = 1e-4
            assert pc_after < threshold
            assert page.locator("#after-table tbody tr[data-level=red]").count() == 0
            assert page.locator("#burns-table tbody tr td.num").count() == 3  # one impulse: R, T, N

            # the plan's trajectory in 3D: the maneuvered track (cyan) drawn, canvas not blank
            page.wait_for_timeout(500)
            pixels = _canvas_pixels(page)
            share = _share_not_background(pixels)
            assert share > 0.15, f"3D canvas nearly blank: {share:.1%} non-background pixels"
            assert _cyan_pixels(pixels) > 100

            # b-plane of a conjunction kept by the plan: before and after points
            after.first.click()
            page.wait_for_timeout(300)
            assert _canvas2d_ink(page, "#bplane-plot") > 0.02
            shots.take(page, "plan")
            shots.take(page, "views2d", "#views2d")

            # export links of the selected plan
            exports = page.locator("#plans-list li.selected .exports a")
            hrefs = {a.get_attribute("data-format"): a.get_attribute("href") for a in exports.all()}
            assert set(hrefs) == {"json", "opm"}
            plan_json = page.request.get(base_url + hrefs["json"])
            assert plan_json.ok and "dv_rtn_mps" in plan_json.text()
            opm = page.request.get(base_url + hrefs["opm"])
            assert opm.ok and "CCSDS_OPM_VERS" in opm.text()

            # the min-dv objective from the Agents panel: the cheapest plan that brings the Pc to 1e-5
            page.select_option("#objective-select", "min-dv")
            page.fill("#pc-max-input", "1e-5")
            page.select_option("#agent-select", "auto")
            page.click("#run-agent")
            _wait_for(page, "document.querySelectorAll('#jobs-list li[data-status=done]').length === 2",
                                   timeout=60_000)
            _wait_for(page, "document.querySelectorAll('#plans-list li:not([data-run-id=baseline])').length"
                                   " === 2", timeout=10_000)
            plans = page.locator("#plans-list li:not([data-run-id=baseline])")
            after_pcs = []
            for k in range(2):
                run_id = plans.nth(k).get_attribute("data-run-id")
                plans.nth(k).click()
                page.wait_for_selector(f"#plans-list li.selected[data-run-id='{run_id}']")
                page.wait_for_timeout(300)
                after_pcs.append(float(page.get_attribute("#result-total-pc-after", "data-value")))
            assert min(after_pcs) <= 1e-5, after_pcs

            # a bad upload shows the server's message in the error banner
            page.set_input_files("#upload-input", files=[{
                "name": "broken.toml", "mimeType": "text/plain", "buffer": b"schema_version = 1\nname = 3\n[[[",
            }])
            page.wait_for_selector("#error-banner:not([hidden])")
            assert "broken.toml" in page.text_content("#error-text")
            assert page.locator("#token-form").is_hidden()  # an open server never asks for a token
            assert not _csp_violations(page, csp)  # everything above ran under the page's strict policy
        finally:
            browser.close()
    unexpected = [e for e in errors if "GPU stall" not in e and "HTTP 4" not in e and "status of 4" not in e]
    assert not unexpected, unexpected


def test_ui_lists_only_the_plans_made_for_the_situation_shown(sync_playwright, base_url):
    """Issue 14, bug 1: plans were matched to the situation by name. Generate seed 0 with 10 objects,
    run gs, generate seed 0 with 20 objects (the same name, gen-0-0): the 10-object plan was listed,
    and showed "total Pc 7.56e-5, below the threshold" over 15 red conjunctions. Now runs are keyed by
    a hash of the situation's content: no plan is listed for the 20 objects, and generating the 10
    again lists it again."""
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport=VIEWPORT)
            page.set_default_timeout(60_000)
            page.goto(base_url + "/")
            page.wait_for_selector("body[data-ready=true]")

            def generate(objects: int) -> str:
                before = page.get_attribute("body", "data-situation") or ""
                page.fill("#gen-seed", "0")
                page.fill("#gen-objects", str(objects))
                page.click("#generate")
                _wait_for(page, f"document.body.dataset.situation && document.body.dataset.situation !== "
                                       f"'{before}'")
                page.wait_for_selector("body[data-scenario=gen-0-0]")
                page.wait_for_timeout(300)  # the run list is fetched after the situation is shown
                return page.get_attribute("body", "data-situation")

            plans = "#plans-list li:not([data-run-id=baseline])"
            ten = generate(10)
            page.select_option("#objective-select", "reward")
            page.select_option("#agent-select", AGENT)
            page.click("#run-agent")
            page.wait_for_selector("#jobs-list li[data-status=done]", timeout=60_000)
            page.locator(plans).first.wait_for(state="visible")
            assert page.locator(plans).count() == 1
            twenty = generate(20)
            assert twenty != ten
            assert page.locator("#before-table tbody tr[data-object]").count() >= 15
            assert page.locator(plans).count() == 0
            assert generate(10) == ten
            page.locator(plans).first.wait_for(state="visible")
            assert page.locator(plans).count() == 1
        finally:
            browser.close()


def test_api_docs_render_with_the_network_cut(sync_playwright, base_url):
    """Issue 14, item 4: /docs loaded Swagger UI from a CDN and was blank offline. Every request that
    does not go to our server is refused here (a cut network): /docs renders the API without asking for
    anything else, /redoc renders it too."""
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport=VIEWPORT)
            page.set_default_timeout(30_000)
            outside: list[str] = []

            def only_our_server(route):
                if route.request.url.startswith(base_url):
                    route.continue_()
                else:
                    outside.append(route.request.url)
                    route.abort("internetdisconnected")

            page.route("**/*", only_our_server)
            csp = _watch_csp(page)
            page.goto(base_url + "/docs")
            page.wait_for_selector(".swagger-ui .info .title")
            assert "SpaceNav" in page.text_content(".swagger-ui .info .title")
            page.wait_for_selector(".opblock-summary-path[data-path='/api/optimize']")
            assert not outside, outside
            # ReDoc renders too; its only request out is the "API docs by Redocly" footer logo
            page.goto(base_url + "/redoc")
            page.wait_for_selector("h1:has-text('SpaceNav')")
            assert all(u.startswith("https://cdn.redoc.ly/redoc/logo") for u in outside), outside
            violations = _csp_violations(page, csp)  # under their own policy: only the outside logo is refused
            assert all("cdn.redoc.ly" in v for v in violations), violations
        finally:
            browser.close()


# ----------------------------------------------------------------------------- issue 14: a new user's review

SMALL_SCREEN = {"width": 1280, "height": 720}
DATA = Path(__file__).parent / "data"


@contextlib.contextmanager
def _page(sync_playwright, base_url, viewport=SMALL_SCREEN):
    """A fresh page of the UI (ready), and the JavaScript errors it raised (checked empty at the end)."""
    errors: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport=viewport)
            page.on("pageerror", lambda err: errors.append(f"page error: {err}"))
            page.set_default_timeout(60_000)
            csp = _watch_csp(page)
            page.goto(base_url + "/")
            page.wait_for_selector("body[data-ready=true]")
            yield page
            errors.extend(f"CSP: {v}" for v in _csp_violations(page, csp))
        finally:
            browser.close()
    assert not errors, errors


def _example(base_url: str, name: str = EXAMPLE) -> dict:
    import urllib.request

    with urllib.request.urlopen(f"{base_url}/api/examples/{name}") as answer:
        return json.load(answer)["scenario"]


def _upload(page, name: str, data: bytes) -> None:
    page.set_input_files("#upload-input", files=[{"name": name, "mimeType": "text/plain", "buffer": data}])


def _open_json(page, scenario: dict, name: str) -> None:
    """Upload a native scenario dict as a JSON file and wait until it is shown."""
    scenario = {**scenario, "name": name}
    _upload(page, f"{name}.json", json.dumps(scenario).encode())
    page.wait_for_selector(f"body[data-scenario='{name}']")


def _run(page, agent: str = AGENT, done: int = 1):
    """Run the agent, wait for the ``done``-th finished job of this page (done or unmitigated) and its
    plan in the list (the module's server may list plans of earlier tests for the same situation);
    returns the new plan's list item."""
    plans = "#plans-list li:not([data-run-id=baseline])"
    listed = page.locator(plans).count()
    page.select_option("#agent-select", agent)
    page.click("#run-agent")
    _wait_for(page, "document.querySelectorAll('#jobs-list li[data-status=done], "
                           f"#jobs-list li[data-status=unmitigated]').length === {done}", timeout=60_000)
    _wait_for(page, f"document.querySelectorAll('{plans}').length > {listed}")
    return page.locator(plans).last  # the list is oldest first


def _boxes_apart(boxes: list[dict]) -> list[tuple]:
    """The pairs of boxes {x, y, w|width, h|height} that overlap."""
    def span(b):
        return b["x"], b["y"], b.get("w", b.get("width")), b.get("h", b.get("height"))
    out = []
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            ax, ay, aw, ah = span(a)
            bx, by, bw, bh = span(b)
            if ax < bx + bw - 0.5 and bx < ax + aw - 0.5 and ay < by + bh - 0.5 and by < ay + ah - 0.5:
                out.append((a, b))
    return out


def test_the_alert_banner_says_what_the_selected_plan_does(sync_playwright, base_url):
    """Issue 14, item 11: the banner stayed red when the selected plan cleared every conjunction, was red
    for a situation with every conjunction below the threshold, and an unmitigated plan looked like a
    success. Now: a plan that clears the situation turns it green and says so; a plan that does not (a 1 mm/s
    dv cap) says "NOT mitigated", names the conjunctions still above the threshold and the verdict's reason;
    conjunctions all below the threshold are amber (their total above it) or green, never red."""
    with _page(sync_playwright, base_url) as page:
        banner = page.locator("#alert-banner")
        page.click("#load-example")
        page.wait_for_selector(f"body[data-scenario={EXAMPLE}]")
        assert banner.get_attribute("data-level") == "danger"
        _run(page).click()
        page.wait_for_selector("#alert-banner[data-level=ok]")
        text = banner.text_content()
        assert "Mitigated" in text and "clears every conjunction" in text and "ALERT" not in text, text

        capped = _example(base_url)
        capped["requirements"]["max_dv_per_impulse_mps"] = 0.001
        _open_json(page, capped, "capped")
        plan = _run(page, done=2)
        assert plan.get_attribute("data-status") == "unmitigated"
        assert "not mitigated" in plan.text_content()
        plan.click()
        page.wait_for_selector("#plans-list li.selected[data-status=unmitigated]")
        page.wait_for_selector("#alert-banner[data-level=danger]")
        text = banner.text_content()
        assert "NOT mitigated" in text and "Mitigated —" not in text, text
        assert all(f"DEBRIS{k} (TCA" in text for k in range(5)), text
        assert "dv cap" in text, text

        quiet = _example(base_url)
        quiet["requirements"]["thresholds"]["pc"] = 6e-3  # each Pc ~5e-3 is below; their total 2.5e-2 is not
        _open_json(page, quiet, "below_threshold")
        assert page.locator("#before-table tbody tr[data-level=red]").count() == 0
        assert banner.get_attribute("data-level") == "caution"
        assert "No conjunction is above the Pc threshold" in banner.text_content()
        quiet["requirements"]["thresholds"]["pc"] = 0.05
        _open_json(page, quiet, "far_below_threshold")
        assert banner.get_attribute("data-level") == "ok"


def test_the_error_bar_does_not_look_like_the_alert_bar(sync_playwright, base_url):
    """Issue 14, item 11: a refused upload's error bar and the situation's red alert bar looked alike
    (both dark red bands). The error bar is a slate box with a dashed outline and an "Input error" tag."""
    with _page(sync_playwright, base_url) as page:
        page.click("#load-example")
        page.wait_for_selector(f"body[data-scenario={EXAMPLE}]")
        _upload(page, "broken.toml", b"name = [")
        page.wait_for_selector("#error-banner:not([hidden])")
        assert page.locator("#alert-banner[data-level=danger]").is_visible()
        assert page.text_content("#error-label") == "Input error"
        style = "e => { const s = getComputedStyle(e); return [s.backgroundColor, s.borderTopStyle] }"
        error = page.eval_on_selector("#error-banner", style)
        alert = page.eval_on_selector("#alert-banner", style)
        assert error[0] != alert[0] and error[1] == "dashed" and alert[1] != "dashed", (error, alert)

        def rgb(css: str) -> np.ndarray:
            return np.array([float(x) for x in css[css.index("(") + 1:css.index(")")].split(",")[:3]])
        assert np.abs(rgb(error[0]) - rgb(alert[0])).sum() > 80, (error, alert)  # far apart, not two reds


def test_conjunction_tables_sort_by_pc_most_dangerous_first(sync_playwright, base_url):
    """Issue 14, item 11: the tables were in TCA order. They open sorted by Pc, highest first; a click on a
    header sorts by that column, a second click reverses it."""
    with _page(sync_playwright, base_url) as page:
        page.fill("#gen-objects", "20")
        page.click("#generate")
        page.wait_for_selector("body[data-scenario=gen-0-0]")

        def column(attribute: str) -> list[float]:
            return [float(x) for x in page.eval_on_selector_all(
                "#before-table tbody tr[data-object]", f"rows => rows.map(r => r.dataset.{attribute})")]
        pcs = column("pc")
        assert len(pcs) >= 15 and pcs == sorted(pcs, reverse=True) and pcs != column("pc")[::-1]
        assert page.get_attribute("#before-table th[data-sort=pc]", "aria-sort") == "descending"
        page.click("#before-table th[data-sort=tca]")
        assert column("tca") == sorted(column("tca"))
        assert page.get_attribute("#before-table th[data-sort=tca]", "aria-sort") == "ascending"
        page.click("#before-table th[data-sort=tca]")
        assert column("tca") == sorted(column("tca"), reverse=True)
        page.click("#before-table th[data-sort=pc]")
        assert column("pc") == pcs

        _run(page).click()
        after = [float(x) for x in page.eval_on_selector_all("#after-table tbody tr[data-object]",
                                                             "rows => rows.map(r => r.dataset.pc)")]
        assert len(after) >= 2 and after == sorted(after, reverse=True)


def test_the_layout_works_at_1280_by_720(sync_playwright, base_url):
    """Issue 14, item 11: at 1280 x 720 the playback row ran out of the center column (the time label cut
    off, "next TCA »" broken over three lines). Every essential control is inside the window and its
    column, the panels and the playback controls do not overlap, the tables fit their panel."""
    with _page(sync_playwright, base_url) as page:
        page.fill("#gen-objects", "20")
        page.click("#generate")
        page.wait_for_selector("body[data-scenario=gen-0-0]")
        page.wait_for_timeout(300)

        def box(selector: str) -> dict:
            return page.eval_on_selector(selector, "e => e.getBoundingClientRect().toJSON()")
        essential = ["#alert-banner", "#example-select", "#load-example", "#upload-input", "#generate",
                     "#agent-select", "#run-agent", "#plans-list li", "#canvas3d", "#play-button", "#time-slider",
                     "#next-tca", "#speed-select", "#time-label", "#distance-plot", "#bplane-plot",
                     "#before-table thead"]
        for selector in essential:
            b = box(selector)
            assert b["width"] > 0 and b["height"] > 0, selector
            assert b["left"] >= 0 and b["top"] >= 0 and b["right"] <= 1280 and b["bottom"] <= 720, (selector, b)
        assert box("#time-slider")["width"] >= 120
        center = box("#center")
        for selector in ("#play-button", "#time-slider", "#next-tca", "#speed-select", "#time-label"):
            b = box(selector)  # inside the center column, not cut by the 3D view's right edge
            assert center["left"] <= b["left"] and b["right"] <= center["right"] + 0.5, (selector, b, center)
        assert box("#next-tca")["height"] <= 32  # its text on one line
        assert not _boxes_apart([box(s) for s in ("#left", "#center", "#right")])
        assert not _boxes_apart([box(s) for s in ("#play-button", "#time-slider", "#next-tca", "#speed-select",
                                                  "#time-label")])
        assert not _boxes_apart([box(s) for s in ("#view3d", "#playback", "#views2d")])
        right = box("#right")
        for selector in ("#before-table", "#before-table tbody tr:first-child td:last-child"):
            assert box(selector)["right"] <= right["right"] + 0.5, selector  # the Pc column is in the panel
        label = page.eval_on_selector("#time-label", "e => [e.scrollWidth, e.clientWidth]")
        assert label[0] <= label[1] + 1, label  # the time label is not cut


def _visible_3d_labels(page) -> list[dict]:
    return page.eval_on_selector_all(
        "#labels3d div", "ds => ds.filter(d => getComputedStyle(d).display !== 'none')"
        ".map(d => ({text: d.textContent, ...d.getBoundingClientRect().toJSON()}))")


def test_3d_labels_do_not_pile_up_with_20_objects(sync_playwright, base_url):
    """Issue 14, item 6: with 20 generated objects the 3D view's labels piled up and were clipped at its
    right edge. They are placed around their points without overlaps (the most dangerous first, at most six
    conjunctions unless hovered), inside the view, clear of its legend — also after turning the camera."""
    with _page(sync_playwright, base_url) as page:
        page.fill("#gen-objects", "20")
        page.click("#generate")
        page.wait_for_selector("body[data-scenario=gen-0-0]")
        page.wait_for_timeout(500)
        view = page.eval_on_selector("#view3d", "e => e.getBoundingClientRect().toJSON()")
        legend = page.eval_on_selector("#legend3d", "e => e.getBoundingClientRect().toJSON()")
        for _ in range(3):  # three camera positions
            labels = _visible_3d_labels(page)
            assert len(labels) >= 3, labels
            assert sum("Pc" in b["text"] for b in labels) <= 6
            assert not _boxes_apart(labels), _boxes_apart(labels)
            for b in labels:
                assert view["left"] <= b["left"] and b["right"] <= view["right"], b
                assert view["top"] <= b["top"] and b["bottom"] <= view["bottom"], b
                assert not _boxes_apart([b, legend]), (b, legend)
            page.click("#next-tca")  # turns the camera to the next dangerous conjunction
            page.click("#play-button")
            page.wait_for_timeout(400)


def test_bplane_labels_do_not_collide_for_an_elongated_covariance(sync_playwright, base_url):
    """Issue 14, item 6: the b-plane's labels (σ levels, HBR, miss points, axes, legend) collided for an
    elongated covariance. They are placed without overlaps inside the canvas; those with no room are left
    out (the canvas lists where each went: data-labels)."""
    elongated = _example(base_url)
    for body in (elongated["protected"], *elongated["objects"]):
        body["uncertainty"]["sigma_rtn_m"] = [20.0, 6000.0, 20.0]
    with _page(sync_playwright, base_url) as page:
        _open_json(page, elongated, "elongated")
        rows = page.locator("#before-table tbody tr[data-object]")
        for k in range(rows.count()):
            rows.nth(k).click()
            page.wait_for_timeout(250)
            placed = page.get_attribute("#bplane-plot", "data-labels")
            assert placed, "the b-plane does not say where its labels are"
            labels = json.loads(placed)
            texts = [b["text"] for b in labels]
            assert "before" in texts and any(t.startswith("HBR") for t in texts), texts
            assert not _boxes_apart(labels), _boxes_apart(labels)
            width, height = page.eval_on_selector("#bplane-plot", "c => [c.clientWidth, c.clientHeight]")
            for b in labels:
                assert b["x"] >= 0 and b["x"] + b["w"] <= width + 0.5, b
                assert b["y"] >= 0 and b["y"] + b["h"] <= height + 0.5, b
        sigma = next(t for t in texts if t.endswith("(1/2/3\u03c3)"))  # the legend says it whole
        assert "km" in sigma.split("\u00d7")[0] and " m " in sigma.split("\u00d7")[1], sigma  # km by m: elongated


def test_a_cdm_shows_its_own_numbers_and_asks_for_a_missing_hbr(sync_playwright, base_url):
    """Issue 14, item 9: for a CDM the web app showed neither the CDM's own Pc, nor where the hard-body
    radius came from, nor the 2D-validity flag, and had no way to give an HBR to a CDM without one (the
    upload failed with "give one (--hbr)"). Now the CDM table shows what `spacenav cdm` prints, and a CDM
    without an HBR points at the HBR field, which the next upload uses."""
    no_hbr = DATA / "cdm" / "orekit_CDMExample1.txt"
    terra = DATA / "cdm" / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"
    with _page(sync_playwright, base_url) as page:
        _upload(page, no_hbr.name, no_hbr.read_bytes())
        page.wait_for_selector("#error-banner:not([hidden])")
        message = page.text_content("#error-text")
        assert "hard-body radius" in message and "HBR field" in message, message
        assert "needed" in page.get_attribute("#hbr-input", "class")
        page.fill("#hbr-input", "12")
        page.click("#upload-button")
        page.wait_for_selector("#cdm-section:not([hidden])")
        row = page.locator("#cdm-table tbody tr")
        assert row.count() == 1
        cells = row.first.locator("td").all_text_contents()
        assert cells[2] == "12.00" and cells[3] == "the HBR field", cells
        assert cells[6] in ("yes", "no")

        page.fill("#hbr-input", "")
        _upload(page, terra.name, terra.read_bytes())
        _wait_for(page, "document.querySelector('#cdm-table tbody td.hbr-source')?.textContent"
                               " === 'COMMENT HBR'")
        cells = page.locator("#cdm-table tbody tr").first.locator("td").all_text_contents()
        ours, theirs = cells[4], cells[5]
        assert ours.startswith("2.12e\u22122"), cells  # our Pc (tests/test_cdm.py: 0.02117…)
        assert theirs != "—" and theirs != ours, cells  # the CDM's own Pc, beside it
        page.click("#load-example")
        page.wait_for_selector(f"body[data-scenario={EXAMPLE}]")
        assert page.locator("#cdm-section").is_hidden()  # not a CDM: no CDM table


def test_plan_settings_of_the_cli_reach_the_plan(sync_playwright, base_url):
    """Issue 14, item 9: the web optimize form lacked the CLI's number of maneuvers, return burn, earliest
    burn and the OPM's mass and Isp. Two maneuvers with a return burn after 22:00 UTC make three burns, none
    before it; the OPM export takes the mass."""
    with _page(sync_playwright, base_url) as page:
        page.click("#load-example")
        page.wait_for_selector(f"body[data-scenario={EXAMPLE}]")
        page.click("#agent-settings summary")
        page.fill("#maneuvers-input", "2")
        page.check("#return-input")
        page.fill("#earliest-input", "2018-01-26T22:00:00")
        plan = _run(page)
        run_id = plan.get_attribute("data-run-id")
        plan.click()
        page.wait_for_selector(f"#plans-list li.selected[data-run-id='{run_id}']")
        epochs = page.eval_on_selector_all("#burns-table tbody tr", "rows => rows.map(r => r.cells[0].textContent)")
        assert len(epochs) == 3, epochs
        assert all(e >= "2018-01-26 22:00:00" for e in epochs), epochs
        page.fill("#mass-input", "500")
        with page.expect_download() as download:
            page.click("#plans-list li.selected .exports a[data-format=opm]")
        opm = Path(download.value.path()).read_text()
        assert "MASS                 = 500" in opm and opm.count("MAN_EPOCH_IGNITION") == 3, opm[:400]


def test_a_tle_txt_upload_is_the_catalog_plans_are_rescreened_against(sync_playwright, base_url, tmp_path):
    """Issue 14, items 12 and 5: a TLE .txt upload was rejected as "not a valid CDM", and a TLE history
    could not be read (no duplicates choice). Now a TLE set is read as a catalog and kept to re-screen
    plans against; the duplicates choice reads a history; a plan made with a catalog shows its re-screen."""
    from spacenav.catalog import load_catalog, write_omm_csv
    from spacenav.io.scenario import situation_from_dict

    stations = DATA / "catalog" / "stations.tle"
    history = DATA / "catalog" / "f9_upper_stage_62878_decay_2025-02.txt"
    starlink = situation_from_dict(_example(base_url, "starlink_1008_screen"))
    full = load_catalog(DATA / "catalog" / "celestrak_active_omm_2026-07-10.csv")
    ids = [starlink.protected.norad] + [o.norad for o in starlink.objects]
    neighbours = write_omm_csv(full.subset([full.index_of(n) for n in ids]), tmp_path / "neighbours.csv")
    with _page(sync_playwright, base_url) as page:
        _upload(page, "stations.txt", stations.read_bytes())
        page.wait_for_selector("#catalog-status[data-objects='90']")
        assert page.get_attribute("#error-banner", "class") == "banner warn"  # a note, not an error
        assert "TLE set" in page.text_content("#error-text")

        _upload(page, history.name, history.read_bytes())
        page.wait_for_selector("#error-banner.error:not([hidden])")
        assert "duplicates" in page.text_content("#error-text")
        page.select_option("#duplicates-select", "latest")
        page.click("#upload-button")
        page.wait_for_selector("#catalog-status[data-objects='1']")

        page.select_option("#example-select", "starlink_1008_screen")
        page.click("#load-example")
        page.wait_for_selector("body[data-scenario]:not([data-scenario=''])")
        page.set_input_files("#catalog-input", str(neighbours))
        page.wait_for_selector(f"#catalog-status[data-objects='{len(ids)}']")
        _run(page).click()
        _wait_for(page, "document.querySelector('#rescreen-summary').textContent.includes('neighbours.csv')")
        assert "Re-screened against neighbours.csv" in page.text_content("#rescreen-summary")


# ----------------------------------------------------------------------------- issue 15: the access token

def test_a_server_with_a_token_asks_for_it_and_the_ui_sends_it(sync_playwright, tmp_path):
    """Issue 15, item 5: a server started with --token answers 401 to every /api request without it. The
    page still loads, shows the token field, keeps the token in sessionStorage and sends it with every
    request: the examples load and a simulation runs; a new tab (a fresh session) asks again."""
    from spacenav.web import create_app

    token = "e2e-token-0123456789"
    with _serve(create_app(tmp_path / "runs.sqlite", token=token)) as url, \
            _page(sync_playwright, url) as page:
        form = page.locator("#token-form")
        form.wait_for(state="visible")
        assert "HTTP 401" in page.text_content("#error-text")
        assert page.locator("#example-select option").count() == 0
        sent: list[str | None] = []
        page.on("request", lambda req: sent.append(req.headers.get("authorization")) if "/api/" in req.url else None)
        page.fill("#token-input", token)
        page.click("#token-submit")
        _wait_for(page, "document.querySelectorAll('#example-select option').length > 0")
        assert page.evaluate("sessionStorage.getItem('spacenav-token')") == token
        assert form.is_hidden()
        page.select_option("#example-select", EXAMPLE)
        page.click("#load-example")
        page.wait_for_selector(f"body[data-scenario={EXAMPLE}]")
        assert sent and set(sent) == {f"Bearer {token}"}, sent
        other = page.context.browser.new_page()  # another session: no token kept
        other.goto(url + "/")
        other.locator("#token-form").wait_for(state="visible")
        other.close()
