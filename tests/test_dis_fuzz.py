"""Hostile input: >= 100,000 mutated and random datagrams are counted and dropped, never a crash."""

import functools
import socket
import struct
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from oodsim import geo
from oodsim.dis import codec, enums
from oodsim.dis.pdus import Detonation, EntityId, EntityState, Fire, Munition
from oodsim.dis.receiver import DROP_REASONS, Receiver

FRAME = geo.Frame(36.6, -121.9)
N_FUZZ = 100_000


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def corpus():
    """Valid PDUs of every kind and class, from another application (site 2, app 7)."""
    out = []
    for n, (name, info) in enumerate(enums.CLASSES.items(), start=1):
        p = FRAME.to_ecef(1000.0 * n, -500.0 * n, 10.0 * n)
        out.append(codec.encode(EntityState(EntityId(2, 7, n), info.entity_type, info.force, tuple(p),
                                            (3.0, -1.0, 0.5), (0.1, -1.2, 0.3), drm=info.drm, marking=f"{name}-{n}",
                                            angular_velocity=(0.0, 0.0, 0.02), acceleration=(0.1, 0.0, 0.0))))
    m = Munition(enums.CLASSES["SAM"].entity_type, 1000, 3000, 1, 0)
    out.append(codec.encode(Fire(EntityId(2, 7, 1), EntityId(3, 1, 1), EntityId(2, 7, 5), (2, 7, 1), (1.0, 2.0, 3.0), m)))
    out.append(codec.encode(Detonation(EntityId(2, 7, 1), EntityId(3, 1, 1), EntityId(2, 7, 5), (2, 7, 1),
                                       (1.0, 2.0, 3.0), m, 1)))
    return out


def mutants(rng, base, n):
    """n datagrams: random bytes, truncations, bit flips, forged headers, wild floats, bundles, giants."""
    for _ in range(n):
        b = bytearray(base[rng.integers(len(base))])
        kind = rng.integers(10)
        if kind == 0:
            b = bytearray(rng.bytes(int(rng.integers(0, 300))))
        elif kind == 1:
            b = b[: rng.integers(0, len(b))]
        elif kind == 2:
            for _ in range(int(rng.integers(1, 9))):
                i = rng.integers(len(b))
                b[i] ^= 1 << int(rng.integers(8))
        elif kind == 3:  # forge the header: version, exercise, type, family, length
            field = rng.integers(5)
            if field == 4:
                struct.pack_into(">H", b, 8, int(rng.integers(0, 65536)))
            else:
                b[(0, 1, 2, 3)[field]] = int(rng.integers(256))
        elif kind == 4:  # wild numbers in the float fields (NaN, inf, 1e38 ...)
            for _ in range(int(rng.integers(1, 4))):
                off = int(rng.integers(12, len(b) - 8))
                b[off:off + 8] = rng.bytes(8)
        elif kind == 5:
            b += rng.bytes(int(rng.integers(1, 64)))
        elif kind == 6:  # a bundle, some members damaged
            parts = [bytearray(base[rng.integers(len(base))]) for _ in range(int(rng.integers(2, 6)))]
            if rng.random() < 0.5:
                parts[-1] = parts[-1][: rng.integers(1, len(parts[-1]))]
            b = bytearray().join(parts)
        elif kind == 7 and rng.random() < 0.05:
            b = bytearray(rng.bytes(int(rng.integers(8193, 20000))))
        elif kind == 8:  # a well-formed header for any PDU type with a matching length
            b[2] = int(rng.integers(256))
            b[3] = int(rng.integers(256))
        elif kind == 9:  # variable-parameter count lies
            b[19 if b[2] == 1 else min(len(b) - 1, 101)] = int(rng.integers(1, 256))
        yield bytes(b)


@pytest.mark.slow
def test_receiver_survives_100k_hostile_datagrams():
    """Every datagram is either applied or counted under a drop reason; tracks stay finite.  (Its speed
    is bench/bench_dis.py's business, not a test's.)"""
    rng = np.random.default_rng(20261215)
    base = corpus()
    with Receiver(FRAME, port=free_port(), site=1, application=1) as rx:
        for k, data in enumerate(mutants(rng, base, N_FUZZ)):
            rx.feed(data, k * 1e-3)
        snap = rx.snapshot(N_FUZZ * 1e-3)
        counts = rx.counts
    assert counts["datagrams"] == N_FUZZ
    assert set(counts) == {"datagrams", "pdus", "entity_state", "fire", "detonation", "own", "other_exercise",
                           "deactivated", "timed_out", *DROP_REASONS}
    assert all(counts[r] > 0 for r in DROP_REASONS), counts
    assert counts["entity_state"] > 10_000 and counts["fire"] > 100 and counts["detonation"] > 100
    for arr in (snap.x, snap.y, snap.z, snap.heading, snap.speed, snap.climb):
        assert np.all(np.isfinite(arr))


def test_hostile_datagrams_through_the_socket():
    """The same garbage over a real loopback socket: poll() drains it and keeps counting."""
    port = free_port()
    rng = np.random.default_rng(5)
    base = corpus()
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    tx.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
    sent = 0
    with Receiver(FRAME, port=port, site=1, application=1) as rx:
        gen = mutants(rng, base, 5000)
        for burst in range(10):
            for _ in range(500):
                tx.sendto(next(gen), ("127.255.255.255", port))
                sent += 1
            deadline = time.monotonic() + 2.0
            while rx.counts["datagrams"] < sent and time.monotonic() < deadline:
                rx.poll(float(burst))
        tx.close()
        assert rx.counts["datagrams"] == sent
        assert sum(rx.drops.values()) > 1000


@settings(max_examples=3000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.binary(max_size=400))
def test_any_bytes_decode_or_raise_decode_error(data):
    """codec.decode either returns PDUs or raises DecodeError with a known reason, nothing else."""
    try:
        codec.decode(data)
    except codec.DecodeError as exc:
        assert exc.reason in DROP_REASONS


@pytest.mark.slow
@settings(max_examples=3000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(pdu_type=st.sampled_from([1, 2, 3]), body=st.binary(min_size=84, max_size=140), exercise=st.integers(0, 255))
def test_well_framed_garbage_never_raises(pdu_type, body, exercise):
    """A correct header (type, family, length) over random body bytes: decoded or dropped, never raised."""
    length = 12 + len(body)
    data = struct.pack(">BBBBIHBB", 7, exercise, pdu_type, enums.FAMILY[pdu_type], 0, length, 0, 0) + body
    rx = _shared_receiver()
    rx.feed(data, 0.0)
    rx.snapshot(1.0)


@functools.cache
def _shared_receiver():
    """One receiver for all hypothesis examples (a socket per example would be slow)."""
    return Receiver(FRAME, port=free_port(), site=1, application=1)
