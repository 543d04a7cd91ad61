"""`oodsim dis listen|record|replay`: watch, keep and play back a DIS PDU stream on this host."""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

from ..errors import UserError
from . import codec, net, pcap
from .receiver import Receiver

DEFAULT_ORIGIN = (36.6, -121.9, 0.0)  # Monterey Bay: where `listen` shows local x/y when no chart is given


def register(subparsers) -> None:
    p = subparsers.add_parser("dis", help="DIS tools: listen to, record and replay PDUs on this host")
    sub = p.add_subparsers(dest="dis_command", metavar="ACTION")
    sub.required = True

    def common(sp):
        sp.add_argument("--dis-address", default=net.DEFAULT_ADDRESS,
                        help="loopback broadcast/unicast or multicast address (default %(default)s)")
        sp.add_argument("--dis-port", type=int, default=net.DEFAULT_PORT, help="UDP port (default %(default)s)")

    ls = sub.add_parser("listen", help="live table of the entities heard, with drop counters")
    common(ls)
    ls.add_argument("--exercise", type=int, default=1, help="exercise id to follow (default %(default)s)")
    ls.add_argument("--duration", type=float, default=None, help="stop after S seconds (default: until Ctrl-C)")
    ls.add_argument("--origin", type=float, nargs=3, metavar=("LAT", "LON", "ALT_M"), default=DEFAULT_ORIGIN,
                    help="geodetic origin of the x/y columns (default Monterey Bay %(default)s)")
    ls.set_defaults(func=listen)

    rec = sub.add_parser("record", help="write every datagram heard to FILE (pcap, readable by tshark)")
    rec.add_argument("file", metavar="FILE")
    common(rec)
    rec.add_argument("--duration", type=float, default=None, help="stop after S seconds")
    rec.set_defaults(func=record)

    rep = sub.add_parser("replay", help="send the datagrams of FILE again, keeping their timing")
    rep.add_argument("file", metavar="FILE")
    common(rep)
    rep.add_argument("--rate", type=float, default=1.0, help="playback speed, 2 = twice as fast (default 1)")
    rep.set_defaults(func=replay)


def _duration(d):
    if d is not None and not (math.isfinite(d) and d >= 0):
        raise UserError(f"--duration: {d} is not a number of seconds >= 0")
    return d


def _table(rx: Receiver, t: float) -> str:
    snap = rx.snapshot(t)
    lines = [f"{'id':<14}{'dis id':<14}{'class':<6}{'force':>5}{'x yd':>10}{'y yd':>10}{'z yd':>8}"
             f"{'hdg':>6}{'kts':>6}{'age s':>7}"]
    for i in range(len(snap)):
        lines.append(f"{snap.ids[i][:13]:<14}{str(snap.keys[i]):<14}{snap.classes[i]:<6}{snap.force[i]:>5}"
                     f"{snap.x[i]:>10.0f}{snap.y[i]:>10.0f}{snap.z[i]:>8.0f}{snap.heading[i]:>6.0f}"
                     f"{snap.speed[i]:>6.1f}{snap.age[i]:>7.1f}")
    c = rx.counts
    lines.append(f"datagrams {c['datagrams']}  entity state {c['entity_state']}  fire {c['fire']}  "
                 f"detonation {c['detonation']}  other exercise {c['other_exercise']}  dropped "
                 + " ".join(f"{k}={v}" for k, v in rx.drops.items()))
    return "\n".join(lines)


def listen(args) -> int:
    duration = _duration(args.duration)
    from ..geo import Frame
    rx = Receiver(Frame(*args.origin), address=args.dis_address, port=args.dis_port, exercise=args.exercise)
    live = sys.stdout.isatty()
    t0 = time.monotonic()
    last_draw = -1.0
    heard = {}
    try:
        while True:
            t = time.monotonic() - t0
            rx.poll(t)
            for tr in rx.tracks.values():
                heard[str(tr.key)] = {"marking": tr.marking, "class": tr.cls, "entity_type": str(tr.entity_type),
                                      "force": tr.force, "updates": tr.updates}
            if live and t - last_draw >= 1.0:
                print("\x1b[H\x1b[2J" + _table(rx, t), flush=True)
                last_draw = t
            if duration is not None and t >= duration:
                break
            time.sleep(0.02)
    except KeyboardInterrupt:
        pass
    finally:
        rx.close()
    if not live:
        print(_table(rx, time.monotonic() - t0))
    print(json.dumps({"seconds": round(time.monotonic() - t0, 3), "entities": heard, "counts": rx.counts,
                      "drops": rx.drops}))
    return 0


def record(args) -> int:
    duration = _duration(args.duration)
    sock = net.receiver(args.dis_address, args.dis_port)
    sock.setblocking(True)
    sock.settimeout(0.1)
    t0 = time.monotonic()
    w = pcap.Writer(args.file)
    try:
        while duration is None or time.monotonic() - t0 < duration:
            try:
                data, src = sock.recvfrom(65536)
            except TimeoutError:
                continue
            w.write(time.time(), data, src=src, dst=(args.dis_address, args.dis_port))
    except KeyboardInterrupt:
        pass
    finally:
        w.close()
        sock.close()
    print(json.dumps({"file": str(args.file), "datagrams": w.count, "seconds": round(time.monotonic() - t0, 3)}))
    return 0


def replay(args) -> int:
    if not (math.isfinite(args.rate) and args.rate > 0):
        raise UserError(f"--rate: {args.rate} is not a speed-up factor > 0")
    if not Path(args.file).is_file():
        raise UserError(f"{args.file}: no such file")
    sock, dest = net.sender(args.dis_address, args.dis_port)
    n, kinds, start, first = 0, {}, time.monotonic(), None
    try:
        for ts, payload, _dst in pcap.read(args.file):
            first = ts if first is None else first
            wait = start + (ts - first) / args.rate - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            sock.sendto(payload, dest)
            n += 1
            try:
                for h, _ in codec.split(payload):
                    kinds[h.pdu_type] = kinds.get(h.pdu_type, 0) + 1
            except codec.DecodeError:
                kinds["bad"] = kinds.get("bad", 0) + 1
    except KeyboardInterrupt:
        pass
    finally:
        sock.close()
    print(json.dumps({"file": str(args.file), "datagrams": n, "pdu_types": {str(k): v for k, v in kinds.items()},
                      "seconds": round(time.monotonic() - start, 3)}))
    return 0
