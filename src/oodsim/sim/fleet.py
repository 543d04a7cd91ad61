"""The surface fleet of a run: ids, classes and behaviours beside the dynamics arrays."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import units
from ..dynamics.ship import FleetParams, FleetState
from ..shipclass import load_class
from ..world.scenario import EntitySpec


@dataclass
class Fleet:
    """N surface ships: identity columns plus `params`/`state` arrays (row i = ship i)."""

    ids: list[str]
    classes: list[str]
    ood: np.ndarray  # bool: the CLIPS OOD decides for this ship ("fixed" ships hold course and speed)
    goal_x: np.ndarray  # yards; NaN without a goal
    goal_y: np.ndarray
    params: FleetParams
    state: FleetState
    max_speed: np.ndarray  # knots
    tactical_diameter: np.ndarray  # yards, at normal rudder

    @classmethod
    def from_specs(cls, specs: list[EntitySpec]) -> "Fleet":
        classes = [load_class(s.cls) for s in specs]
        params = FleetParams.from_classes(classes)
        state = FleetState.create(params, [s.x for s in specs], [s.y for s in specs],
                                  [s.heading for s in specs], [s.speed for s in specs])
        goal = np.array([s.goal if s.goal is not None else (np.nan, np.nan) for s in specs], dtype=float)
        return cls(ids=[s.id for s in specs], classes=[s.cls for s in specs],
                   ood=np.array([s.behavior == "ood" for s in specs], dtype=bool),
                   goal_x=goal[:, 0].copy(), goal_y=goal[:, 1].copy(), params=params, state=state,
                   max_speed=np.array([c.max_speed_kts for c in classes]),
                   tactical_diameter=np.array([c.tactical_diameter_yd for c in classes]))

    def __len__(self) -> int:
        return len(self.ids)

    @property
    def length(self) -> np.ndarray:
        return self.params.length_yd

    @property
    def beam(self) -> np.ndarray:
        return self.params.beam_yd

    @property
    def speed_kts(self) -> np.ndarray:
        return units.yds_to_kts(self.state.u)

    def goal_geometry(self):
        """True bearing (deg) and range (yd) from each ship to its goal (NaN without one)."""
        dx, dy = self.goal_x - self.state.x, self.goal_y - self.state.y
        with np.errstate(invalid="ignore"):
            return units.bearing_to(dx, dy), np.hypot(dx, dy)

    def order(self, i: int, heading: float | None, speed: float | None) -> None:
        """Give ship i an ordered heading and/or speed (the helmsman and lee helmsman obey)."""
        s = self.state
        if heading is not None:
            s.ordered_heading[i] = units.norm360(heading)
            s.rudder_order[i] = np.nan
            s.rudder_limit[i] = self.params.rudder_normal[i]
        if speed is not None:
            s.ordered_speed[i] = float(np.clip(speed, 0.0, self.max_speed[i]))
            s.rpm_order[i] = np.nan
