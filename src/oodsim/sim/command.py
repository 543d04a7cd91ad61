"""`oodsim run SCENARIO` and `oodsim why RUN_DIR`."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from ..errors import UserError
from ..outputs.plot_run import plot_run
from ..outputs.recorder import RunRecorder, read_events
from ..world.scenario import ENGINES, load_scenario
from .observers import RecorderObserver, start_event
from .simulation import SimOptions, Simulation


def register(sub) -> None:
    p = sub.add_parser(
        "run", help="run a scenario headless and write tracks, events, summary and a plot",
        description="Run a scenario: every OOD ship is decided by CLIPS rules, the dynamics obey. "
        "Writes tracks.csv, events.jsonl, summary.json and tracks.png into --out and prints the "
        "summary as one JSON object on the last line of stdout.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("scenario", help="built-in name (lake, box, imazu-01 ... imazu-22, ...) or a .toml path")
    p.add_argument("--duration", type=float, default=None, help="simulated seconds (default: the scenario's)")
    p.add_argument("--seed", type=int, default=None, help="random seed (default: the scenario's)")
    p.add_argument("--out", type=Path, default=None, help="run folder (default: a new folder under runs/)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--realtime", action="store_true", help="pace the run against the wall clock")
    p.add_argument("--rate", type=float, default=1.0, help="with --realtime: simulated seconds per wall second")
    p.add_argument("--decision-hz", type=float, default=10.0, help="OOD decision cycles per simulated second")
    p.add_argument("--physics-hz", type=float, default=10.0,
                   help="physics steps per simulated second (a whole multiple of --decision-hz)")
    p.add_argument("--track-hz", type=float, default=1.0, help="tracks.csv rows per entity per simulated second")
    p.add_argument("--rules", action="append", default=[], metavar="FILE.clp",
                   help="extra CLIPS rule file loaded after the built-in rules (repeatable)")
    p.add_argument("--no-builtin-rules", action="store_true", help="start from the fact templates alone")
    p.add_argument("--engines", choices=ENGINES, default=None,
                   help="CLIPS environments: 'shared' (one for every OOD, the fast path) or 'per-ship' (each "
                   "OOD-driven ship decides in her own, from her own facts and her contacts as perceived; air "
                   "entities share one more). Default: the scenario's [scenario] engines, else shared")
    p.add_argument("--trace", action="append", default=[], metavar="RULE|all",
                   help="log each firing of this rule (or all rules) with the facts it matched into "
                   "trace.log in the run folder (repeatable)")
    add_dis_arguments(p)
    p.set_defaults(func=run)

    w = sub.add_parser("why", help="print the decision timeline of a finished run",
                       description="Readable timeline of a run's orders and incidents with the rules "
                       "that fired and why.")
    w.add_argument("run_dir", type=Path)
    w.add_argument("--entity", default=None, help="only this entity's decisions")
    w.set_defaults(func=why)


def add_dis_arguments(p) -> None:
    g = p.add_argument_group("DIS (IEEE 1278.1)", "publish our entities and see other applications' as contacts")
    g.add_argument("--dis", action="store_true", help="join a DIS exercise")
    g.add_argument("--dis-address", default="127.255.255.255",
                   help="broadcast or multicast address on the loopback network")
    g.add_argument("--dis-port", type=int, default=3000, help="UDP port")
    g.add_argument("--exercise", type=int, default=1, help="exercise id (1-255)")
    g.add_argument("--site", type=int, default=1, help="site number of our entity ids")
    g.add_argument("--application", type=int, default=None,
                   help="application number of our entity ids (default: from the process id)")
    g.add_argument("--dis-timeout", type=float, default=12.0, help="seconds before a silent remote entity is dropped")
    g.add_argument("--dis-loss", type=float, default=0.0,
                   help="fraction of our PDUs dropped on purpose (robustness tests)")
    g.add_argument("--dis-bundle", type=int, default=0, metavar="BYTES",
                   help="pack each cycle's Entity State PDUs into datagrams of up to BYTES (e.g. 1440: 10 PDUs; "
                   "0 = one PDU per datagram, what most DIS tools and tshark expect)")


def dis_observer(args, scenario):
    """A DisObserver for `--dis` runs (None without --dis); bad settings are UserErrors."""
    if not args.dis:
        return None
    from ..dis.enums import CLASSES, UNKNOWN_CLASS
    from ..dis.link import DisLink
    from ..dis.observer import DisObserver
    from ..geo import Frame

    if not 0.0 <= args.dis_loss < 1.0:
        raise UserError(f"--dis-loss: {args.dis_loss:g} is outside the allowed range 0 <= loss < 1")
    if not 1 <= args.exercise <= 255:
        raise UserError(f"--exercise: {args.exercise} is outside the allowed range 1-255")
    _check_positive("--dis-timeout", args.dis_timeout)
    if args.dis_bundle and not 144 <= args.dis_bundle <= 65507:
        raise UserError(f"--dis-bundle: {args.dis_bundle} is outside the allowed range 144-65507 bytes "
                        "(an Entity State PDU is 144; a UDP datagram holds 65,507), or 0 for none")
    try:
        link = DisLink(Frame(*scenario.origin), address=args.dis_address, port=args.dis_port,
                       exercise=args.exercise, site=args.site, application=args.application,
                       timeouts={c: args.dis_timeout for c in (*CLASSES, UNKNOWN_CLASS)}, loss=args.dis_loss,
                       seed=scenario.seed, bundle_bytes=args.dis_bundle)
    except (ValueError, OSError) as exc:
        raise UserError(f"--dis: cannot join the exercise at {args.dis_address}:{args.dis_port}: {exc}") from None
    return DisObserver(link)


def _check_positive(name: str, value: float) -> None:
    if not value > 0:
        raise UserError(f"{name}: {value:g} is not allowed; expected a number > 0")


def run(args) -> int:
    for name in ("--rate", "--decision-hz", "--physics-hz", "--track-hz"):
        _check_positive(name, getattr(args, name[2:].replace("-", "_")))
    if args.duration is not None:
        _check_positive("--duration", args.duration)
    scenario = load_scenario(args.scenario, seed=args.seed, duration=args.duration)
    options = SimOptions(decision_hz=args.decision_hz, physics_hz=args.physics_hz,
                         rule_files=tuple(args.rules), builtin_rules=not args.no_builtin_rules,
                         engines=args.engines)
    sim = Simulation(scenario, options)  # every input error surfaces before any output is written
    tracer = None
    if args.trace:  # workbench: off (and off the hot path) unless asked for
        from ..workbench.trace import RuleTrace

        tracer = RuleTrace(sim, args.trace)
    dis = dis_observer(args, scenario)
    if dis is not None:
        sim.observers.append(dis)
    out = args.out or Path("runs") / f"{scenario.name}-{time.strftime('%Y%m%d-%H%M%S')}"
    recorder = RunRecorder(out)
    if tracer is not None:
        tracer.open(out / "trace.log")
    sim.observers.append(RecorderObserver(recorder, 1.0 / args.track_hz))
    recorder.event(start_event(scenario))
    bar = None
    if not args.quiet and not args.realtime:
        from tqdm import tqdm

        bar = tqdm(total=int(scenario.duration), unit="sim s", desc=scenario.name, file=sys.stderr,
                   leave=False, mininterval=0.5)
    progress = (lambda t: bar.update(int(t) - bar.n)) if bar else None
    complete = False
    try:
        sim.run(scenario.duration, progress=progress, realtime_rate=args.rate if args.realtime else None)
        complete = True
    except KeyboardInterrupt:
        print("oodsim: interrupted; outputs so far are in " + str(out), file=sys.stderr)
    finally:
        if bar:
            bar.close()
        recorder.close()
        summary = sim.summary(complete=complete)
        if dis is not None:
            summary["dis"] = dis.close(sim)
        if tracer is not None:
            summary.update(tracer.close())
        summary["out"] = str(out)
        try:
            plot_run(out, f"{scenario.name} (seed {scenario.seed}), {sim.t:.0f} s", scenario.chart, scenario.area)
        finally:
            recorder.write_summary(summary)
    print(json.dumps(summary))
    return 0 if complete else 130


def _fmt_time(t: float) -> str:
    m, s = divmod(t, 60.0)
    h, m = divmod(m, 60.0)
    return f"{int(h):02d}:{int(m):02d}:{s:04.1f}"


def why(args) -> int:
    run_dir = args.run_dir
    if not (run_dir / "events.jsonl").exists():
        raise UserError(f"{run_dir}: not a run folder (no events.jsonl); expected the --out folder of `oodsim run`")
    events = read_events(run_dir)
    shown = 0
    for ev in events:
        ent = ev.get("entity", "")
        kind = ev.get("kind")
        if kind == "start":
            print(f"scenario {ev.get('scenario')} seed {ev.get('seed')}: "
                  + ", ".join(f"{e['id']} ({e['class']}) {e['heading']:03.0f}° {e['speed']:g} kt"
                              for e in ev.get("entities", [])))
            continue
        if args.entity and ent != args.entity and ev.get("other") != args.entity:
            continue
        stamp = _fmt_time(float(ev.get("t", 0.0)))
        if kind == "order":
            change = []
            if ev.get("heading") != ev.get("prev_heading"):
                change.append(f"course {ev['prev_heading']:05.1f} → {ev['heading']:05.1f}")
            if ev.get("speed") != ev.get("prev_speed"):
                change.append(f"speed {ev['prev_speed']:g} → {ev['speed']:g} kt")
            print(f"{stamp}  {ent:<10} {'; '.join(change) or 'order'}")
            print(f"{'':22}why: {ev.get('why', '')}")
            print(f"{'':22}rules: {', '.join(ev.get('rules', []))}")
        else:
            extra = f" with {ev['other']}" if "other" in ev else ""
            print(f"{stamp}  {ent:<10} {kind.upper()}{extra}")
        shown += 1
    if shown == 0:
        who = f" for {args.entity}" if args.entity else ""
        print(f"no decisions{who} in {run_dir}")
    return 0


