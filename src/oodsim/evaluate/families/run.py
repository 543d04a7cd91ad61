"""`oodsim eval FAMILY`: write each seed's scenario into its run folder, run them on the workers,
score the runs and write the Monte Carlo report with the family's table and worst-cases grid."""

from __future__ import annotations

import json
import time

from ..command import _prepare_out, _split, mc_totals
from ..report import write_mc_report
from ..runner import Job, run_jobs
from . import Family
from .report import family_section, worst_grid
from .score import family_totals, lake_row, own_row


def run_family(fam: Family, args, command: str) -> int:
    """Run R seeds of `fam` (variants in turn), print the JSON line; exit 1 if a run failed."""
    hours = fam.hours if args.hours is None else args.hours
    seconds = hours * 3600.0
    width = max(3, len(str(args.runs)))
    plans = []
    for i in range(args.runs):  # every plan is drawn before anything is written (a bad draw stops early)
        seed, variant = args.seed + i, fam.variants[i % len(fam.variants)]
        plans.append((f"run-{i + 1:0{width}d}", seed, variant, *fam.build(variant, seed, seconds)))
    out = _prepare_out(args.out, fam.name)
    jobs = []
    for label, seed, variant, text, _ in plans:
        (out / label).mkdir(parents=True, exist_ok=True)
        path = out / label / "scenario.toml"
        path.write_text(text, encoding="utf-8")
        jobs.append(Job(str(path), seed, seconds, str(out / label), stop_at_goal=fam.stop_at_goal, label=label))
    start = time.perf_counter()
    results, failed = _split(run_jobs(jobs, args.processes, desc=f"eval {fam.name}", quiet=args.quiet))
    wall = time.perf_counter() - start
    by_label = {label: (variant, plan) for label, _, variant, _, plan in plans}
    rows = []
    for r in results:
        variant, plan = by_label[r["label"]]
        rows.append(own_row(r, plan, variant, fam.min_distance_yd, fam.check_first) if plan["own"]
                    else lake_row(r, plan, variant))
    totals = mc_totals(fam.name, results, failed, hours, wall, args.processes, out)
    totals.update(family_totals(fam.name, rows, own_ship=fam.min_distance_yd is not None))
    grid = worst_grid(fam, rows, out)
    write_mc_report(out, results, totals, command, sections=family_section(fam, rows, totals, out, grid))
    (out / "eval.json").write_text(json.dumps({"totals": totals, "runs": results}, indent=1) + "\n", encoding="utf-8")
    print(json.dumps(totals))
    return 1 if failed else 0
