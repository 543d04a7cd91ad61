"""Fact synchronisation: the situation's arrays become CLIPS facts, modified in place slot by slot.

A `FactTable` keeps one deftemplate's facts, one per key, and rewrites only the slots that moved
beyond a deadband (`changed_cells`).  It writes through the compiled writer (ood/native.py) when
that is safe, else clipspy's cffi calls, else clipspy's Python API: the same facts every way.
`FactSync` holds the tables of one engine and writes a cycle's surface and air pictures.
"""

from __future__ import annotations

import itertools
import re
from typing import Mapping

import clips
import numpy as np

from ..errors import UserError
from .clipsapi import ffi as _ffi, lib as _lib, release
from .facts import (ALL_ROWS, BOX, CONTACT, DECK, HELO, MISSILE, SHIP, SHORE, THREAT, ZONE, Frame, Layout,
                    carry_rows, changed_cells, changed_cells4, keyed_frame, match_sorted)
from .native import FactWriter
from .quiet import QuietContacts

_ID_RE = re.compile(r'^[^\s()"&|<~;?$]+$')
_NONE = (np.empty((0, 0)), np.empty((0, 0)), np.empty((2, 0)), np.empty(0, dtype=bool), ALL_ROWS)  # no rows to compare


def _gather(items: list, src: np.ndarray) -> list:
    """[items[i] if i >= 0 else None for i in src] through an object array (a big fleet's contact list
    is re-gathered whenever contacts come and go: tens of thousands of rows a cycle)."""
    pool = np.fromiter(itertools.chain(items, (None,)), dtype=object, count=len(items) + 1)
    return pool[src].tolist()  # src -1 -> the None at the end


class FactTable:
    """The facts of one deftemplate, one per key, rewritten in place slot by slot (deadband)."""

    def __init__(self, env, cenv, val, layout: Layout, resolution: Mapping[str, float],
                 range_resolution: Mapping[str, float], native: bool):
        self.cenv, self.val = cenv, val  # C environment and a scratch CLIPSValue (None: clipspy's API)
        fast = cenv is not None
        self.layout = layout
        self.tpl = env.find_template(layout.template)
        self.key_slots, self.num_slots, self.sym_slots = layout.key_slots, layout.num_slots, layout.sym_slots
        self.num_b = [s.encode() for s in self.num_slots]
        self.sym_b = [s.encode() for s in self.sym_slots]
        per_range = range_resolution if self.num_slots[:1] == ("range",) else {}
        self.tol = np.array([[resolution.get(s, 0.0) for s in self.num_slots],  # changed_cells' tolerances
                             [per_range.get(s, 0.0) for s in self.num_slots]], dtype=float)
        self.ang = np.array([s in layout.angle_slots for s in self.num_slots], dtype=bool)
        self.ang_names = set(layout.angle_slots)
        # One FactModifier per template: CLIPS 6.4's FMSetFact miscounts memory when one modifier
        # switches between templates with different slot counts (clipspy shares one per env).
        self.mod = _lib.CreateFactModifier(cenv, _ffi.NULL) if fast else None
        self.builder = _lib.CreateFactBuilder(cenv, layout.template.encode()) if fast else None
        self.key_b = [k.encode() for k in self.key_slots]
        # numbers-only cycles (the usual change) and new facts: one compiled call each (ood/native.py)
        self.writer = FactWriter(cenv, self.mod, self.builder, self.key_b + self.sym_b, self.num_b) \
            if fast and native else None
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
            release(f)
        self.clear()

    def forget(self):
        """The environment was reset (facts gone): release our wrappers."""
        for f in self.facts:
            release(f)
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
            release(f)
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




class FactSync:
    """The fact tables of one engine: the surface picture every cycle, the air picture when there is one."""

    def __init__(self, env, cenv, val, resolution: Mapping[str, float], range_resolution: Mapping[str, float],
                 native: bool):
        def table(layout: Layout) -> FactTable:
            return FactTable(env, cenv, val, layout, resolution, range_resolution, native)
        self.ships, self.contacts, self.shore, self.zones = table(SHIP), table(CONTACT), table(SHORE), table(ZONE)
        self.air_tables = tuple(table(layout) for layout in (BOX, HELO, DECK, MISSILE, THREAT))
        self.tables = (self.ships, self.contacts, self.shore, self.zones) + self.air_tables
        self.ood: set | None = None  # the OOD-driven ships' ids (None: every ship)
        self._ood_sig = None
        self.quiet: QuietContacts | None = None  # the quiet-contact gate (ood/tuning.py turns it on)
        self.last_contacts: Frame | None = None  # the contact frame last written (for flush_quiet)
        self._cells = np.empty(1024, dtype=np.int64)  # changed_cells4's output, grown as needed
        self._sync_key = None  # last cycle's frames, tables' `last` arrays and changed_cells4 arguments
        self._air_facts = False
        changed_cells4(self._cells, *(_NONE * 4))  # load the compiled code now, not in the first cycle
        none = np.zeros(0, dtype=np.int64)
        match_sorted(none, none, none, np.zeros(0, dtype=np.bool_))
        carry_rows(none, np.zeros((0, 1)), np.zeros((0, 1)), none, none, np.zeros((0, 1)), none, none)

    def surface(self, ships: Frame, contacts: Frame | None, shore: Frame | None, zones: Frame | None) -> int:
        """Write the surface picture; ships the OOD does not drive get no contact/shore/zone facts."""
        ood = ships.ood
        if ood is not None:
            sig = (ships.sig, ood.tobytes())
            if self._ood_sig != sig:
                self._ood_sig = sig
                self.ood = None if ood.all() else {k[0] for k, d in zip(ships.keys(), ood.tolist()) if d}
            if self.ood is not None:
                contacts = None if contacts is None else contacts.rows(ood[contacts.own])
                shore = None if shore is None else shore.rows(ood[shore.own])
                zones = None if zones is None else zones.rows(ood[zones.own])
        else:
            self.ood = None
        if self.quiet is not None and contacts is not None and len(contacts) and self.contacts.prepare(contacts):
            self.contacts.live = self.quiet.mark(contacts, self.contacts.last, ships, shore, zones)
        else:
            self.contacts.live = ALL_ROWS
        self.last_contacts = contacts
        return self._sync_tables((self.ships, ships), (self.contacts, contacts), (self.shore, shore),
                                 (self.zones, zones))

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

    def air(self, boxes, helos, decks, missiles, threats) -> int:
        """Write the air picture (dicts of arrays; None: no rows) when it has or had facts."""
        if boxes is None and helos is None and decks is None and missiles is None and threats is None \
                and not self._air_facts:
            return 0
        written = sum(table.sync(keyed_frame(table.layout, data))
                      for table, data in zip(self.air_tables, (boxes, helos, decks, missiles, threats)))
        self._air_facts = any(t.facts for t in self.air_tables)
        return written

    def flush_quiet(self) -> int:
        """Write the quiet contacts too (for someone reading the facts: a console, `facts()`); they
        match no rule, so nothing fires.  Returns the facts written."""
        frame, tab = self.last_contacts, self.contacts
        if self.quiet is not None and frame is not None and len(frame) and tab.live is not ALL_ROWS:
            return tab.apply(frame, changed_cells(frame.num, tab.last, tab.tol, tab.ang))
        return 0

    def owns(self, fact) -> bool:
        """`fact` (a clipspy wrapper) is one of the facts these tables keep."""
        return any(fact._fact == g._fact for tbl in self.tables for g in tbl.facts)

    def forget(self) -> None:
        """The environment was reset (facts gone): release our wrappers."""
        self.last_contacts = None
        for tbl in self.tables:
            tbl.forget()

    def close(self) -> None:
        """Free the fact modifiers and builders (before the environment goes)."""
        for tbl in self.tables:
            tbl.dispose()
