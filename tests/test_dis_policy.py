"""Send policy over real loopback sockets: heartbeats, DR-threshold updates, loss, final PDUs, weapons."""

import socket
import time

import numpy as np
import pytest

from oodsim import geo, units
from oodsim.dis import enums
from oodsim.dis.pdus import Detonation, Fire
from oodsim.dis.publisher import Publisher
from oodsim.dis.receiver import Receiver

FRAME = geo.Frame(36.6, -121.9)


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def link():
    """A publisher (site 1, application 20) and a receiver (application 10) sharing a random port."""
    port = free_port()
    rx = Receiver(FRAME, port=port, site=1, application=10)
    pub = Publisher(FRAME, port=port, site=1, application=20)
    yield pub, rx
    pub.close()
    rx.close()


def sync(pub, rx, t):
    """Poll until every PDU the publisher put on the wire has arrived (loopback is lossless, not instant)."""
    want = sum(pub.stats[k] for k in ("entity_state", "fire", "detonation")) - pub.stats["lost_on_purpose"]
    deadline = time.monotonic() + 2.0
    while True:
        rx.poll(t)
        if rx.counts["pdus"] >= want or time.monotonic() > deadline:
            return


def circle(t, v_yds, rate_dps, h0=0.0, x0=0.0, y0=0.0):
    """Exact position/heading of a steady turn: x = x0 + v/w (cos h0 - cos h), y = y0 + v/w (sin h - sin h0)."""
    w = np.radians(rate_dps)
    h = np.radians(h0) + w * t
    return x0 + v_yds / w * (np.cos(np.radians(h0)) - np.cos(h)), y0 + v_yds / w * (np.sin(h) - np.sin(np.radians(h0))), \
        np.degrees(h) % 360


def test_straight_course_sends_only_heartbeats(link):
    """A ship holding course and speed: DR is exact, so PDUs go out at t = 0, 5, 10 ... and never between."""
    pub, rx = link
    v = units.kts_to_yds(15.0)
    h = np.radians(30.0)
    sent_at = []
    for k in range(1201):  # 120 s at 10 Hz
        t = k * 0.1
        if pub.step(t, ["CG-52"], ["CG"], v * t * np.sin(h), v * t * np.cos(h), 0.0, 30.0, 15.0):
            sent_at.append(t)
    np.testing.assert_allclose(sent_at, np.arange(0.0, 120.1, 5.0), atol=1e-9)
    sync(pub, rx, 120.0)
    assert rx.counts["entity_state"] == 25


def test_turn_triggers_updates_and_receiver_stays_within_thresholds(link):
    """Turning at 1 deg/s: more PDUs than heartbeats, and at every step the receiver's dead-reckoned
    track is within 1 m and 3 deg of the truth (the sender's thresholds)."""
    pub, rx = link
    v = units.kts_to_yds(15.0)
    worst_m = worst_deg = later_deg = 0.0
    for k in range(181):
        t = float(k)
        x, y, h = circle(t, v, 1.0)
        pub.step(t, ["CG-52"], ["CG"], x, y, 0.0, h, 15.0)
        sync(pub, rx, t)
        s = rx.snapshot(t)
        worst_m = max(worst_m, units.yd_to_m(np.hypot(s.x[0] - x, s.y[0] - y)))
        err = abs(units.norm180(s.heading[0] - h))
        worst_deg = max(worst_deg, err)
        if k >= 10:  # the first PDU has no turn rate yet (no previous step to difference)
            later_deg = max(later_deg, err)
    n = pub.sent_by_entity["CG-52"]
    assert n > 181 / 5 + 1, n
    assert worst_m <= 1.0 + 1e-6
    assert worst_deg <= 3.0
    # once the angular velocity is in the PDUs, RPW follows the turn's heading closely
    assert later_deg < 0.1


def test_heartbeats_resume_after_the_turn(link):
    """Straight 60 s, 90 deg turn, straight again: after the turn the intervals are back to 5 s."""
    pub, rx = link
    v = units.kts_to_yds(12.0)
    x = y = 0.0
    h = 0.0
    sent_at = []
    for k in range(241):
        t = float(k)
        if 60 <= k < 150:
            h += 1.0
        if k:
            x += v * np.sin(np.radians(h))
            y += v * np.cos(np.radians(h))
        if pub.step(t, ["AOR-1"], ["AOR"], x, y, 0.0, h, 12.0):
            sent_at.append(t)
    before = [s for s in sent_at if s <= 60]
    turning = [s for s in sent_at if 60 < s <= 150]
    after = np.diff([s for s in sent_at if s > 151])
    assert before == [0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60]
    assert len(turning) > 90 / 5
    assert set(after) == {5.0}


def test_twenty_percent_loss_keeps_track_within_bound():
    """20 % of PDUs dropped on purpose: a zigzagging ship stays tracked (never times out) and the
    receiver's dead-reckoned error stays under 30 m; a straight runner stays within 1 m (DR exact)."""
    port = free_port()
    rx = Receiver(FRAME, port=port, site=1, application=10)
    pub = Publisher(FRAME, port=port, site=1, application=20, loss=0.2, seed=7)
    v = units.kts_to_yds(18.0)
    xz = yz = 0.0
    hz = 0.0
    worst = {"CG-52": 0.0, "CV-63": 0.0}
    try:
        for k in range(601):
            t = float(k)
            hz += 2.0 if (k // 60) % 2 == 0 else -2.0  # rudder over every minute
            hz = hz % 360
            if k:
                xz += v * np.sin(np.radians(hz))
                yz += v * np.cos(np.radians(hz))
            xs, ys = 5000.0 + v * t, 0.0
            pub.step(t, ["CG-52", "CV-63"], ["CG", "CV"], [xz, xs], [yz, ys], 0.0, [hz, 90.0], 18.0)
            sync(pub, rx, t)
            s = rx.snapshot(t)
            assert "CG-52" in s.ids, f"zigzagging ship lost at t={t}"
            for i, name in enumerate(s.ids):
                truth = (xz, yz) if name == "CG-52" else (xs, ys)
                worst[name] = max(worst[name], units.yd_to_m(np.hypot(s.x[i] - truth[0], s.y[i] - truth[1])))
        lost = pub.stats["lost_on_purpose"] / pub.stats["entity_state"]
        assert 0.15 < lost < 0.25
        assert worst["CG-52"] < 30.0, worst  # worst seen with this seed: 21 m
        assert worst["CV-63"] < 1.0, worst
    finally:
        pub.close()
        rx.close()


def test_removed_entity_gets_a_final_deactivated_pdu(link):
    """An entity absent from a step is deactivated at once; the receiver drops it without waiting."""
    pub, rx = link
    pub.step(0.0, ["CG-52", "CV-63"], ["CG", "CV"], [0.0, 1000.0], [0.0, 0.0], 0.0, [0.0, 90.0], 10.0)
    sync(pub, rx, 0.0)
    assert len(rx.tracks) == 2
    pub.step(1.0, ["CV-63"], ["CV"], [1000.0], [0.0], 0.0, [90.0], 10.0)
    sync(pub, rx, 1.0)
    assert [tr.marking for tr in rx.tracks.values()] == ["CV-63"]
    assert rx.counts["deactivated"] == 1
    assert not pub.remove(2.0, "CG-52")  # already gone: no second final PDU
    pub.close(3.0)
    sync(pub, rx, 3.0)
    assert rx.tracks == {} and rx.counts["deactivated"] == 2
    pub.close = lambda *a: None  # the fixture's close: socket already closed


def test_fire_and_detonation_share_one_event_id(link):
    """Launch -> Fire PDU, impact -> Detonation PDU: same event id; munition id = the missile's own entity id."""
    pub, rx = link
    ids, classes = ["CG-52", "AIR-1"], ["CG", "AIR"]
    pub.step(0.0, ids, classes, [0.0, 20000.0], [0.0, 20000.0], [0.0, 3000.0], [0.0, 225.0], [15.0, 450.0])
    event = pub.fire(1.0, "CG-52", "SAM-1", "AIR-1")
    for k in range(1, 6):
        pub.step(float(k), ids + ["SAM-1"], classes + ["SAM"], [0.0, 20000.0, 0.0], [0.0, 20000.0, 0.0],
                 [0.0, 3000.0, 40.0 * k], [0.0, 225.0, 45.0], [15.0, 450.0, 0.0], climb=[0.0, 0.0, 80.0],
                 pitch=[0.0, 0.0, 90.0])
    assert pub.detonate(5.0, "SAM-1", result="proximate") == event
    pub.step(6.0, ids, classes, [0.0, 20000.0], [0.0, 20000.0], [0.0, 3000.0], [0.0, 225.0], [15.0, 450.0])
    sync(pub, rx, 6.0)
    evs = [e for _, e in rx.events()]
    fire = next(e for e in evs if isinstance(e, Fire))
    det = next(e for e in evs if isinstance(e, Detonation))
    assert fire.event_id == det.event_id == event == (1, 20, 1)
    assert fire.munition_id == det.munition_id == pub.entity_id("SAM-1")
    assert fire.firing_id == det.firing_id == pub.entity_id("CG-52")
    assert fire.target_id == det.target_id == pub.entity_id("AIR-1")
    assert det.result == enums.DET_ENTITY_PROXIMATE
    assert fire.descriptor.munition_type == enums.CLASSES["SAM"].entity_type
    assert sorted(tr.marking for tr in rx.tracks.values()) == ["AIR-1", "CG-52"]  # the missile's final PDU came


def test_dis_timestamps_follow_simulation_time(link):
    """Relative timestamps carry the simulation clock past the hour (6.2.88), LSB 0."""
    pub, rx = link
    seen = []
    rx_feed = rx.feed
    rx.feed = lambda data, t: (seen.append(int.from_bytes(data[4:8], "big")), rx_feed(data, t))
    pub.step(3725.5, ["CG-52"], ["CG"], 0.0, 0.0, 0.0, 0.0, 0.0)
    sync(pub, rx, 0.0)
    from oodsim.dis import timestamp
    secs, absolute = timestamp.decode(seen[0])
    assert not absolute and secs == pytest.approx(125.5, abs=1e-5)
