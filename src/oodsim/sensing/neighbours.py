"""Ship pairs within a radius, cycle after cycle, without a tree search every cycle (a Verlet list).

The cKDTree search for pairs within r + skin is kept while no ship has moved more than skin / 2 from
where it was at that search (then no pair can have closed from beyond r + skin to within r); each
cycle only filters the kept candidates by their present distance.  Ships move a few yards a cycle,
so with the default 1,000-yd skin a 10,000-ship picture searches about once in half a minute instead
of ten times a second (molecular dynamics' neighbour list: Verlet 1967, Phys. Rev. 159, 98).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .geometry import pairs_within

DEFAULT_SKIN_YD = 1000.0


@njit(cache=True)
def pairs_in_range(x, y, candidates, radius):
    """The rows of candidates (P, 2) whose ships' centres are within radius, in their order."""
    keep = np.empty(candidates.shape[0], np.bool_)
    r2 = radius * radius  # (squared distances, as the tree search: hypot costs ~30 ns)
    for p in range(candidates.shape[0]):
        i, j = candidates[p, 0], candidates[p, 1]
        dx, dy = x[j] - x[i], y[j] - y[i]
        keep[p] = dx * dx + dy * dy <= r2
    return candidates[keep]


@njit(cache=True)
def moved_beyond(x, y, x0, y0, limit):
    """Has any point moved farther than limit from (x0, y0)?"""
    lim2 = limit * limit
    for i in range(x.shape[0]):
        dx, dy = x[i] - x0[i], y[i] - y0[i]
        if dx * dx + dy * dy > lim2:
            return True
    return False


class NeighbourList:
    """pairs(key, x, y, radius): the unordered pairs (i < j, any order) within radius, the same set
    as geometry.pairs_within; `key` names the ship list (a new object = other ships or another order:
    search again).  `searches` counts the tree searches."""

    def __init__(self, skin_yd: float = DEFAULT_SKIN_YD):
        if not skin_yd >= 0.0:
            raise ValueError(f"skin {skin_yd!r}: expected a distance >= 0 yd")
        self.skin = float(skin_yd)
        self.searches = 0
        self._key = None
        self._radius = None
        self._x0 = self._y0 = None
        self._candidates = None

    def pairs(self, key, x, y, radius: float) -> np.ndarray:
        x = np.ascontiguousarray(x, dtype=float)
        y = np.ascontiguousarray(y, dtype=float)
        if (self._x0 is None or key is not self._key or radius != self._radius or len(x) != len(self._x0)
                or moved_beyond(x, y, self._x0, self._y0, self.skin / 2.0)):
            self._candidates = pairs_within(x, y, radius + self.skin)
            self._key, self._radius, self._x0, self._y0 = key, radius, x.copy(), y.copy()
            self.searches += 1
        return pairs_in_range(x, y, self._candidates, float(radius))
