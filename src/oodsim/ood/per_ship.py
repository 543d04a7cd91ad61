"""Independent minds: every OOD-driven ship decides in a CLIPS environment of her own.

`PerShipEngines` offers `OODEngine.decide()`: it cuts each cycle's frames into every ship's share
(`ood/split.py`: her `ship` fact, her contacts as perceived, her `shore` and `zone` facts), runs her
engine on it, and merges the orders.  No rule can then read another ship's encounter, intent or
order.  Rows of air tables go by owner: a ship's `box` and `threat` rows and her commands to her
engine; helicopters, their decks, missiles in flight and the rest to one air engine (their rules
read only their own facts and the decks' geometry: splitting them changes nothing).
`make_engine("shared" | "per-ship", ...)` builds either; docs/architecture.md.
"""

from __future__ import annotations

from typing import Iterable, Mapping

import numpy as np

from ..errors import UserError
from .engine import OODEngine, Order
from .facts import SHIP, Frame, to_frames
from .split import FrameSplitter

ENGINES = ("shared", "per-ship")
_SHIP_TABLES = {"boxes": "own", "threats": "own"}  # air-side tables with rows owned by a ship
_AIR_TABLES = ("helos", "decks", "missiles")
_NO_SHIPS = Frame((), lambda: [], np.zeros((0, len(SHIP.num_slots))), [])


def make_engine(engines: str, **kwargs):
    """One OODEngine for all ships ("shared") or one per OOD-driven ship ("per-ship")."""
    if engines == "shared":
        return OODEngine(**kwargs)
    if engines == "per-ship":
        return PerShipEngines(**kwargs)
    raise UserError(f"engines: unknown {engines!r} (expected one of {', '.join(ENGINES)})")


def _rows(table: Mapping | None, keep: np.ndarray) -> Mapping | None:
    """The rows of a dict of arrays where `keep` holds (scalars stay; None when no row is kept)."""
    if table is None or not keep.any():
        return None
    return {k: v if np.ndim(v) == 0 else np.asarray(v)[keep] for k, v in table.items()}


class PerShipEngines:
    """OODEngine's decide() over one engine per OOD-driven ship (and one for air entities)."""

    def __init__(self, **engine_kwargs):
        self._kwargs = engine_kwargs
        self._spare: OODEngine | None = OODEngine(**engine_kwargs)  # loads the rules now: errors before a run
        self.params = self._spare.params
        self.engines: dict[str, OODEngine] = {}
        self._air: OODEngine | None = None
        self._trace = None  # (rules, on_fire) for engines made later
        self._retired = [0, 0]  # rule firings and facts written of engines dropped
        self._splitter = FrameSplitter()
        self.air_orders, self.launches, self.notices = [], [], []

    def _new(self) -> OODEngine:
        eng, self._spare = self._spare, None
        if eng is None:
            eng = OODEngine(**self._kwargs)
            if self._trace is not None:
                eng.trace(*self._trace)
        return eng

    def _all(self) -> list[OODEngine]:
        return list(self.engines.values()) + [e for e in (self._air, self._spare) if e is not None]

    @property
    def rule_firings(self) -> int:
        return self._retired[0] + sum(e.rule_firings for e in self._all())

    @property
    def facts_written(self) -> int:
        return self._retired[1] + sum(e.facts_written for e in self._all())

    def decide(self, t: float, ships, contacts=None, shore=None, zones=None, commands: Iterable[Mapping] = (),
               **air: Mapping | None) -> list[Order]:
        """OODEngine.decide for each ship on her share of the frames; the orders of all."""
        shares = self._splitter.split(*to_frames(ships, contacts, shore, zones))
        for sid in set(self.engines) - {sid for sid, _ in shares}:  # no longer OOD-driven (or gone)
            self._drop(sid)
        commands = list(commands)
        owners = {k: np.asarray(air[k][slot]) for k, slot in _SHIP_TABLES.items() if air.get(k) is not None}
        orders, self.air_orders, self.launches, self.notices = [], [], [], []
        for sid, frames in shares:
            eng = self.engines.get(sid)
            if eng is None:
                eng = self.engines[sid] = self._new()
            mine = {k: _rows(air[k], who == sid) for k, who in owners.items()}
            orders += eng.decide(t, *frames, commands=[c for c in commands if str(c["entity"]) == sid], **mine)
            self._gather(eng)
        rest = {k: air.get(k) for k in _AIR_TABLES}
        for k, who in owners.items():
            rest[k] = _rows(air[k], ~np.isin(who, list(self.engines)))
        rest_commands = [c for c in commands if str(c["entity"]) not in self.engines]
        if self._air is not None or rest_commands or any(v is not None for v in rest.values()):
            self._air = self._air or self._new()
            orders += self._air.decide(t, _NO_SHIPS, commands=rest_commands, **rest)
            self._gather(self._air)
        return orders

    def _gather(self, eng: OODEngine) -> None:
        self.air_orders += eng.air_orders
        self.launches += eng.launches
        self.notices += eng.notices

    def _drop(self, sid: str) -> None:
        eng = self.engines.pop(sid)
        self._retired[0] += eng.rule_firings
        self._retired[1] += eng.facts_written
        eng.close()

    # ------------------------------------------------------------------ what a run reads besides decide
    def rules(self) -> list[tuple[str, str]]:
        """(rule name, file) as every engine has them (they load the same files)."""
        return self._all()[0].rules()

    def trace(self, rules, on_fire) -> list[str]:
        """OODEngine.trace in every engine, and in those made later."""
        names = [e.trace(rules, on_fire) for e in self._all()][0]
        self._trace = (list(rules), on_fire)
        return names

    def untrace(self) -> None:
        self._trace = None
        for e in self._all():
            e.untrace()

    def close(self) -> None:
        for e in self._all():
            e.close()
