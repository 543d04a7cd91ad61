"""Planned encounters in the plane: ships placed so that, holding course and speed, each is at a
chosen point at a chosen time; rotations about the origin in the true-bearing sense."""

from __future__ import annotations

import numpy as np

from ...units import heading_vector, kts_to_yds
from ..tracks import view  # noqa: F401 - the families' situation of a planned pair


def advance(x, y, heading, dist_yd):
    """The point `dist_yd` from (x, y) along `heading` (degrees true); scalars or arrays."""
    e, n = heading_vector(heading)
    return x + e * dist_yd, y + n * dist_yd


def position_at(x, y, heading, speed_kt, t_s):
    """Where a ship at (x, y) yd holding `heading` and `speed_kt` is after `t_s` seconds."""
    return advance(x, y, heading, kts_to_yds(speed_kt) * t_s)


def cpa_tcpa(a: dict, b: dict) -> tuple[float, float]:
    """Closest point of approach (yd) and its time (s) of two ships holding course and speed."""
    (ea, na), (eb, nb) = heading_vector(a["heading"]), heading_vector(b["heading"])
    vx = kts_to_yds(b["speed"]) * eb - kts_to_yds(a["speed"]) * ea
    vy = kts_to_yds(b["speed"]) * nb - kts_to_yds(a["speed"]) * na
    dx, dy = b["x"] - a["x"], b["y"] - a["y"]
    v2 = vx * vx + vy * vy
    t = -(dx * vx + dy * vy) / v2 if v2 > 1e-12 else 0.0
    return float(np.hypot(dx + vx * t, dy + vy * t)), float(t)


def start_for(meet_x, meet_y, heading, speed_kt, t_s):
    """Start point of a ship that, holding `heading` and `speed_kt`, reaches (meet_x, meet_y) at `t_s` s."""
    return position_at(meet_x, meet_y, heading, speed_kt, -t_s)


def rotate(x, y, deg):
    """Rotate (x, y) about the origin by `deg` clockwise, as a heading turns: bearing b becomes b + deg."""
    a = np.radians(deg)
    return float(x * np.cos(a) + y * np.sin(a)), float(-x * np.sin(a) + y * np.cos(a))


def straight_tracks(ships: list[dict], t: np.ndarray):
    """x, y arrays (ships x times) of ships holding course and speed (dicts with x, y, heading, speed)."""
    e, n = heading_vector(np.array([s["heading"] for s in ships], dtype=float))
    v = kts_to_yds(np.array([s["speed"] for s in ships], dtype=float))
    x0 = np.array([s["x"] for s in ships], dtype=float)
    y0 = np.array([s["y"] for s in ships], dtype=float)
    return x0[:, None] + (e * v)[:, None] * t, y0[:, None] + (n * v)[:, None] * t


def closest_pair_yd(ships: list[dict], seconds: float, step_s: float = 5.0) -> float:
    """Smallest distance between two of `ships` holding course and speed over [0, seconds]."""
    if len(ships) < 2:
        return float("inf")
    xs, ys = straight_tracks(ships, np.arange(0.0, seconds + step_s, step_s))
    best = float("inf")
    for i in range(len(ships)):
        for j in range(i + 1, len(ships)):
            best = min(best, float(np.hypot(xs[i] - xs[j], ys[i] - ys[j]).min()))
    return best


def place_target(own: dict, rel_course: float, speed_kt: float, t_cpa: float) -> tuple[dict, tuple]:
    """A target on a collision course with `own` (x, y, heading, speed): heading own + `rel_course`,
    at `speed_kt`, it is where own ship is `t_cpa` s from now, at the same moment (CPA 0 if unaltered).
    Returns (x, y, heading, speed) and that meeting point."""
    meet = position_at(own["x"], own["y"], own["heading"], own["speed"], t_cpa)
    heading = float(np.mod(own["heading"] + rel_course, 360.0))
    x, y = start_for(*meet, heading, speed_kt, t_cpa)
    return {"x": x, "y": y, "heading": heading, "speed": speed_kt}, meet
