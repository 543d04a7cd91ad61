"""`oodsim dis listen|record|replay` as a user runs them: separate processes sharing a loopback port."""

import json
import socket
import subprocess
import sys
import time

import pytest

from oodsim import geo
from oodsim.dis import codec, enums, pcap
from oodsim.dis.pdus import EntityId, EntityState
from oodsim.dis.publisher import Publisher
from oodsim.dis.receiver import Receiver

FRAME = geo.Frame(36.6, -121.9)
CLI = [sys.executable, "-m", "oodsim.cli", "dis"]


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def feed_while_running(proc, port, garbage=True):
    """Publish two ships (heartbeat 0.2 s) plus some junk until the CLI process exits."""
    junk = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    junk.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
    with Publisher(FRAME, port=port, site=4, application=44, heartbeat_s=0.2) as pub:
        t0 = time.monotonic()
        while proc.poll() is None and time.monotonic() - t0 < 30:
            t = time.monotonic() - t0
            pub.step(t, ["CG-52", "CV-63"], ["CG", "CV"], [0.0, 3000.0], [0.0, 1000.0], 0.0, [0.0, 270.0], [0.0, 0.0])
            if garbage:
                junk.sendto(b"\x07\x01\x01", ("127.255.255.255", port))
            time.sleep(0.1)
    junk.close()


@pytest.mark.slow
@pytest.mark.realtime
def test_listen_reports_entities_and_drops():
    """listen --duration: a table, then one JSON line with the entities heard and the drop counters."""
    port = free_port()
    proc = subprocess.Popen(CLI + ["listen", "--dis-port", str(port), "--duration", "3"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    feed_while_running(proc, port)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    lines = out.strip().splitlines()
    final = json.loads(lines[-1])
    markings = sorted(e["marking"] for e in final["entities"].values())
    assert markings == ["CG-52", "CV-63"]
    assert {e["class"] for e in final["entities"].values()} == {"CG", "CV"}
    assert final["entities"]["4:44:1"]["entity_type"] == str(enums.CLASSES["CG"].entity_type)
    assert final["counts"]["entity_state"] > 2 and final["drops"]["truncated"] > 2
    assert any("CG-52" in ln for ln in lines[:-1])  # the table


@pytest.mark.slow
@pytest.mark.realtime
def test_record_then_replay_keeps_bytes_and_timing(tmp_path):
    """record writes what it hears to a pcap; replay --rate 2 sends the same bytes at half the intervals."""
    port = free_port()
    path = tmp_path / "dis.pcap"
    proc = subprocess.Popen(CLI + ["record", str(path), "--dis-port", str(port), "--duration", "2.5"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    feed_while_running(proc, port, garbage=False)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    recorded = list(pcap.read(path))
    assert json.loads(out.strip().splitlines()[-1])["datagrams"] == len(recorded) > 0
    assert all(codec.decode(p)[0].marking in ("CG-52", "CV-63") for _, p, _ in recorded)

    # a short file with known gaps for the timing check
    short = tmp_path / "short.pcap"
    with pcap.Writer(short) as w:
        for k, t in enumerate([100.0, 100.5, 101.0]):
            w.write(t, codec.encode(EntityState(EntityId(5, 5, k + 1), enums.CLASSES["AOR"].entity_type,
                                                location=tuple(FRAME.origin_ecef), marking=f"AOR-{k}")))
    port2 = free_port()
    with Receiver(FRAME, port=port2, site=1, application=1) as rx:
        t0 = time.monotonic()
        got = subprocess.run(CLI + ["replay", str(short), "--dis-port", str(port2), "--rate", "2"],
                             capture_output=True, text=True, timeout=30)
        assert got.returncode == 0, got.stderr
        assert json.loads(got.stdout.strip().splitlines()[-1])["datagrams"] == 3
        deadline = time.monotonic() + 2
        while rx.counts["entity_state"] < 3 and time.monotonic() < deadline:
            rx.poll(0.0)
        assert sorted(tr.marking for tr in rx.tracks.values()) == ["AOR-0", "AOR-1", "AOR-2"]
        seconds = json.loads(got.stdout.strip().splitlines()[-1])["seconds"]
        assert 0.45 <= seconds < 0.9  # 1.0 s of recorded gaps played at rate 2
        assert time.monotonic() - t0 >= 0.45


@pytest.mark.parametrize("args, needle", [
    (["listen", "--dis-address", "8.8.8.8", "--duration", "0"], "--dis-address"),
    (["listen", "--dis-address", "not-an-ip"], "--dis-address"),
    (["listen", "--dis-port", "70000", "--duration", "0"], "--dis-port"),
    (["listen", "--duration", "-1"], "--duration"),
    (["replay", "/nonexistent/x.pcap"], "no such file"),
    (["replay", __file__], "not a pcap file"),
    (["replay", __file__, "--rate", "0"], "--rate"),
    (["record", "/nonexistent/dir/x.pcap", "--duration", "0"], "cannot write"),
])
def test_bad_input_is_one_line_and_exit_2(args, needle, capsys):
    from oodsim.cli import main

    assert main(["dis"] + args) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("oodsim: error:") and needle in lines[0], lines


@pytest.mark.realtime
def test_run_with_dis_bundle_packs_pdus_into_one_datagram(tmp_path):
    """oodsim run --dis --dis-bundle 1440: both ships' first Entity State PDUs leave in one datagram."""
    port = free_port()
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    rx.bind(("", port))
    rx.settimeout(20)
    proc = subprocess.Popen([sys.executable, "-m", "oodsim.cli", "run", "imazu-01", "--dis", "--dis-port", str(port),
                             "--dis-bundle", "1440", "--duration", "3", "--quiet", "--out", str(tmp_path / "r")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    sizes = []
    try:
        while not sizes:
            data, _ = rx.recvfrom(65536)
            if data[2] == 1:  # Entity State
                sizes.append(len(data))
    finally:
        rx.close()
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    assert sizes[0] == 2 * 144  # two PDUs back to back (each 144 bytes with no articulation)


def test_run_rejects_a_bundle_smaller_than_a_pdu(capsys):
    from oodsim.cli import main

    assert main(["run", "imazu-01", "--dis", "--dis-bundle", "100", "--duration", "1", "--quiet"]) == 2
    assert "--dis-bundle" in capsys.readouterr().err
