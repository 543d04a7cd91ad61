"""The family's part of report.md: what was drawn, the per-run table, the worst cases' tracks."""

from __future__ import annotations

import os
from pathlib import Path

from ...world.chart import load_chart
from ..imazu import plot_grid
from .lake import CHART
from .score import worst

GRID = "worst_cases.png"


def _title(row: dict) -> str:
    value = "–" if row["min_distance_yd"] is None else f"{row['min_distance_yd']:,.0f} yd"
    variant = "" if row["variant"] is None else f" {row['variant']}"
    return f"seed {row['seed']}{variant} {'pass' if row['pass'] else 'FAIL'}\nmin {value}"


def worst_grid(fam, rows: list[dict], out: Path) -> str | None:
    """worst_cases.png: the worst runs' tracks as small multiples (None without runs)."""
    if not rows:
        return None
    own = fam.min_distance_yd is not None
    what = ("own ship (blue), targets (orange), closest approach (red), first course change (▲), goal (★)" if own
            else "closest pair (blue, red line at its closest approach), the other ships (orange)")
    plot_grid(worst(rows), out / GRID, title=_title, suptitle=f"{fam.name}, worst runs: {what}",
              chart=None if own else load_chart(CHART))
    return GRID


def _link(row, base: Path) -> str:
    rel = os.path.relpath(row["dir"], base)
    return f"[{row['label']}]({rel}/)"


def _own_lines(rows, base: Path) -> list[str]:
    lines = ["| run | seed | case | own (kt) | targets: situation, kt, CPA planned at s | min distance, yd (target, t s) "
             "| first course change (t s, °, rule) | required | ok | arrived | result |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        tg = "; ".join(f"{t['id']} {t['situation']} {t['speed']:.1f} kt @{t['t_cpa']:.0f}"
                       + (f" port-turn {t['turn_deg']:.0f}° at {t['turn_at']:.0f}" if t.get("behavior") == "port-turn" else "")
                       for t in r["targets"])
        fc = "none" if r["t_first_change"] is None else (f"{r['t_first_change']:.0f}, {r['first_change_deg']:+.0f}, "
                                                        f"{(r['first_change_rules'] or ['?'])[0]}")
        ok = {True: "yes", False: "**no**", None: "–"}[r["first_change_ok"]]
        lines.append(f"| {_link(r, base)} | {r['seed']} | {r['variant']} | {r['own_class']} {r['own_speed']:.1f} | {tg} | "
                     f"{r['min_distance_yd']:,.0f} ({r['nearest']}, {r['t_min_distance']:.0f}) | {fc} | "
                     f"{r['first_change_check']} | {ok} | {'yes' if r['arrived'] else 'no'} | "
                     f"{'pass' if r['pass'] else '**FAIL**'} |")
    return lines


def _lake_lines(rows, base: Path) -> list[str]:
    lines = ["| run | seed | ships (kt) | collisions | groundings | near misses | min separation, yd | closest pair "
             "| result |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ships = ", ".join(f"{s['id']} {s['speed']:.1f}" for s in r["ships"])
        if "spacing_yd" in r:
            ships += f"; {r['spacing_yd']:.0f} yd apart, heading {r['heading']:05.1f}, shore {r['shore_ahead_yd']:,.0f} yd ahead"
        sep = "–" if r["min_separation_yd"] is None else f"{r['min_separation_yd']:,.0f}"
        pair = "–" if r["own"] is None else f"{r['own']}–{r['nearest']} at {r['t_min_distance']:.0f} s"
        lines.append(f"| {_link(r, base)} | {r['seed']} | {ships} | {r['collisions']} | {r['groundings']} | "
                     f"{r['near_misses']} | {sep} | {pair} | {'pass' if r['pass'] else '**FAIL**'} |")
    return lines


def family_section(fam, rows: list[dict], totals: dict, base: Path, grid: str | None) -> list[str]:
    """Markdown lines: the family, its pass count, per-variant counts, the grid and every run."""
    lines = [f"## Family `{fam.name}`", "", fam.help + ".", "",
             f"**{totals['passed']} of {len(rows)} runs pass**"
             + (f"; failing seeds: {', '.join(map(str, totals['failed_seeds']))}" if totals["failed_seeds"] else "") + ".", ""]
    if "first_action" in totals:
        fa = totals["first_action"]
        lines += [f"Own ship's closest approach to a target: {totals['min_distance_yd']:,.0f} yd; collisions with own ship: "
                  f"{totals['own_collisions']}; first course change COLREG-correct {fa['ok']}, wrong {fa['wrong']}, "
                  f"not checked {fa['unchecked']}.", ""]
    if totals.get("by_variant"):
        lines += ["| variant | runs | passed | min distance, yd |", "|---|---|---|---|"]
        lines += [f"| {v} | {c['runs']} | {c['passed']} | {c['min_distance_yd']:,.0f} |" for v, c in totals["by_variant"].items()]
        lines.append("")
    if grid:
        lines += [f"![worst runs]({grid})", ""]
    lines += (_own_lines if "first_action" in totals else _lake_lines)(rows, base)
    return lines + [""]
