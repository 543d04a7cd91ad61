"""report.md with its plots: totals, incidents with links to run folders, separations, COLREG scores."""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path

import numpy as np

from ..outputs.style import plt
from .colreg import tally

RULE_TITLES = {"rule8": "Rule 8 (alteration ≥ 30° or substantial speed change)",
               "rule14": "Rule 14 (head-on: first alteration to starboard)",
               "rule15": "Rule 15 (crossing: give-way does not cross ahead)",
               "rule17": "Rule 17 (stand-on holds until she must act)"}


def machine() -> str:
    """One line: date, host CPU model, core count, Python."""
    model = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{time.strftime('%Y-%m-%d %H:%M %Z')}, {model}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}")


def _link(run_dir: str, base: Path) -> str:
    rel = os.path.relpath(run_dir, base)
    return f"[{Path(rel).name}]({rel}/)"


def _fmt(v, spec=",.0f"):
    return "–" if v is None else format(v, spec)


def plot_separation(results, out: Path) -> list[str]:
    """closest_approach.png (per encounter and per pair) and min_separation.png (per run)."""
    enc = [e["closest_yd"] for r in results for e in r["encounters"]]
    pairs = [p["closest_yd"] for r in results for p in r["pairs"]]
    fig, ax = plt.subplots(figsize=(7, 4))
    top = max(enc + pairs + [1000.0])
    bins = np.linspace(0, top * 1.05, 30)
    if pairs:
        ax.hist(pairs, bins=bins, alpha=0.5, label=f"per pair and run ({len(pairs)})", color="tab:gray")
    if enc:
        ax.hist(enc, bins=bins, alpha=0.7, label=f"per encounter ({len(enc)})", color="tab:blue")
    ax.axvline(500, color="red", ls="--", lw=1, label="near miss (500 yd)")
    ax.set_xlabel("closest approach, yd (centre to centre)")
    ax.set_ylabel("count")
    ax.legend(fontsize=7)
    ax.set_title("Closest approach")
    fig.tight_layout()
    fig.savefig(out / "closest_approach.png")
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    labels = [r["label"] for r in results]
    seps = [r["summary"]["min_separation_yd"] or 0.0 for r in results]
    colours = ["tab:red" if s < 500 else "tab:blue" for s in seps]
    ax.bar(range(len(seps)), seps, color=colours)
    ax.set_xticks(range(len(seps)), labels, rotation=90 if len(seps) > 12 else 0, fontsize=7)
    ax.axhline(500, color="red", ls="--", lw=1)
    ax.set_ylabel("minimum separation, yd")
    ax.set_title("Minimum separation per run")
    fig.tight_layout()
    fig.savefig(out / "min_separation.png")
    plt.close(fig)
    return ["closest_approach.png", "min_separation.png"]


def colreg_section(results, base: Path, max_rows: int = 300) -> list[str]:
    """Markdown: the per-rule tally, the failures, and every encounter with its scores."""
    encs = [(r, e) for r in results for e in r["encounters"]]
    t = tally([e for _, e in encs])
    lines = ["## COLREG scoring per encounter", "",
             f"{len(encs)} encounters (risk of collision by the rules' own test, from the 1 Hz tracks); "
             "how each rule is scored: docs/eval.md.", "",
             "| rule | pass | fail | excused | n/a | pass rate |", "|---|---|---|---|---|---|"]
    for rule, c in t.items():
        rate = "–" if c["pass_rate"] is None else f"{100 * c['pass_rate']:.0f} %"
        lines.append(f"| {RULE_TITLES[rule]} | {c['pass']} | {c['fail']} | {c['excused']} | {c['na']} | {rate} |")
    fails = [(r, e, rule, sc) for r, e in encs for rule, scs in e["scores"].items() for sc in scs
             if sc["outcome"] in ("fail", "excused")]
    lines += ["", "### Failures and excused scores", ""]
    if fails:
        lines += ["| run | pair | situation | rule | ship | outcome | detail |", "|---|---|---|---|---|---|---|"]
        for r, e, rule, sc in fails:
            lines.append(f"| {_link(r['dir'], base)} (seed {r['seed']}) | {e['a']}–{e['b']} t={e['t_onset']:.0f}s "
                         f"| {e['situation']} | {rule} | {sc['ship']} | {sc['outcome']} | {sc['detail']} |")
    else:
        lines.append("None.")
    lines += ["", "### Every encounter", "",
              "| run | pair | onset s | closest yd (at s) | situation | give-way | OOD saw | scores |",
              "|---|---|---|---|---|---|---|---|"]
    for r, e in encs[:max_rows]:
        scores = "; ".join(f"{rule[4:]} {sc['ship']} {sc['outcome']}" for rule, scs in e["scores"].items() for sc in scs)
        seen = ", ".join(f"{k}: {v}" for k, v in e["ood_view"].items()) or "–"
        lines.append(f"| {_link(r['dir'], base)} | {e['a']}–{e['b']} | {e['t_onset']:.0f} | "
                     f"{e['closest_yd']:,.0f} ({e['t_closest']:.0f}) | {e['situation']} | {e['give_way'] or '–'} "
                     f"| {seen} | {scores or '–'} |")
    if len(encs) > max_rows:
        lines.append(f"\n({len(encs) - max_rows} more encounters in the JSON line of the command.)")
    return lines


def incidents_section(results, base: Path) -> list[str]:
    rows = []
    for r in results:
        for inc in r["incidents"]:
            other = f"with {inc['other']}" if inc.get("other") else ""
            rows.append((r, inc["kind"], inc["t"], f"{inc['entity']} {other}".strip(),
                         _fmt(inc.get("range_yd")) if inc.get("range_yd") is not None else "–"))
        for nm in r["near_misses"]:
            rows.append((r, "near miss", nm["t_min"], f"{nm['a']}–{nm['b']}", _fmt(nm["min_range_yd"])))
    lines = ["## Incidents", ""]
    if not rows:
        return lines + ["No collisions, groundings or near misses (< 500 yd).", ""]
    lines += ["| run | seed | kind | t, s | ships | range, yd | plot |", "|---|---|---|---|---|---|---|"]
    for r, kind, t, who, rng in rows:
        rel = os.path.relpath(r["dir"], base)
        lines.append(f"| {_link(r['dir'], base)} | {r['seed']} | {kind} | {float(t):.0f} | {who} | {rng} | "
                     f"[tracks.png]({rel}/tracks.png) |")
    return lines + [""]


def failed_section(totals: dict) -> list[str]:
    failed = totals.get("failed_runs") or []
    if not failed:
        return []
    return ["## Runs that failed", "", "| run | seed | error |", "|---|---|---|",
            *(f"| {f['label']} | {f['seed']} | {f['error']} |" for f in failed), ""]


def write_mc_report(out: Path, results, totals: dict, command: str, sections: list[str] = ()) -> Path:
    """report.md for `oodsim eval SCENARIO`; `sections` (Markdown lines, e.g. a family's table) follow
    the totals."""
    out = Path(out)
    plots = plot_separation(results, out)
    lines = [f"# oodsim eval: {totals['scenario']}", "", f"`{command}`", "", f"Run {machine()}.", "",
             "| runs | simulated h per run | ship-hours | collisions | groundings | near misses (< 500 yd) "
             "| min separation, yd | stops of 10 min or more (< 1 kt) | longest stop, s | encounters | wall s |",
             "|---|---|---|---|---|---|---|---|---|---|---|",
             f"| {totals['runs']} | {totals['hours']:g} | {totals['ship_hours']:.2f} | {totals['collisions']} | "
             f"{totals['groundings']} | {totals['near_misses']} | {_fmt(totals['min_separation_yd'])} | "
             f"{totals['long_stops']} | {totals['longest_stop_s']:.0f} | "
             f"{totals['encounters']} | {totals['wall_seconds']:.0f} |", "", *sections]
    lines += failed_section(totals) + incidents_section(results, out)
    lines += ["## Separation", "", f"![closest approach]({plots[0]})", "", f"![minimum separation]({plots[1]})", ""]
    lines += colreg_section(results, out)
    lines += ["", "## Runs", "", "| run | seed | collisions | groundings | near misses | min separation, yd "
              "| longest stop, s | orders | encounters | realtime × |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        s = r["summary"]
        lines.append(f"| {_link(r['dir'], out)} | {r['seed']} | {s['collisions']} | {s['groundings']} | "
                     f"{len(r['near_misses'])} | {_fmt(s['min_separation_yd'])} | {r['longest_stop_s']:.0f} | "
                     f"{s['orders']} | "
                     f"{len(r['encounters'])} | {_fmt(s['realtime_factor'], '.0f')} |")
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_imazu_report(out: Path, rows, results, totals: dict, command: str) -> Path:
    """report.md for `oodsim eval imazu`: the case table, the grid, the COLREG scores."""
    out = Path(out)
    lines = ["# oodsim eval: Imazu cases", "", f"`{command}`", "", f"Run {machine()}.", "",
             f"{totals['passed']} of {len(rows)} cases pass (own ship ≥ 1,000 yd from every target, first course "
             "change as required, goal reached, no collision).", "",
             "| case | targets (situation at start: rel. bearing / target angle) | min distance, yd (target, t s) "
             "| first course change (t s, °, rule) | required | ok | goal reached (t s) | collisions | result |",
             "|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        tg = "; ".join(f"{t['id']} {t['situation']} ({t['rel_bearing']:03.0f}°/{t['target_angle']:03.0f}°)"
                       for t in row["targets"])
        if row["t_first_change"] is None:
            fc = "none"
        else:
            rule = (row["first_change_rules"] or ["?"])[0]
            fc = f"{row['t_first_change']:.0f}, {row['first_change_deg']:+.0f} {row['first_change_dir']}, {rule}"
        ok = {True: "yes", False: "**no**", None: "–"}[row["first_change_ok"]]
        arr = f"yes ({row['t_arrive']:.0f})" if row["arrived"] else f"**no** ({row['goal_final_yd']:,.0f} yd short)"
        res = "pass" if row["pass"] else "**FAIL**"
        md = f"{row['min_distance_yd']:,.0f}" if row["min_distance_yd"] >= 1000 else f"**{row['min_distance_yd']:,.0f}**"
        rel = os.path.relpath(row["dir"], out)
        lines.append(f"| [{row['case']:02d}]({rel}/) "
                     f"| {tg} | {md} ({row['nearest']}, {row['t_min_distance']:.0f}) | {fc} | "
                     f"{row['first_change_check']} | {ok} | {arr} | {row['collisions']} | {res} |")
    lines += ["", "![Imazu grid](imazu_grid.png)", ""] + failed_section(totals)
    lines += colreg_section(results, out)
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
