"""`oodsim serve SCENARIO | --replay RUN_DIR | --dis`: the browser view."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from ..errors import UserError


def register(sub) -> None:
    p = sub.add_parser(
        "serve", help="watch a scenario, a finished run or a DIS exercise in the browser",
        description="Serve the browser view on http://HOST:PORT/. With SCENARIO the simulation runs in real "
        "time x --rate (with --rules files, as `oodsim run`) and the page can order the helicopter, fire the "
        "missile, pause, change the rate and show the selected ship's CLIPS facts and agenda. "
        "--replay plays a finished run folder with a time slider; --dis alone shows the entities heard on "
        "a DIS exercise (with SCENARIO, the live run joins the exercise).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("scenario", nargs="?", default=None,
                   help="built-in name (lake, box, imazu-01 ...) or a .toml path")
    p.add_argument("--replay", type=Path, default=None, metavar="RUN_DIR",
                   help="replay the tracks.csv and events.jsonl of a finished run")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (keep the loopback default "
                   "unless others must reach it: the page can give orders)")
    p.add_argument("--port", type=int, default=8000, help="TCP port (0 = any free port)")
    p.add_argument("--rate", type=float, default=1.0, help="simulated seconds per wall second at start")
    p.add_argument("--duration", type=float, default=None, help="stop the simulation at S seconds "
                   "(default: the scenario's duration)")
    p.add_argument("--seed", type=int, default=None, help="random seed (default: the scenario's)")
    p.add_argument("--frame-hz", type=float, default=20.0, help="state frames per second to the browser")
    p.add_argument("--decision-hz", type=float, default=10.0, help="OOD decision cycles per simulated second")
    p.add_argument("--physics-hz", type=float, default=10.0, help="physics steps per simulated second")
    p.add_argument("--rules", action="append", default=[], metavar="FILE.clp",
                   help="with SCENARIO: extra CLIPS rule file loaded after the built-in rules (repeatable)")
    p.add_argument("--no-builtin-rules", action="store_true",
                   help="with SCENARIO: start from the fact templates alone (plus --rules files)")
    p.add_argument("--out", type=Path, default=None, help="with SCENARIO: run folder for tracks.csv, events.jsonl, "
                   "summary.json, tracks.png and faults.log (default: a new folder under runs/)")
    p.add_argument("--chart", default=None, help="with --dis alone: draw this chart (built-in name or .geojson) "
                   "and use its geodetic origin (default: the open-water origin, no chart)")
    from ..sim.command import add_dis_arguments

    add_dis_arguments(p)
    p.set_defaults(func=serve)


def _positive(name: str, v: float) -> None:
    if not v > 0:
        raise UserError(f"{name}: {v:g} is not allowed; expected a number > 0")


def build_source(args):
    """The Source the arguments ask for (every input error is a UserError before anything listens)."""
    from .protocol import RATE_RANGE
    from .sources import LiveSource, ReplaySource

    for name in ("--frame-hz", "--decision-hz", "--physics-hz"):
        _positive(name, getattr(args, name[2:].replace("-", "_")))
    if not RATE_RANGE[0] <= args.rate <= RATE_RANGE[1]:
        raise UserError(f"--rate: {args.rate:g} is outside {RATE_RANGE[0]:g}-{RATE_RANGE[1]:g}")
    if not 0 <= args.port <= 65535:
        raise UserError(f"--port: {args.port} is outside 0-65535")
    if args.duration is not None:
        _positive("--duration", args.duration)
    if (args.rules or args.no_builtin_rules or args.out) and (args.replay is not None or args.scenario is None):
        raise UserError("--rules, --no-builtin-rules and --out need a live SCENARIO (not --replay or --dis alone)")
    if args.replay is not None:
        if args.dis:
            raise UserError("--replay and --dis: choose one")
        scenario = None
        if args.scenario:
            from ..world.scenario import load_scenario

            scenario = load_scenario(args.scenario)
        return ReplaySource(args.replay, rate=args.rate, frame_hz=args.frame_hz, scenario=scenario)
    if args.scenario is None:
        if not args.dis:
            raise UserError("serve: give a SCENARIO, --replay RUN_DIR or --dis (see `oodsim serve --help`)")
        return _dis_listener(args)
    from ..sim.command import dis_observer
    from ..sim.simulation import SimOptions, Simulation
    from ..world.scenario import load_scenario

    scenario = load_scenario(args.scenario, seed=args.seed, duration=args.duration)
    options = SimOptions(decision_hz=args.decision_hz, physics_hz=args.physics_hz,
                         rule_files=tuple(args.rules), builtin_rules=not args.no_builtin_rules,
                         engines="shared")  # (the OOD panel reads one CLIPS environment)
    sim = Simulation(scenario, options)  # a broken rule file is a UserError here, before anything listens
    dis = dis_observer(args, scenario)
    out = args.out or Path("runs") / f"{scenario.name}-{time.strftime('%Y%m%d-%H%M%S')}"
    return LiveSource(sim, rate=args.rate, duration=scenario.duration, frame_hz=args.frame_hz,
                      extra_observers=[dis] if dis is not None else [], run_dir=out)


def _dis_listener(args):
    from ..dis import net
    from ..dis.receiver import Receiver
    from ..geo import Frame
    from ..world.chart import load_chart
    from ..world.scenario import OPEN_WATER_ORIGIN, Scenario
    from .sources import DisSource

    if not 1 <= args.exercise <= 255:
        raise UserError(f"--exercise: {args.exercise} is outside the allowed range 1-255")
    net.check_address(args.dis_address)
    net.check_port(args.dis_port)
    chart = load_chart(args.chart) if args.chart else None
    origin = chart.origin if chart is not None else OPEN_WATER_ORIGIN
    view = Scenario(name="dis", world="lake" if chart else "open", duration=0.0, seed=0, entities=[], chart=chart)
    try:
        rec = Receiver(Frame(*origin), address=args.dis_address, port=args.dis_port,
                       exercise=args.exercise, timeout_s=args.dis_timeout)
    except (OSError, ValueError) as exc:
        raise UserError(f"--dis: cannot listen on {args.dis_address}:{args.dis_port}: {exc}") from None
    return DisSource(rec, frame_hz=args.frame_hz, scenario=view,
                     label=f"DIS exercise {args.exercise} on {args.dis_address}:{args.dis_port}")


def serve(args) -> int:
    from .server import ViewerServer

    source = build_source(args)
    try:
        server = ViewerServer(source, args.host, args.port, log_level="warning")
    except UserError:
        source.close()
        raise
    if args.host not in ("127.0.0.1", "localhost", "::1"):
        print(f"oodsim: warning: listening on {args.host}: anyone who can reach it can give orders",
              file=sys.stderr)
    source.start()
    where = f"; run folder {source.run_dir}" if getattr(source, "run_dir", None) is not None else ""
    print(f"oodsim serve: {source.describe()} on {server.url}{where} (Ctrl-C stops)", file=sys.stderr, flush=True)
    try:
        server.run()
    except KeyboardInterrupt:  # Ctrl-C is how a serve session ends: not an error
        pass
    finally:
        source.stop()
        server.sock.close()
    print(f"oodsim serve: stopped at t = {source.sim_time:.1f} s", file=sys.stderr)
    return 0
