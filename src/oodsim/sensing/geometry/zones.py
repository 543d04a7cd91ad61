"""Zone kernel: the zone each ship is in, its centre and the bearings and ranges of its beacons."""

from __future__ import annotations

import math

import numpy as np

from ...kernels import kernel
from .edge_grid import first_odd_group, grid_lists
from .plane import bearing, norm360


@kernel
def zone_kernel(x, y, heading, grid, index, edges, group, n_groups, centers, beacons):
    """Zone index (first zone containing the ship, -1 none) and f (5 + 3 B, N): zone centre x, y
    (nan outside), its true and relative bearing (nan outside) and range, then for each beacon b the
    true bearing (row 5 + b), relative bearing (5 + B + b) and range (5 + 2 B + b).
    centers is (Z + 1, 2) with a nan row last (the -1 index)."""
    rows = grid_lists(grid, index)[2]
    n, nb = len(x), len(beacons)
    idx = np.empty(n, np.int64)
    f = np.empty((5 + 3 * nb, n))
    parity = np.zeros(max(n_groups, 1), np.int64)
    for i in range(n):
        px, py, h = x[i], y[i], heading[i]
        z = first_odd_group(px, py, grid, rows, edges, group, parity) if n_groups else -1
        idx[i] = z
        cx, cy = centers[z, 0], centers[z, 1]
        f[0, i], f[1, i] = cx, cy
        if z >= 0:
            f[2, i] = bearing(cx - px, cy - py)
            f[3, i] = norm360(f[2, i] - h)
        else:
            f[2, i] = f[3, i] = np.nan
        f[4, i] = math.hypot(cx - px, cy - py)
        for b in range(nb):
            dx, dy = beacons[b, 0] - px, beacons[b, 1] - py
            f[5 + b, i] = tb = bearing(dx, dy)
            f[5 + nb + b, i] = norm360(tb - h)
            f[5 + 2 * nb + b, i] = math.hypot(dx, dy)
    return idx, f
