"""Hull kernels: outlines, overlapping hull pairs and ships aground (pointed or rectangular hulls)."""

from __future__ import annotations

import math

import numpy as np

from ...kernels import kernel, row_kernel
from .edge_grid import _cell_range, first_odd_group, grid_lists
from .plane import RAD, convex_overlap, inside_convex, point_segment, segments_cross


@kernel
def outline(x, y, heading, length, beam, pointed, bow, out):
    """Hull vertices into out (K, 2), yards: "rect" (K=4) or pointed (K=5, the entrance over the
    forward bow * length).  Local (forward a, starboard b) -> world p + a f + b s, f = heading
    vector (sin h, cos h), s = heading + 90 deg = (cos h, -sin h)."""
    hl, w = length / 2, beam / 2
    r = heading * RAD
    fx, fy = math.sin(r), math.cos(r)
    sx, sy = fy, -fx
    if pointed:
        sh = hl - bow * length
        a5, b5 = (hl, sh, -hl, -hl, sh), (0.0 * w, w, w, -w, -w)
        for m in range(5):
            out[m, 0] = x + a5[m] * fx + b5[m] * sx
            out[m, 1] = y + a5[m] * fy + b5[m] * sy
    else:
        a4, b4 = (hl, -hl, -hl, hl), (w, w, -w, -w)
        for m in range(4):
            out[m, 0] = x + a4[m] * fx + b4[m] * sx
            out[m, 1] = y + a4[m] * fy + b4[m] * sy


@kernel
def outlines(x, y, heading, length, beam, pointed, bow):
    """outline for each ship -> (N, K, 2)."""
    out = np.empty((len(x), 5 if pointed else 4, 2))
    for i in range(len(x)):
        outline(x[i], y[i], heading[i], length[i], beam[i], pointed, bow, out[i])
    return out


@kernel
def hull_pairs_kernel(x, y, heading, length, beam, pointed, bow, pairs, dense):
    """Pairs i < j whose hull outlines overlap, (P, 2) in the order examined: every pair i < j
    row-major (dense) or the candidate pairs given.  Broad phase: the circumscribed circles
    (radius hypot(L/2, B/2)) must overlap; narrow phase: convex_overlap of the outlines."""
    n = len(x)
    rad = np.empty(n)
    for i in range(n):
        rad[i] = math.hypot(length[i] / 2, beam[i] / 2)
    poly = np.empty((n, 5 if pointed else 4, 2))
    have = np.zeros(n, np.bool_)
    out = np.empty((n * (n - 1) // 2 if dense else len(pairs), 2), np.int64)
    hits = 0
    if dense:
        for i in range(n):
            for j in range(i + 1, n):
                hits = _hull_pair(i, j, x, y, heading, length, beam, pointed, bow, rad, poly, have, out, hits)
    else:
        for p in range(len(pairs)):
            hits = _hull_pair(pairs[p, 0], pairs[p, 1], x, y, heading, length, beam, pointed, bow, rad, poly, have,
                              out, hits)
    return out[:hits].copy()


@row_kernel
def _hull_pair(i, j, x, y, heading, length, beam, pointed, bow, rad, poly, have, out, hits):
    """Test pair (i, j) (outlines made on first use); append it to out when the hulls overlap."""
    dx, dy, reach = x[i] - x[j], y[i] - y[j], rad[i] + rad[j]
    if not dx * dx + dy * dy < reach * reach:  # (not hypot: ~30 ns a call, most pairs are far apart)
        return hits
    for s in (i, j):
        if not have[s]:
            outline(x[s], y[s], heading[s], length[s], beam[s], pointed, bow, poly[s])
            have[s] = True
    if convex_overlap(poly[i], poly[j]):
        out[hits, 0], out[hits, 1] = i, j
        hits += 1
    return hits


@kernel
def aground_kernel(x, y, heading, length, beam, pointed, bow, grid, index, edges):
    """Per ship: reference point on land, or, for a ship whose circumscribed circle reaches an edge,
    a hull vertex on land, a hull edge crossing such an edge or an end of one strictly inside the
    hull (a rock wholly under the hull).  Candidate edges: those in the cells under the circle's box."""
    cells, _, rows = grid_lists(grid, index)
    n = len(x)
    out = np.empty(n, np.bool_)
    poly = np.empty((5 if pointed else 4, 2))
    parity = np.zeros(1, np.int64)
    group = np.zeros(len(edges), np.int64)
    x0, y0, cell, nx, ny = grid[0], grid[1], grid[2], int(grid[3]), int(grid[4])
    for i in range(n):
        px, py = x[i], y[i]
        out[i] = hit = first_odd_group(px, py, grid, rows, edges, group, parity) != 0
        r = math.hypot(length[i] / 2, beam[i] / 2)
        if hit or not (math.isfinite(r) and math.isfinite(px) and math.isfinite(py)):
            continue
        i0, i1 = _cell_range(px - r, px + r, x0, cell, nx)
        j0, j1 = _cell_range(py - r, py + r, y0, cell, ny)
        near = False
        for cj in range(j0, j1 + 1):
            for ci in range(i0, i1 + 1):
                c = cj * nx + ci
                for s in range(cells[c], cells[c + 1]):
                    e = cells[s]
                    ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                    if not point_segment(px, py, ax, ay, bx, by)[0] <= r:
                        continue
                    if not near:
                        near = True
                        outline(px, py, heading[i], length[i], beam[i], pointed, bow, poly)
                        for m in range(len(poly)):
                            if first_odd_group(poly[m, 0], poly[m, 1], grid, rows, edges, group, parity) != 0:
                                hit = True
                    k = len(poly)
                    for m in range(k):
                        q = (m + 1) % k
                        if segments_cross(poly[m, 0], poly[m, 1], poly[q, 0], poly[q, 1], ax, ay, bx, by):
                            hit = True
                    if inside_convex(ax, ay, poly) or inside_convex(bx, by, poly):
                        hit = True
                    if hit:
                        break
                if hit:
                    break
            if hit:
                break
        out[i] = hit
    return out
