"""Run tracks as aligned arrays, pair geometry (range, CPA/TCPA, bearings) and episodes in time.

Everything here works on the 1 Hz rows of `tracks.csv`: yards, degrees true, knots, seconds.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..units import bearing_to, heading_vector, kts_to_yds, norm180, relative_bearing
from ..world.scenario import SURFACE_CLASSES


@dataclass
class Tracks:
    """Ship tracks on one common time base: `x[id]` etc. are arrays aligned with `t`."""

    t: np.ndarray
    classes: dict
    x: dict
    y: dict
    heading: dict
    speed: dict

    @property
    def ids(self) -> list[str]:
        return list(self.x)

    def surface_ids(self) -> list[str]:
        return [i for i in self.x if self.classes[i] in SURFACE_CLASSES]

    def index_at(self, t: float) -> int:
        """Index of the first sample at or after `t` (clamped to the track)."""
        return int(min(np.searchsorted(self.t, t - 1e-6), len(self.t) - 1))


def tracks_from_rows(rows) -> Tracks:
    """Tracks from (t, id, class, x, y, heading, speed) tuples; ships missing at a time are interpolated."""
    per: dict = {}
    classes = {}
    for t, ident, cls, x, y, h, s in rows:
        per.setdefault(ident, []).append((t, x, y, h, s))
        classes[ident] = cls
    times = np.unique(np.array([r[0] for v in per.values() for r in v], dtype=float))
    out = {k: {} for k in ("x", "y", "heading", "speed")}
    for ident, vals in per.items():
        a = np.array(sorted(vals), dtype=float)
        if len(a) == len(times) and np.allclose(a[:, 0], times):
            cols = a[:, 1:].T
        else:  # headings interpolate through their unwrapped angle
            unwrapped = np.degrees(np.unwrap(np.radians(a[:, 3])))
            cols = [np.interp(times, a[:, 0], a[:, 1]), np.interp(times, a[:, 0], a[:, 2]),
                    np.mod(np.interp(times, a[:, 0], unwrapped), 360.0), np.interp(times, a[:, 0], a[:, 4])]
        for k, c in zip(("x", "y", "heading", "speed"), cols):
            out[k][ident] = np.asarray(c, dtype=float)
    return Tracks(t=times, classes=classes, **out)


def read_tracks(run_dir: Path) -> Tracks:
    """tracks.csv of a run folder as aligned arrays (a half-written last row is skipped)."""
    rows = []
    with open(Path(run_dir) / "tracks.csv", newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            try:
                rows.append((float(row["t"]), row["id"], row["class"], float(row["x"]), float(row["y"]),
                             float(row["heading"]), float(row["speed"])))
            except (TypeError, ValueError, KeyError):
                continue
    return tracks_from_rows(rows)


@dataclass
class PairGeometry:
    """Time series of one pair (a, b): what `a` sees of `b` and `b` of `a`."""

    a: str
    b: str
    t: np.ndarray
    range_yd: np.ndarray
    cpa_yd: np.ndarray
    tcpa_s: np.ndarray  # +inf without relative motion
    rel_bearing_ab: np.ndarray  # b seen from a, deg relative to a's heading
    rel_bearing_ba: np.ndarray  # a seen from b (= target angle of a's contact b)


def pair_geometry(tr: Tracks, a: str, b: str) -> PairGeometry:
    """Range, CPA/TCPA on present courses and speeds, and both relative bearings at every sample."""
    dx, dy = tr.x[b] - tr.x[a], tr.y[b] - tr.y[a]
    ea, na = heading_vector(tr.heading[a])
    eb, nb = heading_vector(tr.heading[b])
    va, vb = kts_to_yds(tr.speed[a]), kts_to_yds(tr.speed[b])
    vx, vy = eb * vb - ea * va, nb * vb - na * va
    v2 = vx * vx + vy * vy
    moving = v2 > 1e-9
    tcpa = np.where(moving, -(dx * vx + dy * vy) / np.where(moving, v2, 1.0), np.inf)
    tc = np.where(moving, tcpa, 0.0)
    cpa = np.hypot(dx + vx * tc, dy + vy * tc)
    brg = bearing_to(dx, dy)
    return PairGeometry(a, b, tr.t, np.hypot(dx, dy), cpa, tcpa,
                        relative_bearing(brg, tr.heading[a]), relative_bearing(brg + 180.0, tr.heading[b]))


def distances_from(tr: Tracks, own: str, others) -> dict:
    """Centre-to-centre range (yd) from `own` to each of `others` at every sample."""
    return {o: np.hypot(tr.x[o] - tr.x[own], tr.y[o] - tr.y[own]) for o in others}


def episodes(mask, max_gap: int = 0) -> list[tuple[int, int]]:
    """Contiguous runs of True as (first, last) sample indices; runs separated by <= max_gap False merge."""
    idx = np.flatnonzero(np.asarray(mask, dtype=bool))
    if len(idx) == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > max_gap + 1)
    starts = np.concatenate([[idx[0]], idx[breaks + 1]])
    ends = np.concatenate([idx[breaks], [idx[-1]]])
    return list(zip(starts.tolist(), ends.tolist()))


def near_misses(tr: Tracks, limit_yd: float = 500.0) -> list[dict]:
    """Episodes with two surface ships' centres closer than `limit_yd`: one per contiguous run per pair."""
    out = []
    ids = tr.surface_ids()
    for i, a in enumerate(ids):
        for b in ids[i + 1:]:
            rng = np.hypot(tr.x[b] - tr.x[a], tr.y[b] - tr.y[a])
            for s, e in episodes(rng < limit_yd):
                k = s + int(np.argmin(rng[s:e + 1]))
                out.append({"a": a, "b": b, "t_start": float(tr.t[s]), "t_end": float(tr.t[e]),
                            "t_min": float(tr.t[k]), "min_range_yd": round(float(rng[k]), 1)})
    return out


def stop_episodes(tr: Tracks, ids, limit_kt: float = 1.0) -> list[dict]:
    """Every stretch in which a ship of `ids` makes less than `limit_kt`: id, start, end, seconds."""
    return [{"id": i, "t_start": float(tr.t[s]), "t_end": float(tr.t[e]), "seconds": round(float(tr.t[e] - tr.t[s]), 1)}
            for i in ids if i in tr.speed for s, e in episodes(np.abs(tr.speed[i]) < limit_kt)]


def long_stops(tr: Tracks, ids, limit_kt: float = 1.0, min_s: float = 600.0) -> list[dict]:
    """Stops of at least `min_s` seconds (a ship left dead in the water: the avoidance's deadlock,
    never a safe outcome in a run with goals)."""
    return [st for st in stop_episodes(tr, ids, limit_kt) if st["seconds"] >= min_s]


def longest_stop_s(tr: Tracks, ids, limit_kt: float = 1.0) -> float:
    """The longest stretch (s) any ship of `ids` makes less than `limit_kt` (0 if none ever does)."""
    return max((st["seconds"] for st in stop_episodes(tr, ids, limit_kt)), default=0.0)


def near_ahead(rel, sector: float):
    """Relative bearing within `sector` degrees of the bow."""
    return np.abs(norm180(rel)) <= sector


def in_stern_sector(rel, stern: float):
    """Relative bearing in the stern sector [stern, 360 - stern]."""
    rel = np.mod(rel, 360.0)
    return (rel >= stern) & (rel <= 360.0 - stern)


def classify(rel_ab: float, rel_ba: float, meet_sector: float = 10.0, stern: float = 112.5) -> str:
    """The situation of `a` towards `b` from the two relative bearings (the rules' sectors).

    head-on | crossing-starboard (b on a's starboard: a gives way) | crossing-port (a stands on) |
    overtaking (a is in b's stern sector) | overtaken (b in a's stern sector) | none (both abaft).
    """
    if near_ahead(rel_ab, meet_sector) and near_ahead(rel_ba, meet_sector):
        return "head-on"
    a_astern_of_b = bool(in_stern_sector(rel_ba, stern))
    b_astern_of_a = bool(in_stern_sector(rel_ab, stern))
    if a_astern_of_b and not b_astern_of_a:
        return "overtaking"
    if b_astern_of_a and not a_astern_of_b:
        return "overtaken"
    if a_astern_of_b and b_astern_of_a:
        return "none"
    return "crossing-starboard" if np.mod(rel_ab, 360.0) < 180.0 else "crossing-port"


def view(own: dict, other: dict, meet_sector: float = 10.0, stern: float = 112.5) -> dict:
    """What `own` sees of `other` (dicts with x, y, heading): relative bearing, target angle, situation."""
    brg = float(bearing_to(other["x"] - own["x"], other["y"] - own["y"]))
    rb = float(relative_bearing(brg, own["heading"]))
    ta = float(relative_bearing(brg + 180.0, other["heading"]))
    return {"rel_bearing": round(rb, 2), "target_angle": round(ta, 2),
            "situation": classify(rb, ta, meet_sector, stern)}
