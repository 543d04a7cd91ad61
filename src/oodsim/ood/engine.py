"""The Officer of the Deck's CLIPS engine: one environment, its rule files, and the decision cycle.

`OODEngine` composes the parts of ood/ that touch clipspy: loading.py (rule files, problems with
file and line), sync.py (the situation as facts, modified in place beyond a deadband), tuning.py
(what may go unwritten), orders.py (reading orders back), workbench_support.py (trace, console)
and native.py (compiled slot writes, checked at start-up).  See docs/rules.md for the facts.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Mapping

import clips

from ..errors import UserError
from . import native
from .clipsapi import ffi as _ffi, lib as _lib
from .clipsapi import release as _release  # noqa: F401 - viewer/inspection.py imports it from here
from .colav import ColavClock, Planner, head_reach_host_function, plan_host_function
from .facts import Frame, check_layouts, to_frames
from .loading import (AIR_RULE_FILES, AVOIDANCE, RULES_DIR, TEMPLATE_FILE, WORLD_RULE_FILES, Capture,
                      RuleLoader, RuleProblem, world_rule_files)
from .native import FactWriter
from .orders import AirOrder, Launch, Order, OrderReader
from .params import clips_global, merge_params, merge_range_resolution, merge_resolution
from .quiet import load as load_quiet
from .sync import FactSync, FactTable
from .tuning import UNREAD_POSITION_YD, tune_quiet_contacts, tune_unread_positions
from .workbench_support import RuleInfo, WorkbenchSupport

__all__ = ["AIR_RULE_FILES", "AVOIDANCE", "MAX_FIRINGS_PER_CYCLE", "RULES_DIR", "TEMPLATE_FILE",
           "UNREAD_POSITION_YD", "WORLD_RULE_FILES", "AirOrder", "FactTable", "Launch", "OODEngine", "Order",
           "RuleInfo", "RuleProblem", "check_rule_files", "world_rule_files"]
MAX_FIRINGS_PER_CYCLE = 1_000_000  # more in one decision cycle: the rules loop (a clear error, not a hang)


class OODEngine(WorkbenchSupport):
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
        self._cap = Capture.install(self.env)
        self._loader = RuleLoader(self.env, self._cap)
        self.rule_files, self.loaded_files = self._loader.rule_files, self._loader.loaded_files
        self.planner = Planner(self.params, chart)  # colav-plan, the avoidance core (ood/colav.py)
        self.env.define_function(plan_host_function(self.planner), name="colav-plan")
        self.env.define_function(head_reach_host_function(self.planner), name="head-reach")
        self._clock = ColavClock(self.params["colav_replan"])
        self._builtin_rules = self._loader.load_world(
            world, avoidance, air, builtin, extra_rule_files, {clips_global(n): v for n, v in self.params.items()})
        check_layouts(self.env)  # the fact layouts Python writes against the deftemplates
        self.env.reset()
        self._fast = _lib is not None
        self._cenv = self.env._env if self._fast else None
        self._val = _ffi.new("CLIPSValue *") if self._fast else None
        self._now = self.env.find_global("now")
        self._cmd_tpl = self.env.find_template("command")
        load_quiet()
        FactWriter.load()
        self.native = self._fast and native.usable()  # compiled slot writes (checked once per process)
        self.sync = FactSync(self.env, self._cenv, self._val, self.resolution, self.range_resolution, self.native)
        self._orders = OrderReader(self.env, self._cenv)
        self.air_orders: list[AirOrder] = []  # this cycle's, read after decide()
        self.launches: list[Launch] = []
        self.notices: list[dict] = []
        self.quiet_contacts = quiet_contacts  # leave contacts no rule can match unwritten (ood/quiet.py)
        self._tune()  # sets positions_tracked, and quiet_reason: why the quiet gate is off (None: on)
        self._touched = True  # something but a decision cycle changed CLIPS since the last cycle
        self._now_ptr = None  # the ?*now* defglobal (looked up again whenever _touched)
        self.cycles = 0
        self.rule_firings = 0  # cumulative
        self.last_firings = 0
        self.facts_written = 0  # cumulative slot-modified facts (a cost measure)

    # ------------------------------------------------------------------ loading and tuning
    @property
    def _tables(self) -> tuple[FactTable, ...]:
        """Every fact table (tests read them)."""
        return self.sync.tables

    @property
    def _contacts(self) -> FactTable:
        """The contact facts' table (tests read it)."""
        return self.sync.contacts

    def load(self, path: str | Path):
        """Load another rule file now (e.g. from a console); a rule of the same name is replaced."""
        self._touched = True
        self._loader.load(Path(path), str(path))

    def _tune(self) -> None:
        """Deadbands for what the rules loaded now can read (ood/tuning.py)."""
        self.positions_tracked = tune_unread_positions(self.env, self.sync, self.resolution, self._positions_given)
        self.quiet_reason = tune_quiet_contacts(self.env, self._cenv, self.sync, self.quiet_contacts,
                                                self._builtin_rules)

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
            self._tune()
        self._set_now(float(t))
        ships, contacts, shore, zones = to_frames(ships, contacts, shore, zones)
        written = self.sync.surface(ships, contacts, shore, zones)
        self._clock.advance(self.env, float(t))
        written += self.sync.air(boxes, helos, decks, missiles, threats)
        self.facts_written += written
        self.planner.see(ships, contacts, t)
        self._assert_commands(commands, float(t))
        fired = self._run(float(t))
        if fired or commands or self.air_orders or self.launches or self.notices:
            # their facts are made only by a rule firing (or a command's)
            self.air_orders, self.launches, self.notices = self._orders.air()
        orders = self._orders.ships(ships, self.sync.ood) if fired or self._touched else []  # (orders: firings)
        self._touched = False
        return orders

    def _assert_commands(self, commands: Iterable[Mapping], t: float) -> None:
        """A `command` fact for each user command due now (t: when none is given)."""
        for c in commands:
            self._cmd_tpl.assert_fact(entity=clips.Symbol(str(c["entity"])),
                                      order=clips.Symbol(str(c["order"])),
                                      on=clips.Symbol(str(c.get("on") or "nil")),
                                      t=float(c.get("t", t)))

    def _run(self, t: float) -> int:
        """Run the rules and count the cycle; CLIPS errors and rules that never settle are UserErrors."""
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
        return fired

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

    def flush_quiet(self) -> None:
        """Write the quiet contacts too (for someone reading the facts: a console, `facts()`)."""
        self.facts_written += self.sync.flush_quiet()

    # ------------------------------------------------------------------ changing the environment
    def eval(self, expression: str):
        """Evaluate a CLIPS expression (tests, console)."""
        self._touched = True
        return self.env.eval(expression)

    def set_param(self, name: str, value: float):
        """Change one tunable number now (until the next reset)."""
        merge_params({name: value})
        self._touched = True
        self.env.find_global(clips_global(name.replace("-", "_"))).value = float(value)

    def reset(self):
        """Back to the loaded rules with no facts and no memory."""
        self._touched = True
        self._clock.forget()
        self.env.reset()
        self.sync.forget()

    def close(self):
        """Release what we hold in the CLIPS environment (called when the engine is collected)."""
        sync = getattr(self, "sync", None)
        if sync is not None:
            sync.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # pragma: no cover - interpreter shutdown
            pass


def check_rule_files(paths: Iterable[str | Path], world: str = "lake",
                     builtin: bool = True) -> list[RuleProblem]:
    """Load `paths` into a fresh engine after the templates (and built-ins); every problem found."""
    eng = OODEngine(world=world, builtin=builtin)
    probs: list[RuleProblem] = []
    for p in paths:
        probs += eng._loader.load(Path(p), str(p), raise_errors=False)
    return probs
