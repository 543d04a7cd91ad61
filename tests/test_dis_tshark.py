"""tshark's DIS dissector as the independent judge of what we put on the wire.

Live: capture our PDUs on lo with tshark while a Publisher sends them; offline: decode the pcap our
recorder wrote.  Without tshark these tests fail (tasks.py installs it): they are the protocol check.
"""

import json
import shutil
import socket
import subprocess
import time

import numpy as np
import pytest

from oodsim import geo
from oodsim.dis import enums, pcap
from oodsim.dis.publisher import Publisher

pytestmark = pytest.mark.needs_tshark

FRAME = geo.Frame(36.6, -121.9)
IDS = ["CG-52", "CV-63", "AOR-1", "HELO-1", "AIR-1"]
CLASSES = ["CG", "CV", "AOR", "HELO", "AIR"]
X = np.array([0.0, 2000.0, -3000.0, 500.0, 30000.0])
Y = np.array([0.0, 1000.0, -4000.0, 800.0, 25000.0])
Z = np.array([0.0, 0.0, 0.0, 150.0, 4000.0])


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def tshark():
    exe = shutil.which("tshark")
    assert exe, "tshark is not installed (python3 tasks.py test installs it; apt-get install tshark)"
    return exe


def find(obj, key):
    """All values of `key` anywhere in tshark's nested JSON, in document order."""
    out = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k == key:
                out.append(v)
            out.extend(find(v, key))
    elif isinstance(obj, list):
        for v in obj:
            out.extend(find(v, key))
    return out


def dis_layers(packets):
    return [p["_source"]["layers"]["dis"] for p in packets if "dis" in p["_source"]["layers"]]


def publish_scenario(pub):
    """Five entities, one shot: Entity State x5, Fire, Entity State (missile), Detonation, final ES (missile).

    Everyone holds still (speed 0), so within the 5 s heartbeat no other Entity State PDU is due."""
    pub.step(0.0, IDS, CLASSES, X, Y, Z, [0.0, 90.0, 180.0, 45.0, 225.0], 0.0)
    pub.fire(1.0, "CG-52", "SAM-1", "AIR-1")
    pub.step(1.0, IDS + ["SAM-1"], CLASSES + ["SAM"], np.append(X, 0.0), np.append(Y, 0.0), np.append(Z, 40.0),
             [0.0, 90.0, 180.0, 45.0, 225.0, 45.0], 0.0, pitch=[0, 0, 0, 0, 0, 90.0])
    pub.detonate(2.0, "SAM-1", result="impact")
    pub.step(2.0, IDS, CLASSES, X, Y, Z, [0.0, 90.0, 180.0, 45.0, 225.0], 0.0)


def check_decoded(layers, pub):
    """The facts tshark must agree with: type, length, ids, entity types, marking, ECEF position +-1 m."""
    layers = layers[:9]
    types = [int(find(d, "dis.pdu_type")[0]) for d in layers]
    assert types == [1, 1, 1, 1, 1, 2, 1, 3, 1]
    for d, t in zip(layers, types):
        assert int(find(d, "dis.proto_ver")[0]) == 7
        assert int(find(d, "dis.pdu_length")[0]) == {1: 144, 2: 96, 3: 104}[t]
    es = [d for d, t in zip(layers, types) if t == 1]
    truth = dict(zip(IDS + ["SAM-1"], list(FRAME.to_ecef(X, Y, Z)) + [FRAME.to_ecef(0.0, 0.0, 40.0)]))
    classes = dict(zip(IDS + ["SAM-1"], CLASSES + ["SAM"]))
    for d in es[:6]:
        marking = find(d, "dis.entity_marking")[0]
        eid = pub.entity_id(marking)
        got_id = [int(find(d, k)[0]) for k in ("dis.entity_id_site", "dis.entity_id_application", "dis.entity_id_entity")]
        assert got_id == list(eid)
        et = enums.CLASSES[classes[marking]].entity_type
        cat = find(d, "dis.category.surface") or find(d, "dis.category.air") or find(d, "dis.category")
        got_type = [int(find(d, "dis.entityKind")[0]), int(find(d, "dis.entityDomain")[0]),
                    int(find(d, "dis.country")[0]), int(cat[0]), int(find(d, "dis.subcategory")[0]),
                    int(find(d, "dis.specific")[0])]
        assert got_type == list(et[:6]), marking
        assert int(find(d, "dis.force_id")[0]) == enums.CLASSES[classes[marking]].force
        loc = [float(find(d, f"dis.entity_location.{c}")[0]) for c in "xyz"]
        assert np.linalg.norm(np.array(loc) - truth[marking]) < 1.0, marking
    # the missile's final PDU carries the deactivated bit (general appearance bit 23)
    assert int(find(es[-1], "dis.appearance")[0], 16) & (1 << 23)
    assert find(es[-1], "dis.entity_marking")[0] == "SAM-1"
    # Fire and Detonation: one event id, munition = the missile's entity
    fire, det = layers[5], layers[7]
    assert find(fire, "dis.event_number") == find(det, "dis.event_number") == ["1"]
    assert find(fire, "dis.entity_id_entity")[2] == find(det, "dis.entity_id_entity")[2] == str(pub.entity_id("SAM-1").entity)


def test_tshark_decodes_a_live_capture_on_loopback():
    """Capture on lo with tshark -i lo -f 'udp port N' while we broadcast; decode with the DIS dissector."""
    exe = tshark()
    port = free_port()
    cmd = [exe, "-i", "lo", "-f", f"udp port {port}", "-d", f"udp.port=={port},dis", "-c", "9",
           "-a", "duration:30", "-l", "-T", "json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = ""
        deadline = time.monotonic() + 20
        while "Capturing on" not in line:
            line = proc.stderr.readline()
            assert line or proc.poll() is None, f"tshark did not start: {proc.stderr.read()}"
            assert time.monotonic() < deadline, "tshark did not start capturing within 20 s"
        time.sleep(0.3)
        with Publisher(FRAME, port=port, site=3, application=77) as pub:
            publish_scenario(pub)
            out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, err
    check_decoded(dis_layers(json.loads(out)), pub)


def test_tshark_decodes_our_recorded_pcap(tmp_path):
    """The recorder's pcap (raw IPv4, linktype 228) decodes in tshark with the same facts."""
    exe = tshark()
    path = tmp_path / "stream.pcap"

    class Tap:  # a real UDP socket whose datagrams we also write to the pcap
        def __init__(self):
            self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
            self.writer = pcap.Writer(path)

        def sendto(self, data, dest):
            self.writer.write(time.time(), data, dst=dest)
            return self.sock.sendto(data, dest)

        def close(self):
            self.writer.close()
            self.sock.close()

    port = free_port()
    with Publisher(FRAME, port=port, site=3, application=78, sock=Tap(), address="127.255.255.255") as pub:
        publish_scenario(pub)
    got = subprocess.run([exe, "-r", str(path), "-d", f"udp.port=={port},dis", "-T", "json"],
                         capture_output=True, text=True, timeout=60)
    assert got.returncode == 0, got.stderr
    layers = dis_layers(json.loads(got.stdout))
    check_decoded(layers, pub)
    # closing the publisher deactivated the five entities still live
    assert sorted(find(d, "dis.entity_marking")[0] for d in layers[9:]) == sorted(IDS)
    assert all(int(find(d, "dis.appearance")[0], 16) & (1 << 23) for d in layers[9:])
    assert [p for _, p, _ in pcap.read(path)][0][:4] == bytes([7, 1, 1, 1])


@pytest.mark.parametrize("lat", [0.0, 60.0, -45.0])
def test_tshark_sees_positions_at_other_latitudes(tmp_path, lat):
    """ECEF positions within 1 m per tshark at several chart origins (a pcap written with our writer)."""
    exe = tshark()
    frame = geo.Frame(lat, 10.0)
    path = tmp_path / "p.pcap"
    from oodsim.dis import codec
    from oodsim.dis.pdus import EntityState
    with pcap.Writer(path) as w:
        for i, (x, y) in enumerate([(0.0, 0.0), (12000.0, -8000.0), (-30000.0, 20000.0)]):
            pdu = EntityState(entity_id=(1, 2, i + 1), entity_type=enums.CLASSES["CG"].entity_type,
                              location=tuple(frame.to_ecef(x, y, 0.0)), marking=f"S{i}")
            w.write(float(i), codec.encode(pdu))
    got = subprocess.run([exe, "-r", str(path), "-T", "json"], capture_output=True, text=True, timeout=60)
    layers = dis_layers(json.loads(got.stdout))
    assert len(layers) == 3
    for d, (x, y) in zip(layers, [(0.0, 0.0), (12000.0, -8000.0), (-30000.0, 20000.0)]):
        loc = np.array([float(find(d, f"dis.entity_location.{c}")[0]) for c in "xyz"])
        assert np.linalg.norm(loc - frame.to_ecef(x, y, 0.0)) < 1.0
