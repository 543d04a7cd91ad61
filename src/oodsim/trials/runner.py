"""Run a single ship through a scripted manoeuvre and keep its history in preallocated arrays."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import units
from ..dynamics.ship import FleetParams, FleetState, step
from ..shipclass import ShipClass

HISTORY_FIELDS = ("t", "x", "y", "heading", "turned", "r", "speed", "rudder", "rpm", "roll")


@dataclass
class History:
    """Time histories of one ship: t (s), x/y (yd), heading (deg), turned (deg, unwrapped change),
    r (deg/s), speed (kt), rudder (deg), rpm, roll (deg)."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    turned: np.ndarray
    r: np.ndarray
    speed: np.ndarray
    rudder: np.ndarray
    rpm: np.ndarray
    roll: np.ndarray


class TrialShip:
    """One ship of a class, steady on 000 at `speed_kts`, stepped at `hz` with history recording."""

    def __init__(self, cls: ShipClass, speed_kts: float, hz: float, max_seconds: float):
        self.cls = cls
        self.params = FleetParams.from_classes([cls])
        self.state = FleetState.create(self.params, 0.0, 0.0, 0.0, speed_kts)
        # engine setting held through the manoeuvre, as in a sea trial (IMO MSC.137(76) 5.2)
        self.state.rpm_order[:] = self.state.n
        self.h = 1.0 / hz
        self.k = 0
        cap = int(np.ceil(max_seconds * hz)) + 2
        self._rows = np.zeros((cap, len(HISTORY_FIELDS)))
        self._turned = 0.0
        self._record()

    @property
    def t(self) -> float:
        return self.k * self.h  # t = k * dt: no accumulated drift

    def _record(self):
        s = self.state
        self._rows[self.k] = (self.t, s.x[0], s.y[0], s.heading[0], self._turned, s.r[0],
                              units.yds_to_kts(s.u[0]), s.rudder[0], s.n[0], s.roll[0])

    def advance(self):
        before = self.state.heading[0]
        step(self.state, self.params, self.h)
        self._turned += units.norm180(self.state.heading[0] - before)
        self.k += 1
        self._record()

    @property
    def turned(self) -> float:
        return self._turned

    def history(self) -> History:
        rows = self._rows[: self.k + 1]
        return History(*(rows[:, i].copy() for i in range(len(HISTORY_FIELDS))))


def crossing_time(t, values, level):
    """First time `values` reaches `level` (linear interpolation), or None."""
    idx = np.nonzero(values >= level)[0]
    if len(idx) == 0:
        return None
    i = idx[0]
    if i == 0:
        return float(t[0])
    f = (level - values[i - 1]) / (values[i] - values[i - 1])
    return float(t[i - 1] + f * (t[i] - t[i - 1]))


def value_at(t, series, when):
    """Series linearly interpolated at time `when`."""
    return float(np.interp(when, t, series))
