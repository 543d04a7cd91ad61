"""Sensing results -> the arrays the OOD engine turns into CLIPS facts (names as in templates.clp)."""

from __future__ import annotations

import numpy as np

from ..sensing.contacts import ContactTable
from ..sensing.shore import ShoreTable
from ..sensing.zones import ZoneTable
from .fleet import Fleet

FAR = 1.0e9  # "no such hazard" in a CLIPS FLOAT slot


def _finite(a):
    return np.where(np.isfinite(a), a, FAR)


def ship_inputs(fleet: Fleet) -> dict:
    s = fleet.state
    goal_bearing, goal_range = fleet.goal_geometry()
    has_goal = np.isfinite(fleet.goal_x)
    return {
        "id": fleet.ids, "cls": fleet.classes, "ood": fleet.ood,
        "x": s.x, "y": s.y, "heading": s.heading, "speed": fleet.speed_kts,
        "ordered_heading": s.ordered_heading, "ordered_speed": s.ordered_speed,
        "max_speed": fleet.max_speed, "length": fleet.length, "tactical_diameter": fleet.tactical_diameter,
        "goal_x": np.where(has_goal, fleet.goal_x, 0.0), "goal_y": np.where(has_goal, fleet.goal_y, 0.0),
        "has_goal": has_goal, "goal_bearing": np.where(has_goal, goal_bearing, 0.0),
        "goal_range": np.where(has_goal, goal_range, FAR),
    }


def contact_inputs(con: ContactTable, fleet: Fleet) -> dict:
    speed = fleet.speed_kts
    return {
        "own": con.own, "other": con.other, "range": con.range_yd, "true_bearing": con.true_bearing,
        "rel_bearing": con.rel_bearing, "target_angle": con.target_angle, "cpa": con.cpa_yd,
        "tcpa": _finite(con.tcpa_s), "intercept_range": _finite(con.intercept_range_yd),
        "other_heading": fleet.state.heading[con.other], "other_speed": speed[con.other],
    }


def shore_inputs(sh: ShoreTable) -> dict:
    out = {"ahead_range": _finite(sh.ahead_range_yd), "fwd_range": _finite(sh.point_range_yd),
           "fwd_rel_bearing": np.nan_to_num(sh.point_rel_bearing), "nearest_range": _finite(sh.nearest_yd)}
    for side, sign in (("stbd", 1), ("port", -1)):
        for ang in (30, 60, 90):
            out[f"clear_{side}_{ang}"] = _finite(sh.ray(sign * ang))
    return out


def zone_inputs(z: ZoneTable) -> dict:
    rel = z.center_rel_bearing
    return {
        "name": [n if n else "none" for n in z.zone],
        "center_rel_bearing": np.nan_to_num(np.where(rel >= 180.0, rel - 360.0, rel)),
        "beacon_d_true_bearing": z.beacon_true_bearing.get("D", np.zeros(len(rel))),
        "beacon_f_true_bearing": z.beacon_true_bearing.get("F", np.zeros(len(rel))),
    }


def ood_inputs(fleet: Fleet, con: ContactTable, shore: ShoreTable | None, zones: ZoneTable | None):
    """(ships, contacts, shore, zones) dicts of arrays for OODEngine.decide."""
    return (ship_inputs(fleet), contact_inputs(con, fleet),
            shore_inputs(shore) if shore is not None else None,
            zone_inputs(zones) if zones is not None else None)
