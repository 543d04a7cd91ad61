"""`oodsim bench --ships N --duration S`: open-water traffic throughput against the baseline loop."""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from pathlib import Path

from ..errors import UserError
from .resources import machine as _machine
from .resources import peak_rss_mb
from .traffic import traffic_scenario

BASELINE = Path(__file__).resolve().parents[3] / "bench" / "baseline.py"


def register(sub) -> None:
    p = sub.add_parser(
        "bench", help="measure OOD throughput on open-water traffic (and the baseline loop)",
        description="Run N OOD ships transiting between random goals and report throughput. The "
        "baseline (bench/baseline.py: all-pairs contacts, facts asserted one by one each cycle) runs "
        "the same traffic on a shorter slice in the same process. Prints one JSON object last.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--ships", type=int, default=1000, help="number of OOD ships (traffic)")
    p.add_argument("--scenario", default=None,
                   help="benchmark this scenario (built-in name or TOML path, e.g. lake) instead of "
                   "open-water traffic; its own ships, physics at the run default unless --physics-hz")
    p.add_argument("--duration", type=float, default=60.0, help="simulated seconds")
    p.add_argument("--physics-hz", type=float, default=None,
                   help="physics steps per simulated second (default: 30 for traffic, 10 for --scenario)")
    p.add_argument("--decision-hz", type=float, default=10.0, help="decisions per ship per simulated second")
    p.add_argument("--baseline-seconds", type=float, default=2.0,
                   help="simulated seconds of the baseline slice (0 = skip)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--processes", type=int, default=1,
                   help="split the fleet over P processes sharing one DIS exercise on loopback, each "
                   "paced in real time (reports whether they kept up)")
    p.add_argument("--dis-port", type=int, default=0, help="with --processes: UDP port (0 = a free one)")
    p.add_argument("--phases", action="store_true",
                   help="also report where the wall time goes per decision cycle (sensing: for a small fleet "
                   "the fused kernel that also makes the fact rows and incident geometry; writing facts, "
                   "CLIPS run, incident checks, the rest: physics, recording, loop); costs ~1 us a cycle")
    p.add_argument("--general", action="store_true",
                   help="--scenario: take the general per-kernel path even where the fused cycle applies "
                   "(sim/cycle.py), to compare the two")
    p.add_argument("--engines", choices=("shared", "per-ship", "both"), default="shared",
                   help="--scenario: one CLIPS environment for every OOD ship, one per ship (oodsim run "
                   "--engines), or both one after the other, reported side by side")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _load_baseline():
    if not BASELINE.exists():
        return None
    spec = importlib.util.spec_from_file_location("oodsim_bench_baseline", BASELINE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def time_phases(sim) -> dict:
    """Wrap the simulation's per-cycle calls with wall-clock accumulators (seconds, by phase)."""
    acc = {"sense": 0.0, "ood": 0.0, "clips_run": 0.0, "incidents": 0.0}

    def wrap(obj, name, key):
        inner = getattr(obj, name)

        def timed(*a, **kw):
            t0 = time.perf_counter()
            try:
                return inner(*a, **kw)
            finally:
                acc[key] += time.perf_counter() - t0
        setattr(obj, name, timed)

    wrap(sim, "sense", "sense")
    if sim._fused is not None:  # the fused cycle's one kernel (sensing, fact rows, incident geometry)
        wrap(sim._fused, "run", "sense")
    wrap(sim.engine, "decide", "ood")
    wrap(sim.engine, "run_rules", "clips_run")
    wrap(sim, "check_incidents", "incidents")
    return acc


def phase_report(acc: dict, wall: float, cycles: int) -> dict:
    """Microseconds per decision cycle by phase; `ood_facts` is decide() without the CLIPS run."""
    us = lambda v: round(v / max(cycles, 1) * 1e6, 1)  # noqa: E731
    rest = wall - acc["sense"] - acc["ood"] - acc["incidents"]
    return {"sense": us(acc["sense"]), "ood_facts": us(acc["ood"] - acc["clips_run"]),
            "clips_run": us(acc["clips_run"]), "incidents": us(acc["incidents"]),
            "physics_and_rest": us(rest), "total": us(wall)}


def run(args) -> int:
    from ..sim.simulation import SimOptions, Simulation
    from ..world.scenario import load_scenario

    if args.scenario is not None:
        if args.processes > 1:
            raise UserError("--scenario: not with --processes (the split fleet is open-water traffic)")
        if args.phases and args.engines != "shared":
            raise UserError("--phases: with --engines shared only (per-ship engines are made during the run)")
        return _run_scenario(args, load_scenario(args.scenario, seed=args.seed, duration=args.duration))
    if args.engines != "shared":
        raise UserError("--engines: with --scenario only (traffic runs in one shared environment)")
    if args.physics_hz is None:
        args.physics_hz = 30.0
    if args.ships < 1:
        raise UserError(f"--ships: {args.ships} is not allowed; expected at least 1")
    for name in ("duration", "physics_hz", "decision_hz"):
        if not getattr(args, name) > 0:
            raise UserError(f"--{name.replace('_', '-')}: expected a number > 0")
    if args.processes < 1:
        raise UserError(f"--processes: {args.processes} is not allowed; expected at least 1")
    if args.processes > 1:
        from .multiprocess import run_split

        result = run_split(args.ships, args.processes, args.duration, args.physics_hz, args.decision_hz,
                           args.seed, args.dis_port)
        result["peak_rss_mb"] = round(peak_rss_mb(), 1)
        print(json.dumps(result))
        return 0
    scenario = traffic_scenario(args.ships, seed=args.seed, duration=args.duration)
    sim = Simulation(scenario, SimOptions(decision_hz=args.decision_hz, physics_hz=args.physics_hz))
    wall, acc = _timed_run(sim, args, f"{args.ships} ships")
    decisions = args.ships * sim.stats.decision_cycles
    result = {
        "ships": args.ships, "sim_seconds": round(sim.t, 3), "wall_seconds": round(wall, 4),
        "realtime_factor": round(sim.t / wall, 2), "physics_hz": args.physics_hz,
        "decision_hz": args.decision_hz, "ship_decisions_per_s": round(decisions / wall, 1),
        "baseline_ship_decisions_per_s": None, "speedup_vs_baseline": None,
        "orders": sim.stats.orders, "collisions": sim.stats.collisions,
        "min_separation_yd": round(sim.stats.min_separation_yd, 1),
    }
    if acc is not None:
        result["phases_us_per_cycle"] = phase_report(acc, wall, sim.stats.decision_cycles)
    baseline = _load_baseline() if args.baseline_seconds > 0 else None
    if baseline is not None:
        b = baseline.run_baseline(traffic_scenario(args.ships, seed=args.seed), args.baseline_seconds,
                                  args.physics_hz, args.decision_hz)
        result["baseline_ship_decisions_per_s"] = round(b["ship_decisions_per_s"], 1)
        result["speedup_vs_baseline"] = round(result["ship_decisions_per_s"] / b["ship_decisions_per_s"], 2)
    elif args.baseline_seconds > 0:
        result["baseline_note"] = f"{BASELINE} not found (run from a source checkout)"
    result["peak_rss_mb"] = round(peak_rss_mb(), 1)
    result["machine"] = _machine()
    print(json.dumps(result))
    return 0


def _timed_run(sim, args, label: str):
    """Run `args.duration` simulated seconds (progress bar unless --quiet); (wall seconds, phase
    accumulators or None)."""
    bar = None
    if not args.quiet:
        from tqdm import tqdm

        bar = tqdm(total=int(args.duration), unit="sim s", desc=label, file=sys.stderr, leave=False)
    acc = time_phases(sim) if args.phases else None
    start = time.perf_counter()
    sim.run(args.duration, progress=(lambda t: bar.update(int(t) - bar.n)) if bar else None)
    wall = time.perf_counter() - start
    if bar:
        bar.close()
    return wall, acc


def _run_scenario(args, scenario) -> int:
    """`oodsim bench --scenario NAME`: headless runs of a scenario, no recording (as `oodsim run --quiet`
    but without writing files), reporting the real-time factor and optionally where the time goes;
    with `--engines both` the shared and the per-ship run side by side."""
    if args.engines != "both":
        print(json.dumps(_scenario_result(args, scenario, args.engines)))
        return 0
    runs = {e: _scenario_result(args, scenario, e) for e in ("shared", "per-ship")}
    print(json.dumps({"scenario": scenario.name, "engines": runs,
                      "per_ship_slowdown": round(runs["shared"]["realtime_factor"]
                                                 / runs["per-ship"]["realtime_factor"], 2),
                      "machine": _machine()}))
    return 0


def _scenario_result(args, scenario, engines: str) -> dict:
    """One headless run of the scenario with these engines: its result object."""
    from ..sim.simulation import SimOptions, Simulation

    opt = SimOptions(decision_hz=args.decision_hz, engines=engines)
    if args.physics_hz is not None:
        opt.physics_hz = args.physics_hz
    opt.fused_cycle = not args.general
    sim = Simulation(scenario, opt)
    wall, acc = _timed_run(sim, args, scenario.name)
    n = len(sim.fleet)
    result = {
        "scenario": scenario.name, "ships": n, "sim_seconds": round(sim.t, 3), "wall_seconds": round(wall, 4),
        "realtime_factor": round(sim.t / wall, 1), "physics_hz": opt.physics_hz, "decision_hz": opt.decision_hz,
        "cycle": "general" if sim._fused is None else "fused", "engines": engines,
        "ship_decisions_per_s": round(n * sim.stats.decision_cycles / wall, 1),
        "orders": sim.stats.orders, "rule_firings": sim.stats.rule_firings,
        "facts_written": sim.engine.facts_written, "collisions": sim.stats.collisions,
        "groundings": sim.stats.groundings,
        "min_separation_yd": round(sim.stats.min_separation_yd, 1),
    }
    if acc is not None:
        result["phases_us_per_cycle"] = phase_report(acc, wall, sim.stats.decision_cycles)
    result["peak_rss_mb"] = round(peak_rss_mb(), 1)
    result["machine"] = _machine()
    return result
