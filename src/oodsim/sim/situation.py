"""Sensing results -> the fact frames the OOD engine writes into CLIPS (layouts in ood/facts.py).

Numbers reach CLIPS quantised: positions to 25 yd, distances and times to 2 % of their size.  A rule
compares a range or a time with a threshold; a 2 % step keeps that comparison within 2 % while a
distant, slowly changing contact no longer rewrites its fact every cycle.  The rows are filled by
compiled kernels, so a cycle costs a few microseconds whatever the fleet size.
"""

from __future__ import annotations

import math

import numpy as np
from ..kernels import jit

from .. import units
from ..ood.facts import (BIG, CONTACT, SHIP, SHORE, SHORE_RAY_REL_BEARINGS, ZONE, Frame, clean, pair_frame,
                         per_ship_frame)
from ..sensing.contacts import ContactTable
from ..sensing.shore import ShoreTable
from ..sensing.zones import ZoneTable
from .fleet import Fleet

FAR = BIG  # "no such hazard" in a CLIPS FLOAT slot
REL_STEP = 0.02  # distances and times reach CLIPS quantised to 2 % of their size ...
FLOOR_YD, FLOOR_S = 250.0, 60.0  # ... and to 2 % of these floors below them (5 yd, 1.2 s)
POSITION_STEP_YD = 25.0  # x, y reach CLIPS to the nearest 25 yd (the built-in rules use ranges, not x/y)
_LOG_STEP = math.log1p(REL_STEP)
# exp(k * _LOG_STEP) for the steps k a quantised number can take below ~1e17 (the same bits as the
# exp it replaces: an exp a number was a tenth of the contact rows' cost)
_STEPS = np.array([math.exp(float(k) * _LOG_STEP) for k in range(2048)])  # (libm's exp, as in the kernel)
_KNOT = units.KNOT_IN_YDS


@jit
def quantise(v, floor):
    """Relative quantisation of one number: |v| >= floor to steps of 2 % of |v|, below it to 2 % of
    the floor; NaN and +-inf become FAR ("none")."""
    if not np.isfinite(v):
        return FAR
    a = abs(v)
    if a >= floor:
        k = np.rint(math.log(a) / _LOG_STEP)
        q = _STEPS[int(k)] if k < _STEPS.shape[0] else math.exp(k * _LOG_STEP)
        return q if v > 0.0 else -q
    step = floor * REL_STEP
    return np.rint(v / step) * step


@jit
def _angle(v):
    """Degrees in [0, 360) (v % 360); NaN stays NaN (written as BIG).  Most angles are in range
    already (bearings from the sensing kernels), and a float modulo costs ~35 ns: pass them through."""
    if 0.0 < v < 360.0:
        return v
    return v % 360.0


@jit
def _ship_rows(x, y, heading, u, ordered_heading, ordered_speed, max_speed, length, td, goal_x, goal_y, r, out):
    for i in range(x.shape[0]):
        out[i, 0] = np.rint(x[i] / POSITION_STEP_YD) * POSITION_STEP_YD
        out[i, 1] = np.rint(y[i] / POSITION_STEP_YD) * POSITION_STEP_YD
        out[i, 2] = _angle(heading[i])
        out[i, 3] = u[i] / _KNOT
        out[i, 4] = _angle(ordered_heading[i])
        out[i, 5] = ordered_speed[i]
        out[i, 6] = max_speed[i]
        out[i, 7] = length[i]
        out[i, 8] = td[i]
        if np.isfinite(goal_x[i]):
            dx, dy = goal_x[i] - x[i], goal_y[i] - y[i]
            out[i, 9], out[i, 10] = goal_x[i], goal_y[i]
            out[i, 11] = _angle(math.degrees(math.atan2(dx, dy)))
            out[i, 12] = quantise(math.hypot(dx, dy), FLOOR_YD)
        else:
            out[i, 9] = out[i, 10] = out[i, 11] = 0.0
            out[i, 12] = FAR
        out[i, 13] = np.rint(r[i] * 100.0) / 100.0  # deg/s, + = swinging to starboard
    return out


@jit
def _contact_rows(rng, tb, rb, ta, cpa, tcpa, intercept, other, heading, speed, out):
    for j in range(rng.shape[0]):
        out[j, 0] = quantise(rng[j], FLOOR_YD)
        out[j, 1] = _angle(tb[j])
        out[j, 2] = _angle(rb[j])
        out[j, 3] = _angle(ta[j])
        out[j, 4] = quantise(cpa[j], FLOOR_YD)
        out[j, 5] = quantise(tcpa[j], FLOOR_S)
        out[j, 6] = quantise(intercept[j], FLOOR_YD)
        out[j, 7] = _angle(heading[other[j]])
        out[j, 8] = speed[other[j]]
    return out


@jit
def _shore_rows(ahead, point_range, point_rel, rays, ray_cols, nearest, out):
    for i in range(ahead.shape[0]):
        out[i, 0] = quantise(ahead[i], FLOOR_YD)
        out[i, 1] = quantise(point_range[i], FLOOR_YD)
        out[i, 2] = _angle(point_rel[i]) if np.isfinite(point_rel[i]) else 0.0
        for k in range(ray_cols.shape[0]):
            out[i, 3 + k] = quantise(rays[i, ray_cols[k]], FLOOR_YD)
        out[i, 3 + ray_cols.shape[0]] = quantise(nearest[i], FLOOR_YD)
    return out


@jit
def _zone_rows(center_rel, beacon_d, beacon_f, out):
    for i in range(center_rel.shape[0]):
        rel = center_rel[i]
        out[i, 0] = (rel + 180.0) % 360.0 - 180.0 if np.isfinite(rel) else 0.0
        out[i, 1] = _angle(beacon_d[i])
        out[i, 2] = _angle(beacon_f[i])
    return out


def ray_columns(ray_rel_deg) -> np.ndarray:
    """Columns of a ShoreTable's side rays in SHORE_RAY_SLOTS order (cached per ray set)."""
    key = tuple(np.asarray(ray_rel_deg, dtype=float).tolist())
    cols = _RAY_COLS.get(key)
    if cols is None:
        cols = _RAY_COLS[key] = np.array([int(np.flatnonzero(np.isclose(key, b % 360.0))[0])
                                          for b in SHORE_RAY_REL_BEARINGS], dtype=np.int64)
    return cols


_RAY_COLS: dict = {}


class OODInputs:
    """Builds each cycle's frames for one fleet; keys, symbols and ray columns are cached between
    cycles and rebuilt only when they change."""

    def __init__(self, fleet: Fleet):
        self.fleet = fleet
        self._ids: tuple = ()
        self._ids_src = None
        self._sym_sig = None
        self._ship_sym: list = []
        self._contact_sig = None
        self._contact_sym: list = []
        self._class_src, self._class_tup = None, np.empty(0, dtype=object)
        self._zone_sig = None
        self._zone_sym: list = []
        self._no_sym: list = []  # [()] per ship, and her row index: for frames of our own ships only
        self._own = np.arange(0)

    def ships(self, pic: dict | None = None) -> Frame:
        f, s = self.fleet, self.fleet.state
        if pic is None:
            num = _ship_rows(s.x, s.y, s.heading, s.u, s.ordered_heading, s.ordered_speed, f.max_speed, f.length,
                             f.tactical_diameter, f.goal_x, f.goal_y, s.r, np.empty((len(f), len(SHIP.num_slots))))
            return self.ship_frame(clean(num))
        n_local = len(f)  # remote ships after ours: no OOD of ours, no goal, guessed dimensions
        n = len(pic["ids"]) - n_local
        pad = lambda v, fill: np.concatenate([v, np.full(n, fill)])  # noqa: E731
        mean = lambda v: float(np.mean(v)) if len(v) else 0.0  # noqa: E731
        num = _ship_rows(pic["x"], pic["y"], pic["heading"], units.kts_to_yds(pic["speed"]),
                         np.concatenate([s.ordered_heading, pic["heading"][n_local:]]),
                         np.concatenate([s.ordered_speed, pic["speed"][n_local:]]),
                         pad(f.max_speed, mean(f.max_speed)), np.asarray(pic["length"], dtype=float),
                         pad(f.tactical_diameter, mean(f.tactical_diameter)), pad(f.goal_x, np.nan),
                         pad(f.goal_y, np.nan), pad(s.r, 0.0), np.empty((len(pic["ids"]), len(SHIP.num_slots))))
        return self._ship_frame(pic["ids"], list(f.classes) + ["OTHER"] * n, pad(f.ood, False).astype(bool),
                                pad(np.isfinite(f.goal_x), False).astype(bool), clean(num))

    def ship_frame(self, num: np.ndarray, has_goal: np.ndarray | None = None) -> Frame:
        """The ship frame of our own fleet from its (clean) rows."""
        f = self.fleet
        return self._ship_frame(f.ids, f.classes, f.ood, np.isfinite(f.goal_x) if has_goal is None else has_goal, num)

    def _ship_frame(self, ids, classes, ood, has_goal, num) -> Frame:
        if ids is not self._ids_src or len(ids) != len(self._ids):
            new = tuple(ids)
            if new != self._ids:  # (a new list with the same ships keeps the keys, symbols and signature)
                self._ids = new
                self._sym_sig = None
            self._ids_src = ids
        sym_sig = has_goal.tobytes()
        if sym_sig != self._sym_sig:
            self._sym_sig = sym_sig
            self._ship_sym = [(str(c), "yes" if g else "no") for c, g in zip(classes, has_goal.tolist())]
        idt = self._ids
        return Frame(idt, lambda: [(i,) for i in idt], num, self._ship_sym, None, ood)

    def contacts(self, con: ContactTable, ships: Frame, heading: np.ndarray, speed_kts: np.ndarray) -> Frame | None:
        if len(con) == 0:
            return None
        own = np.ascontiguousarray(con.own, dtype=np.int64)
        oth = np.ascontiguousarray(con.other, dtype=np.int64)
        num = _contact_rows(con.range_yd, con.true_bearing, con.rel_bearing, con.target_angle, con.cpa_yd,
                            con.tcpa_s, con.intercept_range_yd, oth, np.ascontiguousarray(heading, dtype=float),
                            np.ascontiguousarray(speed_kts, dtype=float), np.empty((len(own), len(CONTACT.num_slots))))
        return self.contact_frame(ships, own, oth, clean(num))

    def contact_frame(self, ships: Frame, own: np.ndarray, oth: np.ndarray, num: np.ndarray) -> Frame | None:
        """The contact frame from its rows (None when there are none)."""
        if num.shape[0] == 0:
            return None
        frame = pair_frame(ships, own, oth, num, [])
        if frame.sig != self._contact_sig:
            self._contact_sig = frame.sig
            if self._class_src is not ships.sym:  # each ship's (class,), the contact's symbol
                tup = {}
                self._class_src = ships.sym
                self._class_tup = np.fromiter((tup.setdefault(c[0], (c[0],)) for c in ships.sym), dtype=object,
                                              count=len(ships.sym))
            self._contact_sym = self._class_tup[oth].tolist()  # (one object-array gather)
        frame.sym = self._contact_sym
        frame.sym_key = self._class_tup  # a contact's symbol is her class: class_tup[other]
        return frame

    def shore(self, sh: ShoreTable | None, ships: Frame) -> Frame | None:
        if sh is None:
            return None
        cols = ray_columns(sh.ray_rel_deg)
        n_local = len(sh.ahead_range_yd)
        num = _shore_rows(sh.ahead_range_yd, sh.point_range_yd, sh.point_rel_bearing, sh.ray_range_yd, cols,
                          sh.nearest_yd, np.empty((n_local, len(SHORE.num_slots))))
        return self.shore_frame(ships, num)

    def shore_frame(self, ships: Frame, num: np.ndarray) -> Frame:
        """The shore frame from its rows (local ships first; remote ones get none)."""
        n_local, n = num.shape[0], len(ships)
        if n_local == n:
            return self._own_rows(ships, num, None)
        return per_ship_frame(ships, _pad(num, n, FAR), [()] * n, _local(ships, n_local))

    def _own_rows(self, ships: Frame, num: np.ndarray, sym: list | None) -> Frame:
        """A one-row-per-ship frame of our own ships only (what per_ship_frame makes, from kept parts);
        sym None: no symbols."""
        n = len(ships)
        if len(self._own) != n:
            self._no_sym, self._own = [()] * n, np.arange(n)
        idt = ships.sig
        return Frame((idt, "rows"), lambda: [(i,) for i in idt], num, self._no_sym if sym is None else sym, self._own)

    def zones(self, z: ZoneTable | None, ships: Frame) -> Frame | None:
        if z is None:
            return None
        n_local = len(z.zone)
        zeros = np.zeros(n_local)
        num = _zone_rows(z.center_rel_bearing, z.beacon_true_bearing.get("D", zeros),
                         z.beacon_true_bearing.get("F", zeros), np.empty((n_local, len(ZONE.num_slots))))
        return self.zone_frame(ships, num, z.zone_index, lambda: z.zone)

    def zone_frame(self, ships: Frame, num: np.ndarray, index: np.ndarray, names) -> Frame:
        """The zone frame from its rows, each local ship's zone index (-1 none) and `names()`, her zone
        names ('' outside every zone), called only when an index changed."""
        sig = index.tobytes()
        if sig != self._zone_sig:
            self._zone_sig = sig
            self._zone_sym = [(str(z) or "none",) for z in names()]
        n_local, n = num.shape[0], len(ships)
        if n_local == n:
            return self._own_rows(ships, num, self._zone_sym)
        sym = self._zone_sym + [("none",)] * (n - n_local)
        return per_ship_frame(ships, _pad(num, n, 0.0), sym, _local(ships, n_local))

    def frames(self, con: ContactTable, shore: ShoreTable | None, zones: ZoneTable | None,
               pic: dict | None = None):
        """(ships, contacts, shore, zones) frames for OODEngine.decide; `pic` adds remote ships."""
        ships = self.ships(pic)
        if pic is None:
            heading, speed = self.fleet.state.heading, self.fleet.speed_kts
        else:
            heading, speed = pic["heading"], pic["speed"]
        return ships, self.contacts(con, ships, heading, speed), self.shore(shore, ships), self.zones(zones, ships)


def _pad(num: np.ndarray, n: int, fill: float) -> np.ndarray:
    """Rows for remote ships (never written: they are not ours to drive)."""
    if num.shape[0] == n:
        return num
    return np.vstack([num, np.full((n - num.shape[0], num.shape[1]), fill)])


def _local(ships: Frame, n_local: int) -> np.ndarray | None:
    return None if len(ships) == n_local else np.arange(len(ships)) < n_local
