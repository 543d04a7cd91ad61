"""Scripted behaviour of ships the OOD does not drive: `port-turn` holds course and speed like
`fixed`, then turns once to port by `turn_deg` at `turn_at` s or when the nearest other surface ship
is within `turn_range` yd, whichever comes first (a non-cooperating target for evaluation)."""

from __future__ import annotations

import numpy as np

from ..units import norm360


class PortTurns:
    """The fleet's port-turn ships and whether each has turned yet."""

    def __init__(self, fleet, specs):
        rows = [(i, s) for i, s in enumerate(specs) if s.behavior == "port-turn"]
        self.fleet = fleet
        self.index = [i for i, _ in rows]
        self.at = [np.inf if s.turn_at is None else s.turn_at for _, s in rows]
        self.range = [-np.inf if s.turn_range is None else s.turn_range for _, s in rows]
        self.deg = [s.turn_deg for _, s in rows]
        self.done = [False] * len(rows)

    def __bool__(self) -> bool:
        return not all(self.done)

    def apply(self, sim) -> None:
        """Order the turn of every ship whose trigger has come (time, or range to the nearest ship)."""
        pic, _ = sim.surface_picture()
        for k, i in enumerate(self.index):
            if self.done[k]:
                continue
            others = np.arange(len(pic["ids"])) != i
            rng = float(np.hypot(pic["x"][others] - pic["x"][i], pic["y"][others] - pic["y"][i]).min()) \
                if others.any() else np.inf
            if sim.t < self.at[k] - 1e-9 and rng > self.range[k]:
                continue
            s = self.fleet.state
            prev = float(s.heading[i])
            self.fleet.order(i, norm360(prev - self.deg[k]), None)
            self.done[k] = True
            sim.emit({"t": round(sim.t, 3), "entity": self.fleet.ids[i], "kind": "scripted-turn",
                      "behavior": "port-turn", "heading": round(float(s.ordered_heading[i]), 1),
                      "prev_heading": round(prev, 1), "range_yd": round(rng, 1),
                      "why": f"port-turn: {self.deg[k]:g}° to port at t={sim.t:.0f} s, nearest ship {rng:,.0f} yd"})
