"""Sensing results -> the arrays the OOD engine turns into CLIPS facts (names as in templates.clp)."""

from __future__ import annotations

import numpy as np

from ..sensing.contacts import ContactTable
from ..sensing.shore import ShoreTable
from ..sensing.zones import ZoneTable
from .fleet import Fleet

FAR = 1.0e9  # "no such hazard" in a CLIPS FLOAT slot
REL_STEP = 0.02  # distances and times reach CLIPS quantised to 2 % of their size ...
FLOOR = {"yd": 250.0, "s": 60.0}  # ... and to 2 % of these floors below them (5 yd, 1.2 s)
_LOG_STEP = np.log1p(REL_STEP)


def quantise(v, floor):
    """Relative quantisation: |v| >= floor to steps of 2 % of |v|, below it to 2 % of the floor.

    A rule compares a range or time with a threshold; a 2 % step keeps that comparison within 2 % while
    a distant, slowly changing contact no longer rewrites its CLIPS fact every cycle.
    """
    v = np.asarray(v, dtype=float)
    a = np.abs(v)
    with np.errstate(divide="ignore", invalid="ignore"):
        big = np.sign(v) * np.exp(np.round(np.log(a) / _LOG_STEP) * _LOG_STEP)
    small_step = floor * REL_STEP
    out = np.where(a >= floor, big, np.round(v / small_step) * small_step)
    return np.where(np.isfinite(v), out, v)


POSITION_STEP_YD = 25.0  # x, y reach CLIPS to the nearest 25 yd (the built-in rules use ranges, not x/y)


def _finite(a):
    return np.where(np.isfinite(a), a, FAR)


def _dist(a):
    return _finite(quantise(a, FLOOR["yd"]))


def ship_inputs(fleet: Fleet) -> dict:
    s = fleet.state
    goal_bearing, goal_range = fleet.goal_geometry()
    has_goal = np.isfinite(fleet.goal_x)
    return {
        "id": fleet.ids, "cls": fleet.classes, "ood": fleet.ood,
        "x": np.round(s.x / POSITION_STEP_YD) * POSITION_STEP_YD,
        "y": np.round(s.y / POSITION_STEP_YD) * POSITION_STEP_YD, "heading": s.heading, "speed": fleet.speed_kts,
        "ordered_heading": s.ordered_heading, "ordered_speed": s.ordered_speed,
        "max_speed": fleet.max_speed, "length": fleet.length, "tactical_diameter": fleet.tactical_diameter,
        "goal_x": np.where(has_goal, fleet.goal_x, 0.0), "goal_y": np.where(has_goal, fleet.goal_y, 0.0),
        "has_goal": has_goal, "goal_bearing": np.where(has_goal, goal_bearing, 0.0),
        "goal_range": np.where(has_goal, quantise(goal_range, FLOOR["yd"]), FAR),
    }


def contact_inputs(con: ContactTable, heading: np.ndarray, speed: np.ndarray) -> dict:
    return {
        "own": con.own, "other": con.other, "range": _dist(con.range_yd), "true_bearing": con.true_bearing,
        "rel_bearing": con.rel_bearing, "target_angle": con.target_angle, "cpa": _dist(con.cpa_yd),
        "tcpa": _finite(quantise(con.tcpa_s, FLOOR["s"])), "intercept_range": _dist(con.intercept_range_yd),
        "other_heading": heading[con.other], "other_speed": speed[con.other],
    }


def shore_inputs(sh: ShoreTable) -> dict:
    out = {"ahead_range": _dist(sh.ahead_range_yd), "fwd_range": _dist(sh.point_range_yd),
           "fwd_rel_bearing": np.nan_to_num(sh.point_rel_bearing), "nearest_range": _dist(sh.nearest_yd)}
    for side, sign in (("stbd", 1), ("port", -1)):
        for ang in (30, 60, 90):
            out[f"clear_{side}_{ang}"] = _dist(sh.ray(sign * ang))
    return out


def zone_inputs(z: ZoneTable) -> dict:
    rel = z.center_rel_bearing
    return {
        "name": [n if n else "none" for n in z.zone],
        "center_rel_bearing": np.nan_to_num(np.where(rel >= 180.0, rel - 360.0, rel)),
        "beacon_d_true_bearing": z.beacon_true_bearing.get("D", np.zeros(len(rel))),
        "beacon_f_true_bearing": z.beacon_true_bearing.get("F", np.zeros(len(rel))),
    }


def with_remote(ships: dict, pic: dict, n_local: int) -> dict:
    """Append remote ships (no OOD of ours, no goal) so contact indices resolve to their ids."""
    n = len(pic["ids"]) - n_local
    out = {}
    for k, v in ships.items():
        if k == "id":
            out[k] = list(pic["ids"])
        elif k == "cls":
            out[k] = list(v) + ["OTHER"] * n
        elif k in ("x", "y", "heading", "speed", "length"):
            out[k] = pic[k]
        elif k in ("ood", "has_goal"):
            out[k] = np.concatenate([v, np.zeros(n, dtype=bool)])
        elif k == "goal_range":
            out[k] = np.concatenate([v, np.full(n, FAR)])
        elif k == "ordered_heading":
            out[k] = np.concatenate([v, pic["heading"][n_local:]])
        elif k == "ordered_speed":
            out[k] = np.concatenate([v, pic["speed"][n_local:]])
        else:
            out[k] = np.concatenate([v, np.full(n, float(np.mean(v)) if len(v) else 0.0)])
    return out


def ood_inputs(fleet: Fleet, con: ContactTable, shore: ShoreTable | None, zones: ZoneTable | None,
               pic: dict | None = None):
    """(ships, contacts, shore, zones) dicts of arrays for OODEngine.decide; `pic` adds remote ships."""
    ships = ship_inputs(fleet)
    heading, speed = fleet.state.heading, fleet.speed_kts
    if pic is not None:
        ships = with_remote(ships, pic, len(fleet))
        heading, speed = pic["heading"], pic["speed"]
    shore_d = shore_inputs(shore) if shore is not None else None
    zones_d = zone_inputs(zones) if zones is not None else None
    if pic is not None:  # per-ship tables get (ignored) rows for the remote ships
        n = len(pic["ids"]) - len(fleet)
        pad = lambda d, fill: {k: (list(v) + ["none"] * n) if k == "name" else  # noqa: E731
                               np.concatenate([v, np.full(n, fill)]) for k, v in d.items()}
        shore_d = pad(shore_d, FAR) if shore_d is not None else None
        zones_d = pad(zones_d, 0.0) if zones_d is not None else None
    return ships, contact_inputs(con, heading, speed), shore_d, zones_d
