"""Shore kernels: the shore picture of N ships (rays, DR line, the seed's shore point) and track crossings."""

from __future__ import annotations

import math

import numpy as np

from ...kernels import kernel
from .edge_grid import (first_odd_group, grid_lists, margin, nearest_edge, nearest_vertex_ahead, ray_cast,
                        track_crosses)
from .plane import RAD, bearing, norm360, ray_segment


@kernel
def shore_kernel(x, y, heading, angles, lookahead, dr_length, cutoff, grid, index, edges, vertex_segments):
    """Shore picture of N ships against a chart's edge grid.

    Returns (f (A + 9, N), ints (3, N), wet (N,)):
    f[a] for a < A: ray_cast along heading + angles[a] up to lookahead; then the nearest shore
    distance, its relative bearing, x, y (nearest_edge within lookahead), the seed's forward vertex
    x, y, range, relative bearing (nearest_vertex_ahead) and the range along the heading to where the
    dr_length line meets one of that vertex's two edges (ray_segment);
    ints: the vertex index and its two edges (-1 none); wet: p inside the chart's rings.
    The nearest edge is found first: no ray can cross the shore nearer than that (the walks start
    there, less a margin), none at all when it lies beyond the look-ahead (plus the margin).
    """
    cells, vertex_cells, rows = grid_lists(grid, index)
    pad = grid[5]
    n, na = len(x), len(angles)
    f = np.empty((na + 9, n))
    ints = np.empty((3, n), np.int64)
    wet = np.empty(n, np.bool_)
    m = 2 * int(grid[3] + grid[4]) + 4
    buf_cell, buf_exit, buf = np.empty(m, np.int64), np.empty(m), np.empty(m, np.int64)
    parity = np.zeros(1, np.int64)
    group = np.zeros(len(edges), np.int64)
    for i in range(n):
        px, py, h = x[i], y[i], heading[i]
        wet[i] = first_odd_group(px, py, grid, rows, edges, group, parity) == 0
        d, qx, qy, k = nearest_edge(px, py, lookahead + margin(lookahead, pad), grid, cells, edges, buf)
        start = max(d - margin(d, pad), 0.0) if d < np.inf else np.inf  # no crossing nearer than the nearest edge
        for a in range(na):
            if start > lookahead:
                f[a, i] = np.inf
                continue
            r = (h + angles[a]) * RAD
            f[a, i] = ray_cast(px, py, math.sin(r), math.cos(r), start, lookahead, grid, cells, edges, buf_cell,
                               buf_exit)
        if not d <= lookahead:
            d, qx, qy, k = np.inf, np.nan, np.nan, -1
        f[na, i], f[na + 2, i], f[na + 3, i] = d, qx, qy
        f[na + 1, i] = norm360(bearing(qx - px, qy - py) - h) if k >= 0 else np.nan
        v, vd, rb = nearest_vertex_ahead(px, py, h, cutoff, lookahead, d, grid, vertex_cells, edges, buf)
        if v >= 0:
            sa, sb = vertex_segments[v, 0], vertex_segments[v, 1]
            r = h * RAD
            hx, hy = math.sin(r), math.cos(r)
            dr = min(ray_segment(px, py, hx, hy, edges[sa, 0], edges[sa, 1], edges[sa, 2], edges[sa, 3], dr_length),
                     ray_segment(px, py, hx, hy, edges[sb, 0], edges[sb, 1], edges[sb, 2], edges[sb, 3], dr_length))
            f[na + 4, i], f[na + 5, i], f[na + 6, i], f[na + 7, i], f[na + 8, i] = edges[v, 0], edges[v, 1], vd, rb, dr
            ints[0, i], ints[1, i], ints[2, i] = v, sa, sb
        else:
            f[na + 4, i], f[na + 5, i], f[na + 6, i], f[na + 7, i], f[na + 8, i] = np.nan, np.nan, np.inf, np.nan, np.inf
            ints[0, i] = ints[1, i] = ints[2, i] = -1
    return f, ints, wet


@kernel
def tracks_cross(x0, y0, x1, y1, grid, index, edges):
    """track_crosses for each track (x0, y0) -> (x1, y1) -> bool array."""
    cells = grid_lists(grid, index)[0]
    m = 2 * int(grid[3] + grid[4]) + 4
    buf_cell, buf_exit = np.empty(m, np.int64), np.empty(m)
    out = np.empty(len(x0), np.bool_)
    for i in range(len(x0)):
        out[i] = track_crosses(x0[i], y0[i], x1[i], y1[i], grid, cells, edges, buf_cell, buf_exit)
    return out
