"""The Officer of the Deck's CLIPS engine: the one module in oodsim that imports clipspy.

`OODEngine` owns one `clips.Environment`.  It loads rules/templates.clp, then the world's rule
files in a fixed order, then user rule files; each decision cycle it writes the sensing arrays
into facts (modified in place, only slots that moved beyond a small deadband), runs the engine
and returns at most one `Order` per ship.  See docs/rules.md for the fact interface.
"""

from __future__ import annotations

import inspect
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Mapping

import clips
import numpy as np

from ..errors import UserError
from .params import clips_global, merge_params, merge_resolution

try:  # fast path for slot writes: clipspy's own cffi handles (same calls modify_slots makes)
    from clips._clips import ffi as _ffi, lib as _lib
except ImportError:  # pragma: no cover - other clipspy layouts fall back to modify_slots
    _ffi = _lib = None

# clipspy 1.0.6's Fact.__del__ calls ReleaseFact(env, fact) on a one-argument C function; the
# TypeError is swallowed, so a wrapped fact is never released and leaks once retracted (CLIPS
# then reports "[ENVRNMNT8] Environment data not fully deallocated" on stdout at exit).  We
# release the facts we wrap ourselves when we retract them, and never wrap facts in hot paths.
try:
    _MUST_RELEASE = _lib is not None and "ReleaseFact(self._env" in inspect.getsource(clips.facts.Fact.__del__)
except (OSError, TypeError, AttributeError):  # pragma: no cover
    _MUST_RELEASE = False


def _release(fact) -> None:
    """Drop our hold on a wrapped fact that has been (or is being) retracted."""
    if _MUST_RELEASE:
        _lib.ReleaseFact(fact._fact)

RULES_DIR = Path(__file__).resolve().parent / "rules"
TEMPLATE_FILE = "templates.clp"
WORLD_RULE_FILES: dict[str, tuple[str, ...]] = {
    "open": ("collision.clp", "shoreline.clp", "zones.clp", "transit.clp"),
    "lake": ("collision.clp", "shoreline.clp", "zones.clp", "transit.clp"),
    "box": ("box.clp", "collision.clp", "transit.clp"),  # collision.clp only with avoidance="colreg"
}
AIR_RULE_FILES = ("air.clp", "helo.clp", "missile.clp")  # always in the box world; elsewhere with air=True
AVOIDANCE = ("table", "colreg")


def world_rule_files(world: str, avoidance: str | None = None, air: bool = False) -> tuple[str, ...]:
    """Built-in rule files of a world, in load order (box: the crude table or COLREG; air rules)."""
    files = WORLD_RULE_FILES[world]
    if world == "box":
        if (avoidance or "table") == "table":
            files = tuple(f for f in files if f != "collision.clp")
        air = True
    if air:
        files = files[:-1] + AIR_RULE_FILES + files[-1:]  # transit stays last
    return files
BIG = 1.0e9  # yd: "none" for ranges (no shore ahead, no intercept); NaN/inf are written as +-BIG
SHORE_RAY_REL_BEARINGS = (-90.0, -60.0, -30.0, 30.0, 60.0, 90.0)  # columns of shore["clear"]
_SHORE_RAY_SLOTS = ("clear-port-90", "clear-port-60", "clear-port-30",
                    "clear-stbd-30", "clear-stbd-60", "clear-stbd-90")
# numeric slots of the air fact tables, in the order of the arrays Python passes (dict keys with _)
HELO_NUM = ("x", "y", "z", "heading", "speed", "ordered-heading", "ordered-speed", "ordered-altitude")
DECK_NUM = ("bearing", "range", "fwd", "stbd", "z", "ship-heading", "ship-speed", "heading-error",
            "astern-bearing", "astern-range", "intercept-heading", "intercept-speed")
MISSILE_NUM = ("heading", "pitch", "speed", "target-bearing", "target-elevation", "target-range",
               "bearing-rate", "elevation-rate", "closing", "los-off", "time")
_ID_RE = re.compile(r'^[^\s()"&|<~;?$]+$')
_PROBLEM_RE = re.compile(r"\[([A-Z]+[0-9]+)\]\s+(.*?), Line (\d+):\s+(.*?)(?:\n\s*\n|\Z)", re.S)
_HEADING_EPS = 0.05  # deg: an order within this of the ordered heading does not change it
_SPEED_EPS = 0.005  # kt


@dataclass
class Order:
    """One ship's order from one decision cycle, with its explanation."""

    ship: str
    heading: float  # deg true, [0, 360)
    speed: float  # kt
    rules: list[str]  # the rules that fired for it, deciding rule last
    why: str  # one line with the numbers
    prev_heading: float = math.nan  # the ordered heading it replaces
    prev_speed: float = math.nan
    priority: int = 0  # the intent level that won (see templates.clp)


@dataclass
class AirOrder:
    """One air entity's order from one decision cycle (NaN = keep / not given)."""

    entity: str
    heading: float  # deg true
    speed: float  # kt
    altitude: float  # yd
    pitch: float  # deg (missile)
    turn_rate: float  # deg/s (missile, PN)
    pitch_rate: float  # deg/s
    mode: str | None  # fly | ride | hover; None = keep
    on: str | None  # the ship a ride/hover refers to
    rules: list[str]
    why: str
    level: int = 0


@dataclass
class Launch:
    """A SAM to create at the shooter's VLS."""

    shooter: str
    target: str
    rules: list[str]
    why: str


@dataclass(frozen=True)
class RuleInfo:
    """One rule as `oodsim rules list` shows it."""

    name: str
    file: str
    module: str
    salience: int | None  # evaluated; None if the expression cannot be evaluated now
    salience_expr: str  # as written, e.g. ?*assess*
    comment: str  # the defrule's doc string, on one line


_DEFRULE_RE = re.compile(r'\(defrule\s+\S+\s*(?:"((?:[^"\\]|\\.)*)")?', re.S)
_FIRE_RE = re.compile(r"FIRE\s+\d+\s+(\S+?):\s*(.*)")


def _salience_expr(text: str) -> str | None:
    """The expression after `(declare (salience` in a rule's text, parentheses balanced."""
    m = re.search(r"\(declare\s+\(salience\s+", text)
    if m is None:
        return None
    i, depth = m.end(), 0
    for j in range(i, len(text)):
        c = text[j]
        if c == "(":
            depth += 1
        elif c == ")":
            if depth == 0:
                return text[i:j].strip()
            depth -= 1
        elif c.isspace() and depth == 0:
            return text[i:j].strip()
    return None


def _clips_text(value) -> str:
    """A Python value from clipspy as the CLIPS prompt prints it."""
    if isinstance(value, clips.Symbol):
        return str(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "(" + " ".join(_clips_text(v) for v in value) + ")"
    if isinstance(value, clips.facts.Fact):
        return f"<Fact-{value.index}>"
    return str(value)


@dataclass(frozen=True)
class RuleProblem:
    """A CLIPS error found while loading a rule file."""

    file: str
    line: int | None
    message: str

    def __str__(self) -> str:
        where = f"{self.file}, line {self.line}" if self.line is not None else self.file
        return f"{where}: {self.message}"


class _Capture(clips.Router):
    """Collects what CLIPS writes (errors, warnings, printout) instead of printing or logging it."""

    def __init__(self):
        super().__init__("oodsim-capture", 35)
        self.errors: list[str] = []
        self.output: list[str] = []
        self.fire_hook = None  # OODEngine.trace: called with each "FIRE ..." line of (watch rules)
        self._line = ""

    def query(self, name: str) -> bool:
        return name in ("stderr", "stdwrn", "stdout")

    def write(self, name: str, message: str):
        if self.fire_hook is not None and name == "stdout":  # tracing: whole lines, FIRE ones to the hook
            self._line += message
            if "\n" not in message:
                return
            *lines, self._line = self._line.split("\n")
            for ln in lines:
                if ln.startswith("FIRE "):
                    self.fire_hook(ln)
                else:
                    self.output.append(ln + "\n")
            return
        (self.output if name == "stdout" else self.errors).append(message)
        if len(self.output) > 20000:
            del self.output[:10000]


def _problems(text: str, shown: dict[str, str]) -> list[RuleProblem]:
    """Parse CLIPS error text ("[ID] file, Line N: message ... ERROR: ...") into problems."""
    out = []
    for m in _PROBLEM_RE.finditer(text):
        fname = shown.get(m.group(2), m.group(2))
        msg = " ".join(m.group(4).split())
        out.append(RuleProblem(fname, int(m.group(3)), f"{msg} [{m.group(1)}]"))
    if not out and text.strip():
        first = " ".join(text.strip().split("\n\n")[0].split())
        out.append(RuleProblem(next(iter(shown.values()), "?"), None, first))
    return out


class _FactTable:
    """The facts of one deftemplate, one per key, rewritten in place slot by slot (deadband)."""

    def __init__(self, eng: "OODEngine", template: str, key_slots: tuple[str, ...],
                 num_slots: tuple[str, ...], sym_slots: tuple[str, ...], angle_slots: set[str]):
        self.cenv = eng._cenv if eng._fast else None
        self.val = eng._val if eng._fast else None
        self.tpl = eng.env.find_template(template)
        self.key_slots = key_slots
        self.num_slots = num_slots
        self.sym_slots = sym_slots
        self.num_b = [s.encode() for s in num_slots]
        self.sym_b = [s.encode() for s in sym_slots]
        self.tol = np.array([eng.resolution.get(s, 0.0) for s in num_slots], dtype=float)
        self.ang = np.array([s in angle_slots for s in num_slots], dtype=bool)
        self.ang_names = set(angle_slots)
        self.any_ang = bool(self.ang.any())
        # One FactModifier per template: CLIPS 6.4's FMSetFact miscounts memory when one modifier
        # switches between templates with different slot counts (clipspy shares one per env).
        self.mod = _lib.CreateFactModifier(eng._cenv, _ffi.NULL) if eng._fast else None
        self.clear()

    def clear(self):
        """Forget every fact (the caller retracts them or resets the environment)."""
        self.sig = None
        self.keys: list[tuple] = []
        self.facts: list = []
        self.last = np.zeros((0, len(self.num_slots)))
        self.last_sym = np.empty((0, len(self.sym_slots)), dtype=object)

    def dispose(self):
        """Free the fact modifier (before the environment goes)."""
        if self.mod is not None:
            _lib.FMDispose(self.mod)
            self.mod = None

    def retract_all(self):
        for f in self.facts:
            if f.exists:
                f.retract()
            _release(f)
        self.clear()

    def forget(self):
        """The environment was reset (facts gone): release our wrappers."""
        for f in self.facts:
            _release(f)
        self.clear()

    def sync(self, sig, keys_fn, num: np.ndarray, sym: np.ndarray) -> int:
        """Make the facts equal `num`/`sym` (rows in key order); returns the facts written."""
        if sig != self.sig:
            self._rekey(keys_fn(), num, sym)
            self.sig = sig
        d = num - self.last
        if self.any_ang:
            d[:, self.ang] = (d[:, self.ang] + 180.0) % 360.0 - 180.0
        ch = np.abs(d) > self.tol
        if self.sym_slots:
            chs = sym != self.last_sym
            rows = np.flatnonzero(ch.any(axis=1) | chs.any(axis=1))
        else:
            chs = None
            rows = np.flatnonzero(ch.any(axis=1))
        if rows.size == 0:
            return 0
        changed: dict[int, list] = {r: [] for r in rows.tolist()}
        for r, c in zip(*np.nonzero(ch)):
            changed[int(r)].append(int(c))
        schanged: dict[int, list] = {}
        if chs is not None:
            for r, c in zip(*np.nonzero(chs)):
                schanged.setdefault(int(r), []).append(int(c))
        vals = num[rows].tolist()
        for (r, cols), row in zip(changed.items(), vals):
            self._modify(self.facts[r], [(self.num_b[c], row[c]) for c in cols],
                         [(self.sym_b[c], sym[r, c]) for c in schanged.get(r, ())])
        self.last[ch] = num[ch]
        if chs is not None:
            self.last_sym[chs] = sym[chs]
        return int(rows.size)

    def _modify(self, fact, nums: list[tuple[bytes, float]], syms: list[tuple[bytes, str]]):
        if self.mod is None:
            slots = {k.decode(): float(v) for k, v in nums}
            slots.update({k.decode(): clips.Symbol(v) for k, v in syms})
            fact.modify_slots(**slots)
            return
        lib, val, env, mod = _lib, self.val, self.cenv, self.mod
        lib.FMSetFact(mod, fact._fact)
        for name, v in nums:
            val.floatValue = lib.CreateFloat(env, v)
            lib.FMPutSlot(mod, name, val)
        for name, v in syms:
            val.lexemeValue = lib.CreateSymbol(env, str(v).encode())
            lib.FMPutSlot(mod, name, val)
        if lib.FMModify(mod) == _ffi.NULL:
            raise RuntimeError(f"CLIPS could not modify {fact}")

    def _rekey(self, keys: list[tuple], num: np.ndarray, sym: np.ndarray):
        old = {k: i for i, k in enumerate(self.keys)}
        if len(set(keys)) != len(keys):
            raise ValueError(f"{self.tpl.name}: duplicate keys in one cycle")
        wanted = set(keys)
        for k, i in old.items():
            if k not in wanted:
                if self.facts[i].exists:
                    self.facts[i].retract()
                _release(self.facts[i])
        facts, last, last_sym = [], num.copy(), sym.copy()
        for j, k in enumerate(keys):
            i = old.get(k, -1)
            if i >= 0:
                facts.append(self.facts[i])
                last[j] = self.last[i]
                last_sym[j] = self.last_sym[i]
            else:
                slots = {s: clips.Symbol(v) for s, v in zip(self.key_slots, k)}
                slots.update({s: float(v) for s, v in zip(self.num_slots, num[j].tolist())})
                slots.update({s: clips.Symbol(v) for s, v in zip(self.sym_slots, sym[j].tolist())})
                facts.append(self.tpl.assert_fact(**slots))
        self.keys, self.facts, self.last, self.last_sym = list(keys), facts, last, last_sym


def _col(d: Mapping, key: str, n: int, default=None, dtype=float) -> np.ndarray:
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


def _clean(a: np.ndarray) -> np.ndarray:
    """NaN and +-inf as +-BIG (CLIPS compares them badly)."""
    if np.isfinite(a).all():
        return a
    return np.nan_to_num(a, nan=BIG, posinf=BIG, neginf=-BIG)


class OODEngine:
    """One CLIPS environment deciding for every OOD-driven ship of a simulation."""

    def __init__(self, world: str = "open", extra_rule_files: Iterable[str | Path] = (),
                 builtin: bool = True, params: Mapping[str, float] | None = None,
                 resolution: Mapping[str, float] | float | None = None, avoidance: str | None = None,
                 air: bool = False):
        if world not in WORLD_RULE_FILES:
            raise UserError(f"world: unknown world {world!r} (expected one of {', '.join(WORLD_RULE_FILES)})")
        if avoidance is not None and avoidance not in AVOIDANCE:
            raise UserError(f"avoidance: unknown {avoidance!r} (expected one of {', '.join(AVOIDANCE)})")
        self.world = world
        params = dict(params or {})
        if world == "box" and avoidance == "colreg":
            params.setdefault("box_table", 0.0)  # COLREG instead of the crude table
        self.params = merge_params(params)
        self.resolution = merge_resolution(resolution)
        self.env = clips.Environment()
        self._cap = _Capture()
        self.env.add_router(self._cap)
        for r in list(self.env.routers()):
            if r.name == "python-logging-router":  # our capture replaces logging of CLIPS output
                r.delete()
        self.rule_files: dict[str, str] = {}  # rule name -> file that (last) defined it
        self.loaded_files: list[str] = []
        self._load(RULES_DIR / TEMPLATE_FILE, TEMPLATE_FILE)
        for name, value in self.params.items():
            self.env.build(f"(defglobal ?*{clips_global(name)}* = {value!r})")
        if builtin:
            for fname in world_rule_files(world, avoidance, air):
                self._load(RULES_DIR / fname, fname)
        for p in extra_rule_files:
            self._load(Path(p), str(p))
        self.env.reset()
        self._fast = _lib is not None
        if self._fast:
            self._cenv = self.env._env
            self._val = _ffi.new("CLIPSValue *")
        self._now = self.env.find_global("now")
        self._order_tpl = self.env.find_template("order")
        self._cmd_tpl = self.env.find_template("command")
        self._ships = _FactTable(self, "ship", ("id",), (
            "x", "y", "heading", "speed", "ordered-heading", "ordered-speed", "max-speed", "length",
            "tactical-diameter", "goal-x", "goal-y", "goal-bearing", "goal-range"), ("class", "has-goal"),
            {"heading", "ordered-heading", "goal-bearing"})
        self._contacts = _FactTable(self, "contact", ("own", "other"), (
            "range", "true-bearing", "rel-bearing", "target-angle", "cpa", "tcpa", "intercept-range",
            "other-heading", "other-speed"), ("other-class",),
            {"true-bearing", "rel-bearing", "target-angle", "other-heading"})
        self._shore = _FactTable(self, "shore", ("own",), (
            "ahead-range", "fwd-range", "fwd-rel-bearing") + _SHORE_RAY_SLOTS + ("nearest-range",), (),
            {"fwd-rel-bearing"})
        self._zones = _FactTable(self, "zone", ("own",), (
            "center-rel-bearing", "beacon-d-true-bearing", "beacon-f-true-bearing"), ("name",),
            {"center-rel-bearing", "beacon-d-true-bearing", "beacon-f-true-bearing"})
        self._box = _FactTable(self, "box", ("own",), ("heading", "ordered-heading"), ("kind", "cell"),
                               {"heading", "ordered-heading"})
        self._helos = _FactTable(self, "helo", ("id",), HELO_NUM, ("mode", "riding"),
                                 {"heading", "ordered-heading"})
        self._decks = _FactTable(self, "deck", ("helo", "ship"), DECK_NUM, ("class", "over"),
                                 {"bearing", "ship-heading", "astern-bearing", "intercept-heading"})
        self._missiles = _FactTable(self, "missile", ("id",), MISSILE_NUM, ("target", "phase"),
                                    {"heading", "target-bearing"})
        self._threats = _FactTable(self, "threat", ("own", "other"), ("range", "bearing", "elevation"), ("class",),
                                   {"bearing"})
        self._air_tables = (self._box, self._helos, self._decks, self._missiles, self._threats)
        self._tables = (self._ships, self._contacts, self._shore, self._zones) + self._air_tables
        self._air_tpls = [self.env.find_template(n) for n in ("air-order", "launch", "notice")]
        self.air_orders: list[AirOrder] = []  # this cycle's, read after decide()
        self.launches: list[Launch] = []
        self.notices: list[dict] = []
        self._ood = None
        self.cycles = 0
        self.rule_firings = 0  # cumulative
        self.last_firings = 0
        self.facts_written = 0  # cumulative slot-modified facts (a cost measure)

    # ------------------------------------------------------------------ loading
    def _load(self, path: Path, shown: str, raise_errors: bool = True) -> list[RuleProblem]:
        """Load one .clp file; CLIPS errors become UserError naming the file and line."""
        if not path.is_file():
            prob = [RuleProblem(shown, None, "rule file not found")]
            if raise_errors:
                raise UserError(str(prob[0]))
            return prob
        before = {r.name for r in self.env.rules()}
        self._cap.errors.clear()
        failed = False
        try:
            self.env.load(str(path))
        except clips.CLIPSError:
            failed = True
        text = "".join(self._cap.errors)
        self._cap.errors.clear()
        probs = _problems(text, {str(path): shown}) if failed else []
        if failed and not probs:
            probs = [RuleProblem(shown, None, "CLIPS could not load the file")]
        self._track_rule_files(before, shown)
        self.loaded_files.append(shown)
        if probs and raise_errors:
            more = f" (and {len(probs) - 1} more)" if len(probs) > 1 else ""
            raise UserError(f"{probs[0]}{more}")
        return probs

    def _track_rule_files(self, before: set[str], shown: str):
        text_cache = None
        for r in self.env.rules():
            if r.name not in before:
                self.rule_files[r.name] = shown
            elif self.rule_files.get(r.name) != shown:
                # redefined by a later file? CLIPS keeps one rule per name; check its source text
                if text_cache is None:
                    try:
                        text_cache = Path(shown).read_text(errors="replace") if Path(shown).is_file() \
                            else (RULES_DIR / shown).read_text(errors="replace")
                    except OSError:
                        text_cache = ""
                if re.search(r"\(defrule\s+(MAIN::)?" + re.escape(r.name) + r"[\s\"]", text_cache):
                    self.rule_files[r.name] = shown

    def load(self, path: str | Path):
        """Load another rule file now (e.g. from a console); a rule of the same name is replaced."""
        self._load(Path(path), str(path))

    # ------------------------------------------------------------------ writing facts
    def _ship_arrays(self, ships: Mapping) -> tuple[list[str], np.ndarray, np.ndarray]:
        ids = [str(i) for i in ships["id"]]
        n = len(ids)
        x, y = _col(ships, "x", n), _col(ships, "y", n)
        hdg = np.mod(_col(ships, "heading", n), 360.0)
        spd = _col(ships, "speed", n)
        has_goal = _col(ships, "has_goal", n, False, bool)
        gx, gy = _col(ships, "goal_x", n, 0.0), _col(ships, "goal_y", n, 0.0)
        if "goal_bearing" in ships and ships["goal_bearing"] is not None:
            gb, gr = _col(ships, "goal_bearing", n), _col(ships, "goal_range", n)
        else:  # plain geometry, done here once rather than in CLIPS
            dx, dy = gx - x, gy - y
            gb, gr = np.degrees(np.arctan2(dx, dy)), np.hypot(dx, dy)
        gb = np.where(has_goal, np.mod(gb, 360.0), 0.0)
        gr = np.where(has_goal, gr, BIG)
        num = np.column_stack((
            x, y, hdg, spd,
            np.mod(_col(ships, "ordered_heading", n, hdg), 360.0),
            _col(ships, "ordered_speed", n, spd),
            _col(ships, "max_speed", n, 30.0), _col(ships, "length", n, 180.0),
            _col(ships, "tactical_diameter", n, 1000.0), gx, gy, gb, gr))
        cls = ships.get("cls", ships.get("class"))
        cls = np.full(n, "OTHER", dtype=object) if cls is None else np.asarray(cls, dtype=object)
        if cls.ndim == 0:
            cls = np.full(n, cls.item(), dtype=object)
        sym = np.empty((n, 2), dtype=object)
        sym[:, 0] = [str(c) for c in cls]
        sym[:, 1] = np.where(has_goal, "yes", "no")
        return ids, _clean(num.astype(float)), sym

    def _sync(self, ships, contacts, shore, zones) -> tuple[list[str], np.ndarray]:
        ids, snum, ssym = self._ship_arrays(ships)
        n = len(ids)
        idt = tuple(ids)
        if idt != self._ships.sig:
            for i in ids:
                if not _ID_RE.match(i):
                    raise UserError(f"entity id {i!r}: must be one word without spaces, quotes or ()&|<~;?$")
        written = self._ships.sync(idt, lambda: [(i,) for i in ids], snum, ssym)
        ood = _col(ships, "ood", n, True, bool)
        self._ood = None if ood.all() else {i for i, k in zip(ids, ood) if k}
        if self._ood is not None:  # only OOD-driven ships look: no contacts/shore/zone for others
            contacts = self._subset(contacts, ood[np.asarray(contacts["own"], dtype=np.int64)]) \
                if contacts is not None and len(contacts.get("own", ())) else contacts
            shore = None if shore is None else {**shore, "valid": _col(shore, "valid", n, True, bool) & ood}
            zones = None if zones is None else {**zones, "valid": _col(zones, "valid", n, True, bool) & ood}

        if contacts is None or len(contacts.get("own", ())) == 0:
            if self._contacts.facts:
                self._contacts.retract_all()
        else:
            own = np.asarray(contacts["own"], dtype=np.int64)
            oth = np.asarray(contacts["other"], dtype=np.int64)
            m = own.shape[0]
            cnum = np.column_stack((
                _col(contacts, "range", m), np.mod(_col(contacts, "true_bearing", m), 360.0),
                np.mod(_col(contacts, "rel_bearing", m), 360.0),
                np.mod(_col(contacts, "target_angle", m), 360.0),
                _col(contacts, "cpa", m), _col(contacts, "tcpa", m),
                _col(contacts, "intercept_range", m, BIG),
                np.mod(_col(contacts, "other_heading", m, snum[oth, 2]), 360.0),
                _col(contacts, "other_speed", m, snum[oth, 3])))
            csym = np.empty((m, 1), dtype=object)
            oc = contacts.get("other_class")
            csym[:, 0] = ssym[oth, 0] if oc is None else [str(c) for c in oc]
            idarr = np.asarray(ids, dtype=object)
            written += self._contacts.sync(
                (idt, own.tobytes(), oth.tobytes()),
                lambda: list(zip(idarr[own].tolist(), idarr[oth].tolist())), _clean(cnum), csym)

        written += self._sync_per_ship(self._shore, shore, ids, idt, self._shore_arrays)
        written += self._sync_per_ship(self._zones, zones, ids, idt, self._zone_arrays)
        self.facts_written += written
        return ids, snum

    @staticmethod
    def _subset(d: Mapping, keep: np.ndarray) -> dict:
        """Rows `keep` of a dict of equal-length arrays (scalars and None pass through)."""
        m = keep.shape[0]
        return {k: (np.asarray(v)[keep] if v is not None and np.ndim(v) and len(v) == m else v)
                for k, v in d.items()}

    def _sync_per_ship(self, table, data, ids, idt, build) -> int:
        if data is None:
            if table.facts:
                table.retract_all()
            return 0
        n = len(ids)
        num, sym = build(data, n)
        valid = _col(data, "valid", n, True, bool)
        if valid.all():
            return table.sync(idt, lambda: [(i,) for i in ids], num, sym)
        sel = np.flatnonzero(valid)
        sel_ids = [ids[i] for i in sel]
        return table.sync((idt, valid.tobytes()), lambda: [(i,) for i in sel_ids], num[sel], sym[sel])

    @staticmethod
    def _shore_arrays(shore, n):
        if "clear" in shore:
            clear = np.asarray(shore["clear"], dtype=float).reshape(n, len(_SHORE_RAY_SLOTS))
        else:
            clear = np.column_stack([_col(shore, s.replace("-", "_"), n, BIG) for s in _SHORE_RAY_SLOTS])
        num = np.column_stack((
            _col(shore, "ahead_range", n, BIG), _col(shore, "fwd_range", n, BIG),
            np.mod(_col(shore, "fwd_rel_bearing", n, 0.0), 360.0), clear,
            _col(shore, "nearest_range", n, BIG)))
        return _clean(num), np.empty((n, 0), dtype=object)

    @staticmethod
    def _zone_arrays(zones, n):
        num = np.column_stack((
            (np.mod(_col(zones, "center_rel_bearing", n, 0.0) + 180.0, 360.0) - 180.0),
            np.mod(_col(zones, "beacon_d_true_bearing", n, 0.0), 360.0),
            np.mod(_col(zones, "beacon_f_true_bearing", n, 0.0), 360.0)))
        names = zones.get("name")
        sym = np.empty((n, 1), dtype=object)
        sym[:, 0] = "none" if names is None else [str(z) if str(z) else "none" for z in names]
        return _clean(num), sym

    def _sync_keyed(self, table: _FactTable, data: Mapping | None, keys: tuple[str, ...],
                    num: tuple[str, ...], sym: tuple[str, ...]) -> int:
        """One air fact table from a dict of arrays (keys: slot names with _ for -); None = no facts."""
        n = 0 if data is None else len(data[keys[0].replace("-", "_")])
        if n == 0:
            if table.facts:
                table.retract_all()
            return 0
        kcols = [[str(v) for v in data[k.replace("-", "_")]] for k in keys]
        for col in kcols:
            for v in col:
                if not _ID_RE.match(v):
                    raise UserError(f"entity id {v!r}: must be one word without spaces, quotes or ()&|<~;?$")
        kk = list(zip(*kcols))
        narr = np.column_stack([_col(data, k.replace("-", "_"), n) for k in num])
        ang = [i for i, k in enumerate(num) if k in table.ang_names]
        narr[:, ang] = np.mod(narr[:, ang], 360.0)
        sarr = np.empty((n, len(sym)), dtype=object)
        for j, k in enumerate(sym):
            v = data[k.replace("-", "_")]
            sarr[:, j] = [str(x) for x in (np.broadcast_to(np.asarray(v, dtype=object), (n,)))]
        return table.sync(tuple(kk), lambda: kk, _clean(narr.astype(float)), sarr)

    # ------------------------------------------------------------------ one cycle
    def decide(self, t: float, ships: Mapping[str, np.ndarray], contacts: Mapping | None = None,
               shore: Mapping | None = None, zones: Mapping | None = None,
               commands: Iterable[Mapping] = (), boxes: Mapping | None = None, helos: Mapping | None = None,
               decks: Mapping | None = None, missiles: Mapping | None = None,
               threats: Mapping | None = None) -> list[Order]:
        """Write this cycle's situation as facts, run the rules, return the orders that change
        a ship's ordered heading or speed (at most one per ship).  Air entities' orders, launches
        and notices of the cycle are left in `air_orders`, `launches` and `notices`."""
        self._now.value = float(t)
        ids, snum = self._sync(ships, contacts, shore, zones)
        self.facts_written += (
            self._sync_keyed(self._box, boxes, ("own",), ("heading", "ordered-heading"), ("kind", "cell"))
            + self._sync_keyed(self._helos, helos, ("id",), HELO_NUM, ("mode", "riding"))
            + self._sync_keyed(self._decks, decks, ("helo", "ship"), DECK_NUM, ("class", "over"))
            + self._sync_keyed(self._missiles, missiles, ("id",), MISSILE_NUM, ("target", "phase"))
            + self._sync_keyed(self._threats, threats, ("own", "other"), ("range", "bearing", "elevation"),
                               ("class",)))
        for c in commands:
            self._cmd_tpl.assert_fact(entity=clips.Symbol(str(c["entity"])),
                                      order=clips.Symbol(str(c["order"])),
                                      on=clips.Symbol(str(c.get("on") or "nil")),
                                      t=float(c.get("t", t)))
        self._cap.errors.clear()
        fired = self.env.run()
        if self._cap.errors:
            text = " ".join("".join(self._cap.errors).split())
            self._cap.errors.clear()
            raise UserError(f"CLIPS error while running the rules at t={t:g} s: {text}")
        self.cycles += 1
        self.last_firings = fired
        self.rule_firings += fired
        self._collect_air()
        return self._collect(ids, snum)

    def _collect_air(self) -> None:
        self.air_orders, self.launches, self.notices = [], [], []
        if _lib is not None and all(_lib.GetNextFactInTemplate(tp._ptr(), _ffi.NULL) == _ffi.NULL
                                    for tp in self._air_tpls):
            return
        flat = self.env.call("ood-take-air")
        opt = lambda v, none: math.nan if float(v) == none else float(v)  # noqa: E731
        k = 0
        while k < len(flat):
            tag = str(flat[k])
            if tag == "A":
                own, lvl, hdg, spd, alt, pit, tr, pr, mode, on, nr = flat[k + 1:k + 12]
                rules = [str(r) for r in flat[k + 12:k + 12 + nr]]
                why = str(flat[k + 12 + nr])
                k += 13 + nr
                self.air_orders.append(AirOrder(
                    str(own), opt(hdg, -1.0) if float(hdg) >= 0 else math.nan,
                    math.nan if float(spd) < 0 else float(spd), math.nan if float(alt) < 0 else float(alt),
                    opt(pit, -999.0), opt(tr, -999.0), opt(pr, -999.0),
                    None if str(mode) == "keep" else str(mode), None if str(on) == "nil" else str(on),
                    rules, why, int(lvl)))
            elif tag == "L":
                shooter, target, nr = flat[k + 1:k + 4]
                rules = [str(r) for r in flat[k + 4:k + 4 + nr]]
                self.launches.append(Launch(str(shooter), str(target), rules, str(flat[k + 4 + nr])))
                k += 5 + nr
            else:
                ent, kind, why = flat[k + 1:k + 4]
                self.notices.append({"entity": str(ent), "kind": str(kind), "why": str(why)})
                k += 4

    def _collect(self, ids: list[str], snum: np.ndarray) -> list[Order]:
        if _lib is not None and _lib.GetNextFactInTemplate(self._order_tpl._ptr(), _ffi.NULL) == _ffi.NULL:
            return []  # the usual quiet cycle: one C call
        flat = self.env.call("ood-take-orders")  # every order as one flat list, retracted in CLIPS
        best: dict[str, tuple] = {}
        k = 0
        while k < len(flat):
            ship, hdg, spd, pri, rule, nr = flat[k:k + 6]
            rules = [str(r) for r in flat[k + 6:k + 6 + nr]]
            why = str(flat[k + 6 + nr])
            k += 7 + nr
            if str(rule) != "nil" and str(rule) not in rules:
                rules.append(str(rule))
            ship = str(ship)
            if ship not in best or int(pri) > best[ship][0]:
                best[ship] = (int(pri), float(hdg), float(spd), rules, why)
        index = {s: i for i, s in enumerate(ids)}
        out = []
        for ship, (pri, hdg, spd, rules, why) in best.items():
            if self._ood is not None and ship not in self._ood:
                continue  # a ship on "fixed" behaviour takes no orders
            i = index.get(ship)
            ph, ps = (float(snum[i, 4]), float(snum[i, 5])) if i is not None else (math.nan, math.nan)
            hdg = ph if hdg < 0.0 else hdg % 360.0
            spd = ps if spd < 0.0 else spd
            if i is not None and abs((hdg - ph + 180.0) % 360.0 - 180.0) < _HEADING_EPS \
                    and abs(spd - ps) < _SPEED_EPS:
                continue
            out.append(Order(ship, 0.0 if hdg >= 360.0 else hdg, spd, rules, why, ph, ps, pri))
        return out

    # ------------------------------------------------------------------ inspection
    def facts(self, template: str | None = None) -> list[str]:
        """Current facts as CLIPS text, optionally of one template."""
        facts = self.env.facts() if template is None else self.env.find_template(template).facts()
        out = []
        for f in facts:
            out.append(str(f))
            if not any(f._fact == g._fact for tbl in self._tables for g in tbl.facts):
                _release(f)  # a wrapper of our own for printing only
        return out

    def rules(self) -> list[tuple[str, str]]:
        """(rule name, file that defined it) for every rule, in definition order."""
        return [(r.name, self.rule_files.get(r.name, "?")) for r in self.env.rules()]

    def eval(self, expression: str):
        """Evaluate a CLIPS expression (tests, console)."""
        return self.env.eval(expression)

    def set_param(self, name: str, value: float):
        """Change one tunable number now (until the next reset)."""
        merge_params({name: value})
        self.env.find_global(clips_global(name.replace("-", "_"))).value = float(value)

    def drain_output(self) -> list[str]:
        """What rules printed to stdout since the last call."""
        out, self._cap.output[:] = "".join(self._cap.output), []
        return out.splitlines()

    def close(self):
        """Release what we hold in the CLIPS environment (called when the engine is collected)."""
        for tbl in getattr(self, "_tables", ()):
            tbl.dispose()
        self._tables = ()

    def __del__(self):
        try:
            self.close()
        except Exception:  # pragma: no cover - interpreter shutdown
            pass

    def reset(self):
        """Back to the loaded rules with no facts and no memory."""
        self.env.reset()
        for tbl in self._tables:
            tbl.forget()

    # ------------------------------------------------------------------ workbench (issue 8)
    def rule_table(self) -> list["RuleInfo"]:
        """Every rule with its file, module, salience (value and expression) and doc string."""
        out = []
        for r in self.env.rules():
            text = str(r)
            m = _DEFRULE_RE.match(text)
            comment = " ".join(m.group(1).replace('\\"', '"').split()) if m and m.group(1) is not None else ""
            expr = _salience_expr(text[m.end():] if m else text)
            try:
                value = int(self.env.eval(expr)) if expr else 0
            except (clips.CLIPSError, TypeError, ValueError):
                value = None
            self._cap.errors.clear()
            out.append(RuleInfo(r.name, self.rule_files.get(r.name, "?"), str(r.module.name), value,
                                expr or "0", comment))
        return out

    def trace(self, rules: Iterable[str], on_fire) -> list[str]:
        """Watch firings of `rules` (names, or "all"): `on_fire(rule, [(fact index, fact text)...])` is
        called at each firing, before its actions run, with the facts its patterns matched."""
        wanted = list(rules)
        known = [n for n, _ in self.rules()]
        if "all" in wanted:
            self.env.eval("(watch rules)")  # rules loaded later are watched too
            names = known
        else:
            missing = [r for r in wanted if r not in known]
            if missing:
                raise UserError(f"trace: no rule named {missing[0]!r} (see `oodsim rules list`)")
            names = list(dict.fromkeys(wanted))
            for r in names:
                self.env.find_rule(r).watch_firings = True
        self._cap.fire_hook = lambda line: self._fired(line, on_fire)
        return names

    def _fired(self, line: str, on_fire) -> None:
        m = _FIRE_RE.match(line)
        if m is None:
            return
        facts = []
        for tok in m.group(2).split(","):
            tok = tok.strip()
            if tok.startswith("f-") and tok[2:].isdigit():
                text = self.env.eval(f'(if (fact-existp {tok[2:]}) then (ppfact {tok[2:]} nil) else "")')
                facts.append((int(tok[2:]), " ".join(str(text).split())))
        on_fire(m.group(1).split("::")[-1], facts)

    def untrace(self) -> None:
        """Stop tracing (see `trace`)."""
        self.env.eval("(unwatch rules)")
        self._cap.fire_hook = None
        if self._cap._line:
            self._cap.output.append(self._cap._line)
            self._cap._line = ""

    def console_eval(self, expression: str) -> tuple[str, bool]:
        """Evaluate one expression as the CLIPS prompt does: (what it printed and its value, or
        CLIPS's error message; True if it worked).  Facts Python owns that it retracted come back
        next cycle."""
        self._cap.errors.clear()
        ok, value = True, None
        try:
            value = self.env.eval(expression)
        except clips.CLIPSError as exc:
            ok, value = False, exc
        text = "".join(self._cap.output)
        self._cap.output[:] = []
        if not ok:
            err = "".join(self._cap.errors).strip() or str(value)
            text += ("\n" if text and not text.endswith("\n") else "") + err
        elif value is not None:
            text += _clips_text(value)
            if isinstance(value, clips.facts.Fact) and not any(
                    value._fact == g._fact for tbl in self._tables for g in tbl.facts):
                _release(value)
        self._cap.errors.clear()
        for tbl in self._tables:  # a Python-owned fact retracted (or replaced) at the prompt
            if any(not f.exists for f in tbl.facts):
                tbl.retract_all()
        return text.rstrip("\n"), ok


def check_rule_files(paths: Iterable[str | Path], world: str = "lake",
                     builtin: bool = True) -> list[RuleProblem]:
    """Load `paths` into a fresh engine after the templates (and built-ins); every problem found."""
    eng = OODEngine(world=world, builtin=builtin)
    probs: list[RuleProblem] = []
    for p in paths:
        probs += eng._load(Path(p), str(p), raise_errors=False)
    return probs
