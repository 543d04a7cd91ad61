"""Ship pairs within a radius, cycle after cycle, without a tree search every cycle (a Verlet list).

The cKDTree search for pairs within r + skin is kept while no ship has moved more than skin / 2 from
where it was at that search (then no pair can have closed from beyond r + skin to within r); each
cycle only filters the kept candidates by their present distance.  Ships move a few yards a cycle,
so with the default 1,000-yd skin a 10,000-ship picture searches about once in half a minute instead
of ten times a second (molecular dynamics' neighbour list: Verlet 1967, Phys. Rev. 159, 98).
"""

from __future__ import annotations

import numpy as np
from ..kernels import jit

from .geometry import pairs_within

DEFAULT_SKIN_YD = 1000.0


@jit
def pairs_in_range(x, y, candidates, radius):
    """The rows of candidates (P, 2) whose ships' centres are within radius, in their order."""
    keep = np.empty(candidates.shape[0], np.bool_)
    r2 = radius * radius  # (squared distances, as the tree search: hypot costs ~30 ns)
    for p in range(candidates.shape[0]):
        i, j = candidates[p, 0], candidates[p, 1]
        dx, dy = x[j] - x[i], y[j] - y[i]
        keep[p] = dx * dx + dy * dy <= r2
    return candidates[keep]


@jit
def moved_beyond(x, y, x0, y0, limit):
    """Has any point moved farther than limit from (x0, y0)?"""
    lim2 = limit * limit
    for i in range(x.shape[0]):
        dx, dy = x[i] - x0[i], y[i] - y0[i]
        if dx * dx + dy * dy > lim2:
            return True
    return False


@jit
def directed_rows(candidates, n, n_own):
    """The candidates (i, j) as rows (own, other) for each end that is < n_own, sorted by own then
    other (the order of the contact rows): (2, D) int64."""
    deg = np.zeros(n + 1, np.int64)
    for p in range(candidates.shape[0]):
        i, j = candidates[p, 0], candidates[p, 1]
        if i < n_own:
            deg[i + 1] += 1
        if j < n_own:
            deg[j + 1] += 1
    head = np.cumsum(deg)[:n]
    out = np.empty((2, deg.sum()), np.int64)
    for p in range(candidates.shape[0]):
        i, j = candidates[p, 0], candidates[p, 1]
        if i < n_own:
            out[0, head[i]], out[1, head[i]] = i, j
            head[i] += 1
        if j < n_own:
            out[0, head[j]], out[1, head[j]] = j, i
            head[j] += 1
    for i in range(min(n, n_own)):  # each own ship's others in order
        a = head[i] - deg[i + 1]  # (head[i] is now the end of her rows)
        out[1, a:head[i]] = np.sort(out[1, a:head[i]])
    return out


@jit
def rows_in_range(x, y, rows, radius):
    """The columns of rows (2, D) whose ships' centres are within radius, in their order."""
    keep = np.empty(rows.shape[1], np.bool_)
    r2 = radius * radius
    for k in range(rows.shape[1]):
        dx, dy = x[rows[1, k]] - x[rows[0, k]], y[rows[1, k]] - y[rows[0, k]]
        keep[k] = dx * dx + dy * dy <= r2
    return rows[:, keep]


class NeighbourList:
    """Ship pairs within a radius from kept candidates.  update(key, x, y, radius) searches again when
    needed (`key` names the ship list: a new object means other ships or another order); then
    `candidates` holds every pair i < j within radius (and some farther), pairs(...) the pairs within
    it exactly (the set geometry.pairs_within gives), contact_ids(...) them as sorted contact rows.
    `searches` counts the tree searches."""

    def __init__(self, skin_yd: float = DEFAULT_SKIN_YD):
        if not skin_yd >= 0.0:
            raise ValueError(f"skin {skin_yd!r}: expected a distance >= 0 yd")
        self.skin = float(skin_yd)
        self.searches = 0
        self._key = None
        self._radius = None
        self._x0 = self._y0 = None
        self.candidates = None
        self._directed = (None, None)  # (n_own, directed_rows of the candidates)

    def update(self, key, x, y, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Search again if the ships or the radius changed or a ship moved more than skin / 2 since the
        last search; returns x, y as contiguous float arrays."""
        x = np.ascontiguousarray(x, dtype=float)
        y = np.ascontiguousarray(y, dtype=float)
        if (self._x0 is None or key is not self._key or radius != self._radius or len(x) != len(self._x0)
                or moved_beyond(x, y, self._x0, self._y0, self.skin / 2.0)):
            self.candidates = pairs_within(x, y, radius + self.skin)
            self._key, self._radius, self._x0, self._y0 = key, radius, x.copy(), y.copy()
            self._directed = (None, None)
            self.searches += 1
        return x, y

    def pairs(self, key, x, y, radius: float) -> np.ndarray:
        """Unordered pairs (i < j, any order) within radius."""
        x, y = self.update(key, x, y, radius)
        return pairs_in_range(x, y, self.candidates, float(radius))

    def contact_ids(self, key, x, y, radius: float, n_own: int) -> np.ndarray:
        """(2, R) rows (own, other) within radius for own < n_own, sorted by own then other: the rows
        geometry.contacts_kernel would make, without its sorting."""
        x, y = self.update(key, x, y, radius)
        if self._directed[0] != n_own:
            self._directed = (n_own, directed_rows(self.candidates, len(x), int(n_own)))
        return rows_in_range(x, y, self._directed[1], float(radius))
