"""Benchmark the DIS layer: codec rate, and Entity State PDUs per entity per minute under the send policy.

Run: .venv/bin/python bench/bench_dis.py [--minutes M]   (prints a JSON object as its last line)
Not a test; numbers go to docs/dis.md.
"""

from __future__ import annotations

import argparse
import json
import socket
import time

import numpy as np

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


def codec_rate(n=20000):
    pdu = EntityState(EntityId(1, 2, 3), enums.CLASSES["CG"].entity_type, 1, tuple(FRAME.to_ecef(100.0, 200.0, 0.0)),
                      (3.0, 4.0, 0.0), (0.1, -1.2, 0.3), drm=enums.DRM_RPW, marking="CG-52")
    t0 = time.perf_counter()
    for _ in range(n):
        data = codec.encode(pdu)
    t1 = time.perf_counter()
    for _ in range(n):
        codec.decode(data)
    t2 = time.perf_counter()
    with Receiver(FRAME, port=free_port(), site=9, application=9) as rx:
        t3 = time.perf_counter()
        for k in range(n):
            rx.feed(data, k * 0.01)
        t4 = time.perf_counter()
    return {"encode_per_s": round(n / (t1 - t0)), "decode_per_s": round(n / (t2 - t1)),
            "receiver_feed_per_s": round(n / (t4 - t3))}


def tracks(kind, t, v_yds):
    """(x, y, heading) of a ship: a steady turn at 1 deg/s, or straight."""
    if kind == "straight":
        return 0.0, v_yds * t, 0.0
    if kind == "turning":
        w = np.radians(1.0)
        return v_yds / w * (1 - np.cos(w * t)), v_yds / w * np.sin(w * t), np.degrees(w * t) % 360
    raise ValueError(kind)


def policy_rate(kind, minutes, dt, drm=None):
    """PDUs per minute for one ship at 15 kts stepped every dt seconds."""
    v = units.kts_to_yds(15.0)
    steps = int(round(minutes * 60 / dt))
    port = free_port()
    with Publisher(FRAME, port=port, site=1, application=1, drm=drm) as pub:
        if kind == "zigzag":
            x = y = h = 0.0
            for k in range(steps + 1):
                t = k * dt
                phase = (t + 4.0) % 80.0  # rudder reversals 1 s after a heartbeat (worst case)
                rate = 1.0 if phase < 20 or phase >= 60 else -1.0  # swing +-20 deg
                if k:
                    h = (h + rate * dt) % 360
                    x += v * dt * np.sin(np.radians(h))
                    y += v * dt * np.cos(np.radians(h))
                pub.step(t, ["S"], ["CG"], x, y, 0.0, h, 15.0)
        else:
            for k in range(steps + 1):
                t = k * dt
                x, y, h = tracks(kind, t, v)
                pub.step(t, ["S"], ["CG"], x, y, 0.0, h, 15.0)
        return pub.sent_by_entity["S"] / minutes


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--minutes", type=float, default=10.0)
    args = ap.parse_args()
    out = {"codec": codec_rate()}
    rates = {}
    for dt in (1.0, 0.1):
        every = 60.0 / dt
        for kind in ("straight", "turning", "zigzag"):
            rates[f"{kind}_dt{dt}_RPW"] = round(policy_rate(kind, args.minutes, dt), 1)
            rates[f"{kind}_dt{dt}_RVW"] = round(policy_rate(kind, args.minutes, dt, drm={"CG": enums.DRM_RVW}), 1)
        rates[f"every_cycle_dt{dt}"] = every
    out["pdus_per_entity_per_minute"] = rates
    for k, v in out["codec"].items():
        print(f"{k:>24}: {v}")
    for k, v in rates.items():
        print(f"{k:>24}: {v}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
