"""Orders read back from CLIPS after a cycle: one per ship (the highest intent level), and the air side's.

The rules leave `order`, `air-order`, `launch` and `notice` facts; the deffunctions ood-take-orders
and ood-take-air hand them over as one flat list each and retract them, so Python makes one call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .clipsapi import ffi, lib
from .facts import Frame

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


class OrderReader:
    """Takes one environment's orders after a run of the rules (`ships`, `air`)."""

    def __init__(self, env, cenv):
        self.env, self.cenv = env, cenv  # cenv None: clipspy's API only (no quick "any facts?" test)
        self._ship_index = (None, {})  # (ship frame signature, id -> row), for collecting orders

    def has_facts(self, template: bytes) -> bool:
        """Any fact of this template (one C lookup, one C call)?"""
        tpl = lib.FindDeftemplate(self.cenv, template)
        return tpl != ffi.NULL and lib.GetNextFactInTemplate(tpl, ffi.NULL) != ffi.NULL

    def air(self) -> tuple[list[AirOrder], list[Launch], list[dict]]:
        """The air orders, launches and notices the rules made (retracted in CLIPS)."""
        air_orders, launches, notices = [], [], []
        if self.cenv is not None and not any(self.has_facts(name) for name in (b"air-order", b"launch", b"notice")):
            return air_orders, launches, notices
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
                air_orders.append(AirOrder(
                    str(own), opt(hdg, -1.0) if float(hdg) >= 0 else math.nan,
                    math.nan if float(spd) < 0 else float(spd), math.nan if float(alt) < 0 else float(alt),
                    opt(pit, -999.0), opt(tr, -999.0), opt(pr, -999.0),
                    None if str(mode) == "keep" else str(mode), None if str(on) == "nil" else str(on),
                    rules, why, int(lvl)))
            elif tag == "L":
                shooter, target, nr = flat[k + 1:k + 4]
                rules = [str(r) for r in flat[k + 4:k + 4 + nr]]
                launches.append(Launch(str(shooter), str(target), rules, str(flat[k + 4 + nr])))
                k += 5 + nr
            else:
                ent, kind, why = flat[k + 1:k + 4]
                notices.append({"entity": str(ent), "kind": str(kind), "why": str(why)})
                k += 4
        return air_orders, launches, notices

    def ships(self, ships: Frame, ood: set | None) -> list[Order]:
        """Each ship's winning order where it changes her ordered heading or speed (None `ood`: every
        ship takes orders, else only those in it)."""
        if self.cenv is not None and not self.has_facts(b"order"):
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
            if ood is not None and ship not in ood:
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
