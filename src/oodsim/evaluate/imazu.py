"""The Imazu table: one row per case (distance kept, first course change, arrival) and a plot grid."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import UserError
from ..ood.params import DEFAULT_PARAMS
from ..outputs.style import plt
from .colreg import course_change, first_action_check, first_course_change
from .tracks import distances_from, read_tracks, view

N_CASES = 22
MIN_DISTANCE_YD = 1000.0


def parse_cases(text: str | None) -> list[int]:
    """'1,2,5-7' -> [1, 2, 5, 6, 7]; None -> all 22 cases."""
    if text is None:
        return list(range(1, N_CASES + 1))
    out: list[int] = []
    try:
        for part in text.split(","):
            part = part.strip()
            if "-" in part:
                lo, hi = (int(p) for p in part.split("-", 1))
                out.extend(range(lo, hi + 1))
            else:
                out.append(int(part))
    except ValueError:
        raise UserError(f"--cases: {text!r} is not a list of case numbers (expected e.g. 1,2,5-7)") from None
    bad = [c for c in out if not 1 <= c <= N_CASES]
    if bad or not out:
        raise UserError(f"--cases: {bad[0] if bad else text!r} is not an Imazu case (expected 1-{N_CASES})")
    return sorted(set(out))


def initial_situations(scenario) -> tuple[str, list[dict]]:
    """Own ship id and each target's situation at the start, from relative bearing and target angle."""
    own = next(e for e in scenario.entities if e.behavior == "ood")
    rows = [{"id": e.id, **view(vars(own), vars(e), DEFAULT_PARAMS["meet_sector"], DEFAULT_PARAMS["stern_sector"])}
            for e in scenario.entities if e is not own]
    return own.id, rows


def case_row(case: int, scenario, result: dict) -> dict:
    """One table row from a finished run's analysis."""
    own, targets = initial_situations(scenario)
    tr = read_tracks(result["dir"])
    dists = distances_from(tr, own, [t["id"] for t in targets])
    nearest = min(dists, key=lambda k: dists[k].min())
    first = first_course_change(_orders(result["dir"]), own)
    direction = None if first is None else ("starboard" if course_change(first) > 0 else "port")
    check, ok = first_action_check([t["situation"] for t in targets], direction)
    goal = result["goals"].get(own, {})
    s = result["summary"]
    row = {"case": case, "scenario": scenario.name, "own": own, "targets": targets,
           "min_distance_yd": round(float(dists[nearest].min()), 1), "nearest": nearest,
           "t_min_distance": float(tr.t[int(np.argmin(dists[nearest]))]),
           "t_first_change": None if first is None else float(first["t"]),
           "first_change_deg": None if first is None else round(course_change(first), 1),
           "first_change_dir": direction, "first_change_rules": [] if first is None else first.get("rules", []),
           "first_change_check": check, "first_change_ok": ok,
           "arrived": goal.get("t_arrive") is not None, "t_arrive": goal.get("t_arrive"),
           "goal": goal.get("goal"), "goal_final_yd": goal.get("final_yd"), "collisions": s["collisions"], "sim_seconds": s["sim_seconds"],
           "dir": result["dir"]}
    row["pass"] = bool(row["min_distance_yd"] >= MIN_DISTANCE_YD and ok is not False and row["arrived"]
                       and row["collisions"] == 0)
    return row


def _orders(run_dir):
    from ..outputs.recorder import read_events

    return [e for e in read_events(run_dir) if e.get("kind") == "order"]


IMAZU_GRID_TITLE = ("Imazu cases: own ship (blue), targets (orange), closest approach (red), first course change (▲), "
                    "goal (★)")


def _imazu_title(row: dict) -> str:
    return f"{row['case']:02d} {'pass' if row['pass'] else 'FAIL'}  min {row['min_distance_yd']:,.0f} yd"


def _own_limits(ax, x, y, pad: float = 3000.0, half: float = 5000.0) -> None:
    """Axes around own ship's track: its extent, at least 2 x `half` wide, plus `pad` (targets run on)."""
    cx = 0.5 * (x.min() + x.max())
    ax.set_xlim(min(x.min(), cx - half) - pad, max(x.max(), cx + half) + pad)
    ax.set_ylim(y.min() - pad, y.max() + pad)


def plot_grid(rows: list[dict], path: Path, title=_imazu_title, suptitle: str = IMAZU_GRID_TITLE, chart=None) -> Path:
    """Small multiples: every row's tracks, start marks, goal, the closest approach (`own`-`nearest` at
    `t_min_distance`) and the first course change; on `chart` (the whole lake) when given."""
    from ..outputs.plot_run import draw_chart

    n = len(rows)
    cols = min(6, n)
    nrows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(2.6 * cols, 2.7 * nrows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax, row in zip(axes.flat, rows):
        tr = read_tracks(row["dir"])
        own = row["own"]
        if chart is not None:
            draw_chart(ax, chart)
        for ident in tr.ids:
            colour = "tab:blue" if ident == own else "tab:orange"
            ax.plot(tr.x[ident], tr.y[ident], color=colour, lw=1.0 if ident == own else 0.8)
            ax.plot(tr.x[ident][0], tr.y[ident][0], "o", color=colour, ms=3)
        if row.get("nearest") is not None:
            k = tr.index_at(row["t_min_distance"])
            ax.plot([tr.x[own][k], tr.x[row["nearest"]][k]], [tr.y[own][k], tr.y[row["nearest"]][k]], "r-", lw=1.2)
        if row.get("t_first_change") is not None:
            j = tr.index_at(row["t_first_change"])
            ax.plot(tr.x[own][j], tr.y[own][j], "k^", ms=4)
        if row.get("goal"):
            ax.plot(*row["goal"], "*", color="tab:green", ms=7)
        if chart is None:
            _own_limits(ax, tr.x[own], tr.y[own])
        else:
            xmin, ymin, xmax, ymax = chart.bounds
            ax.set_xlim(xmin - 300, xmax + 300)
            ax.set_ylim(ymin - 300, ymax + 300)
        ax.set_title(title(row), fontsize=8, color="black" if row["pass"] else "red")
        ax.set_aspect("equal", adjustable="box")
        ax.tick_params(labelsize=6)
    fig.suptitle(suptitle, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
