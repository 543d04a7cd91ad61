"""Receiver: remote tracks in our frame, own/other-exercise filtering, timeouts, port sharing, multicast."""

import json
import socket
import time

import numpy as np
import pytest

from oodsim import geo, units
from oodsim.dis import codec, enums
from oodsim.dis.pdus import EntityId, EntityState
from oodsim.dis.publisher import Publisher
from oodsim.dis.receiver import Receiver

FRAME = geo.Frame(36.6, -121.9)


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(rx, t, n_pdus, timeout=2.0):
    deadline = time.monotonic() + timeout
    while rx.counts["pdus"] < n_pdus and time.monotonic() < deadline:
        rx.poll(t)
        time.sleep(0.001)
    rx.poll(t)


def test_remote_entities_appear_in_our_local_frame():
    """A remote ship (another application, another chart origin 10 km away) is seen at the right yards,
    heading, speed and class, dead-reckoned between its PDUs."""
    port = free_port()
    other = geo.Frame(36.65, -121.85)  # the sender's chart origin differs from ours
    with Receiver(FRAME, port=port, site=1, application=10) as rx, \
            Publisher(other, port=port, site=2, application=30) as pub:
        v = units.kts_to_yds(20.0)
        pub.step(0.0, ["CV-63", "HELO-1"], ["CV", "HELO"], [0.0, 500.0], [0.0, 500.0], [0.0, 150.0],
                 [90.0, 180.0], [20.0, 60.0], climb=[0.0, 5.0])
        wait_for(rx, 0.0, 2)
        s = rx.snapshot(4.0)  # 4 s after the PDU: dead-reckoned
        i = s.ids.index("CV-63")
        truth = FRAME.from_ecef(other.to_ecef(v * 4.0, 0.0, 0.0))
        assert abs(s.x[i] - truth[0]) < 1.0 and abs(s.y[i] - truth[1]) < 1.0 and abs(s.z[i] - truth[2]) < 1.0
        assert s.classes[i] == "CV" and s.force[i] == enums.FORCE_FRIENDLY
        assert s.speed[i] == pytest.approx(20.0, abs=1e-3)
        # heading/course differ only by the meridian convergence between the two origins (< 0.05 deg)
        assert abs(units.norm180(s.heading[i] - 90.0)) < 0.05 and abs(units.norm180(s.course[i] - 90.0)) < 0.05
        j = s.ids.index("HELO-1")
        # our "up" is tilted 0.06 deg from the sender's (7 km apart): 60 kts x 0.0011 rad of its speed shows as climb
        assert s.classes[j] == "HELO" and s.climb[j] == pytest.approx(5.0, abs=0.1)
        assert s.age[j] == pytest.approx(4.0)
        assert rx.entity_id_of("HELO-1") == EntityId(2, 30, 2)


def test_own_and_other_exercise_pdus_are_ignored():
    """Same site+application = our own broadcast echo; another exercise id = not our exercise."""
    port = free_port()
    with Receiver(FRAME, port=port, site=1, application=20, exercise=1) as rx, \
            Publisher(FRAME, port=port, site=1, application=20, exercise=1) as mine, \
            Publisher(FRAME, port=port, site=1, application=21, exercise=2) as other:
        mine.step(0.0, ["CG-52"], ["CG"], 0.0, 0.0, 0.0, 0.0, 10.0)
        other.step(0.0, ["CG-99"], ["CG"], 0.0, 0.0, 0.0, 0.0, 10.0)
        mine.fire(0.0, "CG-52", "SAM-1")
        wait_for(rx, 0.0, 3)
        assert rx.tracks == {}
        assert rx.counts["own"] == 2 and rx.counts["other_exercise"] == 1
        assert rx.events() == []


def test_timeouts_are_per_class():
    """No PDU for more than 12 s drops a track; a class given a longer timeout is kept."""
    port = free_port()
    with Receiver(FRAME, port=port, site=1, application=10, timeouts={"CV": 60.0}) as rx, \
            Publisher(FRAME, port=port, site=1, application=20) as pub:
        pub.step(0.0, ["CG-52", "CV-63"], ["CG", "CV"], [0.0, 1e4], [0.0, 0.0], 0.0, 0.0, 10.0)
        wait_for(rx, 0.0, 2)
        rx.poll(12.0)
        assert len(rx.tracks) == 2
        rx.poll(12.5)
        assert [tr.marking for tr in rx.tracks.values()] == ["CV-63"]
        assert rx.counts["timed_out"] == 1
        rx.poll(60.5)
        assert rx.tracks == {}


def test_processes_share_the_port_on_loopback_broadcast():
    """SO_REUSEADDR+SO_REUSEPORT on 127.255.255.255: two listeners on one port each get every PDU."""
    port = free_port()
    with Receiver(FRAME, port=port, site=9, application=1) as a, Receiver(FRAME, port=port, site=9, application=2) as b, \
            Publisher(FRAME, port=port, site=1, application=20) as pub:
        pub.step(0.0, ["CG-52", "CV-63", "AOR-1"], ["CG", "CV", "AOR"], [0, 1, 2], [0, 0, 0], 0, 0, 5.0)
        wait_for(a, 0.0, 3)
        wait_for(b, 0.0, 3)
        assert len(a.tracks) == len(b.tracks) == 3


def test_multicast_by_option():
    """A multicast group instead of broadcast: joined on 127.0.0.1, TTL 0, so it never leaves the host."""
    port = free_port()
    group = "239.255.78.3"
    with Receiver(FRAME, address=group, port=port, site=1, application=10) as rx, \
            Publisher(FRAME, address=group, port=port, site=1, application=20) as pub:
        pub.step(0.0, ["CG-52"], ["CG"], 0.0, 0.0, 0.0, 0.0, 10.0)
        wait_for(rx, 0.0, 1)
        assert [tr.marking for tr in rx.tracks.values()] == ["CG-52"]


def test_unlike_markings_and_duplicates_get_unique_ids():
    """Two applications both calling a ship CG-52 become two distinct contacts."""
    port = free_port()
    with Receiver(FRAME, port=port, site=1, application=10) as rx:
        send, dest = socket.socket(socket.AF_INET, socket.SOCK_DGRAM), ("127.255.255.255", port)
        send.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
        for app in (40, 41):
            pdu = EntityState(EntityId(1, app, 1), enums.CLASSES["CG"].entity_type, 1, tuple(FRAME.origin_ecef),
                              marking="CG-52")
            send.sendto(codec.encode(pdu), dest)
        pdu = EntityState(EntityId(1, 42, 7), enums.EntityType(1, 3, 826, 6, 1, 0), 3, tuple(FRAME.origin_ecef))
        send.sendto(codec.encode(pdu), dest)
        send.close()
        wait_for(rx, 0.0, 3)
        s = rx.snapshot(0.0)
        assert sorted(s.ids) == ["CG-52@1:40:1", "CG-52@1:41:1", "DIS-1:42:7"]
        assert s.classes[s.ids.index("DIS-1:42:7")] == "CG"  # a frigate of another navy: a combatant
        np.testing.assert_allclose([s.x, s.y, s.z], 0.0, atol=1e-6)


def test_fire_target_can_be_a_remote_entity():
    """The publisher names a remote contact as the target through the receiver's id lookup."""
    port = free_port()
    with Receiver(FRAME, port=port, site=1, application=10) as rx, \
            Publisher(FRAME, port=port, site=2, application=50) as enemy:
        enemy.step(0.0, ["AIR-1"], ["AIR"], 20000.0, 20000.0, 3000.0, 225.0, 450.0)
        wait_for(rx, 0.0, 1)
        with Receiver(FRAME, port=port, site=2, application=51) as watcher, \
                Publisher(FRAME, port=port, site=1, application=10, resolve_remote=rx.entity_id_of) as pub:
            pub.step(1.0, ["CG-52"], ["CG"], 0.0, 0.0, 0.0, 0.0, 10.0)
            pub.fire(1.0, "CG-52", "SAM-1", "AIR-1")
            wait_for(watcher, 1.0, 2)
            ((_, fire),) = watcher.events()
            assert fire.target_id == enemy.entity_id("AIR-1") == EntityId(2, 50, 1)


@pytest.mark.slow
@pytest.mark.realtime
def test_two_processes_see_each_others_ships_not_their_own():
    """Two processes, each a DisLink owning one ship on a head-on course: each sees exactly the other's."""
    import subprocess
    import sys

    from oodsim.dis.link import DisLink

    port = free_port()
    child = f"""
import time, json
from oodsim import geo, units
from oodsim.dis.link import DisLink
f = geo.Frame(36.6, -121.9)
seen = set()
with DisLink(f, port={port}, application=202) as link:
    t0 = time.monotonic()
    while time.monotonic() - t0 < 6.0:  # > one 5 s heartbeat: a late joiner hears everyone
        t = time.monotonic() - t0
        r = link.step(t, ["CV-63"], ["CV"], 0.0, 10000.0 - units.kts_to_yds(20.0) * t, 0.0, 180.0, 20.0)
        seen.update(r.ids)
        time.sleep(0.05)
print(json.dumps(sorted(seen)))
"""
    proc = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = set()
    ys = []
    with DisLink(FRAME, port=port, application=101) as link:
        t0 = time.monotonic()
        while proc.poll() is None and time.monotonic() - t0 < 20:
            t = time.monotonic() - t0
            r = link.step(t, ["CG-52"], ["CG"], 0.0, units.kts_to_yds(15.0) * t, 0.0, 0.0, 15.0)
            seen.update(r.ids)
            if "CV-63" in r.ids:
                ys.append((t, r.y[r.ids.index("CV-63")]))
            time.sleep(0.05)
        summary = link.summary()
    out, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert json.loads(out) == ["CG-52"]
    assert seen == {"CV-63"}
    assert summary["received"]["own"] > 0  # our own broadcasts came back and were ignored
    # the remote carrier closes at 20 kts (dead-reckoned between its PDUs)
    assert ys[-1][1] < ys[0][1]
    assert summary["drops"] == {"truncated": 0, "malformed": 0, "unknown_type": 0, "oversized": 0}
