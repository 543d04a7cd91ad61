"""Viewer server without a browser: protocol validation, newest-wins fan-out, websocket behaviour, replay, DIS."""

import json
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from websockets.sync.client import connect

from oodsim.errors import UserError
from oodsim.sim.simulation import Simulation
from oodsim.viewer import protocol
from oodsim.viewer.hub import Hub
from oodsim.viewer.server import ViewerServer, bind
from oodsim.viewer.sources import DisSource, LiveSource, ReplaySource
from oodsim.world.scenario import load_scenario


# ----------------------------------------------------------------------------------- helpers
def live(scenario="lake", rate=4.0, **kw):
    """A started LiveSource and its server on a free loopback port."""
    src = LiveSource(Simulation(load_scenario(scenario)), rate=rate, **kw).start()
    return src, ViewerServer(src, "127.0.0.1", 0).start()


def ws_url(srv):
    return f"ws://127.0.0.1:{srv.port}/ws"


def recv_json(ws, kind, timeout=5.0, pred=lambda m: True):
    """Next message of type `kind` (satisfying pred) within timeout seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        msg = json.loads(ws.recv(timeout=max(0.01, deadline - time.monotonic())))
        if msg.get("type") == kind and pred(msg):
            return msg
    raise AssertionError(f"no {kind} message within {timeout} s")


@pytest.fixture
def lake_server():
    src, srv = live()
    yield src, srv
    srv.stop()
    src.stop()


# ----------------------------------------------------------------------------------- protocol
@pytest.mark.parametrize("text", [
    '{"cmd": "land"}', '{"cmd": "hover", "entity": "HELO-1", "on": "CG-52"}', '{"cmd": "launch"}',
    '{"cmd": "fire", "target": "AIR-1"}', '{"cmd": "pause"}', '{"cmd": "pause", "paused": false}',
    '{"cmd": "rate", "rate": 16}', '{"cmd": "seek", "t": 12.5}', '{"cmd": "inspect", "entity": "CG-52"}'])
def test_protocol_accepts_the_listed_commands(text):
    cmd = protocol.parse(text)
    assert cmd["cmd"] in protocol.SCHEMA and set(cmd) <= {"cmd", *protocol.SCHEMA[cmd["cmd"]]}


@pytest.mark.parametrize("text, words", [
    ("not json", "not JSON"), ("[1, 2]", "JSON object"), ('{"cmd": "eval"}', "unknown command"),
    ('{"cmd": "(assert (order))"}', "unknown command"), ('{"kind": "land"}', "unknown command"),
    ('{"cmd": "land", "entity": "HELO-1) (assert (x)"}', "entity id"),
    ('{"cmd": "fire", "target": 7}', "entity id"), ('{"cmd": "land", "code": "x"}', "unknown field"),
    ('{"cmd": "rate"}', "required"), ('{"cmd": "rate", "rate": 1000}', "expected 0.1 to 64"),
    ('{"cmd": "rate", "rate": true}', "number"), ('{"cmd": "rate", "rate": NaN}', "number"),
    ('{"cmd": "pause", "paused": "yes"}', "true or false"), ('{"cmd": "seek", "t": -1}', ">= 0"),
    ('{"cmd": "pause", "pad": "' + "x" * 2000 + '"}', "longer than"), (b"\x00\x01", "binary"),
    ('{"cmd": "inspect"}', "required"), ('{"cmd": "inspect", "entity": "(facts)"}', "entity id"),
    ('{"cmd": "inspect", "entity": ["CG-52"]}', "entity id"), ('{"cmd": "inspect", "entity": "CG-52", "expr": "(agenda)"}', "unknown field")])
def test_protocol_refuses_malformed_commands(text, words):
    with pytest.raises(UserError, match=words.replace("(", r"\(")):
        protocol.parse(text)


# ----------------------------------------------------------------------------------- hub
def test_hub_keeps_only_the_newest_frame_but_every_event():
    """A client that has not read for 50 frames gets the 50th, with all events since its last read, in order."""
    import asyncio

    hub = Hub()
    loop = asyncio.new_event_loop()
    try:
        c = hub.register(loop)
        for k in range(50):
            hub.event({"t": k, "kind": "order", "entity": "CG-52"})
            hub.publish({"type": "frame", "t": float(k)})
        msg = hub.take(c)
        assert msg["t"] == 49.0 and [e["t"] for e in msg["events"]] == list(range(50))
        assert hub.take(c) is None  # nothing new
        hub.event({"t": 50, "kind": "land", "entity": "HELO-1"})
        assert [e["kind"] for e in hub.take(c)["events"]] == ["land"]
        hub.reset_events([{"t": 1, "kind": "order"}])
        msg = hub.take(c)
        assert msg["events_reset"] and len(msg["events"]) == 1
    finally:
        loop.close()


# ----------------------------------------------------------------------------------- websocket
def test_websocket_refuses_malformed_and_unknown_commands(lake_server):
    """Bad messages get an error back; an unknown entity is refused by Simulation.command; time goes on."""
    src, srv = lake_server
    with connect(ws_url(srv)) as ws:
        world = recv_json(ws, "world")
        assert world["mode"] == "live" and world["chart"]["shore"] and world["name"] == "lake"
        for bad in ("garbage", '{"cmd": "shutdown"}', '{"cmd": "land", "entity": "x\\"; (assert (a))"}'):
            ws.send(bad)
            assert "error" in recv_json(ws, "error")
        ws.send(json.dumps({"cmd": "land", "entity": "NOPE-1", "on": "CV-63"}))
        err = recv_json(ws, "error")
        assert err["cmd"] == "land" and "unknown entity 'NOPE-1'" in err["error"]
        ws.send(json.dumps({"cmd": "land"}))  # the lake has no helicopter
        assert "no helicopter" in recv_json(ws, "error")["error"]
        t0 = recv_json(ws, "frame")["t"]
        assert recv_json(ws, "frame", pred=lambda m: m["t"] > t0 + 1.0)["error"] is None


def test_inspect_returns_the_ships_facts_and_the_agenda(lake_server):
    """{"cmd": "inspect"} of a lake ship: its ship and contact facts as CLIPS text, the agenda; bad ones refused."""
    src, srv = lake_server
    with connect(ws_url(srv)) as ws:
        recv_json(ws, "world")
        recv_json(ws, "frame", pred=lambda m: m["t"] > 1.0)  # a decision cycle or more has run
        ws.send(json.dumps({"cmd": "inspect", "entity": "CG-52"}))
        ack = recv_json(ws, "ack")
        assert ack["cmd"] == "inspect" and ack["entity"] == "CG-52" and ack["t"] > 0
        facts = ack["facts"]
        assert any(f.startswith("(ship (id CG-52)") for f in facts)
        assert any(f.startswith("(contact (own CG-52) (other CV-63)") for f in facts)
        assert not any(f.startswith("(ship (id CV-63)") for f in facts)  # only facts naming CG-52
        assert 1 <= ack["subject"] <= len(facts) == len(ack["indices"])
        assert all("(own CG-52)" not in f for f in facts[ack["subject"]:])  # the rest name it as other
        assert isinstance(ack["agenda"], list) and ack["more_facts"] == 0
        for bad, words in (('{"cmd": "inspect"}', "required"), ('{"cmd": "inspect", "entity": "(agenda)"}', "entity id"),
                           ('{"cmd": "inspect", "entity": "CG-52", "expr": "(facts)"}', "unknown field")):
            ws.send(bad)
            assert words in recv_json(ws, "error")["error"]
        ws.send(json.dumps({"cmd": "inspect", "entity": "NOPE-1"}))
        err = recv_json(ws, "error")
        assert err["cmd"] == "inspect" and "unknown entity 'NOPE-1'" in err["error"]
        t0 = recv_json(ws, "frame")["t"]
        assert recv_json(ws, "frame", pred=lambda m: m["t"] > t0 + 0.5)["error"] is None


def test_inspect_shows_pending_activations_and_is_cheap_when_repeated():
    """The agenda parsed from CLIPS (activations naming the ship's facts flagged); repeats within 0.25 s share one read."""
    from oodsim.viewer.inspection import Inspector

    sim = Simulation(load_scenario("lake"))
    for _ in range(20):
        sim.step()
    sim.engine.env.build("(defrule viewer-test-pending (ship (id CG-52)) (test (> ?*now* 1.0e9)) => )")
    sim.engine.env.build("(defrule viewer-test-pending2 (ship (id ?i)) => )")  # activated, not run
    ins = Inspector(sim)
    a = ins.inspect("CG-52")
    rules = {x["rule"]: x for x in a["agenda"]}
    assert "viewer-test-pending2" in rules and "viewer-test-pending" not in rules
    assert any(x["mentions"] for x in a["agenda"]) and not all(x["mentions"] for x in a["agenda"])
    assert ins.inspect("CG-52") is a  # same sim time: the same answer
    sim.step()
    assert ins.inspect("CG-52") is a  # within MIN_INTERVAL_S of wall time: still shared


def test_inspect_is_not_available_in_replay_or_dis_mode(tmp_path):
    from oodsim.cli import main

    out = tmp_path / "run"
    assert main(["run", "lake", "--duration", "10", "--out", str(out), "--quiet"]) == 0
    src = ReplaySource(out).start()
    try:
        assert "inspect" not in src.hub.world["controls"]
        with pytest.raises(UserError, match="inspect: not available"):
            src.submit({"cmd": "inspect", "entity": "CG-52"}).result(2)
    finally:
        src.stop()


def test_frames_arrive_at_ten_hertz_or_more(lake_server):
    src, srv = lake_server
    with connect(ws_url(srv)) as ws:
        recv_json(ws, "world")
        recv_json(ws, "frame")
        start, n = time.monotonic(), 0
        while time.monotonic() - start < 1.0:
            n += json.loads(ws.recv(timeout=1.0))["type"] == "frame"
        assert n >= 10


def test_pause_stops_sim_time_and_rate_changes_it(lake_server):
    src, srv = lake_server
    with connect(ws_url(srv)) as ws:
        ws.send(json.dumps({"cmd": "pause", "paused": True}))
        assert recv_json(ws, "ack")["paused"] is True
        t_paused = recv_json(ws, "frame", pred=lambda m: m["paused"])["t"]
        time.sleep(0.6)
        assert recv_json(ws, "frame")["t"] == t_paused and round(src.sim.t, 2) == t_paused
        ws.send(json.dumps({"cmd": "rate", "rate": 16}))
        assert recv_json(ws, "ack")["rate"] == 16
        ws.send(json.dumps({"cmd": "pause", "paused": False}))
        recv_json(ws, "ack")
        w0 = time.monotonic()
        recv_json(ws, "frame", pred=lambda m: m["t"] > t_paused + 8.0, timeout=5.0)
        assert time.monotonic() - w0 < 2.0  # 8 s of sim time in well under 2 s of wall time: faster than 4x


def test_slow_and_vanishing_browsers_never_stop_the_simulation(lake_server):
    """A client that never reads and one that drops its connection: sim time keeps pace with the rate."""
    src, srv = lake_server
    lazy = socket.create_connection(("127.0.0.1", srv.port))
    lazy.sendall(b"GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                 b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n")
    with connect(ws_url(srv)) as ws:
        recv_json(ws, "frame")
        ws.close_socket()  # gone without a closing handshake, like a killed tab
    t0, w0 = src.sim.t, time.monotonic()
    time.sleep(1.5)
    assert src.running and src.error is None
    assert src.sim.t - t0 >= 0.6 * src.rate * (time.monotonic() - w0)
    lazy.close()


def test_cross_origin_pages_and_foreign_host_names_are_refused(lake_server):
    """A page from another origin cannot open the socket; a DNS-rebound host name gets 400."""
    src, srv = lake_server
    with pytest.raises(Exception):
        with connect(ws_url(srv), origin="http://evil.example") as ws:
            ws.recv(timeout=2)
    with connect(ws_url(srv), origin=f"http://127.0.0.1:{srv.port}") as ws:
        assert recv_json(ws, "world")["mode"] == "live"
    with socket.create_connection(("127.0.0.1", srv.port)) as s:
        s.sendall(b"GET / HTTP/1.1\r\nHost: evil.example\r\n\r\n")
        assert s.recv(100).startswith(b"HTTP/1.1 400")


def test_page_and_vendored_three_js_are_served_with_a_strict_csp(lake_server):
    import urllib.request

    src, srv = lake_server
    with urllib.request.urlopen(srv.url) as r:
        page, csp = r.read().decode(), r.headers["Content-Security-Policy"]
    assert "Land on carrier" in page and "Fire (F)" in page and "script-src 'self'" in csp
    with urllib.request.urlopen(srv.url + "static/vendor/three.module.min.js") as r:
        assert r.status == 200 and len(r.read()) > 500_000


def test_server_binds_loopback_by_default():
    from oodsim.cli import build_parser

    args = build_parser().parse_args(["serve", "lake"])
    assert args.host == "127.0.0.1" and args.port == 8000


# ----------------------------------------------------------------------------------- replay
@pytest.mark.realtime
def test_replay_plays_a_finished_run_and_seeks(tmp_path):
    from oodsim.cli import main

    out = tmp_path / "run"
    assert main(["run", "lake", "--duration", "90", "--out", str(out), "--quiet"]) == 0
    src = ReplaySource(out, rate=1.0).start()
    srv = ViewerServer(src, "127.0.0.1", 0).start()
    try:
        with connect(ws_url(srv)) as ws:
            world = recv_json(ws, "world")
            assert world["mode"] == "replay" and world["replay"]["t1"] >= 89 and world["chart"] is not None
            first = recv_json(ws, "frame")
            assert {e["id"] for e in first["entities"]} == {"CG-52", "CV-63", "AOR-1"}
            ws.send(json.dumps({"cmd": "land"}))
            assert "not available" in recv_json(ws, "error")["error"]
            ws.send(json.dumps({"cmd": "seek", "t": 60}))
            got = {}
            while len(got) < 2:  # the ack and the first frame after the jump, in either order
                m = json.loads(ws.recv(timeout=5))
                if m["type"] == "ack" or (m["type"] == "frame" and m.get("events_reset")):
                    got[m["type"]] = m
            assert got["ack"]["t"] == 60
            f = got["frame"]
            assert 60 <= f["t"] < 62 and all(e["t"] <= 60 for e in f["events"])
            assert any(e["kind"] == "order" for e in f["events"])
    finally:
        srv.stop()
        src.stop()


# ----------------------------------------------------------------------------------- DIS
@pytest.mark.realtime
def test_dis_view_shows_entities_heard_on_the_exercise():
    from oodsim import geo
    from oodsim.dis.publisher import Publisher
    from oodsim.dis.receiver import Receiver
    from oodsim.world.scenario import OPEN_WATER_ORIGIN

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    frame = geo.Frame(*OPEN_WATER_ORIGIN)
    src = DisSource(Receiver(frame, port=port)).start()
    try:
        with Publisher(frame, port=port, site=7, application=77) as pub:
            for k in range(20):
                pub.step(k * 0.1, ["CG-70", "AIR-9"], ["CG", "AIR"], [1000.0, 5000.0], [2000.0, 9000.0],
                         [0.0, 300.0], [45.0, 200.0], [20.0, 450.0])
                time.sleep(0.05)
            f = src.hub.frame
        ids = {e["id"]: e for e in f["entities"]}
        assert f["mode"] == "dis" and set(ids) == {"CG-70", "AIR-9"}
        assert ids["CG-70"]["x"] == pytest.approx(1000, abs=50) and ids["AIR-9"]["z"] == pytest.approx(300, abs=5)
        with pytest.raises(UserError, match="not available"):
            src.submit({"cmd": "fire"}).result(2)
    finally:
        src.stop()


# ----------------------------------------------------------------------------------- CLI and layering
@pytest.mark.parametrize("argv, words", [
    (["serve"], "give a SCENARIO"), (["serve", "lake", "--rate", "0"], "--rate"),
    (["serve", "--replay", "/nonexistent/run"], "not a run folder"), (["serve", "nosuch"], "unknown scenario"),
    (["serve", "lake", "--port", "70000"], "--port")])
@pytest.mark.slow
def test_serve_bad_input_is_one_line_and_exit_2(argv, words):
    p = subprocess.run([sys.executable, "-m", "oodsim.cli", *argv], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and words in p.stderr and len(p.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_serve_with_a_broken_rule_file_exits_2_naming_file_and_line(tmp_path):
    bad = tmp_path / "broken.clp"
    bad.write_text('(defrule fine (ship (id ?i)) => )\n\n(defrule broken\n  (ship (idd ?x))\n  =>)\n')
    p = subprocess.run([sys.executable, "-m", "oodsim.cli", "serve", "lake", "--rules", str(bad), "--port", "0"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert f"{bad}, line 4:" in p.stderr and "idd" in p.stderr and "oodsim serve:" not in p.stderr


def test_serve_passes_rules_to_the_live_simulation_as_run_does(tmp_path):
    """--rules and --no-builtin-rules reach SimOptions; replay/DIS-only views refuse them."""
    from oodsim.cli import build_parser
    from oodsim.viewer.command import build_source

    mine = tmp_path / "mine.clp"
    mine.write_text('(defrule viewer-user-rule "test" (ship (id ?i)) => )\n')
    args = build_parser().parse_args(["serve", "lake", "--rules", str(mine), "--no-builtin-rules", "--port", "0",
                                        "--out", str(tmp_path / "run1")])
    src = build_source(args)
    try:
        rules = dict(src.sim.engine.rules())
        assert rules.get("viewer-user-rule") == str(mine)
        assert not any(f.endswith("collision.clp") for f in rules.values())  # no built-ins
        assert src.sim.opt.rule_files == (str(mine),) and src.sim.opt.builtin_rules is False
    finally:
        src.close()
    args = build_parser().parse_args(["serve", "lake", "--rules", str(mine), "--out", str(tmp_path / "run2")])
    src = build_source(args)
    try:
        assert "viewer-user-rule" in dict(src.sim.engine.rules()) and "colreg-avoid-steer" in dict(src.sim.engine.rules())
    finally:
        src.close()
    with pytest.raises(UserError, match="need a live SCENARIO"):
        build_source(build_parser().parse_args(["serve", "--dis", "--rules", str(mine)]))


def test_port_in_use_is_a_user_error():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        with pytest.raises(UserError, match="cannot listen"):
            bind("127.0.0.1", s.getsockname()[1])


def test_core_never_imports_the_viewer():
    root = Path(__file__).resolve().parents[1] / "src" / "oodsim"
    offenders = [str(p.relative_to(root)) for p in root.rglob("*.py")
                 if "viewer" not in p.parts and p.name != "cli.py"
                 and ("oodsim.viewer" in p.read_text() or "from ..viewer" in p.read_text()
                      or "from .viewer" in p.read_text())]
    assert offenders == []


@pytest.mark.slow
@pytest.mark.realtime
def test_oodsim_serve_console_script_serves_and_stops_on_ctrl_c(tmp_path):
    """The installed `oodsim serve lake` listens on loopback, answers /api/world, exits 0 on SIGINT."""
    import shutil
    import signal
    import urllib.request

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    exe = shutil.which("oodsim", path=str(Path(sys.executable).parent)) or "oodsim"
    p = subprocess.Popen([exe, "serve", "lake", "--port", str(port), "--rate", "8", "--out", str(tmp_path / "run")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline, world = time.monotonic() + 30, None
        while time.monotonic() < deadline and world is None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/world", timeout=1) as r:
                    world = json.loads(r.read())
            except OSError:
                assert p.poll() is None, p.stderr.read()
                time.sleep(0.2)
        assert world["name"] == "lake" and world["mode"] == "live"
        conns = [c for c in subprocess.run(["ss", "-ltnH"], capture_output=True, text=True).stdout.splitlines()
                 if f":{port} " in c]
        assert conns and all("127.0.0.1:" in c for c in conns)
    finally:
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=20)
    assert p.returncode == 0, err
    assert f"http://127.0.0.1:{port}/" in err
