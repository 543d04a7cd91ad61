"""The DIS link at scale: bundled datagrams, track slots reused, snapshot = per-track dead reckoning,
and the observer's once-per-decision-cycle rate."""

import socket
import time
from types import SimpleNamespace

import numpy as np
import pytest

from oodsim import geo, units
from oodsim.dis import codec, deadreckon, enums
from oodsim.dis.observer import DisObserver
from oodsim.dis.pdus import EntityId, EntityState
from oodsim.dis.publisher import Publisher
from oodsim.dis.receiver import Receiver

FRAME = geo.Frame(36.6, -121.9)


class Sink:
    """A socket that keeps what is sent (and has nothing to receive)."""

    def __init__(self):
        self.out = []

    def sendto(self, data, dest):
        self.out.append(data)

    def recv(self, n):
        raise BlockingIOError

    def close(self):
        pass


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_bundled_pdus_arrive_whole_over_the_socket():
    """bundle_bytes=1440: ten 144-byte Entity State PDUs per datagram; the receiver splits them."""
    port = free_port()
    n = 25
    with Receiver(FRAME, port=port, site=1, application=10) as rx, \
            Publisher(FRAME, port=port, site=1, application=20, bundle_bytes=1440) as pub:
        sent = pub.step(0.0, [f"CG-{i}" for i in range(n)], ["CG"] * n, np.arange(n) * 100.0, 0.0, 0.0, 90.0, 12.0)
        deadline = time.monotonic() + 2.0
        while rx.counts["pdus"] < n and time.monotonic() < deadline:
            rx.poll(0.0)
        assert sent == n and pub.stats["entity_state"] == n and pub.stats["bytes"] == 144 * n
        assert rx.counts["datagrams"] == 3 and rx.counts["entity_state"] == n
        s = rx.snapshot(2.0)
        np.testing.assert_allclose(sorted(s.x), np.arange(n) * 100.0 + units.kts_to_yds(12.0) * 2.0, atol=0.01)
        pub.close(2.0)  # the final PDUs are bundled too
        deadline = time.monotonic() + 2.0
        while rx.counts["deactivated"] < n and time.monotonic() < deadline:
            rx.poll(2.0)
        assert rx.counts["datagrams"] == 6 and rx.counts["deactivated"] == n and rx.tracks == {}
    with pytest.raises(ValueError):
        Publisher(FRAME, sock=Sink(), bundle_bytes=100)


def test_loss_is_per_pdu_inside_bundles():
    sink = Sink()
    pub = Publisher(FRAME, sock=sink, loss=0.5, seed=3, bundle_bytes=8192)
    pub.step(0.0, [f"AOR-{i}" for i in range(400)], ["AOR"] * 400, np.arange(400.0), 0.0, 0.0, 0.0, 5.0)
    got = sum(len(codec.decode(d)) for d in sink.out)
    assert got == 400 - pub.stats["lost_on_purpose"] and 150 < got < 250
    assert all(len(d) <= 8192 for d in sink.out)


def _pdu(app, n, xy, heading=0.0, kts=10.0, marking=None, appearance=0, cls="CG"):
    info = enums.CLASSES[cls]
    speed = units.kts_to_ms(kts)
    v = FRAME.velocity_to_ecef(speed * np.sin(np.radians(heading)), speed * np.cos(np.radians(heading)))
    return codec.encode(EntityState(
        EntityId(2, app, n), info.entity_type, info.force, tuple(FRAME.to_ecef(*xy)), tuple(v),
        tuple(FRAME.hpr_to_euler(heading)), appearance, info.drm, angular_velocity=(0.0, 0.0, 0.01),
        marking=f"{cls}-{n}" if marking is None else marking))


def test_snapshot_is_per_track_dead_reckoning_through_slot_reuse():
    """Tracks come and go (deactivated, timed out, new ones in freed slots, a marking changes); the snapshot
    stays in track order with unique ids and equals dead reckoning of each track on its own."""
    rx = Receiver(FRAME, site=1, application=1, sock=Sink(), timeouts={"CV": 3.0})
    rng = np.random.default_rng(11)
    for n in range(1, 201):
        rx.feed(_pdu(7, n, rng.uniform(-2e4, 2e4, 2), rng.uniform(0, 360), rng.uniform(0, 25),
                     cls="CV" if n % 10 == 0 else "CG"), 0.0)
    for n in range(1, 201, 3):  # deactivate a third
        rx.feed(_pdu(7, n, (0.0, 0.0), appearance=enums.APPEARANCE_DEACTIVATED), 1.0)
    for n in range(2, 201, 5):  # update some
        rx.feed(_pdu(7, n, rng.uniform(-2e4, 2e4, 2), rng.uniform(0, 360), 8.0), 2.0)
    rx.feed(_pdu(7, 5, (100.0, 200.0), marking="CG-2"), 2.5)  # now shares a marking with entity 2
    for n in range(1, 41):  # newcomers from another application take the freed slots
        rx.feed(_pdu(8, n, rng.uniform(-2e4, 2e4, 2), rng.uniform(0, 360), 12.0), 3.0)
    s = rx.snapshot(4.0)  # CVs not updated since t=0 have timed out
    trs = list(rx.tracks.values())
    assert rx.counts["timed_out"] > 0 and len(s) == len(trs) == len(set(s.ids))
    assert s.keys == [tr.key for tr in trs] and s.markings == [tr.marking for tr in trs]
    assert "CG-2@2:7:2" in s.ids and "CG-2@2:7:5" in s.ids
    for i, tr in enumerate(trs):
        dt = 4.0 - tr.t_recv
        p = deadreckon.position(np.array([tr.drm]), tr.p0[None], tr.v0[None], tr.a0[None], np.array([dt]))
        c = deadreckon.orientation(np.array([tr.drm]), tr.c0[None], tr.w[None], np.array([dt]))
        x, y, z = FRAME.from_ecef(p[0])
        h, _, _ = FRAME.euler_to_hpr(*geo.dcm_to_euler(c[0]))
        assert (s.x[i], s.y[i], s.z[i]) == pytest.approx((x, y, z), abs=1e-6)
        assert abs(units.norm180(s.heading[i] - h)) < 1e-6
        assert s.age[i] == pytest.approx(dt) and s.classes[i] == tr.cls
    assert rx.entity_id_of("CG-2") == EntityId(2, 7, 2) and rx.entity_id_of("CG-2@2:7:5") == EntityId(2, 7, 5)
    assert rx.entity_id_of("nobody") is None


class _Link:
    def __init__(self):
        self.times = []

    def step(self, t, ids, *a, **kw):
        self.times.append(round(t, 6))
        return ids


class _Fleet:
    ids = ["CG-1", "CG-2", "CG-3"]
    classes = ["CG"] * 3
    speed_kts = np.zeros(3)
    state = SimpleNamespace(x=np.zeros(3), y=np.zeros(3), heading=np.zeros(3), u=np.ones(3), course=np.zeros(3),
                            roll=np.zeros(3))

    def __len__(self):
        return 3


def _sim(k, steps_per_decision, dt=1 / 30):
    return SimpleNamespace(k=k, t=k * dt, fleet=_Fleet(), air=None, steps_per_decision=steps_per_decision, remote=None)


@pytest.mark.parametrize("every, want", [(None, [0.1, 0.2, 0.3]), (1, [k / 30 for k in range(1, 10)])])
def test_observer_runs_the_link_once_per_decision_cycle(every, want):
    """Default: after the physics step that ends at a decision time (k % steps_per_decision == 0)."""
    link = _Link()
    obs = DisObserver(link, every=every)
    for k in range(1, 10):
        sim = _sim(k, 3)
        obs.on_step(sim)
        assert (sim.remote is not None) == (round(k / 30, 6) in link.times)
    assert link.times == [round(t, 6) for t in want]
    with pytest.raises(ValueError):
        DisObserver(link, every=0)


def test_publisher_send_check_matches_the_annex_e_reference():
    """The compiled send-policy loop decides as the numpy Annex E functions do: for 300 entities turning,
    speeding up and holding course over 30 steps, the PDUs due are those whose dead-reckoned position
    (from what was last sent) is off by over 1 m or orientation by over 3 deg, or whose heartbeat is due."""
    rng = np.random.default_rng(11)
    n = 300
    pub = Publisher(FRAME, sock=Sink(), site=1, application=5, drm={"AOR": enums.DRM_FVW, "CV": enums.DRM_STATIC})
    ids = [f"E{i}" for i in range(n)]
    classes = [("CG", "AOR", "CV", "HELO")[i % 4] for i in range(n)]
    x, y = rng.uniform(-2e4, 2e4, n), rng.uniform(-2e4, 2e4, n)
    heading, speed = rng.uniform(0, 360, n), rng.uniform(0, 25, n)
    rate, accel = rng.choice([0.0, 0.0, 1.5], n), rng.choice([0.0, 0.3], n)  # deg/s, kt/s
    due_total = 0
    for k in range(30):
        t = 0.5 * k
        slots = np.array([pub.entity_id(i).entity - 1 for i in ids])
        if k:
            sent_t = pub._sent_t[slots].copy()
            drm = pub._sent_drm[slots].astype(int)
            dt = t - sent_t
            p_dr = deadreckon.position(drm, pub._sent_p[slots], pub._sent_v[slots], pub._sent_a[slots], dt)
            c_dr = deadreckon.orientation(drm, pub._sent_c[slots], pub._sent_w[slots], dt)
            p_true = FRAME.to_ecef(x, y, 0.0)
            c_true = FRAME.dcm(heading)
            want = ((dt >= 5.0 - 1e-9) | (np.linalg.norm(p_true - p_dr, axis=-1) > 1.0)
                    | (deadreckon.angle_between(c_true, c_dr) > np.radians(3.0)))
        before = pub.stats["entity_state"]
        sent = pub.step(t, ids, classes, x, y, 0.0, heading, speed)
        assert pub.stats["entity_state"] - before == sent
        if k:
            assert sent == int(want.sum())
            assert np.array_equal(pub._sent_t[slots] == t, want)
            due_total += sent
        else:
            assert sent == n  # everyone is new
        crs = np.radians(heading)
        x, y = x + speed * units.KNOT_IN_YDS * 0.5 * np.sin(crs), y + speed * units.KNOT_IN_YDS * 0.5 * np.cos(crs)
        heading, speed = (heading + rate * 0.5) % 360.0, speed + accel * 0.5
    assert 0 < due_total < 29 * n  # some due, not all


@pytest.mark.slow
def test_remote_ships_join_the_picture_and_the_contact_facts_as_their_tracks_change():
    """While the receiver's tracks stay the same the picture keeps its id list (the fact tables need no
    re-key); a ship whose track appears is in the next cycle's picture, contacts and CLIPS facts."""
    from oodsim.benchmark.traffic import traffic_scenario
    from oodsim.sim.simulation import SimOptions, Simulation

    sim = Simulation(traffic_scenario(80, seed=2, duration=10.0), SimOptions(physics_hz=10, decision_hz=10))
    rx = Receiver(FRAME, site=1, application=1, sock=Sink())
    x0, y0 = float(sim.fleet.state.x[0]), float(sim.fleet.state.y[0])
    rx.feed(_pdu(7, 1, (x0 + 2000.0, y0)), 0.0)

    def cycle():
        sim.remote = rx.snapshot(sim.t)
        sim.step()
        pic, n = sim.surface_picture()
        con = sim.last_contacts
        return pic, n, {pic["ids"][j] for i, j in zip(con.own.tolist(), con.other.tolist()) if i == 0}

    pic1, n1, seen = cycle()
    assert n1 == 1 and pic1["ids"][-1] == "CG-1" and "CG-1" in seen
    pic2, _, _ = cycle()
    assert pic2["ids"] is pic1["ids"]
    rx.feed(_pdu(7, 2, (x0 - 1500.0, y0)), sim.t)
    pic3, n3, seen = cycle()
    assert n3 == 2 and pic3["ids"][-2:] == ["CG-1", "CG-2"] and {"CG-1", "CG-2"} <= seen
    facts = sim.engine.facts("contact")
    assert any("S00000" in f and "CG-2" in f for f in facts)
