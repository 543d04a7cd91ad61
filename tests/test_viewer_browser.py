"""The viewer in a real browser: Debian's Chromium driven by Playwright, server in-process on a free port.

Lake tests cover the page, panels, pause and the 3-D toggle; box tests (helicopter and missile) use the
built-in `box` scenario without its scripted [[command]] entries, so only the page's buttons act.
"""

import time
from pathlib import Path

import pytest
from playwright.sync_api import expect, sync_playwright

from oodsim.sim.simulation import Simulation
from oodsim.viewer.server import ViewerServer
from oodsim.viewer.sources import LiveSource
from oodsim.world.scenario import load_scenario

pytestmark = [pytest.mark.needs_chromium, pytest.mark.realtime]  # a live paced simulation in the page

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]  # software WebGL for the 3-D view


@pytest.fixture(scope="module")
def browser():
    assert Path(CHROMIUM).exists(), f"{CHROMIUM} is missing: apt-get install -y chromium"
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


class Viewer:
    """A live source + server + page; `errors` collects uncaught page errors and console errors."""

    def __init__(self, browser, scenario, rate, options=None):
        self.src = LiveSource(Simulation(scenario, options), rate=rate).start()
        self.srv = ViewerServer(self.src, "127.0.0.1", 0).start()
        self.page = browser.new_page(viewport={"width": 1400, "height": 850})
        self.errors = []
        self.page.on("pageerror", lambda e: self.errors.append(f"pageerror: {e}"))
        self.page.on("console", lambda m: self.errors.append(f"console: {m.text}") if m.type == "error" else None)
        self.page.goto(self.srv.url)

    def row(self, ident):
        return self.page.locator(f"#entities tr[data-id='{ident}']")

    def sim_time(self):
        return self.page.evaluate("window.oodsim.frame ? window.oodsim.frame.t : null")

    def wait_time_past(self, t, timeout=5.0):
        """Poll (the page's CSP forbids wait_for_function's eval) until the page shows sim time > t."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if (self.sim_time() or 0.0) > t:
                return
            time.sleep(0.05)
        raise AssertionError(f"sim time on the page stayed at {self.sim_time()} <= {t} for {timeout} s")

    def close(self):
        self.page.close()
        self.srv.stop()
        self.src.stop()


@pytest.fixture
def lake(browser):
    v = Viewer(browser, load_scenario("lake"), rate=4.0)
    yield v
    v.close()


def box_without_script(tmp_path):
    """The built-in box scenario with its scripted commands removed (the page gives the orders)."""
    from importlib import resources

    text = resources.files("oodsim.world.scenarios").joinpath("box.toml").read_text(encoding="utf-8")
    path = tmp_path / "box-unscripted.toml"
    path.write_text(text.split("[[command]]")[0], encoding="utf-8")
    return load_scenario(str(path))


@pytest.fixture
def box(browser, tmp_path):
    v = Viewer(browser, box_without_script(tmp_path), rate=64.0)  # as fast as the machine allows
    yield v
    v.close()


# ------------------------------------------------------------------------------------------ lake
def test_page_lists_ships_draws_the_chart_and_explains_orders(lake):
    """CG and CV are listed with their class; the chart canvas is drawn; a clicked ship shows its orders' why."""
    page = lake.page
    expect(lake.row("CG-52")).to_be_visible(timeout=10_000)
    expect(lake.row("CV-63").locator("td.cls")).to_have_text("CV")
    expect(lake.row("CG-52").locator("td.status")).to_have_text("underway")
    for label in ("Land on carrier", "Hover over cruiser", "Launch", "Fire (F)", "Pause", "1×", "4×", "16×"):
        expect(page.get_by_role("button", name=label, exact=True)).to_be_visible()
    # the lake's water is drawn: the canvas centre is water blue, not empty
    rgb = page.evaluate("""() => { const c = document.querySelector('#chart');
        const g = c.getContext('2d'); const d = g.getImageData(c.width / 2, c.height / 2, 1, 1).data;
        return [d[0], d[1], d[2], d[3]]; }""")
    assert rgb[3] == 255 and rgb[2] > rgb[0]
    expect(page.locator("#events li[data-kind='order']").first).to_be_visible(timeout=10_000)
    lake.row("CG-52").click()
    expect(page.locator("#selected-name")).to_have_text("— CG-52")
    expect(page.locator("#decisions .rules").first).to_contain_text("rules:", timeout=10_000)
    assert lake.errors == []


def test_selected_ship_shows_its_clips_facts_and_the_agenda(lake):
    """Selecting a ship fills the decision panel with its current facts (CLIPS text) and the agenda, refreshed."""
    page = lake.page
    expect(lake.row("CG-52")).to_be_visible(timeout=10_000)
    expect(page.locator("#inspect")).to_be_hidden()
    lake.row("CG-52").click()
    facts = page.locator("#decision-panel #facts")
    expect(facts.locator(".fact").first).to_contain_text("(ship (id CG-52)", timeout=10_000)
    expect(facts).to_contain_text("(contact (own CG-52)")
    expect(page.locator("#decision-panel #agenda")).not_to_be_empty()
    t0 = page.locator("#inspect-t").text_content()
    expect(page.locator("#inspect-t")).not_to_have_text(t0, timeout=5_000)  # refreshed as time goes on
    lake.row("CV-63").click()
    expect(facts.locator(".fact").first).to_contain_text("(ship (id CV-63)", timeout=10_000)
    expect(facts).not_to_contain_text("(ship (id CG-52)")
    assert lake.errors == []
    assert page.locator("#message.error").count() == 0


def test_chart_click_selects_an_entity_and_wheel_and_drag_move_the_view(lake):
    page = lake.page
    expect(lake.row("CV-63")).to_be_visible(timeout=10_000)
    page.get_by_role("button", name="Pause", exact=True).click()
    expect(page.locator("#btn-pause")).to_have_attribute("aria-pressed", "true")
    box = page.locator("#chart").bounding_box()
    x, y = page.evaluate("""() => { const s = window.oodsim, v = s.view, c = document.querySelector('#chart');
        const r = c.getBoundingClientRect(), e = s.frame.entities.find((e) => e.id === 'CV-63');
        return [r.width / 2 + (e.x - v.cx) * v.scale, r.height / 2 - (e.y - v.cy) * v.scale]; }""")
    page.mouse.click(box["x"] + x, box["y"] + y)
    expect(page.locator("#selected-name")).to_have_text("— CV-63")
    expect(lake.row("CV-63")).to_have_class("friendly selected")
    scale0 = page.evaluate("window.oodsim.view.scale")
    page.mouse.move(box["x"] + 300, box["y"] + 300)
    page.mouse.wheel(0, -300)  # zoom in about the cursor
    page.wait_for_timeout(100)
    assert page.evaluate("window.oodsim.view.scale") > 1.3 * scale0
    cx0 = page.evaluate("window.oodsim.view.cx")
    page.mouse.down()
    page.mouse.move(box["x"] + 200, box["y"] + 300, steps=5)
    page.mouse.up()
    assert page.evaluate("window.oodsim.view.cx") > cx0  # dragged west: the view centre moved east
    assert lake.errors == []


def test_pause_stops_sim_time(lake):
    page = lake.page
    expect(lake.row("CG-52")).to_be_visible(timeout=10_000)
    page.get_by_role("button", name="Pause", exact=True).click()
    expect(page.locator("#btn-pause")).to_have_attribute("aria-pressed", "true")
    t0 = lake.sim_time()
    time.sleep(1.0)
    assert lake.sim_time() == t0 and abs(lake.src.sim.t - t0) < 0.01
    page.get_by_role("button", name="Pause", exact=True).click()
    expect(page.locator("#btn-pause")).to_have_attribute("aria-pressed", "false")
    lake.wait_time_past(t0 + 1.0)
    assert lake.errors == []


def test_rate_buttons_change_the_pace(lake):
    page = lake.page
    expect(lake.row("CG-52")).to_be_visible(timeout=10_000)
    page.get_by_role("button", name="16×", exact=True).click()
    expect(page.locator("button.rate.active")).to_have_text("16×")
    assert lake.src.rate == 16.0


def test_3d_view_toggles_without_page_errors(lake):
    page = lake.page
    expect(lake.row("CG-52")).to_be_visible(timeout=10_000)
    page.get_by_role("button", name="3-D", exact=True).click()
    expect(page.locator("#view3d canvas")).to_be_visible(timeout=10_000)
    page.wait_for_timeout(800)  # a few frames rendered in 3-D
    assert page.evaluate("window.oodsim.view3d.available") is True
    page.get_by_role("button", name="3-D", exact=True).click()
    expect(page.locator("#chart")).to_be_visible()
    assert lake.errors == []


def test_malformed_command_from_the_page_is_refused(lake):
    """Raw messages over the page's own socket: errors come back, the simulation goes on."""
    page = lake.page
    expect(lake.row("CG-52")).to_be_visible(timeout=10_000)
    replies = page.evaluate("""() => new Promise((resolve) => {
        const ws = new WebSocket(`ws://${location.host}/ws`), out = [];
        const bad = ['{"cmd": "fire", "target": "(assert (kill))"}', 'rm -rf /', '{"cmd": "eval", "code": "1"}'];
        ws.onopen = () => bad.forEach((b) => ws.send(b));
        ws.onmessage = (ev) => { const m = JSON.parse(ev.data); if (m.type === 'error') out.push(m.error);
                                 if (out.length === bad.length) { ws.close(); resolve(out); } };
        setTimeout(() => resolve(out), 5000); })""")
    assert len(replies) == 3 and "entity id" in replies[0] and "not JSON" in replies[1] and "unknown command" in replies[2]
    page.evaluate("window.oodsim.send({cmd: 'land'})")  # the lake has no helicopter: refused, shown on the page
    expect(page.locator("#message.error")).to_contain_text("no helicopter")
    t0 = lake.sim_time()
    lake.wait_time_past(t0 + 0.5)
    assert lake.src.error is None and lake.errors == []


def test_a_refused_order_is_in_the_event_feed_and_time_goes_on(lake):
    """The lake has no helicopter: "Land on carrier" is a `refused` event in the feed, with its reason."""
    page = lake.page
    expect(lake.row("CG-52")).to_be_visible(timeout=10_000)
    page.get_by_role("button", name="Land on carrier", exact=True).click()
    item = page.locator("#events li[data-kind='refused']").first
    expect(item).to_contain_text("land: no helicopter (HELO) in scenario lake", timeout=10_000)
    lake.wait_time_past(lake.sim_time() + 0.5)
    assert lake.src.sim.stats.refused == 1 and lake.src.error is None and lake.errors == []
    expect(page.locator("#banner")).to_be_hidden()


def test_a_stopped_run_says_so_plainly_and_restarts_from_the_page(browser, tmp_path):
    """A user rule with a run-time error stops the core step: the banner says so with a Restart button,
    which starts the scenario afresh (the clock runs again from 0)."""
    from oodsim.sim.simulation import SimOptions
    from test_live_faults import CRASH_ON_LAUNCH

    rules = tmp_path / "crash.clp"
    rules.write_text(CRASH_ON_LAUNCH)
    v = Viewer(browser, box_without_script(tmp_path), 16.0, SimOptions(rule_files=(str(rules),)))
    try:
        page = v.page
        expect(v.row("HELO-1")).to_be_visible(timeout=10_000)
        v.wait_time_past(3.0, timeout=10)
        expect(page.locator("#btn-restart")).to_be_hidden()
        page.get_by_role("button", name="Launch", exact=True).click()
        banner = page.locator("#banner.stopped")
        expect(banner).to_contain_text("The simulation has stopped. the simulation stopped at 00:00:", timeout=10_000)
        expect(banner).to_contain_text("divide by zero")
        stopped_at = v.sim_time()
        page.wait_for_timeout(600)
        assert v.sim_time() == stopped_at  # it does not pretend to go on
        page.get_by_role("button", name="Restart scenario", exact=True).click()
        expect(page.locator("#banner")).to_be_hidden(timeout=10_000)
        expect(page.locator("#message.ok")).to_contain_text("scenario restarted")
        expect(page.locator("#events li[data-kind='command']")).to_have_count(0)  # the feed of the new run
        v.wait_time_past(1.0, timeout=10)
        assert v.src.error is None and v.src.restarts == 1 and v.src.sim.t > 1.0
        assert v.errors == []
    finally:
        v.close()


# ------------------------------------------------------------------------------------------- box
def test_box_lists_cruiser_carrier_and_helo(box):
    for ident, cls in (("CG-52", "CG"), ("CV-63", "CV"), ("HELO-1", "HELO")):
        expect(box.row(ident).locator("td.cls")).to_have_text(cls, timeout=10_000)
    expect(box.page.locator("#entities tr.hostile").first).to_be_visible()
    assert box.page.evaluate("window.oodsim.world.box.edges.length") == 8


def test_land_on_carrier_puts_the_helo_on_deck(box):
    page = box.page
    expect(box.row("HELO-1")).to_be_visible(timeout=10_000)
    page.get_by_role("button", name="Land on carrier", exact=True).click()
    expect(page.locator("#message.ok")).to_contain_text("HELO-1: land CV-63")
    # about 150 s of sim time from the box's start (5 s at full speed on an idle machine)
    expect(box.row("HELO-1").locator("td.status")).to_have_text("on deck", timeout=60_000)
    expect(page.locator("#events li[data-kind='land']").first).to_be_visible()
    assert box.errors == []


def test_f_key_fires_a_sam_that_impacts(box):
    page = box.page
    expect(box.row("CG-52")).to_be_visible(timeout=10_000)
    page.locator("#chart").click(position={"x": 5, "y": 5})  # focus the page, select nothing
    page.keyboard.press("f")
    expect(page.locator("#events li[data-kind='launch']").first).to_be_visible(timeout=10_000)
    expect(page.locator("#entities td.cls", has_text="SAM").first).to_be_visible(timeout=10_000)
    expect(page.locator("#events li[data-kind='impact']").first).to_be_visible(timeout=30_000)
    assert box.errors == []


def test_3d_view_of_the_box_without_page_errors(box):
    page = box.page
    expect(box.row("HELO-1")).to_be_visible(timeout=10_000)
    page.get_by_role("button", name="Fire (F)", exact=True).click()
    page.get_by_role("button", name="3-D", exact=True).click()
    expect(page.locator("#view3d canvas")).to_be_visible(timeout=10_000)
    page.wait_for_timeout(1500)
    assert box.errors == []


# ----------------------------------------------------------------------------------------- replay
def test_replay_slider_moves_time_and_rebuilds_the_event_feed(browser, tmp_path):
    from oodsim.cli import main
    from oodsim.viewer.sources import ReplaySource

    out = tmp_path / "run"
    assert main(["run", "lake", "--duration", "120", "--out", str(out), "--quiet"]) == 0
    src = ReplaySource(out, rate=1.0).start()
    srv = ViewerServer(src, "127.0.0.1", 0).start()
    page = browser.new_page(viewport={"width": 1400, "height": 850})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    try:
        page.goto(srv.url)
        expect(page.locator("#slider")).to_be_visible(timeout=10_000)
        expect(page.locator("#entities tr[data-id='CV-63']")).to_be_visible()
        expect(page.get_by_role("button", name="Land on carrier", exact=True)).to_be_disabled()
        page.locator("#entities tr[data-id='CV-63']").click()
        expect(page.locator("#decision-panel #facts")).to_contain_text("not available in the replay view")
        page.locator("#slider").evaluate("(el) => { el.value = 100; el.dispatchEvent(new Event('change')); }")
        expect(page.locator("#clock")).to_have_text("00:01:40", timeout=5_000)
        n_late = page.locator("#events li").count()
        page.locator("#slider").evaluate("(el) => { el.value = 0; el.dispatchEvent(new Event('change')); }")
        expect(page.locator("#clock")).to_have_text("00:00:00", timeout=5_000)
        assert page.locator("#events li").count() <= n_late
        assert errors == []
    finally:
        page.close()
        srv.stop()
        src.stop()


def test_a_ship_class_from_a_new_file_draws_in_both_views(browser, tmp_path, monkeypatch):
    """A frigate class on OODSIM_CLASS_PATH (tests/test_class_registry.py): her row has her swatch colour,
    the chart draws her as a slim hull of her colour (not the wide fallback diamond), the 3-D view builds."""
    from test_class_registry import ffg_toml, lake_with_ffg

    from oodsim.shipclass import CLASS_PATH_ENV

    d = tmp_path / "classes"
    d.mkdir()
    (d / "FFG.toml").write_text(ffg_toml(), encoding="utf-8")
    monkeypatch.setenv(CLASS_PATH_ENV, str(d))
    v = Viewer(browser, load_scenario(str(lake_with_ffg(tmp_path)), seed=3), rate=1.0)
    try:
        page = v.page
        expect(v.row("FFG-7").locator("td.cls")).to_have_text("FFG", timeout=10_000)
        swatch = page.evaluate("getComputedStyle(document.querySelector(\"tr[data-id='FFG-7'] .swatch\")).backgroundColor")
        assert swatch == "rgb(224, 224, 96)"
        page.get_by_role("button", name="Pause", exact=True).click()
        expect(page.locator("#btn-pause")).to_have_attribute("aria-pressed", "true")
        page.wait_for_timeout(300)
        px = page.evaluate("""() => { const s = window.oodsim, v = s.view, c = document.querySelector('#chart');
            const r = c.getBoundingClientRect(), e = s.frame.entities.find((e) => e.id === 'FFG-7');
            const x = r.width / 2 + (e.x - v.cx) * v.scale, y = r.height / 2 - (e.y - v.cy) * v.scale;
            const h = e.heading * Math.PI / 180, k = window.devicePixelRatio || 1, g = c.getContext('2d');
            const at = (dx, dy) => Array.from(g.getImageData(Math.round((x + dx) * k), Math.round((y + dy) * k), 1, 1).data);
            return { centre: at(0, 0), abeam: at(6 * Math.cos(h), 6 * Math.sin(h)) }; }""")
        assert px["centre"][:3] == [224, 224, 96]
        assert px["abeam"][:3] != [224, 224, 96]  # 6 px off her centreline: outside a slim hull, inside a diamond
        page.get_by_role("button", name="3-D", exact=True).click()
        expect(page.locator("#view3d canvas")).to_be_visible(timeout=10_000)
        page.wait_for_timeout(800)
        assert page.evaluate("window.oodsim.view3d.available") is True
        assert v.errors == []
    finally:
        v.close()
