"""JSON-ready messages for the browser: the static world (chart, box) and state frames (entities, CPA, trails).

Everything is plain lists/dicts of Python floats rounded for the wire (yards to 0.1, degrees to 0.1,
knots to 0.01).  Builders read a Simulation, a run folder's tracks or a DIS snapshot; none of them
changes what it reads.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ..shipclass import SHIP_CLASSES, load_class, registry
from ..units import KNOT_IN_YDS

HOSTILE_CLASSES = ("AIR",)
THREAT_CPA_YD = 1500.0  # a contact whose CPA is closer than this ...
THREAT_TCPA_S = 900.0  # ... within the next 15 minutes gets a CPA line
TRAIL_DT_S = 5.0  # sim seconds between trail points
TRAIL_POINTS = 120  # 10 minutes of trail at TRAIL_DT_S
EDGE_FRACTION = 0.2  # box world: width of the edge boxes as a fraction of the area's side (drawing only)


def _r(v, nd=1):
    """Round a number for the wire; NaN/inf become None."""
    v = float(v)
    return round(v, nd) if math.isfinite(v) else None


def _ring(a) -> list:
    return [[_r(x), _r(y)] for x, y in np.asarray(a, float)[:, :2]]


def chart_dict(chart) -> dict | None:
    """Shore, islands, zones (with centre and water kind) and beacons in local yards."""
    if chart is None:
        return None
    return {
        "name": chart.name,
        "bounds": [_r(v) for v in chart.bounds],
        "shore": _ring(chart.shore),
        "islands": [_ring(i) for i in chart.islands],
        "zones": [{"name": n, "poly": _ring(p), "center": [_r(c) for c in chart.zone_centers[n]],
                   "water": chart.zone_water.get(n, "open")} for n, p in chart.zones.items()],
        "beacons": [{"name": n, "x": _r(x), "y": _r(y)} for n, (x, y) in chart.beacons.items()],
    }


def box_dict(area, margin: float | None = None) -> dict | None:
    """The operating box and its eight edge boxes, `margin` yd deep (the OOD's box_margin, capped at a third
    of the smaller side as sensing.box does; default EDGE_FRACTION of it)."""
    if area is None:
        return None
    x0, y0, x1, y1 = (float(v) for v in area)
    side = min(x1 - x0, y1 - y0)
    m = min(float(margin), side / 3.0) if margin is not None else EDGE_FRACTION * side
    xs, ys = (x0, x0 + m, x1 - m, x1), (y0, y0 + m, y1 - m, y1)
    names = {(0, 2): "NW", (1, 2): "N", (2, 2): "NE", (0, 1): "W", (2, 1): "E", (0, 0): "SW", (1, 0): "S", (2, 0): "SE"}
    edges = [{"name": n, "rect": [_r(xs[i]), _r(ys[j]), _r(xs[i + 1]), _r(ys[j + 1])]} for (i, j), n in names.items()]
    return {"area": [_r(x0), _r(y0), _r(x1), _r(y1)], "margin": _r(m), "edges": edges}


def box_margin(sim=None) -> float:
    """Depth of the edge boxes (yd): the simulation's OOD parameter, else the rules' default."""
    params = getattr(getattr(sim, "engine", None), "params", None) or {}
    if "box_margin" in params:
        return float(params["box_margin"])
    from ..ood.params import DEFAULT_PARAMS

    return float(DEFAULT_PARAMS.get("box_margin", 1500.0))


def world_message(mode: str, name: str, world: str | None = None, chart=None, area=None, margin=None,
                  **extra) -> dict:
    """The first message a browser gets: what is drawn under the entities and what the controls may do."""
    box = box_dict(area, margin if margin is not None or area is None else box_margin())
    if chart is not None:
        bounds = list(chart.bounds)
    elif area is not None:
        bounds = [float(v) for v in area]
    else:
        bounds = None
    return {"type": "world", "mode": mode, "name": name, "world": world, "chart": chart_dict(chart),
            "box": box, "bounds": [_r(v) for v in bounds] if bounds else None, "classes": classes_dict(),
            **extra}


def classes_dict() -> dict:
    """How the page draws each class (its file's [display] section); ships add hull length and beam (yd)."""
    out = {}
    for name, c in registry().items():
        row = {"kind": c.kind, "colour": c.viewer_colour, "silhouette": c.silhouette, "symbol_px": c.symbol_px,
               "hull_3d": list(c.hull_3d_yd) if c.hull_3d_yd else None}
        if c.kind == "surface":
            ship = load_class(name)
            row.update(length=_r(ship.length_yd), beam=_r(ship.beam_yd))
        out[name] = row
    return out


def entity_row(ident, cls, x, y, z, heading, speed, status="", side=None, **extra) -> dict:
    """One entity on the wire (yards, degrees true, knots)."""
    if side is None:
        side = "hostile" if cls in HOSTILE_CLASSES else "friendly"
    return {"id": str(ident), "cls": str(cls), "x": _r(x), "y": _r(y), "z": _r(z), "heading": _r(heading),
            "speed": _r(speed, 2), "status": status, "side": side, **extra}


class Trails:
    """Per-entity track trails sampled every TRAIL_DT_S of sim time (cleared when time goes back)."""

    def __init__(self, dt: float = TRAIL_DT_S, points: int = TRAIL_POINTS):
        self.dt, self.points = dt, points
        self._tr: dict[str, deque] = {}
        self._next = -math.inf
        self._last_t = -math.inf

    def update(self, t: float, rows: list[dict]) -> None:
        if t < self._last_t:
            self.reset()
        self._last_t = t
        if t < self._next:
            return
        self._next = t + self.dt
        live = set()
        for r in rows:
            live.add(r["id"])
            self._tr.setdefault(r["id"], deque(maxlen=self.points)).append([r["x"], r["y"], r["z"]])
        for gone in set(self._tr) - live:
            del self._tr[gone]

    def reset(self, history: dict | None = None) -> None:
        """Forget everything, or start from `history` = {id: [[x, y, z], ...]}."""
        self._tr = {k: deque(v[-self.points:], maxlen=self.points) for k, v in (history or {}).items()}
        self._next = -math.inf
        self._last_t = -math.inf

    def as_dict(self) -> dict:
        return {k: list(v) for k, v in self._tr.items()}


class EventStatus:
    """Status words an entity earns from events ("on deck" after land until takeoff, "aground" ...)."""

    WORDS = {"land": "on deck", "hover": "hovering", "takeoff": "airborne", "launch": "airborne",
             "grounding": "aground", "impact": "destroyed", "miss": "missed"}

    def __init__(self):
        self.status: dict[str, str] = {}

    def on_event(self, record: dict) -> None:
        kind, ent = record.get("kind"), record.get("entity")
        if kind in self.WORDS and ent:
            self.status[ent] = self.WORDS[kind]
        if kind == "impact" and record.get("target"):
            self.status[str(record["target"])] = "destroyed"

    def get(self, ident: str, default: str) -> str:
        return self.status.get(ident, default)


def surface_status(speed_kts: float) -> str:
    return "stopped" if abs(speed_kts) < 0.3 else "underway"


HELO_MODE_WORDS = {"ride": "on deck", "hover": "hovering", "fly": "airborne"}
SAM_PHASE_WORDS = {0: "boost", 1: "guided"}  # dynamics.missile BOOST, GUIDED


def _word_list(values, n, words, default):
    """Status words for n entities from a per-entity code array (None when the array is missing)."""
    if values is None or len(values) != n:
        return [default] * n
    return [words.get(v.item() if hasattr(v, "item") else v, default) for v in values]


def air_rows(sim, status: EventStatus) -> list[dict]:
    """Air entities (HELO, AIR, SAM) from `sim.air.pose()`, with status words from the helo mode
    (ride = "on deck", hover, fly) and the missile phase (boost, guided)."""
    air = getattr(sim, "air", None)
    if air is None or not callable(getattr(air, "pose", None)) or not len(air):
        return []
    p = air.pose()
    ids, classes = list(p["ids"]), list(p["classes"])
    helo_ids = list(getattr(air, "helo_ids", []))
    helo_words = _word_list(getattr(air, "h_mode", None), len(helo_ids), HELO_MODE_WORDS, "airborne")
    sam_ids = list(getattr(air, "sam_ids", []))
    m = getattr(air, "sam", None)
    sam_words = _word_list(getattr(m, "phase", None), len(sam_ids), SAM_PHASE_WORDS, "in flight")
    words = {**dict(zip(helo_ids, helo_words)), **dict(zip(sam_ids, sam_words))}
    homes = dict(zip(getattr(air, "air_ids", []), getattr(air, "air_home", [])))
    rows = []
    for i, ident in enumerate(ids):
        cls = classes[i]
        if cls == "AIR":
            word = f"inbound on {homes[ident]}" if homes.get(ident) else "hostile"
        else:
            word = words.get(ident) or status.get(ident, "airborne")
        rows.append(entity_row(ident, cls, p["x"][i], p["y"][i], p["z"][i], p["heading"][i], p["speed"][i], word,
                               pitch=_r(p["pitch"][i]) if "pitch" in p else None))
    return rows


def sim_entities(sim, status: EventStatus) -> list[dict]:
    """Every entity of a running simulation: its surface fleet, its air entities, remote (DIS) ones."""
    f, s = sim.fleet, sim.fleet.state
    spd = f.speed_kts
    z = getattr(s, "z", None)
    rows = [entity_row(f.ids[i], f.classes[i], s.x[i], s.y[i], z[i] if z is not None else 0.0, s.heading[i],
                       spd[i], status.get(f.ids[i], surface_status(spd[i])),
                       ordered_heading=_r(s.ordered_heading[i]), ordered_speed=_r(s.ordered_speed[i], 2))
            for i in range(len(f))]
    rows += air_rows(sim, status)
    r = sim.remote
    if r is not None and len(r):
        rows += remote_rows(r)
    return rows


def remote_rows(r) -> list[dict]:
    """Entities heard on DIS (a RemoteTracks snapshot); force 2 (opposing) is hostile."""
    rows = []
    for i, ident in enumerate(r.ids):
        side = "hostile" if int(r.force[i]) == 2 or r.classes[i] in HOSTILE_CLASSES else "friendly"
        speed = float(r.speed[i])
        word = "remote" if r.classes[i] in SHIP_CLASSES else ("airborne" if r.z[i] > 5.0 else "remote")
        rows.append(entity_row(ident, r.classes[i], r.x[i], r.y[i], r.z[i], r.heading[i], speed, word, side,
                               remote=True))
    return rows


def cpa_rows(sim) -> list[dict]:
    """CPA lines to threatening contacts from the simulation's last contact table (own, other, cpa, tcpa)."""
    con = getattr(sim, "last_contacts", None)
    if con is None or not len(con):
        return []
    pic, _ = sim.surface_picture()
    return cpa_lines(con, pic["ids"], pic["x"], pic["y"], pic["heading"], pic["speed"])


def cpa_lines(con, ids, x, y, heading, speed_kts) -> list[dict]:
    """One line per threatening pair: CPA closer than THREAT_CPA_YD within THREAT_TCPA_S, with both CPA points."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    hdg = np.radians(np.asarray(heading, float))
    v = np.asarray(speed_kts, float) * KNOT_IN_YDS
    vx, vy = v * np.sin(hdg), v * np.cos(hdg)
    keep = (con.cpa_yd < THREAT_CPA_YD) & (con.tcpa_s > 0) & (con.tcpa_s < THREAT_TCPA_S) & (con.own < con.other)
    out = []
    for k in np.flatnonzero(keep):
        a, b, tc = int(con.own[k]), int(con.other[k]), float(con.tcpa_s[k])
        if a >= len(ids) or b >= len(ids):
            continue
        out.append({"own": ids[a], "other": ids[b], "cpa_yd": _r(con.cpa_yd[k]), "tcpa_s": _r(tc),
                    "range_yd": _r(con.range_yd[k]),
                    "own_cpa": [_r(x[a] + vx[a] * tc), _r(y[a] + vy[a] * tc)],
                    "other_cpa": [_r(x[b] + vx[b] * tc), _r(y[b] + vy[b] * tc)]})
    return out


def cpa_from_rows(rows: list[dict]) -> list[dict]:
    """CPA lines between the surface ships of a frame (replay and DIS have no contact table)."""
    ships = [r for r in rows if r["cls"] in SHIP_CLASSES and r["x"] is not None]
    if len(ships) < 2:
        return []
    from ..sensing.contacts import contacts

    cols = ([r["x"] for r in ships], [r["y"] for r in ships], [r["heading"] or 0.0 for r in ships],
            [r["speed"] or 0.0 for r in ships])
    return cpa_lines(contacts(*cols), [r["id"] for r in ships], *cols)
