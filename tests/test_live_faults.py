"""A live run keeps going: commands that cannot be carried out are refused, a failing part is contained.

Real sockets only (websockets and UDP on 127.0.0.1), a real full filesystem (a tmpfs), real CLIPS errors.
"""

import json
import os
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from oodsim.errors import CommandRefused, UserError
from oodsim.outputs.recorder import RunRecorder, read_events
from oodsim.sim.observers import RecorderObserver
from oodsim.sim.simulation import Simulation, SimOptions
from oodsim.viewer import protocol
from oodsim.viewer.server import ViewerServer
from oodsim.viewer.sources import LiveSource
from oodsim.world.scenario import SURFACE_CLASSES, builtin_scenarios, load_scenario
from test_viewer_browser import box_without_script
from test_viewer_server import recv_json, ws_url

class Log:
    """Observer keeping every event."""

    def __init__(self):
        self.events = []

    def on_event(self, sim, record):
        self.events.append(record)

    def on_step(self, sim):
        pass

    def kind(self, k):
        return [e for e in self.events if e["kind"] == k]


def wait_for(pred, timeout=20.0, what="the condition"):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = pred()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"{what} did not happen within {timeout} s")


def serve(sim, **kw):
    src = LiveSource(sim, **kw).start()
    return src, ViewerServer(src, "127.0.0.1", 0).start()


def box_with_early_fire(tmp_path):
    """The built-in box scenario plus what the issue's user did: land and fire at once (t = 1 s)."""
    from importlib import resources

    text = resources.files("oodsim.world.scenarios").joinpath("box.toml").read_text(encoding="utf-8")
    text += '\n[[command]]\nt = 1.0\nentity = "CG-52"\norder = "fire"\n'
    path = tmp_path / "box-early-fire.toml"
    path.write_text(text, encoding="utf-8")
    return path


# ------------------------------------------------------------------------------ refused commands
def test_a_stale_scripted_fire_is_refused_and_the_run_goes_on(tmp_path):
    """F at once: SAM-1 destroys AIR-1 before the scenario's own fire at AIR-1 (t = 60 s) falls due; that fire
    is a `refused` event naming why, counted in summary.json, and the run carries on to its end (exit 0)."""
    from oodsim.cli import main

    out = tmp_path / "run"
    assert main(["run", str(box_with_early_fire(tmp_path)), "--duration", "75", "--out", str(out), "--quiet"]) == 0
    events = read_events(out)
    impact = next(e for e in events if e["kind"] == "impact")
    assert impact["target"] == "AIR-1" and impact["t"] < 60.0
    refused = [e for e in events if e["kind"] == "refused"]
    assert [(e["t"], e["entity"], e["order"], e["on"]) for e in refused] == [(60.0, "CG-52", "fire", "AIR-1")]
    assert refused[0]["reason"] == f"AIR-1 is gone (destroyed by {impact['entity']} at {impact['t']:g} s)"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["refused_commands"] == 1 and summary["complete"] and summary["sim_seconds"] == 75.0


def test_a_scenario_whose_commands_are_wrong_at_load_still_exits_2(tmp_path):
    bad = box_with_early_fire(tmp_path)
    bad.write_text(bad.read_text() + '\n[[command]]\nt = 5.0\nentity = "CG-52"\norder = "fire"\ntarget = "AIR-7"\n')
    p = subprocess.run([sys.executable, "-m", "oodsim.cli", "run", str(bad), "--out", str(tmp_path / "r")],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "AIR-7" in p.stderr, p.stderr
    assert "Traceback" not in p.stderr and not (tmp_path / "r").exists()


def test_live_box_goes_past_the_stale_fire_and_shows_the_refusal(tmp_path):
    """The issue's session over a real websocket: land and F at once; the clock passes 00:01:00, the
    refusal is in the event feed, no error, and a land on the deck the helicopter is on is refused too."""
    sim = Simulation(load_scenario("box"))
    src, srv = serve(sim, rate=64.0, run_dir=tmp_path / "live")
    try:
        with connect(ws_url(srv)) as ws:
            recv_json(ws, "world")
            for cmd in ({"cmd": "land"}, {"cmd": "fire"}):
                ws.send(json.dumps(cmd))
                assert recv_json(ws, "ack")["command"]["order"] == cmd["cmd"]
            feed, deadline = [], time.monotonic() + 60
            while time.monotonic() < deadline and not any(e["kind"] == "refused" for e in feed):
                frame = recv_json(ws, "frame")
                feed += frame["events"]
                assert frame["error"] is None
            refused = next(e for e in feed if e["kind"] == "refused")
            assert refused["on"] == "AIR-1" and "AIR-1 is gone (destroyed by SAM-1" in refused["reason"]
            t = recv_json(ws, "frame")["t"]
            assert recv_json(ws, "frame", timeout=20, pred=lambda m: m["t"] > max(t, 61.0) + 5)["error"] is None
            wait_for(lambda: sim.air.h_mode[0] == "ride", 60, "the landing")
            ws.send(json.dumps({"cmd": "land", "entity": "HELO-1", "on": "CV-63"}))
            err = recv_json(ws, "error")
            assert err["cmd"] == "land" and err["error"] == "land refused: HELO-1 is already on CV-63's deck"
        assert sim.stats.refused == 2 and src.faults.entries() == []
    finally:
        srv.stop()
        src.stop()
    summary = json.loads((tmp_path / "live" / "summary.json").read_text())
    assert summary["refused_commands"] == 2 and summary["faults"] == [] and summary["error"] is None
    kinds = [e["kind"] for e in read_events(tmp_path / "live")]
    assert kinds.count("refused") == 2 and kinds[0] == "start" and "impact" in kinds


# ------------------------------------------------------------------------------ the whole command set, headless
COMMANDS = tuple(protocol.SCHEMA)  # land hover launch fire pause rate seek inspect restart
ORDERS = ("land", "hover", "launch", "fire")


def random_command(rng, ids, duration):
    """One message the page could send (or a person typing it could), valid for protocol.parse."""
    c = str(rng.choice(COMMANDS))
    cmd, pick = {"cmd": c}, (lambda: str(rng.choice(ids)))
    if c in ORDERS and rng.random() < 0.5:
        cmd["entity"] = pick()
    if c in ("land", "hover") and rng.random() < 0.5:
        cmd["on"] = pick()
    if c == "fire" and rng.random() < 0.5:
        cmd["target"] = pick()
    if c == "pause" and rng.random() < 0.5:
        cmd["paused"] = bool(rng.random() < 0.5)
    if c == "rate":
        cmd["rate"] = float(rng.choice([1.0, 4.0, 16.0]))
    if c == "seek":
        cmd["t"] = float(rng.uniform(0, duration))
    if c == "inspect":
        cmd["entity"] = pick()
    return protocol.parse(json.dumps(cmd))


@pytest.mark.parametrize("name", builtin_scenarios())
def test_every_builtin_scenario_takes_1000_random_viewer_commands(name, tmp_path):
    """1,000 commands of the viewer's whole set at seeded random times of a 60-s headless run: it never
    stops, tracks.csv has every ship's row every second, and every order is done (queued and taken by
    the rules) or refused; the refusals are the summary's count."""
    duration, n = 60.0, 1000
    sc = load_scenario(name, duration=duration)
    sim = Simulation(sc)
    src = LiveSource(sim)  # not started: this thread steps the simulation and applies the commands
    log, rec = Log(), RunRecorder(tmp_path)
    sim.observers += [log, RecorderObserver(rec, 1.0)]
    rng = np.random.default_rng(19)
    ids = [e.id for e in sc.entities] + ["SAM-1", "GHOST-9"]
    done = refused = n_orders = 0
    for t in np.sort(rng.uniform(0.0, duration, n)):
        while sim.t < t:
            sim.step()
        cmd = random_command(rng, ids, duration)
        n_orders += cmd["cmd"] in ORDERS
        try:
            ack = src.apply(cmd)
        except CommandRefused:
            assert cmd["cmd"] in ORDERS
            refused += 1
        except UserError as exc:  # a control that does not apply now: answered, nothing else
            assert cmd["cmd"] in ("restart", "seek", "inspect"), exc
        else:
            done += cmd["cmd"] in ORDERS
            assert cmd["cmd"] not in ORDERS or ack["command"]["order"] == cmd["cmd"]
    while sim.t < duration - 1e-9 or sim.k % sim.steps_per_decision:
        sim.step()
    sim.step()  # one more decision cycle: the last commands reach the rules
    rec.close()
    assert done + refused == n_orders > 100
    scripted = sum(c.t <= sim.t for c in sc.commands)  # the scenario's own (box) fell due too
    at_once = [e for e in log.kind("refused") if "why" not in e]  # refused before reaching the rules
    assert len(log.kind("command")) + len(at_once) == n_orders + scripted and len(log.kind("command")) >= done
    assert not sim._pending and not [f for f in sim.engine.env.facts() if f.template.name == "command"]
    assert len(log.kind("refused")) == sim.stats.refused == sim.summary()["refused_commands"] >= refused
    rows = {}
    with open(tmp_path / "tracks.csv") as f:
        next(f)
        for line in f:
            t, ident, cls = line.split(",")[:3]
            if cls in SURFACE_CLASSES or cls == "HELO":
                rows.setdefault(ident, []).append(float(t))
    stayed = [e.id for e in sc.entities if e.cls in SURFACE_CLASSES or e.cls == "HELO"]
    assert sorted(rows) == sorted(stayed)
    assert all(ts == [0.1] + [float(k) for k in range(1, int(duration) + 1)] for ts in rows.values())


# ------------------------------------------------------------------------------ websocket clients
def ws_handshake(port):
    """A raw TCP websocket client, upgraded; the socket."""
    s = socket.create_connection(("127.0.0.1", port), timeout=5)
    s.sendall(f"GET /ws HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
              "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n".encode())
    head = b""
    while b"\r\n\r\n" not in head:
        head += s.recv(1)
    assert head.startswith(b"HTTP/1.1 101"), head
    return s


def kill(s):
    """Close with RST (SO_LINGER 0): what a killed browser process leaves behind."""
    s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
    s.close()


def test_a_client_killed_mid_frame_is_dropped_and_the_run_goes_on(lake_live):
    """Two raw clients die: one half-way through reading a frame, one half-way through sending one. The
    server drops both (no fault: a browser going away is normal); a third client keeps getting frames."""
    src, srv = lake_live
    with connect(ws_url(srv)) as healthy:
        recv_json(healthy, "world")
        reader = ws_handshake(srv.port)
        got = reader.recv(700)  # the start of the world message (several KB): mid-frame
        assert got[0] == 0x81 and len(got) <= 700
        writer = ws_handshake(srv.port)
        writer.sendall(bytes([0x81, 0xFE, 0x03, 0xE8, 1, 2, 3, 4]) + b"x" * 100)  # 1000-byte frame, 100 sent
        wait_for(lambda: src.hub.clients == 3, 5, "three clients")
        kill(reader)
        kill(writer)
        wait_for(lambda: src.hub.clients == 1, 10, "the dead clients' removal")
        t0 = recv_json(healthy, "frame")["t"]
        frame = recv_json(healthy, "frame", pred=lambda m: m["t"] > t0 + 2.0)
        assert frame["error"] is None and frame["faults"] == [] and frame["clients"] == 1
    assert src.running and src.faults.entries() == []


HOSTILE_N = 10_000


def hostile_message(rng, ids):
    """Random, oversized or hostile: bytes, broken JSON, deep nesting, wrong types, CLIPS text, big numbers ..."""
    k = rng.integers(0, 11)
    if k == 0:
        return bytes(rng.integers(0, 256, rng.integers(1, 64)).astype(np.uint8))
    if k == 1:
        if rng.random() < 0.05:
            return "B" * 5000  # over the server's 4 KB frame limit: the connection is closed
        return "".join(chr(c) for c in rng.integers(1, 0x2FFF, rng.integers(1, 80)))
    if k == 2:
        return '{"cmd": "pause", "pad": "' + "A" * int(rng.integers(1100, 3800)) + '"}'  # over 1 KB
    if k == 3:
        return "[" * int(rng.integers(100, 1000))
    if k == 4:
        return json.dumps({"cmd": str(rng.choice(["eval", "(facts)", "shutdown", ""])), "x": 1})
    if k == 5:
        return json.dumps({"cmd": "fire", "target": "(assert (order (ship CG-52)))"})
    if k == 6:
        return json.dumps({"cmd": "rate", "rate": float(rng.choice([1e308, -1, 0, 65]))})
    if k == 7:
        return '{"cmd": "rate", "rate": NaN}' if rng.random() < 0.5 else '{"cmd": "rate", "rate": "16"}'
    if k == 8:
        return json.dumps({"cmd": "land", "entity": str(rng.choice(ids)), "on": str(rng.choice(ids)), "x": None})
    if k == 9:
        return json.dumps([{"cmd": "pause"}] * 3)
    # valid in form, the ids may not exist (refused by the simulation), or a read-only inspect
    cmd = str(rng.choice(ORDERS + ("inspect",)))
    return json.dumps({"cmd": cmd, "entity": str(rng.choice(ids))})


def hostile_client(port, seed, n, batch=50):
    """Send n hostile messages over loopback in batches (the replies come back in order); oversized ones
    alone, expecting the server to close.  Counts of what was sent and what came back."""
    rng = np.random.default_rng(seed)
    out = dict.fromkeys(("sent", "replies", "acks", "refused", "closed", "valid", "malformed"), 0)

    def flush(ws, pending):
        for _ in range(pending):
            reply = json.loads(ws.recv(timeout=10))
            while reply["type"] not in ("error", "ack"):  # frames arrive in between
                reply = json.loads(ws.recv(timeout=10))
            out["replies"] += 1
            out["acks"] += reply["type"] == "ack"
            out["refused"] += " refused: " in reply.get("error", "")
        return 0

    while out["sent"] < n:
        with connect(f"ws://127.0.0.1:{port}/ws", max_size=None) as ws:
            recv_json(ws, "world")
            pending = 0
            while out["sent"] < n:
                msg = hostile_message(rng, ["CG-52", "CV-63", "AOR-1", "HELO-1", "GHOST-1"])
                out["sent"] += 1
                try:
                    protocol.parse(msg)
                    out["valid"] += 1
                except UserError:
                    out["malformed"] += 1
                if len(msg) > protocol.MAX_MESSAGE_BYTES * 4:
                    pending = flush(ws, pending)
                    ws.send(msg)
                    with pytest.raises(ConnectionClosed):
                        while True:
                            ws.recv(timeout=10)
                    assert ws.close_code == 1009  # "message too big"
                    out["closed"] += 1
                    break
                ws.send(msg)
                pending += 1
                if pending >= batch:
                    pending = flush(ws, pending)
            flush(ws, pending)
    return out


def test_10000_random_oversized_and_hostile_messages_are_answered_and_dropped(lake_live):
    """Four loopback clients send 10,000 hostile messages between them: each gets its one reply (error or
    ack) or, over the 4 KB frame limit, its connection is closed; malformed ones are counted; the run goes on."""
    src, srv = lake_live
    results = []
    threads = [threading.Thread(target=lambda s=seed: results.append(hostile_client(srv.port, s, HOSTILE_N // 4)))
               for seed in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(120)
    assert len(results) == 4, "a client did not finish"
    total = {k: sum(r[k] for r in results) for k in results[0]}
    assert total["sent"] == HOSTILE_N and total["replies"] + total["closed"] == HOSTILE_N and total["closed"] > 5
    assert total["valid"] > 500 and total["refused"] > 100 and total["acks"] > 100
    assert src.rejected == total["malformed"] - total["closed"]  # the closed ones never reached the parser
    assert src.sim.stats.refused == total["refused"] and src.error is None and src.faults.entries() == []
    with connect(ws_url(srv)) as ws:
        recv_json(ws, "world")
        t0 = recv_json(ws, "frame")["t"]
        assert recv_json(ws, "frame", 10, lambda m: m["t"] > t0 + 2.0)["error"] is None


@pytest.fixture
def lake_live(tmp_path):
    src, srv = serve(Simulation(load_scenario("lake")), rate=4.0, run_dir=tmp_path / "run")
    yield src, srv
    srv.stop()
    src.stop()


# ------------------------------------------------------------------------------ DIS socket, full disk
def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_the_dis_socket_closed_under_a_running_exercise_is_contained(tmp_path):
    """Close the DIS link's socket while the run publishes and listens: the fault is written with its
    traceback to faults.log, shown in the frames, DIS is switched off, the simulation steps on."""
    from oodsim.dis.link import DisLink
    from oodsim.dis.observer import DisObserver
    from oodsim.geo import Frame

    sc = load_scenario("lake")
    link = DisLink(Frame(*sc.origin), address="127.255.255.255", port=free_udp_port(), exercise=19)
    sim = Simulation(sc)
    src, srv = serve(sim, rate=8.0, run_dir=tmp_path / "run", extra_observers=[DisObserver(link)])
    try:
        wait_for(lambda: sim.t > 2.0 and link.publisher.stats["entity_state"] > 0, 20, "DIS traffic")
        link.receiver.close()  # under the running exercise
        fault = wait_for(lambda: [f for f in src.faults.entries() if f["part"] == "DIS link"], 20, "the fault")[0]
        assert fault["off"] and "OSError" in fault["error"] and "Bad file descriptor" in fault["error"]
        t_fault = fault["t"]
        with connect(ws_url(srv)) as ws:
            recv_json(ws, "world")
            frame = recv_json(ws, "frame", 20, lambda m: m["t"] > t_fault + 4.0)
            assert frame["error"] is None and frame["faults"][0]["part"] == "DIS link"
        log = (tmp_path / "run" / "faults.log").read_text()
        assert "DIS link (switched off): OSError" in log and "Traceback (most recent call last)" in log
        assert "receiver.py" in log
    finally:
        srv.stop()
        src.stop()
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["faults"][0]["part"] == "DIS link" and summary["error"] is None
    assert summary["sim_seconds"] > t_fault + 4.0


@pytest.fixture
def full_dir(tmp_path):
    """A folder on a full filesystem: a 256 KiB tmpfs filled to the last block (we are root)."""
    mnt = tmp_path / "tiny"
    mnt.mkdir()
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(mnt)], capture_output=True, text=True)
    assert p.returncode == 0, f"cannot mount a tmpfs here: {p.stderr}"
    try:
        fd = os.open(mnt / "filler", os.O_WRONLY | os.O_CREAT)
        try:
            with pytest.raises(OSError) as exc:
                while True:
                    os.write(fd, b"\0" * 4096)
        finally:
            os.close(fd)
        assert exc.value.errno == 28  # ENOSPC
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def test_a_run_folder_on_a_full_filesystem_is_contained(full_dir, capfd):
    """The recorder cannot write (ENOSPC): it is switched off, the fault goes to stderr with its traceback
    (faults.log cannot be written either) and to the viewer; the simulation steps on; once there is room
    again, summary.json says what happened."""
    run = full_dir / "run"
    sim = Simulation(load_scenario("lake"))
    src, srv = serve(sim, rate=8.0, run_dir=run)
    try:
        fault = wait_for(lambda: [f for f in src.faults.entries() if f["part"] == "recorder"], 10, "the fault")[0]
        assert fault["off"] and "No space left on device" in fault["error"]
        with connect(ws_url(srv)) as ws:
            recv_json(ws, "world")
            frame = recv_json(ws, "frame", 20, lambda m: m["t"] > 4.0)
            assert frame["error"] is None and frame["faults"][0]["part"] == "recorder"
        err = capfd.readouterr().err
        assert "oodsim: fault, t = 0 s, recorder (switched off): OSError: [Errno 28] No space left on device" in err
        assert "could not write" in err and "Traceback (most recent call last)" in err
        os.remove(full_dir / "filler")  # room again: the end of the run can be written
    finally:
        srv.stop()
        src.stop()
    summary = json.loads((run / "summary.json").read_text())
    assert summary["faults"][0]["part"] == "recorder" and summary["sim_seconds"] > 4.0


# ------------------------------------------------------------------------------ the core step fails
CRASH_ON_LAUNCH = """(defrule crash-on-launch "a user's rule with a run-time error: 1 divided by 0"
  (declare (salience 10000))
  (command (entity ?h) (order launch))
  =>
  (printout t (/ 1 0) crlf))
"""


def test_an_error_in_the_core_step_stops_the_run_plainly_and_it_can_be_restarted(tmp_path):
    """A user rule that divides by zero when a launch command arrives: the run stops saying where and why,
    its folder is closed with complete = false; restart starts the scenario afresh in RUN-restart1."""
    rules = tmp_path / "crash.clp"
    rules.write_text(CRASH_ON_LAUNCH)
    sc = box_without_script(tmp_path)
    src, srv = serve(Simulation(sc, SimOptions(rule_files=(str(rules),))), rate=16.0, run_dir=tmp_path / "run")
    try:
        with connect(ws_url(srv)) as ws:
            recv_json(ws, "world")
            recv_json(ws, "frame", 10, lambda m: m["t"] > 2.0)
            ws.send(json.dumps({"cmd": "restart"}))
            assert "still going" in recv_json(ws, "error")["error"]
            ws.send(json.dumps({"cmd": "launch"}))
            recv_json(ws, "ack")
            stopped = recv_json(ws, "frame", 10, lambda m: m["error"] is not None)
            assert stopped["error"].startswith("the simulation stopped at 00:00:")
            assert "CLIPS error while running the rules" in stopped["error"] and "restart" in stopped["error"]
            t_stop = stopped["t"]
            time.sleep(0.5)
            assert recv_json(ws, "frame")["t"] == t_stop  # stopped for good, still serving
            summary = json.loads((tmp_path / "run" / "summary.json").read_text())
            assert summary["complete"] is False and "CLIPS error" in summary["error"]
            assert "simulation step (switched off)" in (tmp_path / "run" / "faults.log").read_text()
            ws.send(json.dumps({"cmd": "restart"}))
            ack = recv_json(ws, "ack")
            assert ack["restarts"] == 1 and ack["out"] == str(tmp_path / "run-restart1")
            frame = recv_json(ws, "frame", 10, lambda m: m["error"] is None and 1.0 < m["t"] < t_stop)
            assert frame["faults"] == [] and src.sim.t < t_stop + 5
        assert (tmp_path / "run-restart1" / "events.jsonl").exists()
    finally:
        srv.stop()
        src.stop()


def test_a_fault_log_keeps_each_fault_once_and_counts_repeats(tmp_path):
    from oodsim.sim.faults import FaultLog

    seen = []
    log = FaultLog(tmp_path, on_fault=seen.append)
    for _ in range(3):
        try:
            {}["x"]
        except KeyError as exc:
            log.record("frame builder", exc, 1.5)
    assert [(e["part"], e["count"]) for e in log.entries()] == [("frame builder", 3)] and len(seen) == 1
    assert (tmp_path / "faults.log").read_text().count("Traceback") == 1
