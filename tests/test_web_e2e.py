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
import io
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


@pytest.fixture(scope="module")
def base_url(tmp_path_factory):
    """The real application on a free loopback port, in a background thread."""
    import uvicorn

    from spacenav.web import create_app

    app = create_app(tmp_path_factory.mktemp("web") / "runs.sqlite")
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
    yield f"http://127.0.0.1:{port}"
    server.should_exit = True
    thread.join(timeout=15)
    sock.close()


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
            page.wait_for_function("document.querySelectorAll('#jobs-list li[data-status=done]').length === 2",
                                   timeout=60_000)
            page.wait_for_function("document.querySelectorAll('#plans-list li:not([data-run-id=baseline])').length"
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
                page.wait_for_function(f"document.body.dataset.situation && document.body.dataset.situation !== "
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
            page.goto(base_url + "/docs")
            page.wait_for_selector(".swagger-ui .info .title")
            assert "SpaceNav" in page.text_content(".swagger-ui .info .title")
            page.wait_for_selector(".opblock-summary-path[data-path='/api/optimize']")
            assert not outside, outside
            # ReDoc renders too; its only request out is the "API docs by Redocly" footer logo
            page.goto(base_url + "/redoc")
            page.wait_for_selector("h1:has-text('SpaceNav')")
            assert all(u.startswith("https://cdn.redoc.ly/redoc/logo") for u in outside), outside
        finally:
            browser.close()
