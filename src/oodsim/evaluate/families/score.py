"""Per-run rows of the families and their totals.  Own-ship families (imazu-random, noncoop): own
ship's closest approach to each target and her first course change against the targets' situations
at the start; lake families: collisions, groundings and the closest pair."""

from __future__ import annotations

import numpy as np

from ...outputs.recorder import read_events
from ..colreg import course_change, first_action_check, first_course_change
from ..tracks import distances_from, read_tracks

WORST = 12  # runs shown in the worst-cases grid and listed as `worst`


def own_row(result: dict, plan: dict, variant, min_yd: float, check_first: bool) -> dict:
    """Score one own-ship run: min distance to every target (pass >= min_yd, no collision and, with
    `check_first`, a first course change that is not wrong), first action, arrival."""
    own = plan["own"]["id"]
    targets = plan["targets"]
    tr = read_tracks(result["dir"])
    events = read_events(result["dir"])
    dist = distances_from(tr, own, [t["id"] for t in targets])
    nearest = min(dist, key=lambda k: dist[k].min())
    first = first_course_change(events, own)
    direction = None if first is None else ("starboard" if course_change(first) > 0 else "port")
    check, ok = first_action_check([t["situation"] for t in targets], direction)
    hits = [i for i in result["incidents"] if i["kind"] == "collision" and own in (i["entity"], i["other"])]
    turns = {e["entity"]: e["t"] for e in events if e.get("kind") == "scripted-turn"}
    goal = result["goals"].get(own, {})
    row = {"label": result["label"], "seed": result["seed"], "variant": variant, "dir": result["dir"], "own": own,
           "own_class": plan["own"]["cls"], "own_speed": plan["own"]["speed"],
           "targets": [{k: t.get(k) for k in ("id", "cls", "speed", "t_cpa", "situation", "rel_bearing",
                                              "target_angle", "behavior", "turn_at", "turn_deg")}
                       | {"min_distance_yd": round(float(dist[t["id"]].min()), 1), "t_turn": turns.get(t["id"])}
                       for t in targets],
           "min_distance_yd": round(float(dist[nearest].min()), 1), "nearest": nearest,
           "t_min_distance": float(tr.t[int(np.argmin(dist[nearest]))]),
           "t_first_change": None if first is None else float(first["t"]),
           "first_change_deg": None if first is None else round(course_change(first), 1),
           "first_change_dir": direction, "first_change_rules": [] if first is None else first.get("rules", []),
           "first_change_check": check, "first_change_ok": ok, "collisions": len(hits),
           "arrived": goal.get("t_arrive") is not None, "goal": goal.get("goal"),
           "sim_seconds": result["summary"]["sim_seconds"]}
    row["pass"] = bool(row["min_distance_yd"] >= min_yd and not hits and (not check_first or ok is not False))
    return row


def lake_row(result: dict, plan: dict, variant) -> dict:
    """Score one lake run: no collision and no grounding passes; the closest pair for the grid."""
    s = result["summary"]
    pair = min(result["pairs"], key=lambda p: p["closest_yd"]) if result["pairs"] else None
    row = {"label": result["label"], "seed": result["seed"], "variant": variant, "dir": result["dir"],
           "ships": [{k: t.get(k) for k in ("id", "cls", "speed", "shore_ahead_yd")} for t in plan["targets"]],
           "collisions": s["collisions"], "groundings": s["groundings"], "near_misses": len(result["near_misses"]),
           "longest_stop_s": result["longest_stop_s"],
           "min_separation_yd": s["min_separation_yd"], "min_distance_yd": None if pair is None else pair["closest_yd"],
           "own": None if pair is None else pair["a"], "nearest": None if pair is None else pair["b"],
           "t_min_distance": None if pair is None else pair["t"], "t_first_change": None,
           "incidents": result["incidents"], "sim_seconds": s["sim_seconds"]}
    row.update({k: plan[k] for k in ("spacing_yd", "heading", "speed", "shore_ahead_yd") if k in plan})
    row["pass"] = s["collisions"] == 0 and s["groundings"] == 0
    return row


def worst(rows: list[dict], n: int = WORST) -> list[dict]:
    """Failed runs first, then by the closest approach (incidents first in the lake families)."""
    def key(r):
        return (r["pass"], -(r.get("groundings", 0) + r["collisions"]),
                r["min_distance_yd"] if r["min_distance_yd"] is not None else np.inf)
    return sorted(rows, key=key)[:n]


def family_totals(name: str, rows: list[dict], own_ship: bool) -> dict:
    """Fields the family adds to the JSON line: passes, failing seeds, worst runs, per-variant counts."""
    out = {"family": name, "passed": sum(r["pass"] for r in rows),
           "failed_seeds": [r["seed"] for r in rows if not r["pass"]],
           "pass_rate": round(sum(r["pass"] for r in rows) / len(rows), 3) if rows else None,
           "min_distance_yd": min((r["min_distance_yd"] for r in rows if r["min_distance_yd"] is not None), default=None),
           "worst": [{"seed": r["seed"], "label": r["label"], "variant": r["variant"],
                      "min_distance_yd": r["min_distance_yd"], "pass": r["pass"]} for r in worst(rows, 5)]}
    if own_ship:
        out["own_collisions"] = sum(r["collisions"] for r in rows)
        out["first_action"] = {"ok": sum(r["first_change_ok"] is True for r in rows),
                               "wrong": sum(r["first_change_ok"] is False for r in rows),
                               "unchecked": sum(r["first_change_ok"] is None for r in rows)}
        out["first_action_failures"] = [r["seed"] for r in rows if r["first_change_ok"] is False]
        out["not_arrived"] = [r["seed"] for r in rows if not r["arrived"]]
    else:
        out["collision_runs"] = [r["seed"] for r in rows if r["collisions"]]
        out["grounding_runs"] = [r["seed"] for r in rows if r["groundings"]]
    variants = sorted({r["variant"] for r in rows if r["variant"] is not None}, key=str)
    if variants:
        out["by_variant"] = {str(v): {"runs": sum(r["variant"] == v for r in rows),
                                      "passed": sum(r["pass"] for r in rows if r["variant"] == v),
                                      "min_distance_yd": min(r["min_distance_yd"] for r in rows if r["variant"] == v)}
                             for v in variants}
    out["cases"] = [{k: v for k, v in r.items() if k != "dir"} for r in rows]
    return out
