"""The Imazu table: one row per case (distance kept, first course change, arrival) and a plot grid."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import UserError
from ..ood.params import DEFAULT_PARAMS
from ..outputs.style import plt
from ..units import bearing_to, relative_bearing
from .colreg import MIN_TURN_DEG, course_change
from .tracks import classify, read_tracks

N_CASES = 22
MIN_DISTANCE_YD = 1000.0
STARBOARD_FIRST = ("head-on", "crossing-starboard")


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
    rows = []
    for e in scenario.entities:
        if e is own:
            continue
        brg = float(bearing_to(e.x - own.x, e.y - own.y))
        rb = float(relative_bearing(brg, own.heading))
        ta = float(relative_bearing(brg + 180.0, e.heading))
        rows.append({"id": e.id, "situation": classify(rb, ta, DEFAULT_PARAMS["meet_sector"],
                                                       DEFAULT_PARAMS["stern_sector"]),
                     "rel_bearing": round(rb, 1), "target_angle": round(ta, 1)})
    return own.id, rows


def case_row(case: int, scenario, result: dict) -> dict:
    """One table row from a finished run's analysis."""
    own, targets = initial_situations(scenario)
    tr = read_tracks(result["dir"])
    dists = {t["id"]: np.hypot(tr.x[t["id"]] - tr.x[own], tr.y[t["id"]] - tr.y[own]) for t in targets}
    nearest = min(dists, key=lambda k: dists[k].min())
    first = None
    for ev in sorted((e for e in _orders(result["dir"]) if e.get("entity") == own), key=lambda e: e["t"]):
        if abs(course_change(ev)) >= MIN_TURN_DEG:
            first = ev
            break
    sits = {t["situation"] for t in targets}
    direction = None if first is None else ("starboard" if course_change(first) > 0 else "port")
    if sits & set(STARBOARD_FIRST):
        check, ok = "starboard", direction == "starboard"
    elif "crossing-port" in sits:
        check, ok = "not port", direction != "port"
    else:
        check, ok = "-", None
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


def plot_grid(rows: list[dict], path: Path) -> Path:
    """Small multiples: every case's tracks, start marks, goal and the closest approach."""
    n = len(rows)
    cols = min(6, n)
    nrows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(2.6 * cols, 2.7 * nrows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax, row in zip(axes.flat, rows):
        tr = read_tracks(row["dir"])
        own = row["own"]
        for ident in tr.ids:
            colour = "tab:blue" if ident == own else "tab:orange"
            ax.plot(tr.x[ident], tr.y[ident], color=colour, lw=1.0 if ident == own else 0.8)
            ax.plot(tr.x[ident][0], tr.y[ident][0], "o", color=colour, ms=3)
        k = tr.index_at(row["t_min_distance"])
        ax.plot([tr.x[own][k], tr.x[row["nearest"]][k]], [tr.y[own][k], tr.y[row["nearest"]][k]], "r-", lw=1.2)
        if row["t_first_change"] is not None:
            j = tr.index_at(row["t_first_change"])
            ax.plot(tr.x[own][j], tr.y[own][j], "k^", ms=4)
        if row.get("goal"):
            ax.plot(*row["goal"], "*", color="tab:green", ms=7)
        pad = 3000.0  # the own ship's neighbourhood; targets run on beyond it
        ax.set_xlim(min(tr.x[own].min(), -5000.0) - pad, max(tr.x[own].max(), 5000.0) + pad)
        ax.set_ylim(tr.y[own].min() - pad, tr.y[own].max() + pad)
        mark = "pass" if row["pass"] else "FAIL"
        ax.set_title(f"{row['case']:02d} {mark}  min {row['min_distance_yd']:,.0f} yd", fontsize=8,
                     color="black" if row["pass"] else "red")
        ax.set_aspect("equal", adjustable="box")
        ax.tick_params(labelsize=6)
    fig.suptitle("Imazu cases: own ship (blue), targets (orange), closest approach (red), first course change (▲), goal (★)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
