"""Ship classes as data: one TOML file per class, found on a search path, every number with its source.

The built-in files are `oodsim/classes/*.toml`; each directory named in the environment variable
OODSIM_CLASS_PATH (separated by os.pathsep) adds the `*.toml` files in it (docs/ship_classes.md).
Every numeric entry is `{ value = ..., source = "..." }`; a source that starts with "estimate" marks a
derived or assumed number.  `load_class("CG")` returns a frozen `ShipClass`; `class_file(name)` any
class's registry entry (its DIS and display sections); SHIP_CLASSES lists the surface classes found.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from functools import lru_cache
from importlib import resources
from pathlib import Path

from . import units
from .errors import UserError

CLASS_PATH_ENV = "OODSIM_CLASS_PATH"
KINDS = ("surface", "helo", "sam", "aircraft")  # air kinds are flown by their own models (dynamics/)
ORDERS = ("land", "hover", "fire")  # [air_ops] default_for: orders a viewer sends to this class by default
# DIS names -> codes: force id [UID 6], dead-reckoning algorithm [UID 44] (SISO-REF-010)
DIS_FORCES = {"other": 0, "friendly": 1, "opposing": 2, "neutral": 3}
DIS_DEAD_RECKONING = {"static": 1, "FPW": 2, "RPW": 3, "RVW": 4, "FVW": 5}
_SHIP_SECTIONS = ("particulars", "manoeuvring", "propulsion", "ood", "benchmark")


@dataclass(frozen=True)
class DeckSpec:
    """A class's helicopter deck: aim point (fraction of L ahead of midships), footprint and height (yd)."""

    aim_fwd: float
    half_length: float
    half_width: float
    z: float


@dataclass(frozen=True)
class ClassFile:
    """One class file of the registry: what every kind has (DIS appearance, display) and the raw TOML."""

    name: str
    kind: str
    label: str  # the file as messages name it
    rank: float  # position in listings; files without one come after, by name
    entity_type: tuple  # DIS kind, domain, country, category, subcategory, specific, extra
    force: int
    dead_reckoning: int
    stands_in_for: tuple  # ((kind, domain or -1, category lo, hi), ...): remote types drawn as this class
    plot_colour: str
    viewer_colour: str
    silhouette: str
    symbol_px: float
    hull_3d_yd: tuple | None
    data: dict


@dataclass(frozen=True)
class ShipClass:
    """Particulars and manoeuvring/propulsion coefficients of one ship class (SI as in the file)."""

    name: str
    description: str
    length_m: float
    beam_m: float
    draft_m: float
    displacement_t: float
    shaft_power_kw: float
    max_speed_kts: float
    max_rpm: float
    kg_m: float
    gm_m: float
    roll_period_s: float
    roll_damping: float
    nomoto_k: float
    nomoto_t: float
    norrbin_alpha: float
    drift_coeff: float
    speed_loss_coeff: float
    rudder_normal_deg: float
    rudder_hard_over_deg: float
    rudder_rate_dps: float
    helm_k1: float
    helm_damping: float
    propulsive_efficiency: float
    added_mass_surge: float
    speed_feedback_gain: float
    astern_thrust_ratio: float
    astern_rpm_ratio: float
    shaft_rate_rpm_s: float
    head_reach_time_s: float  # [ood]: crash-stop head reach / speed, colav-plan's speed lag
    traffic_speed_kts: float  # [benchmark]: her speed in the open-water traffic of `oodsim bench`
    sources: dict
    deck: DeckSpec | None = None  # [air_ops]: the helicopter deck (every ship class has one)
    vls: tuple | None = None  # [air_ops]: (fraction of L ahead of midships, height yd) of a SAM launcher
    default_for: tuple = ()  # [air_ops]: viewer orders that go to this class when no ship is named

    @property
    def length_yd(self) -> float:
        return units.m_to_yd(self.length_m)

    @property
    def beam_yd(self) -> float:
        return units.m_to_yd(self.beam_m)

    @property
    def max_accel_ms2(self) -> float:
        """Full-power thrust / virtual mass = resistance at max speed / m(1+k): A = eta P / (u_max m')."""
        u_max = units.kts_to_ms(self.max_speed_kts)
        mass = self.displacement_t * 1000.0 * (1.0 + self.added_mass_surge)
        return self.propulsive_efficiency * self.shaft_power_kw * 1000.0 / (u_max * mass)

    def steady_turn_ratio(self, rudder_deg: float) -> float:
        """Non-dimensional steady turn rate r' = rL/U from Norrbin's r' + a r'^3 = K' delta."""
        from .dynamics.ship import norrbin_steady_rate

        return float(norrbin_steady_rate(math.radians(rudder_deg), self.nomoto_k, self.norrbin_alpha))

    def turning_radius_yd(self, rudder_deg: float) -> float:
        """Steady turning radius R = L / r' (independent of speed in the Nomoto model)."""
        return self.length_yd / self.steady_turn_ratio(rudder_deg)

    @property
    def tactical_diameter_yd(self) -> float:
        """Approximate tactical diameter at normal (30°) rudder: 2 R + the entry transient ~ 0.35 L."""
        return 2.0 * self.turning_radius_yd(self.rudder_normal_deg) + 0.35 * self.length_yd


_FIELDS = [f.name for f in fields(ShipClass)
           if f.name not in ("name", "description", "sources", "deck", "vls", "default_for")]
_DECK = {"deck_aim_fwd": "aim_fwd", "deck_half_length_yd": "half_length", "deck_half_width_yd": "half_width",
         "deck_height_yd": "z"}
_VLS = ("vls_fwd", "vls_height_yd")
_DIS_KEYS = ("entity_type", "force", "dead_reckoning", "stands_in_for")
_DISPLAY_KEYS = ("plot_colour", "viewer_colour", "silhouette", "symbol_px", "hull_3d_yd")


def sourced(label: str, section: str, key: str, entry, size: int | None = None):
    """The value of a `{ value, source }` entry (a number, or a list of `size` numbers); UserError otherwise."""
    where = f"{label}: [{section}] {key}"
    if not isinstance(entry, dict) or "value" not in entry or "source" not in entry:
        raise UserError(f"{where}: expected {{ value = {'number' if size is None else '[numbers]'}, source = \"...\" }}")
    value = entry["value"]
    items = value if size is not None and isinstance(value, list) else [value]
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in items):
        raise UserError(f"{where}: value must be {'a number' if size is None else 'a list of numbers'}")
    if size is not None and (not isinstance(value, list) or (size and len(value) != size)):
        raise UserError(f"{where}: value must be a list of {size or 'some'} numbers")
    return tuple(float(v) for v in value) if size is not None else float(value)


def _string(label: str, section: str, table: dict, key: str, choices=None, default=None) -> str:
    value = table.get(key, default)
    if not isinstance(value, str) or (choices is not None and value not in choices):
        expected = f"one of {', '.join(choices)}" if choices is not None else "a string"
        raise UserError(f"{label}: [{section}] {key}: expected {expected} (got {value!r})")
    return value


def _colour(label: str, show: dict) -> str:
    value = _string(label, "display", show, "viewer_colour", default="#bbbbbb")
    if not re.fullmatch(r"#[0-9a-fA-F]{6}", value):
        raise UserError(f"{label}: [display] viewer_colour: expected #rrggbb (got {value!r})")
    return value


def _table(label: str, data: dict, section: str) -> dict:
    table = data.get(section, {})
    if not isinstance(table, dict):
        raise UserError(f"{label}: [{section}] must be a table")
    return table


def _parse(path_label: str, text: str) -> ShipClass:
    """A surface class file's text -> ShipClass; every problem a UserError naming the file and entry."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{path_label}: not valid TOML: {exc}") from None
    return _ship(path_label, data)


def _ship(label: str, data: dict) -> ShipClass:
    head = _table(label, data, "class")
    values: dict = {}
    sources: dict = {}
    for section in _SHIP_SECTIONS:
        for key, entry in _table(label, data, section).items():
            values[key] = sourced(label, section, key, entry)
            sources[key] = str(entry["source"])
    missing = [f for f in _FIELDS if f not in values]
    if missing:
        raise UserError(f"{label}: missing entries {', '.join(missing)}")
    unknown = [k for k in values if k not in _FIELDS]
    if unknown:
        raise UserError(f"{label}: unknown entries {', '.join(unknown)}")
    ops = _table(label, data, "air_ops")
    nums = {k: sourced(label, "air_ops", k, e) for k, e in ops.items() if k != "default_for"}
    bad = [k for k in nums if k not in _DECK and k not in _VLS]
    if bad:
        raise UserError(f"{label}: [air_ops] unknown entries {', '.join(bad)}")
    missing = [k for k in _DECK if k not in nums]
    if missing:
        raise UserError(f"{label}: [air_ops] missing entries {', '.join(missing)} (the helicopter deck)")
    deck, vls = DeckSpec(**{f: nums[k] for k, f in _DECK.items()}), None
    if any(k in nums for k in _VLS):
        if not all(k in nums for k in _VLS):
            raise UserError(f"{label}: [air_ops] a VLS needs both {' and '.join(_VLS)}")
        vls = (nums["vls_fwd"], nums["vls_height_yd"])
    default_for = ops.get("default_for", [])
    if not isinstance(default_for, list) or not all(o in ORDERS for o in default_for):
        raise UserError(f"{label}: [air_ops] default_for: expected a list of {', '.join(ORDERS)}")
    return ShipClass(name=str(head.get("name", Path(label).stem)), description=str(head.get("description", "")),
                     sources=sources, deck=deck, vls=vls, default_for=tuple(default_for), **values)


def _class_file(label: str, text: str, builtin: bool) -> ClassFile:
    """Read and check one class file (the whole surface part for a surface class)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{label}: not valid TOML: {exc}") from None
    head = _table(label, data, "class")
    name = _string(label, "class", head, "name", default=Path(label).stem)
    kind = _string(label, "class", head, "kind", choices=KINDS if builtin else ("surface",))
    rank = head.get("rank", math.inf)
    if not isinstance(rank, (int, float)) or isinstance(rank, bool):
        raise UserError(f"{label}: [class] rank: expected a number (position in listings)")
    dis, show = _table(label, data, "dis"), _table(label, data, "display")
    for section, table, known in (("dis", dis, _DIS_KEYS), ("display", show, _DISPLAY_KEYS)):
        unknown = [k for k in table if k not in known]
        if unknown:
            raise UserError(f"{label}: [{section}] unknown entries {', '.join(unknown)}")
    et = sourced(label, "dis", "entity_type", dis.get("entity_type"), size=7)
    guesses = sourced(label, "dis", "stands_in_for", dis["stands_in_for"], size=0) if "stands_in_for" in dis else ()
    if len(guesses) % 4:
        raise UserError(f"{label}: [dis] stands_in_for: value must be kind, domain, lowest and highest category")
    hull = sourced(label, "display", "hull_3d_yd", show["hull_3d_yd"], size=3) if "hull_3d_yd" in show else None
    if kind == "surface":
        _ship(label, data)
    return ClassFile(
        name=name, kind=kind, label=label, rank=float(rank), entity_type=tuple(int(v) for v in et),
        force=DIS_FORCES[_string(label, "dis", dis, "force", choices=tuple(DIS_FORCES))],
        dead_reckoning=DIS_DEAD_RECKONING[_string(label, "dis", dis, "dead_reckoning",
                                                  choices=tuple(DIS_DEAD_RECKONING))],
        stands_in_for=tuple(tuple(int(v) for v in guesses[k:k + 4]) for k in range(0, len(guesses), 4)),
        plot_colour=_string(label, "display", show, "plot_colour", default="tab:gray"),
        viewer_colour=_colour(label, show),
        silhouette=_string(label, "display", show, "silhouette", default="hull"),
        symbol_px=sourced(label, "display", "symbol_px", show["symbol_px"]) if "symbol_px" in show else 7.0,
        hull_3d_yd=hull, data=data)


def search_path() -> list[Path]:
    """The directories OODSIM_CLASS_PATH adds to the built-in classes, in order."""
    return [Path(p) for p in os.environ.get(CLASS_PATH_ENV, "").split(os.pathsep) if p]


@lru_cache(maxsize=8)
def _registry(path_key: str) -> dict[str, ClassFile]:
    found: dict[str, ClassFile] = {}
    files = [(f"classes/{r.name}", r.read_text(encoding="utf-8"), True)
             for r in resources.files("oodsim.classes").iterdir() if r.name.endswith(".toml")]
    for d in search_path():
        if not d.is_dir():
            raise UserError(f"{CLASS_PATH_ENV}: {d} is not a directory")
        files += [(str(p), p.read_text(encoding="utf-8"), False) for p in sorted(d.glob("*.toml"))]
    for label, text, builtin in files:
        entry = _class_file(label, text, builtin)
        if entry.name in found:
            raise UserError(f"{label}: class {entry.name!r} is already defined by {found[entry.name].label}")
        found[entry.name] = entry
    return dict(sorted(found.items(), key=lambda kv: (kv[1].rank, kv[0])))


def registry() -> dict[str, ClassFile]:
    """Every class file on the search path, name -> ClassFile, in listing order (rank, then name)."""
    return _registry(os.environ.get(CLASS_PATH_ENV, ""))


def class_file(name: str) -> ClassFile:
    """The registry entry of class `name` (any kind); UserError naming the known classes."""
    reg = registry()
    if name not in reg:
        raise UserError(f"unknown class {name!r}: expected one of {', '.join(reg)}")
    return reg[name]


class ClassNames(Sequence):
    """The names of the registry's classes that pass `keep(ClassFile)`, read afresh at every use."""

    def __init__(self, keep=lambda c: True):
        self._keep = keep

    def _names(self) -> tuple:
        return tuple(n for n, c in registry().items() if self._keep(c))

    def __getitem__(self, i):
        return self._names()[i]

    def __len__(self) -> int:
        return len(self._names())

    def __contains__(self, name) -> bool:
        return name in self._names()

    def __add__(self, other) -> tuple:
        return self._names() + tuple(other)

    def __eq__(self, other) -> bool:
        return tuple(self) == tuple(other) if isinstance(other, (tuple, list, Sequence)) else NotImplemented

    __hash__ = None

    def __repr__(self) -> str:
        return repr(self._names())


class ClassTable(Mapping):
    """name -> fn(class) over the classes of `names` (ShipClass for surface ones), read afresh at every use."""

    def __init__(self, names: Sequence, fn, ship: bool = True):
        self._names, self._fn, self._ship = names, fn, ship

    def _get(self, name):
        return self._fn(load_class(name) if self._ship else class_file(name))

    def __getitem__(self, name):
        if name not in self._names:
            raise KeyError(name)
        return self._get(name)

    def __iter__(self):
        return iter(tuple(self._names))

    def __len__(self) -> int:
        return len(self._names)


SHIP_CLASSES = ClassNames(lambda c: c.kind == "surface")
VLS_CLASSES = ClassNames(lambda c: c.kind == "surface" and "vls_fwd" in c.data.get("air_ops", {}))


@lru_cache(maxsize=None)
def _load(name: str, path_key: str) -> ShipClass:
    entry = registry().get(name)
    if entry is None or entry.kind != "surface":
        raise UserError(f"unknown ship class {name!r}: expected one of {', '.join(SHIP_CLASSES)}")
    return _ship(entry.label, entry.data)


def load_class(name: str) -> ShipClass:
    """The ship class `name` (CG, CV, AOR or one on OODSIM_CLASS_PATH)."""
    return _load(name, os.environ.get(CLASS_PATH_ENV, ""))
