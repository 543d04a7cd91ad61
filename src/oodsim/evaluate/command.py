"""`oodsim eval SCENARIO --runs R --hours H` (Monte Carlo), `oodsim eval imazu` (the 22-case table) and
`oodsim eval FAMILY` (the stress families of evaluate/families: lake-N, abreast, imazu-random, noncoop)."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

from ..errors import UserError
from ..world.scenario import load_scenario
from .colreg import tally
from .imazu import N_CASES, case_row, parse_cases, plot_grid
from .report import write_imazu_report, write_mc_report
from .runner import Job, run_jobs

IMAZU_CAP_HOURS = 2.0  # simulated hours at most per Imazu case (each stops once at the goal)


def register(sub) -> None:
    from .families import describe

    p = sub.add_parser(
        "eval", help="Monte Carlo safety evaluation with COLREG scoring, or the Imazu table",
        description="Run a scenario many times with seeds N, N+1, ... over several processes; each run "
        "goes to DIR/run-NNN/ as `oodsim run` writes it. Writes DIR/report.md with plots and prints one "
        "JSON object as the last line of stdout. `oodsim eval imazu` runs the 22 imazu-NN cases instead "
        "and writes the case table and DIR/imazu_grid.png. FAMILY runs seeded stress scenarios (each run's "
        "scenario in DIR/run-NNN/scenario.toml, the worst runs in DIR/worst_cases.png): " + describe() + ".",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("scenario", help="built-in name (lake, lake-parallel, imazu-05, ...), a .toml path, 'imazu', "
                   "or a family: lake-N, abreast, imazu-random, noncoop")
    p.add_argument("--runs", type=int, default=6, help="number of runs (seeds N .. N+R-1)")
    p.add_argument("--hours", type=float, default=None,
                   help=f"simulated hours per run (default 1, abreast 0.5; for imazu, imazu-random and noncoop the "
                   f"cap per case, {IMAZU_CAP_HOURS:g}: they stop at own ship's goal)")
    p.add_argument("--seed", type=int, default=1, help="seed of the first run")
    p.add_argument("--out", type=Path, default=None, help="output folder (default: a new folder under runs/)")
    p.add_argument("--processes", type=int, default=2, help="worker processes")
    p.add_argument("--cases", default=None, help=f"imazu, imazu-random: case numbers, e.g. 1,2,5-7 (default 1-{N_CASES}; "
                   "imazu-random's run i takes the i-th in turn); noncoop: kinds, e.g. hold-crossing,port-turn-head-on")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _check(args) -> None:
    if args.runs < 1:
        raise UserError(f"--runs: {args.runs} is not allowed; expected a whole number >= 1")
    if args.hours is not None and not args.hours > 0:
        raise UserError(f"--hours: {args.hours:g} is not allowed; expected a number > 0")
    if args.processes < 1:
        raise UserError(f"--processes: {args.processes} is not allowed; expected a whole number >= 1")
    if args.cases is not None and args.scenario not in ("imazu", "imazu-random", "noncoop"):
        raise UserError("--cases: only with `oodsim eval imazu`, `imazu-random` or `noncoop`")


def _command_line() -> str:
    return "oodsim " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else "oodsim eval"


def _prepare_out(out: Path | None, name: str) -> Path:
    out = out or Path("runs") / f"eval-{name}-{time.strftime('%Y%m%d-%H%M%S')}"
    if out.exists() and not out.is_dir():
        raise UserError(f"--out: {out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    return out


def run(args) -> int:
    from .families import family

    _check(args)
    if args.scenario == "imazu":
        return imazu(args)
    fam = family(args.scenario)
    if fam is not None:
        from .families.run import run_family

        return run_family(fam.with_variants(args.cases), args, _command_line())
    return monte_carlo(args)


def monte_carlo(args) -> int:
    hours = 1.0 if args.hours is None else args.hours
    first = load_scenario(args.scenario, seed=args.seed, duration=hours * 3600.0)  # bad names fail here
    out = _prepare_out(args.out, first.name)
    width = max(3, len(str(args.runs)))
    jobs = [Job(args.scenario, args.seed + i, hours * 3600.0, str(out / f"run-{i + 1:0{width}d}"),
                label=f"run-{i + 1:0{width}d}") for i in range(args.runs)]
    start = time.perf_counter()
    results, failed = _split(run_jobs(jobs, args.processes, desc=f"eval {first.name}", quiet=args.quiet))
    wall = time.perf_counter() - start
    totals = mc_totals(first.name, results, failed, hours, wall, args.processes, out)
    write_mc_report(out, results, totals, _command_line())
    (out / "eval.json").write_text(json.dumps({"totals": totals, "runs": results}, indent=1) + "\n", encoding="utf-8")
    print(json.dumps(totals))
    return 1 if failed else 0


def mc_totals(name: str, results, failed, hours: float, wall: float, processes: int, out: Path) -> dict:
    """The Monte Carlo JSON line's fields over finished runs (docs/eval.md)."""
    seps = [r["summary"]["min_separation_yd"] for r in results if r["summary"]["min_separation_yd"] is not None]
    encounters = [e for r in results for e in r["encounters"]]
    return {
        "scenario": name, "runs": len(results), "seeds": [r["seed"] for r in results], "hours": hours,
        "sim_seconds": round(sum(r["summary"]["sim_seconds"] for r in results), 1),
        "ship_hours": round(sum(r["surface_ships"] * r["summary"]["sim_seconds"] for r in results) / 3600.0, 3),
        "collisions": sum(r["summary"]["collisions"] for r in results),
        "groundings": sum(r["summary"]["groundings"] for r in results),
        "near_misses": sum(len(r["near_misses"]) for r in results),
        "long_stops": sum(len(r["long_stops"]) for r in results),
        "longest_stop_s": max((r["longest_stop_s"] for r in results), default=0.0),
        "min_separation_yd": min(seps) if seps else None,
        "encounters": len(encounters),
        "min_closest_approach_yd": min((e["closest_yd"] for e in encounters), default=None),
        "colreg": tally(encounters),
        "incident_runs": sorted({r["label"] for r in results if r["incidents"] or r["near_misses"]}),
        "orders": sum(r["summary"]["orders"] for r in results),
        "failed_runs": failed, "wall_seconds": round(wall, 1), "processes": processes,
        "out": str(out), "report": str(out / "report.md"),
    }


def _split(results):
    """Finished runs, and the failed ones as {label, seed, error} (reported, exit code 1)."""
    failed = [{k: r[k] for k in ("label", "seed", "error")} for r in results if "error" in r]
    for f in failed:
        print(f"oodsim eval: {f['label']} (seed {f['seed']}) failed: {f['error']}", file=sys.stderr)
    return [r for r in results if "error" not in r], failed


def imazu(args) -> int:
    cases = parse_cases(args.cases)
    hours = IMAZU_CAP_HOURS if args.hours is None else args.hours
    out = _prepare_out(args.out, "imazu")
    scenarios = {c: load_scenario(f"imazu-{c:02d}", duration=hours * 3600.0) for c in cases}
    jobs = [Job(f"imazu-{c:02d}", scenarios[c].seed, hours * 3600.0, str(out / f"imazu-{c:02d}"),
                stop_at_goal=True, label=f"imazu-{c:02d}") for c in cases]
    start = time.perf_counter()
    done, failed = _split(run_jobs(jobs, args.processes, desc="eval imazu", quiet=args.quiet))
    wall = time.perf_counter() - start
    results = [r for r in done]
    rows = [case_row(int(r["label"][-2:]), scenarios[int(r["label"][-2:])], r) for r in results]
    if rows:
        plot_grid(rows, out / "imazu_grid.png")
    encounters = [e for r in results for e in r["encounters"]]
    totals = {
        "scenario": "imazu", "runs": len(rows), "passed": sum(r["pass"] for r in rows),
        "failed": [r["case"] for r in rows if not r["pass"]] + [int(f["label"][-2:]) for f in failed],
        "failed_runs": failed,
        "min_distance_yd": min((r["min_distance_yd"] for r in rows), default=None),
        "collisions": sum(r["collisions"] for r in rows),
        "first_change_failures": [r["case"] for r in rows if r["first_change_ok"] is False],
        "not_arrived": [r["case"] for r in rows if not r["arrived"]],
        "colreg": tally(encounters), "wall_seconds": round(wall, 1), "processes": args.processes,
        "out": str(out), "report": str(out / "report.md"),
        "cases": [{k: v for k, v in r.items() if k != "dir"} for r in rows],
    }
    write_imazu_report(out, rows, results, totals, _command_line())
    (out / "eval.json").write_text(json.dumps({"totals": totals, "runs": results}, indent=1) + "\n", encoding="utf-8")
    print(json.dumps(totals))
    return 1 if failed else 0
