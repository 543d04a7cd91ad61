"""The Officer of the Deck's CLIPS engine: with ood/native.py (compiled slot writes through CLIPS's
C API), the only code in oodsim that touches clipspy.

`OODEngine` owns one `clips.Environment`.  It loads rules/templates.clp, then the world's rule
files in a fixed order, then user rule files; each decision cycle it writes the sensing arrays
into facts (modified in place, only slots that moved beyond a small deadband), runs the engine
and returns at most one `Order` per ship.  See docs/rules.md for the fact interface.
"""

from __future__ import annotations

import inspect
import itertools
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

import clips
import numpy as np

from ..errors import UserError
from .facts import (ALL_ROWS, BOX, CONTACT, DECK, HELO, MISSILE, SHIP, SHORE, THREAT, ZONE, Frame, Layout,
                    carry_rows, changed_cells, changed_cells4, keyed_frame, match_sorted, to_frames)
from .colav import ColavClock, Planner, plan_host_function
from .native import FactWriter, PairReader
from .params import clips_global, merge_params, merge_range_resolution, merge_resolution
from .quiet import READ_BACK, QuietContacts, soundness
from .quiet import load as load_quiet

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
_ID_RE = re.compile(r'^[^\s()"&|<~;?$]+$')
_PROBLEM_RE = re.compile(r"\[([A-Z]+[0-9]+)\]\s+(.*?), Line (\d+):\s+(.*?)(?:\n\s*\n|\Z)", re.S)
# A rule or function reads a position when it names slot x or y in a pattern, `?f:x`, or calls
# fact-slot-value (any slot: counted as a read).  No built-in rule does.
_READS_POSITION = re.compile(r"\((?:x|y)[\s)]|\?[\w-]+:(?:x|y)\b|fact-slot-value")
MAX_FIRINGS_PER_CYCLE = 1_000_000  # more in one decision cycle: the rules loop (a clear error, not a hang)
UNREAD_POSITION_YD = 500.0  # ship x/y that no loaded rule reads are rewritten only this far apart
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


_NONE = (np.empty((0, 0)), np.empty((0, 0)), np.empty((2, 0)), np.empty(0, dtype=bool), ALL_ROWS)  # no rows to compare


def _gather(items: list, src: np.ndarray) -> list:
    """[items[i] if i >= 0 else None for i in src] through an object array (a big fleet's contact list
    is re-gathered whenever contacts come and go: tens of thousands of rows a cycle)."""
    pool = np.fromiter(itertools.chain(items, (None,)), dtype=object, count=len(items) + 1)
    return pool[src].tolist()  # src -1 -> the None at the end


class _FactTable:
    """The facts of one deftemplate, one per key, rewritten in place slot by slot (deadband)."""

    def __init__(self, eng: "OODEngine", layout: Layout):
        self.cenv = eng._cenv if eng._fast else None
        self.val = eng._val if eng._fast else None
        self.layout = layout
        self.tpl = eng.env.find_template(layout.template)
        self.key_slots, self.num_slots, self.sym_slots = layout.key_slots, layout.num_slots, layout.sym_slots
        self.num_b = [s.encode() for s in self.num_slots]
        self.sym_b = [s.encode() for s in self.sym_slots]
        per_range = eng.range_resolution if self.num_slots[:1] == ("range",) else {}
        self.tol = np.array([[eng.resolution.get(s, 0.0) for s in self.num_slots],  # changed_cells' tolerances
                             [per_range.get(s, 0.0) for s in self.num_slots]], dtype=float)
        self.ang = np.array([s in layout.angle_slots for s in self.num_slots], dtype=bool)
        self.ang_names = set(layout.angle_slots)
        # One FactModifier per template: CLIPS 6.4's FMSetFact miscounts memory when one modifier
        # switches between templates with different slot counts (clipspy shares one per env).
        self.mod = _lib.CreateFactModifier(eng._cenv, _ffi.NULL) if eng._fast else None
        self.builder = _lib.CreateFactBuilder(eng._cenv, layout.template.encode()) if eng._fast else None
        self.key_b = [k.encode() for k in self.key_slots]
        # numbers-only cycles (the usual change) and new facts: one compiled call each (ood/native.py)
        self.writer = FactWriter(eng._cenv, self.mod, self.builder, self.key_b + self.sym_b, self.num_b) \
            if eng._fast and FactWriter.available else None
        self.clear()

    def clear(self):
        """Forget every fact (the caller retracts them or resets the environment)."""
        self.sig = None
        self.keys: list[tuple] = []
        self.index: dict | None = {}  # key -> row (None: kept as codes, see _rekey_codes)
        self.codes: np.ndarray | None = None  # the facts' keys as the frames' codes, when they had them
        self.space = None
        self.sym_key = None  # the frames' sym_key while the symbols of kept rows are known unchanged
        self.store: list = []  # the facts' clipspy wrappers by slot (None: a free slot), ...
        self.free: list[int] = []
        self.slot = np.zeros(0, dtype=np.int64)  # ... and each row's slot: a re-key moves numbers, not objects
        self.ptrs = np.zeros(0, dtype=np.int64)  # the facts' C pointers (for the compiled writer)
        self.last = np.zeros((0, len(self.num_slots)))
        self.last_sym: list = []
        self.live = ALL_ROWS  # the rows the deadband test reads (quiet contacts: ood/quiet.py)

    @property
    def facts(self) -> list:
        """The facts' wrappers in row order."""
        store = self.store
        return [store[s] for s in self.slot.tolist()]

    def dispose(self):
        """Free the fact modifier (before the environment goes)."""
        if self.mod is not None:
            _lib.FMDispose(self.mod)
            self.mod = None
        if self.builder is not None:
            _lib.FBDispose(self.builder)
            self.builder = None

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

    def sync(self, frame: Frame | None) -> int:
        """Make the facts equal `frame` (None or empty: no facts); returns the facts written."""
        if not self.prepare(frame):
            return 0
        return self.apply(frame, changed_cells(frame.num, self.last, self.tol, self.ang))

    def prepare(self, frame: Frame | None) -> bool:
        """Retract everything for an empty frame (False), or re-key the facts to the frame's keys when
        they changed (True: the frame's cells are to be compared with `last`)."""
        if frame is None or frame.num.shape[0] == 0:
            if len(self.slot):
                self.retract_all()
            return False
        if frame.sig is not self.sig and frame.sig != self.sig:
            codes = None if frame.codes is None else frame.codes()
            if codes is not None and codes.shape[0] > 1 and not (codes[1:] > codes[:-1]).all():
                codes = None  # (a caller's pairs out of order)
            if codes is not None and self.codes is not None and (frame.space is self.space
                                                                 or frame.space == self.space):
                self._rekey_codes(frame, codes)
            else:
                self._rekey(list(frame.keys()), frame.num, frame.sym)
            self.codes = None if codes is None else codes.copy()
            self.space = frame.space
            self.sig = frame.sig
            self.sym_key = frame.sym_key
        return True

    def deadband(self, frame: Frame) -> tuple:
        """changed_cells' arguments for a prepared frame."""
        return frame.num, self.last, self.tol, self.ang, self.live

    def quiet(self, frame: Frame | None) -> bool:
        """No symbol of the frame changed (None: no facts); the numbers are checked apart."""
        return frame is None or frame.sym is self.last_sym or frame.sym == self.last_sym

    def apply(self, frame: Frame, cells: np.ndarray) -> int:
        """Write the changed cells (row * columns + column, from `changed_cells`) and changed symbols
        of a prepared frame; returns the facts written."""
        num, sym = frame.num, frame.sym
        same_sym = sym is self.last_sym or sym == self.last_sym
        if same_sym:
            if not cells.shape[0]:
                return 0  # the usual quiet cycle
            if self.writer is not None:
                written = self.writer.write(self.ptrs, cells, num)
                if written < 0:
                    raise RuntimeError(f"CLIPS could not modify {self.store[self.slot[-written - 1]]}")
                return written
            return self._write_cells(num, cells.tolist())
        changed: dict[int, list] = {}
        if cells.shape[0]:
            k = num.shape[1]
            for cell in cells.tolist():
                changed.setdefault(cell // k, []).append(cell % k)
        schanged: dict[int, list] = {}
        if not same_sym:
            for r, (new, old) in enumerate(zip(sym, self.last_sym)):
                if new != old:
                    schanged[r] = [c for c, (a, b) in enumerate(zip(new, old)) if a != b]
            self.last_sym = sym
        if not changed and not schanged:
            return 0
        rows = sorted(set(changed) | set(schanged))
        for r in rows:
            self._modify(self.store[self.slot[r]], [(self.num_b[c], float(num[r, c])) for c in changed.get(r, ())],
                         [(self.sym_b[c], sym[r][c]) for c in schanged.get(r, ())])
        return len(rows)

    def _write_cells(self, num: np.ndarray, cells: list) -> int:
        """Numbers only (the usual change): the cells come row by row, in order."""
        k, names, store, slot = num.shape[1], self.num_b, self.store, self.slot
        written, row, slots = 0, -1, []
        for cell in cells:
            r, c = divmod(cell, k)
            if r != row:
                if slots:
                    self._modify(store[slot[row]], slots, ())
                    written += 1
                row, slots = r, []
            slots.append((names[c], float(num[r, c])))
        self._modify(store[slot[row]], slots, ())
        return written + 1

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

    def _rekey(self, keys: list[tuple], num: np.ndarray, sym: list):
        """The set of facts changed: retract the gone, keep the staying (with what was last written to
        them), assert the new.  O(facts) in dict lookups and one numpy gather, whatever the fleet size."""
        old = self.index if self.index is not None else self._index_from_facts()
        index = {k: j for j, k in enumerate(keys)}
        if len(index) != len(keys):
            raise ValueError(f"{self.tpl.name}: duplicate keys in one cycle")
        src = np.fromiter((old.get(k, -1) for k in keys), dtype=np.int64, count=len(keys))
        gone = [i for k, i in old.items() if k not in index]
        self._carry(src, gone, num, sym, keys.__getitem__)
        self.keys, self.index = list(keys), index

    def _rekey_codes(self, frame: Frame, codes: np.ndarray):
        """_rekey for frames with codes: a sorted search of the new codes among the old, Python work
        only for the facts that come and go (the usual change in a big fleet: a few contacts a cycle)."""
        src = np.empty(len(codes), dtype=np.int64)
        stays = np.zeros(len(self.codes), dtype=np.bool_)
        match_sorted(self.codes, codes, src, stays)
        same_sym = frame.sym_key is not None and frame.sym_key is self.sym_key  # kept rows: the same symbols
        self._carry(src, np.flatnonzero(~stays).tolist(), frame.num, frame.sym, frame.key, same_sym)
        self.keys, self.index = [], None

    def _index_from_facts(self) -> dict:
        """key -> row read back from the facts (after code-keyed cycles, for a frame without codes)."""
        return {tuple(str(f[s]) for s in self.key_slots): i for i, f in enumerate(self.facts)}

    def _carry(self, src: np.ndarray, gone: list, num: np.ndarray, sym: list, key, same_sym: bool = False):
        """New rows j keep fact src[j] (>= 0, with what was last written to it) or get a new one
        (key(j)); the facts in `gone` are retracted.  same_sym: the kept rows' symbols are sym's (no
        gather of the old ones)."""
        added = np.flatnonzero(src < 0).tolist()
        for j in added:
            for v in key(j):
                if not _ID_RE.match(v):
                    raise UserError(f"entity id {v!r}: must be one word without spaces, quotes or ()&|<~;?$")
        store, free = self.store, self.free
        for s in self.slot[gone].tolist():
            f = store[s]
            if f.exists:
                f.retract()
            _release(f)
            store[s] = None
            free.append(s)
        last = np.empty_like(num)
        slot = np.empty(len(src), dtype=np.int64)
        ptrs = np.empty(len(src), dtype=np.int64)
        carry_rows(src, num, self.last, self.slot, self.ptrs, last, slot, ptrs)
        last_sym = sym if same_sym else _gather(self.last_sym, src)
        if added:
            if self.writer is not None:  # one compiled call for all the new facts
                made = self.writer.assert_rows([tuple(key(j)) + tuple(str(v) for v in sym[j]) for j in added],
                                               num[added])
                ptrs[added] = made
                new = [clips.facts.TemplateFact(self.cenv, _ffi.cast("struct fact *", p))  # (retains it)
                       for p in made.tolist()]
            else:
                new = [self._assert(key(j), num[j].tolist(), sym[j]) for j in added]
            for j, f in zip(added, new):
                if free:
                    s = free.pop()
                    store[s] = f
                else:
                    s = len(store)
                    store.append(f)
                slot[j] = s
                last_sym[j] = sym[j]
        self.slot, self.last, self.last_sym, self.ptrs = slot, last, last_sym, ptrs

    def _assert(self, key: tuple, nums: list, syms: tuple):
        """Assert one fact (C fact builder, else clipspy's assert_fact); its clipspy wrapper."""
        if self.builder is None:
            slots = {s: clips.Symbol(v) for s, v in zip(self.key_slots, key)}
            slots.update({s: float(v) for s, v in zip(self.num_slots, nums)})
            slots.update({s: clips.Symbol(v) for s, v in zip(self.sym_slots, syms)})
            return self.tpl.assert_fact(**slots)
        lib, val, env, fb = _lib, self.val, self.cenv, self.builder
        for name, v in zip(self.key_b, key):
            val.lexemeValue = lib.CreateSymbol(env, v.encode())
            lib.FBPutSlot(fb, name, val)
        for name, v in zip(self.num_b, nums):
            val.floatValue = lib.CreateFloat(env, v)
            lib.FBPutSlot(fb, name, val)
        for name, v in zip(self.sym_b, syms):
            val.lexemeValue = lib.CreateSymbol(env, str(v).encode())
            lib.FBPutSlot(fb, name, val)
        fact = lib.FBAssert(fb)
        if fact == _ffi.NULL:
            raise RuntimeError(f"CLIPS could not assert a {self.tpl.name} fact for {key}")
        return clips.facts.TemplateFact(env, fact)


class OODEngine:
    """One CLIPS environment deciding for every OOD-driven ship of a simulation."""

    def __init__(self, world: str = "open", extra_rule_files: Iterable[str | Path] = (),
                 builtin: bool = True, params: Mapping[str, float] | None = None,
                 resolution: Mapping[str, float] | float | None = None, avoidance: str | None = None,
                 air: bool = False, quiet_contacts: bool = True, chart=None):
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
        self.range_resolution = merge_range_resolution(resolution)
        self._positions_given = isinstance(resolution, (int, float)) or bool({"x", "y"} & set(resolution or {}))
        self.env = clips.Environment()
        self._cap = _Capture()
        self.env.add_router(self._cap)
        for r in list(self.env.routers()):
            if r.name == "python-logging-router":  # our capture replaces logging of CLIPS output
                r.delete()
        self.rule_files: dict[str, str] = {}  # rule name -> file that (last) defined it
        self.loaded_files: list[str] = []
        self.planner = Planner(self.params, chart)  # colav-plan, the avoidance core (ood/colav.py)
        self.env.define_function(plan_host_function(self.planner), name="colav-plan")
        self._clock = ColavClock(self.params["colav_replan"])
        self._load(RULES_DIR / TEMPLATE_FILE, TEMPLATE_FILE)
        for name, value in self.params.items():
            self.env.build(f"(defglobal ?*{clips_global(name)}* = {value!r})")
        if builtin:
            for fname in world_rule_files(world, avoidance, air):
                self._load(RULES_DIR / fname, fname)
        self._builtin_rules = {r.name: str(r) for r in self.env.rules()} if builtin else {}
        for p in extra_rule_files:
            self._load(Path(p), str(p))
        self.env.reset()
        self._fast = _lib is not None
        if self._fast:
            self._cenv = self.env._env
            self._val = _ffi.new("CLIPSValue *")
        self._now = self.env.find_global("now")
        self._cmd_tpl = self.env.find_template("command")
        self._ships = _FactTable(self, SHIP)
        self._contacts = _FactTable(self, CONTACT)
        self._shore = _FactTable(self, SHORE)
        self._zones = _FactTable(self, ZONE)
        self._box = _FactTable(self, BOX)
        self._helos = _FactTable(self, HELO)
        self._decks = _FactTable(self, DECK)
        self._missiles = _FactTable(self, MISSILE)
        self._threats = _FactTable(self, THREAT)
        self._air_tables = (self._box, self._helos, self._decks, self._missiles, self._threats)
        self._tables = (self._ships, self._contacts, self._shore, self._zones) + self._air_tables
        self.air_orders: list[AirOrder] = []  # this cycle's, read after decide()
        self.launches: list[Launch] = []
        self.notices: list[dict] = []
        self._ood = None
        self._ood_sig = None
        self._ship_index = (None, {})  # (ship frame signature, id -> row), for collecting orders
        self._cells = np.empty(1024, dtype=np.int64)  # changed_cells4's output, grown as needed
        self._sync_key = None  # last cycle's frames, tables' `last` arrays and changed_cells4 arguments
        changed_cells4(self._cells, *(_NONE * 4))  # load the compiled code now, not in the first cycle
        none = np.zeros(0, dtype=np.int64)
        match_sorted(none, none, none, np.zeros(0, dtype=np.bool_))
        carry_rows(none, np.zeros((0, 1)), np.zeros((0, 1)), none, none, np.zeros((0, 1)), none, none)
        load_quiet()
        FactWriter.load()
        self._tune_unread_positions()
        self.quiet_contacts = quiet_contacts  # leave contacts no rule can match unwritten (ood/quiet.py)
        self._quiet: QuietContacts | None = None
        self.quiet_reason = "not yet tuned"  # why the gate is off (None: on)
        self._last_contacts: Frame | None = None  # the contact frame last written (for flush_quiet)
        self._tune_quiet_contacts()
        self._touched = True  # something but a decision cycle changed CLIPS since the last cycle
        self._now_ptr = None  # the ?*now* defglobal (looked up again whenever _touched)
        self._air_facts = False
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
        self._touched = True
        self._load(Path(path), str(path))

    # ------------------------------------------------------------------ writing facts
    def _sync(self, ships: Frame, contacts: Frame | None, shore: Frame | None, zones: Frame | None) -> int:
        """Write the surface picture; ships the OOD does not drive get no contact/shore/zone facts."""
        ood = ships.ood
        if ood is not None:
            sig = (ships.sig, ood.tobytes())
            if self._ood_sig != sig:
                self._ood_sig = sig
                self._ood = None if ood.all() else {k[0] for k, d in zip(ships.keys(), ood.tolist()) if d}
            if self._ood is not None:
                contacts = None if contacts is None else contacts.rows(ood[contacts.own])
                shore = None if shore is None else shore.rows(ood[shore.own])
                zones = None if zones is None else zones.rows(ood[zones.own])
        else:
            self._ood = None
        if self._quiet is not None and contacts is not None and len(contacts) and self._contacts.prepare(contacts):
            self._contacts.live = self._quiet.mark(contacts, self._contacts.last, ships, shore, zones)
        else:
            self._contacts.live = ALL_ROWS
        self._last_contacts = contacts
        return self._sync_tables((self._ships, ships), (self._contacts, contacts), (self._shore, shore),
                                 (self._zones, zones))

    def _sync_tables(self, a, b, c, d) -> int:
        """sync() of four (table, frame) pairs with one deadband kernel call for all of them."""
        (ta, fa), (tb, fb), (tc, fc), (td, fd) = a, b, c, d
        k = self._sync_key
        if (k is not None and fa is k[0] and fb is k[1] and fc is k[2] and fd is k[3] and ta.last is k[4]
                and tb.last is k[5] and tc.last is k[6] and td.last is k[7] and tb.live is k[10]):
            pa, pb, pc, pd = k[8]  # the same frames as last cycle, nothing re-keyed since: as prepared then
            args = k[9]
        else:
            pa, pb, pc, pd = ta.prepare(fa), tb.prepare(fb), tc.prepare(fc), td.prepare(fd)
            size = (4 + (fa.num.size if pa else 0) + (fb.num.size if pb else 0) + (fc.num.size if pc else 0)
                    + (fd.num.size if pd else 0))
            if size > self._cells.shape[0]:
                self._cells = np.empty(2 * size, dtype=np.int64)
            args = (self._cells, *(ta.deadband(fa) if pa else _NONE), *(tb.deadband(fb) if pb else _NONE),
                    *(tc.deadband(fc) if pc else _NONE), *(td.deadband(fd) if pd else _NONE))
            self._sync_key = (fa, fb, fc, fd, ta.last, tb.last, tc.last, td.last, (pa, pb, pc, pd), args, tb.live)
        cells = args[0]
        end = changed_cells4(*args)
        if end == 4 and ta.quiet(fa) and tb.quiet(fb) and tc.quiet(fc) and td.quiet(fd):
            return 0  # the usual cycle: no cell moved, no symbol changed
        written, k = 0, 4
        for t, f, ok, m in zip((ta, tb, tc, td), (fa, fb, fc, fd), (pa, pb, pc, pd), cells[:4].tolist()):
            if ok:
                written += t.apply(f, cells[k:k + m])
            k += m
        return written

    # ------------------------------------------------------------------ one cycle
    def decide(self, t: float, ships: Mapping | Frame, contacts: Mapping | Frame | None = None,
               shore: Mapping | Frame | None = None, zones: Mapping | Frame | None = None,
               commands: Iterable[Mapping] = (), boxes: Mapping | None = None, helos: Mapping | None = None,
               decks: Mapping | None = None, missiles: Mapping | None = None,
               threats: Mapping | None = None) -> list[Order]:
        """Write this cycle's situation as facts, run the rules, return the orders that change
        a ship's ordered heading or speed (at most one per ship).  Each table is a dict of arrays
        (see docs/rules.md) or a ready `Frame` (the simulation's fast path).  Air entities' orders,
        launches and notices of the cycle are left in `air_orders`, `launches` and `notices`."""
        if self._touched:  # a file or the console may have added rules that read positions or contacts
            self._tune_unread_positions()
            self._tune_quiet_contacts()
        self._set_now(float(t))
        ships, contacts, shore, zones = to_frames(ships, contacts, shore, zones)
        written = self._sync(ships, contacts, shore, zones)
        self._clock.advance(self.env, float(t))
        if boxes is not None or helos is not None or decks is not None or missiles is not None \
                or threats is not None or self._air_facts:
            written += sum(table.sync(keyed_frame(table.layout, data)) for table, data in (
                (self._box, boxes), (self._helos, helos), (self._decks, decks), (self._missiles, missiles),
                (self._threats, threats)))
            self._air_facts = any(t.facts for t in self._air_tables)
        self.facts_written += written
        self.planner.see(ships, contacts, t)
        for c in commands:
            self._cmd_tpl.assert_fact(entity=clips.Symbol(str(c["entity"])),
                                      order=clips.Symbol(str(c["order"])),
                                      on=clips.Symbol(str(c.get("on") or "nil")),
                                      t=float(c.get("t", t)))
        self._cap.errors.clear()
        fired = self.run_rules()
        if self._cap.errors:
            text = " ".join("".join(self._cap.errors).split())
            self._cap.errors.clear()
            raise UserError(f"CLIPS error while running the rules at t={t:g} s: {text}")
        if fired >= MAX_FIRINGS_PER_CYCLE:
            raise UserError(f"the rules did not settle at t={t:g} s: {fired:,} firings in one decision cycle "
                            "(two rules undoing each other's work?)")
        self.cycles += 1
        self.last_firings = fired
        self.rule_firings += fired
        if fired or commands or self.air_orders or self.launches or self.notices:
            self._collect_air()  # their facts are made only by a rule firing (or a command's)
        orders = self._collect(ships) if fired or self._touched else []  # (orders too come from firings)
        self._touched = False
        return orders

    def _tune_unread_positions(self) -> None:
        """Ship x/y deadband: the resolution's when a loaded rule or function reads a position or the
        caller gave x/y a resolution (or one number for all), else UNREAD_POSITION_YD.  A ship fact
        rewritten for a 25-yd move re-fires every rule that matches it (transit-goal-steer's intent
        and the choice among intents): a fifth of a 1,000-ship fleet's CPU time."""
        text = "\n".join(str(c) for c in itertools.chain(self.env.rules(), self.env.functions()))
        read = self._positions_given or _READS_POSITION.search(text) is not None
        tab = self._ships
        for slot in ("x", "y"):
            c = tab.num_slots.index(slot)
            tab.tol[0, c] = self.resolution.get(slot, 0.0) if read else max(UNREAD_POSITION_YD,
                                                                               self.resolution.get(slot, 0.0))
        self.positions_tracked = read  # x/y written to their resolution

    def _tune_quiet_contacts(self) -> None:
        """Turn the quiet-contact gate on when the loaded rules allow it (quiet.soundness), with the
        risk flag's limits as CLIPS has them now."""
        self._quiet = None
        tab = self._contacts
        if not self.quiet_contacts:
            self.quiet_reason = "turned off"
        elif tab.writer is None:
            self.quiet_reason = "no compiled fact writer"
        else:
            self.quiet_reason = soundness({r.name: str(r) for r in self.env.rules()},
                                          {f.name: str(f) for f in self.env.functions()}, self._builtin_rules)
        if self.quiet_reason is None:
            limits = {}
            for name in ("act-range", "cpa-risk", "tcpa-act", "goal-slow-range"):
                g = self.env.find_global(name)
                if g is None or not isinstance(g.value, (int, float)):
                    self.quiet_reason = f"no number ?*{name}*"
                    return
                limits[name] = float(g.value)
            goal_tol = float(self._ships.tol[0, self._ships.num_slots.index("goal-range")])
            self._quiet = QuietContacts(PairReader(self._cenv, tab.writer, READ_BACK), limits, tab.tol,
                                        goal_tol)

    def flush_quiet(self) -> None:
        """Write the quiet contacts too (for someone reading the facts: a console, `facts()`); they
        match no rule, so nothing fires."""
        frame, tab = self._last_contacts, self._contacts
        if self._quiet is not None and frame is not None and len(frame) and tab.live is not ALL_ROWS:
            self.facts_written += tab.apply(frame, changed_cells(frame.num, tab.last, tab.tol, tab.ang))

    def run_rules(self) -> int:
        """Run the agenda to the end (CLIPS `run`, at most MAX_FIRINGS_PER_CYCLE); returns the rules fired."""
        return _lib.Run(self._cenv, MAX_FIRINGS_PER_CYCLE) if self._fast else self.env.run(MAX_FIRINGS_PER_CYCLE)

    def _set_now(self, t: float) -> None:
        """?*now* = t (the global looked up again after anything but a decision cycle touched CLIPS:
        a user file or console may redefine it)."""
        if not self._fast:
            self._now.value = t
            return
        ptr = self._now_ptr
        if ptr is None or self._touched:
            ptr = self._now_ptr = _lib.FindDefglobal(self._cenv, b"now")
            if ptr == _ffi.NULL:
                self._now_ptr = None
                raise UserError("the rules no longer define ?*now* (templates.clp)")
        self._val.floatValue = _lib.CreateFloat(self._cenv, t)
        _lib.DefglobalSetValue(ptr, self._val)

    def _has_facts(self, template: bytes) -> bool:
        """Any fact of this template (one C lookup, one C call)?"""
        tpl = _lib.FindDeftemplate(self._cenv, template)
        return tpl != _ffi.NULL and _lib.GetNextFactInTemplate(tpl, _ffi.NULL) != _ffi.NULL

    def _collect_air(self) -> None:
        self.air_orders, self.launches, self.notices = [], [], []
        if self._fast and not any(self._has_facts(name) for name in (b"air-order", b"launch", b"notice")):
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

    def _collect(self, ships: Frame) -> list[Order]:
        if self._fast and not self._has_facts(b"order"):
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
        if self._ship_index[0] is not ships.sig:  # (the keys of 10,000 ships cost ms: kept per signature)
            self._ship_index = (ships.sig, {k[0]: i for i, k in enumerate(ships.keys())})
        index = self._ship_index[1]
        snum = ships.num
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
        self.flush_quiet()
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
        self._touched = True
        return self.env.eval(expression)

    def set_param(self, name: str, value: float):
        """Change one tunable number now (until the next reset)."""
        merge_params({name: value})
        self._touched = True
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
        self._touched = True
        self._last_contacts = None
        self._clock.tick = None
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
        self._touched = True
        self.flush_quiet()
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
