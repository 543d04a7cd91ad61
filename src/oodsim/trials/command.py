"""`oodsim trial turn|zigzag|stop`: standard manoeuvring trials of one ship class."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..errors import UserError
from ..shipclass import SHIP_CLASSES, load_class
from . import imo, manoeuvres
from .plot import plot_trial

HZ_RANGE = (0.5, 1000.0)


def register(sub) -> None:
    p = sub.add_parser(
        "trial",
        help="run a manoeuvring trial (turning circle, zig-zag, crash stop) and plot it",
        description="Run an IMO MSC.137(76) manoeuvring trial for one ship class. Prints one JSON "
        "object as the last line of stdout and writes a PNG of the track and time histories.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("kind", choices=["turn", "zigzag", "stop"],
                   help="turn: hard-over turning circle; zigzag: delta/delta zig-zag (10/10, 20/20 by "
                   "--rudder); stop: full astern from --speed")
    p.add_argument("--class", dest="ship_class", default="CG", help="ship class: a class file in oodsim/classes (CG, CV, AOR) or on OODSIM_CLASS_PATH")
    p.add_argument("--speed", type=float, default=None,
                   help="approach speed in knots (default: IMO test speed, 90%% of the speed at 85%% MCR)")
    p.add_argument("--rudder", type=float, default=None,
                   help="rudder angle in degrees, positive = right (default: hard over for turn, 10 for zigzag)")
    p.add_argument("--hz", type=float, default=5.0, help="physics steps per second")
    p.add_argument("--out", type=Path, default=Path("trials"), help="folder for the PNG")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.ship_class not in SHIP_CLASSES:
        raise UserError(f"--class: unknown ship class {args.ship_class!r}; expected one of {', '.join(SHIP_CLASSES)}")
    cls = load_class(args.ship_class)
    speed = imo.test_speed_kts(cls) if args.speed is None else args.speed
    if not 0.0 < speed <= cls.max_speed_kts:
        raise UserError(f"--speed: {speed:g} kt is outside the allowed range 0 < speed <= "
                        f"{cls.max_speed_kts:g} kt for {cls.name}")
    hard = cls.rudder_hard_over_deg
    rudder = args.rudder
    if rudder is None:
        rudder = hard if args.kind == "turn" else 10.0
    if args.kind != "stop" and not (0.0 < abs(rudder) <= hard):
        raise UserError(f"--rudder: {rudder:g} deg is outside the allowed range 0 < |rudder| <= {hard:g} deg "
                        f"(hard over) for {cls.name}")
    if not HZ_RANGE[0] <= args.hz <= HZ_RANGE[1]:
        raise UserError(f"--hz: {args.hz:g} is outside the allowed range {HZ_RANGE[0]:g} to {HZ_RANGE[1]:g}")
    if args.kind == "turn":
        result, hist = manoeuvres.turn(cls, speed, rudder, args.hz)
    elif args.kind == "zigzag":
        result, hist = manoeuvres.zigzag(cls, speed, rudder, args.hz)
    else:
        result, hist = manoeuvres.stop(cls, speed, args.hz)
    png = plot_trial(args.kind, cls, hist, result, speed, args.out / f"trial_{args.kind}_{cls.name}.png")
    head = {"trial": args.kind, "class": cls.name, "speed_kts": speed, "hz": args.hz,
            "length_yd": cls.length_yd}
    if args.kind != "stop":
        head["rudder_deg"] = rudder
    head.update(result)
    head["plot"] = str(png)
    print(f"{cls.description} {args.kind} trial at {speed:.1f} kt: plot {png}")
    print(json.dumps(head))
    return 0
