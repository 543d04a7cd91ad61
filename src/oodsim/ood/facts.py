"""The fact tables Python writes each decision cycle: their slot layouts and one cycle's rows.

A `Layout` names a deftemplate's key, numeric and symbol slots in the order of the arrays (the
templates themselves are in rules/templates.clp).  A `Frame` is one cycle's facts of one template:
a float matrix in that order, the symbols as tuples, and the keys.  `changed_cells` is the deadband
test that decides which slots CLIPS must see rewritten; it is compiled, so a quiet cycle costs about
a microsecond per table whatever the fleet size.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np
from numba import njit

from ..errors import UserError

BIG = 1.0e9  # yd: "none" for ranges (no shore ahead, no intercept); NaN/inf are written as +-BIG


@dataclass(frozen=True)
class Layout:
    """Slots of one deftemplate as Python writes them: keys (symbols), numbers, symbols; angle slots
    (degrees) compare the short way round."""

    template: str
    key_slots: tuple[str, ...]
    num_slots: tuple[str, ...]
    sym_slots: tuple[str, ...]
    angle_slots: frozenset[str]


SHORE_RAY_SLOTS = ("clear-port-90", "clear-port-60", "clear-port-30",
                   "clear-stbd-30", "clear-stbd-60", "clear-stbd-90")
SHORE_RAY_REL_BEARINGS = (-90.0, -60.0, -30.0, 30.0, 60.0, 90.0)  # of SHORE_RAY_SLOTS

SHIP = Layout("ship", ("id",), (
    "x", "y", "heading", "speed", "ordered-heading", "ordered-speed", "max-speed", "length",
    "tactical-diameter", "goal-x", "goal-y", "goal-bearing", "goal-range", "turn-rate"), ("class", "has-goal"),
    frozenset({"heading", "ordered-heading", "goal-bearing"}))
CONTACT = Layout("contact", ("own", "other"), (
    "range", "true-bearing", "rel-bearing", "target-angle", "cpa", "tcpa", "intercept-range",
    "other-heading", "other-speed"), ("other-class",),
    frozenset({"true-bearing", "rel-bearing", "target-angle", "other-heading"}))
SHORE = Layout("shore", ("own",), ("ahead-range", "fwd-range", "fwd-rel-bearing") + SHORE_RAY_SLOTS
               + ("nearest-range",), (), frozenset({"fwd-rel-bearing"}))
ZONE = Layout("zone", ("own",), ("center-rel-bearing", "beacon-d-true-bearing", "beacon-f-true-bearing"),
              ("name",), frozenset({"center-rel-bearing", "beacon-d-true-bearing", "beacon-f-true-bearing"}))
BOX = Layout("box", ("own",), ("heading", "ordered-heading"), ("kind", "cell"),
             frozenset({"heading", "ordered-heading"}))
HELO = Layout("helo", ("id",), ("x", "y", "z", "heading", "speed", "ordered-heading", "ordered-speed",
                                "ordered-altitude"), ("mode", "riding"), frozenset({"heading", "ordered-heading"}))
DECK = Layout("deck", ("helo", "ship"), (
    "bearing", "range", "fwd", "stbd", "z", "ship-heading", "ship-speed", "heading-error",
    "astern-bearing", "astern-range", "intercept-heading", "intercept-speed"), ("class", "over"),
    frozenset({"bearing", "ship-heading", "astern-bearing", "intercept-heading"}))
MISSILE = Layout("missile", ("id",), (
    "heading", "pitch", "speed", "target-bearing", "target-elevation", "target-range", "bearing-rate",
    "elevation-rate", "closing", "los-off", "time"), ("target", "phase"),
    frozenset({"heading", "target-bearing"}))
THREAT = Layout("threat", ("own", "other"), ("range", "bearing", "elevation"), ("class",), frozenset({"bearing"}))


LAYOUTS = (SHIP, CONTACT, SHORE, ZONE, BOX, HELO, DECK, MISSILE, THREAT)


def check_layouts(env, layouts=LAYOUTS) -> None:
    """Every layout's slots exist in its deftemplate (rules/templates.clp) with the type Python writes:
    SYMBOL for keys and symbols, FLOAT for numbers.  Raises UserError naming the template and slot."""
    for lay in layouts:
        types = {slot.name: tuple(slot.types) for slot in env.find_template(lay.template).slots}
        for names, want in ((lay.key_slots + lay.sym_slots, "SYMBOL"), (lay.num_slots, "FLOAT")):
            for name in names:
                if name not in types:
                    raise UserError(f"templates.clp: deftemplate {lay.template} has no slot {name!r} "
                                    f"(ood/facts.py writes it)")
                if want not in types[name]:
                    raise UserError(f"templates.clp: deftemplate {lay.template} slot {name!r} is "
                                    f"{'/'.join(types[name])}, ood/facts.py writes a {want}")


@dataclass
class Frame:
    """One cycle's facts of one template, rows in key order.

    `sig` is equal between two cycles exactly when the keys are the same in the same order, so the
    keys themselves (`keys()`, built lazily) are only needed when the fact set changes.  `own` is the
    index of the ship each row belongs to (for dropping rows of ships the OOD does not drive).
    Pair frames also carry `codes()`, one strictly increasing integer per key within `space` (the ship
    list), and `key(j)`: the engine then matches a changed fact set with a sorted search instead of
    building every key.
    """

    sig: object
    keys: Callable[[], Sequence[tuple]]
    num: np.ndarray  # (n, len(num_slots)) float64, finite
    sym: list  # n tuples of str, one per row, in sym_slots order
    own: np.ndarray | None = None  # (n,) int64
    ood: np.ndarray | None = None  # ship frames: (n,) bool, the rows the OOD drives
    codes: Callable[[], np.ndarray] | None = None  # -> (n,) int64, increasing: the keys as numbers in `space`
    space: object = None
    key: Callable[[int], tuple] | None = None  # the key of row j
    # not None: each row's symbols are a function of its key for as long as sym_key is the same object
    # (so a re-keyed table keeps the symbols of the rows that stay without comparing them)
    sym_key: object = None

    def __len__(self) -> int:
        return self.num.shape[0]

    def rows(self, keep: np.ndarray) -> "Frame":
        """The rows where the bool mask `keep` holds (the signature records which)."""
        if keep.all():
            return self
        idx = np.flatnonzero(keep)
        keys, key, codes = self.keys, self.key, self.codes
        return Frame((self.sig, keep.tobytes()), lambda: [keys()[i] for i in idx], self.num[idx],
                     [self.sym[i] for i in idx], None if self.own is None else self.own[idx],
                     None if self.ood is None else self.ood[idx],
                     None if self.codes is None else (lambda: codes()[idx]),
                     self.space, None if key is None else (lambda j: key(int(idx[j]))), self.sym_key)


@njit(cache=True)
def clean(num):
    """NaN and +inf as +BIG, -inf as -BIG, in place (CLIPS compares non-finite floats badly)."""
    flat = num.reshape(-1)
    for i in range(flat.shape[0]):
        v = flat[i]
        if not np.isfinite(v):
            flat[i] = -BIG if v < 0.0 else BIG
    return num


ALL_ROWS = np.zeros(0, dtype=np.bool_)  # changed_cells' `live`: every row


def changed_cells(num, last, tol, angle, live=ALL_ROWS):
    """Cells (row * columns + column) of `num` that moved beyond their tolerance from `last`; `last`
    takes the new values of those cells.  `tol` per column: absolute (1-D), or (2, columns) rows
    absolute and per unit of the row's first number (a contact's range).  Angle columns compare
    the short way round.  `live` (one bool per row, or empty for all): rows outside it are neither
    compared nor written (quiet contacts, ood/quiet.py)."""
    tol = np.asarray(tol, dtype=float)
    if tol.ndim == 1:
        tol = np.vstack([tol, np.zeros_like(tol)])
    out = np.empty(num.size, dtype=np.int64)
    return out[:_changed_into(num, last, tol, angle, live, out, 0)]


@njit(cache=True)
def _changed_into(num, last, tol, angle, live, out, m):
    """changed_cells into out[m:]; returns the end of what was written."""
    n, k = num.shape
    every = live.shape[0] == 0
    for r in range(n):
        if not every and not live[r]:
            continue
        for c in range(k):
            d = num[r, c] - last[r, c]
            if angle[c]:  # (d + 180) % 360 - 180, without the modulo when d + 180 is in (0, 360)
                d += 180.0
                d = (d if 0.0 < d < 360.0 else d % 360.0) - 180.0
            if abs(d) > tol[0, c] + tol[1, c] * abs(num[r, 0]):
                out[m] = r * k + c
                last[r, c] = num[r, c]
                m += 1
    return m


@njit(cache=True)
def changed_cells4(out, n0, l0, t0, a0, v0, n1, l1, t1, a1, v1, n2, l2, t2, a2, v2, n3, l3, t3, a3, v3):
    """changed_cells of four tables in one call, into `out` (at least 4 + all their cells long):
    [m0, m1, m2, m3, the m0 cells of table 0, ...]; returns how much of `out` that is."""
    m = 4
    e = _changed_into(n0, l0, t0, a0, v0, out, m)
    out[0], m = e - m, e
    e = _changed_into(n1, l1, t1, a1, v1, out, m)
    out[1], m = e - m, e
    e = _changed_into(n2, l2, t2, a2, v2, out, m)
    out[2], m = e - m, e
    e = _changed_into(n3, l3, t3, a3, v3, out, m)
    out[3], m = e - m, e
    return m


@njit(cache=True)
def match_sorted(old, new, src, stays):
    """src[j] = i where old[i] == new[j], else -1, and stays[i] for each i matched (old and new
    strictly increasing: one merge pass)."""
    i, n = 0, old.shape[0]
    for j in range(new.shape[0]):
        c = new[j]
        while i < n and old[i] < c:
            i += 1
        if i < n and old[i] == c:
            src[j] = i
            stays[i] = True
            i += 1
        else:
            src[j] = -1


@njit(cache=True)
def carry_rows(src, num, old_last, old_slot, old_ptrs, last, slot, ptrs):
    """Row j of the re-keyed table: row src[j]'s last-written numbers, slot and pointer, or (src -1, a
    new fact) num[j] and no slot or pointer yet."""
    k = num.shape[1]
    for j in range(src.shape[0]):
        s = src[j]
        if s >= 0:
            for c in range(k):
                last[j, c] = old_last[s, c]
            slot[j], ptrs[j] = old_slot[s], old_ptrs[s]
        else:
            for c in range(k):
                last[j, c] = num[j, c]
            slot[j], ptrs[j] = -1, 0


# ---------------------------------------------------------------- dicts of arrays -> frames
# The general interface (tests, the workbench, other callers): one dict of arrays per template, keys
# with _ for -.  The simulation builds its frames directly (sim/situation.py).

def col(d: Mapping, key: str, n: int, default=None, dtype=float) -> np.ndarray:
    """Column `key` of a dict of arrays as a length-n array (scalars broadcast)."""
    if key in d and d[key] is not None:
        a = np.asarray(d[key], dtype=dtype)
        if a.ndim == 0:
            a = np.full(n, a.item(), dtype=dtype)
        if a.shape[0] != n:
            raise ValueError(f"{key}: expected {n} values, got {a.shape[0]}")
        return a
    if default is None:
        raise KeyError(f"missing array {key!r}")
    if isinstance(default, np.ndarray):
        return default
    return np.full(n, default, dtype=dtype)


def _finite(a) -> np.ndarray:
    return clean(np.array(a, dtype=float))


def ship_frame(ships: Mapping) -> Frame:
    """Ship facts from `id`, `x`, `y`, `heading`, `speed` and optional `cls`, `ood`, ordered heading
    and speed, `max_speed`, `length`, `tactical_diameter`, `has_goal`, goal x/y (bearing, range)."""
    ids = [str(i) for i in ships["id"]]
    n = len(ids)
    x, y = col(ships, "x", n), col(ships, "y", n)
    hdg = np.mod(col(ships, "heading", n), 360.0)
    spd = col(ships, "speed", n)
    has_goal = col(ships, "has_goal", n, False, bool)
    gx, gy = col(ships, "goal_x", n, 0.0), col(ships, "goal_y", n, 0.0)
    if "goal_bearing" in ships and ships["goal_bearing"] is not None:
        gb, gr = col(ships, "goal_bearing", n), col(ships, "goal_range", n)
    else:  # plain geometry, done here once rather than in CLIPS
        dx, dy = gx - x, gy - y
        gb, gr = np.degrees(np.arctan2(dx, dy)), np.hypot(dx, dy)
    gb = np.where(has_goal, np.mod(gb, 360.0), 0.0)
    gr = np.where(has_goal, gr, BIG)
    num = np.column_stack((
        x, y, hdg, spd, np.mod(col(ships, "ordered_heading", n, hdg), 360.0), col(ships, "ordered_speed", n, spd),
        col(ships, "max_speed", n, 30.0), col(ships, "length", n, 180.0),
        col(ships, "tactical_diameter", n, 1000.0), gx, gy, gb, gr, col(ships, "turn_rate", n, 0.0)))
    cls = ships.get("cls", ships.get("class"))
    cls = ["OTHER"] * n if cls is None else [str(c) for c in np.broadcast_to(np.asarray(cls, dtype=object), (n,))]
    sym = [(c, "yes" if g else "no") for c, g in zip(cls, has_goal.tolist())]
    ids_t = tuple(ids)
    return Frame(ids_t, lambda: [(i,) for i in ids_t], _finite(num), sym, np.arange(n), col(ships, "ood", n, True, bool))


def contact_frame(contacts: Mapping | None, ships: Frame) -> Frame | None:
    """Contact facts (`own`, `other` ship indices into `ships`, range, bearings, CPA, TCPA, ...)."""
    if contacts is None or len(contacts.get("own", ())) == 0:
        return None
    own = np.asarray(contacts["own"], dtype=np.int64)
    oth = np.asarray(contacts["other"], dtype=np.int64)
    m = own.shape[0]
    snum = ships.num
    num = np.column_stack((
        col(contacts, "range", m), np.mod(col(contacts, "true_bearing", m), 360.0),
        np.mod(col(contacts, "rel_bearing", m), 360.0), np.mod(col(contacts, "target_angle", m), 360.0),
        col(contacts, "cpa", m), col(contacts, "tcpa", m), col(contacts, "intercept_range", m, BIG),
        np.mod(col(contacts, "other_heading", m, snum[oth, 2]), 360.0),
        col(contacts, "other_speed", m, snum[oth, 3])))
    oc = contacts.get("other_class")
    sym = [(ships.sym[j][0],) for j in oth.tolist()] if oc is None else [(str(c),) for c in oc]
    return pair_frame(ships, own, oth, _finite(num), sym)


def pair_frame(ships: Frame, own: np.ndarray, oth: np.ndarray, num: np.ndarray, sym: list) -> Frame:
    """A (own, other)-keyed frame over the ships of `ships`."""
    idt = ships.sig
    return Frame((idt, own.tobytes(), oth.tobytes()),
                 lambda: [(idt[a], idt[b]) for a, b in zip(own.tolist(), oth.tolist())], num, sym, own,
                 codes=lambda: own * len(idt) + oth, space=idt, key=lambda j: (idt[own[j]], idt[oth[j]]))


def per_ship_frame(ships: Frame, num: np.ndarray, sym: list, valid: np.ndarray | None = None) -> Frame:
    """A frame with one row per ship of `ships` (keyed by her id), rows where `valid` holds."""
    idt = ships.sig
    f = Frame((idt, "rows"), lambda: [(i,) for i in idt], num, sym, np.arange(len(idt)))
    return f if valid is None else f.rows(valid)


def shore_frame(shore: Mapping | None, ships: Frame) -> Frame | None:
    """Shore facts, one per ship: ahead/fwd/nearest ranges, the six side rays (`clear` (n, 6) in
    SHORE_RAY_SLOTS order, or clear_port_90 ... arrays) and optional `valid`."""
    if shore is None:
        return None
    n = len(ships)
    if "clear" in shore:
        clear = np.asarray(shore["clear"], dtype=float).reshape(n, len(SHORE_RAY_SLOTS))
    else:
        clear = np.column_stack([col(shore, s.replace("-", "_"), n, BIG) for s in SHORE_RAY_SLOTS])
    num = np.column_stack((
        col(shore, "ahead_range", n, BIG), col(shore, "fwd_range", n, BIG),
        np.mod(col(shore, "fwd_rel_bearing", n, 0.0), 360.0), clear, col(shore, "nearest_range", n, BIG)))
    return per_ship_frame(ships, _finite(num), [()] * n, col(shore, "valid", n, True, bool))


def zone_frame(zones: Mapping | None, ships: Frame) -> Frame | None:
    """Zone facts, one per ship: `name` ('' or none outside), centre bearing (relative), beacons D and F
    (true), optional `valid`."""
    if zones is None:
        return None
    n = len(ships)
    num = np.column_stack((
        (np.mod(col(zones, "center_rel_bearing", n, 0.0) + 180.0, 360.0) - 180.0),
        np.mod(col(zones, "beacon_d_true_bearing", n, 0.0), 360.0),
        np.mod(col(zones, "beacon_f_true_bearing", n, 0.0), 360.0)))
    names = zones.get("name")
    sym = [("none",)] * n if names is None else [(str(z) if str(z) else "none",) for z in names]
    return per_ship_frame(ships, _finite(num), sym, col(zones, "valid", n, True, bool))


def keyed_frame(layout: Layout, data: Mapping | None) -> Frame | None:
    """An air fact table from a dict of arrays keyed by its own key slots (None or empty: no facts)."""
    n = 0 if data is None else len(data[layout.key_slots[0].replace("-", "_")])
    if n == 0:
        return None
    kk = list(zip(*[[str(v) for v in data[k.replace("-", "_")]] for k in layout.key_slots]))
    num = np.column_stack([col(data, k.replace("-", "_"), n) for k in layout.num_slots])
    ang = [i for i, k in enumerate(layout.num_slots) if k in layout.angle_slots]
    num[:, ang] = np.mod(num[:, ang], 360.0)
    cols = [[str(x) for x in np.broadcast_to(np.asarray(data[k.replace("-", "_")], dtype=object), (n,))]
            for k in layout.sym_slots]
    sym = list(zip(*cols)) if cols else [()] * n
    return Frame(tuple(kk), lambda: kk, _finite(num), sym)


def to_frames(ships, contacts=None, shore=None, zones=None) -> tuple:
    """(ships, contacts, shore, zones) as frames: dicts of arrays converted, frames and None kept."""
    if not isinstance(ships, Frame):
        ships = ship_frame(ships)
    if contacts is not None and not isinstance(contacts, Frame):
        contacts = contact_frame(contacts, ships)
    if shore is not None and not isinstance(shore, Frame):
        shore = shore_frame(shore, ships)
    if zones is not None and not isinstance(zones, Frame):
        zones = zone_frame(zones, ships)
    return ships, contacts, shore, zones
