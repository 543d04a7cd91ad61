"""The chart's edge index (EdgeGrid) and the queries that walk it: rays, nearest edge and vertex, even-odd."""

from __future__ import annotations

import math

import numpy as np

from ...kernels import kernel
from .plane import RAD, bearing, crosses_right, norm360, point_segment, ray_segment, segments_cross

_FAR = 2.0 ** 40  # cell indices are clamped to +-_FAR before int conversion (points absurdly far away)
GRID_CELL_FACTOR = 0.7  # cell side = factor * sqrt(bounding-box area / number of edges)
GRID_MAX_SIDE = 512  # at most this many cells along either side


class EdgeGrid:
    """Uniform grid of square cells over a set of edges (E, 4) x1, y1, x2, y2 with group labels.

    Arrays for the kernels (an int64 CSR list is one array: entries 0..n are the offsets, into the
    same array, of each of its n lists; ``index`` holds the three below one after another, see
    grid_lists):

    * ``params`` (x0, y0, cell, nx, ny, pad, start of vertex_cells, start of rows in index):
      lower-left corner, cell side, cells along x and y; cell (i, j) is
      [x0 + i cell, x0 + (i+1) cell) x [y0 + j cell, ...), numbered j nx + i;
    * ``cells``: per cell, the edges whose segment touches it (grown by a hair, ``pad``);
    * ``vertex_cells``: per cell, the edges whose first end (the boundary vertex with the edge's
      index) lies in it;
    * ``rows``: per row of cells, the edges whose y-extent reaches the row (the even-odd test
      counts only those);
    * ``group``: per edge, its ring set (0 for a chart's shore and islands, the zone for zones).

    ``dense=True`` makes a single cell holding every edge: the same queries then test all edges.
    """

    def __init__(self, edges, group=None, dense=False):
        e = np.ascontiguousarray(edges, dtype=np.float64).reshape(-1, 4)
        self.edges = e
        self.group = (np.zeros(len(e), np.int64) if group is None
                      else np.ascontiguousarray(group, dtype=np.int64))
        self.n_groups = int(self.group.max(initial=-1)) + 1
        if len(e):
            xs, ys = e[:, 0::2], e[:, 1::2]
            xmin, xmax, ymin, ymax = float(xs.min()), float(xs.max()), float(ys.min()), float(ys.max())
        else:
            xmin = xmax = ymin = ymax = 0.0
        w, h = xmax - xmin, ymax - ymin
        big = max(w, h, 1.0)
        self.pad = pad = 1e-6 * big
        if dense or len(e) == 0:
            cell = big + 8 * pad
        else:
            area = max(w, big / GRID_MAX_SIDE) * max(h, big / GRID_MAX_SIDE)
            cell = max(GRID_CELL_FACTOR * math.sqrt(area / len(e)), (big + 8 * pad) / GRID_MAX_SIDE)
        x0, y0 = xmin - 2 * pad, ymin - 2 * pad
        nx = max(1, math.ceil((xmax + 2 * pad - x0) / cell))
        ny = max(1, math.ceil((ymax + 2 * pad - y0) / cell))
        self.cells, self.vertex_cells, self.rows = _build_grid(e, x0, y0, cell, nx, ny, pad)
        self.index = np.concatenate([self.cells, self.vertex_cells, self.rows])
        a = len(self.cells)
        self.params = np.array([x0, y0, cell, nx, ny, pad, a, a + len(self.vertex_cells)], dtype=np.float64)

    @property
    def shape(self):
        """(nx, ny) cells."""
        return int(self.params[3]), int(self.params[4])


@kernel
def grid_lists(grid, index):
    """The EdgeGrid's CSR lists (cells, vertex_cells, rows) as views of its packed index."""
    a, b = int(grid[6]), int(grid[7])
    return index[:a], index[a:b], index[b:]


@kernel
def _cell_range(lo, hi, origin, cell, n):
    """First and last index (clamped to 0..n-1, n an int) of the cells spanning [lo, hi] along one axis."""
    a = min(max(math.floor((lo - origin) / cell), 0.0), n - 1.0)
    b = min(max(math.floor((hi - origin) / cell), 0.0), n - 1.0)
    return int(a), int(b)


@kernel
def _build_grid(edges, x0, y0, cell, nx, ny, pad):
    """CSR lists (cells, vertex_cells, rows) of an EdgeGrid: two passes, counting then filling.

    An edge goes into every cell of its bounding box whose square, grown by pad, it meets: the
    box-segment separating-axis test on the axes x, y (the bounding box) and the edge normal n,
    |n . (c - a)| <= (|n_x| + |n_y|) (cell/2 + pad) for the cell centre c.
    """
    nc = nx * ny
    cells, verts, rows = np.zeros(nc + 1, np.int64), np.zeros(nc + 1, np.int64), np.zeros(ny + 1, np.int64)
    hc, hv, hr = cells, verts, rows  # write heads (filling pass)
    half = cell / 2 + pad
    for fill in range(2):
        if fill:
            cells, verts, rows = _csr_alloc(cells), _csr_alloc(verts), _csr_alloc(rows)
            hc, hv, hr = cells[:nc].copy(), verts[:nc].copy(), rows[:ny].copy()
        for e in range(edges.shape[0]):
            ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
            nxv, nyv = -(by - ay), bx - ax
            reach = (abs(nxv) + abs(nyv)) * half
            i0, i1 = _cell_range(min(ax, bx) - pad, max(ax, bx) + pad, x0, cell, nx)
            j0, j1 = _cell_range(min(ay, by) - pad, max(ay, by) + pad, y0, cell, ny)
            for j in range(j0, j1 + 1):
                _csr_add(rows, hr, j, e, fill)
                cy = y0 + (j + 0.5) * cell
                for i in range(i0, i1 + 1):
                    cx = x0 + (i + 0.5) * cell
                    if abs(nxv * (cx - ax) + nyv * (cy - ay)) <= reach:
                        _csr_add(cells, hc, j * nx + i, e, fill)
            vi0, vi1 = _cell_range(ax - pad, ax + pad, x0, cell, nx)
            vj0, vj1 = _cell_range(ay - pad, ay + pad, y0, cell, ny)
            for j in range(vj0, vj1 + 1):
                for i in range(vi0, vi1 + 1):
                    _csr_add(verts, hv, j * nx + i, e, fill)
    return cells, verts, rows


@kernel
def _csr_alloc(count):
    """Counts per slot (count[:n]) -> CSR list: offsets (n + 1 entries, into the list itself), then room."""
    n = len(count) - 1
    lst = np.empty(n + 1 + count[:n].sum(), np.int64)
    lst[0] = n + 1
    lst[1:n + 1] = n + 1 + np.cumsum(count[:n])
    return lst


@kernel
def _csr_add(lst, heads, slot, item, fill):
    """Counting pass: lst[slot] += 1.  Filling pass: append item to list slot at its write head."""
    if fill:
        lst[heads[slot]] = item
        heads[slot] += 1
    else:
        lst[slot] += 1


@kernel
def cells_along(px, py, dx, dy, tmin, tmax, grid, out_cell, out_exit):
    """Cells met by the ray p + t d, tmin <= t <= tmax, in order (Amanatides & Woo 1987), into out_cell,
    with out_exit[k] the t at which the ray leaves cell k; returns how many (0: the ray misses the grid).

    The ray is first clipped to the grid's box (slab method); each step crosses the nearer of the
    next vertical and horizontal cell boundaries, whose t advance by cell / |d| per cell.  At an
    exact corner it takes one of the two side cells as well, which only adds a candidate.  The
    rounding in these t (far below the pad edges are registered with) cannot skip an edge.
    """
    if not (math.isfinite(px) and math.isfinite(py) and math.isfinite(dx) and math.isfinite(dy)):
        return 0
    x0, y0, cell = grid[0], grid[1], grid[2]
    nx, ny = int(grid[3]), int(grid[4])
    ix = 1.0 / dx if dx != 0 else np.inf
    iy = 1.0 / dy if dy != 0 else np.inf
    t0, t1 = _slab(px, dx, ix, x0, x0 + nx * cell, tmin, tmax)
    t0, t1 = _slab(py, dy, iy, y0, y0 + ny * cell, t0, t1)
    if not t0 <= t1:
        return 0
    i = int(min(max(math.floor((px + t0 * dx - x0) / cell), 0.0), nx - 1.0))
    j = int(min(max(math.floor((py + t0 * dy - y0) / cell), 0.0), ny - 1.0))
    si, sj = (1 if dx > 0 else -1), (1 if dy > 0 else -1)
    tx = (x0 + (i + (dx > 0)) * cell - px) * ix if dx != 0 else np.inf
    ty = (y0 + (j + (dy > 0)) * cell - py) * iy if dy != 0 else np.inf
    ddx, ddy = cell * abs(ix), cell * abs(iy)
    n = 0
    while n < len(out_cell):
        te = min(tx, ty)
        out_cell[n] = j * nx + i
        out_exit[n] = te
        n += 1
        if te >= t1:
            break
        if tx < ty:
            i += si
            tx += ddx
        else:
            j += sj
            ty += ddy
        if i < 0 or i >= nx or j < 0 or j >= ny:
            break
    return n


@kernel
def _slab(p, d, inv, lo, hi, t0, t1):
    """Clip the parameter interval [t0, t1] of p + t d (inv = 1/d) to lo <= coordinate <= hi (empty: t0 > t1)."""
    if d == 0.0:
        return (t0, t1) if lo <= p <= hi else (1.0, 0.0)
    ta, tb = (lo - p) * inv, (hi - p) * inv
    if ta > tb:
        ta, tb = tb, ta
    return max(t0, ta), min(t1, tb)


@kernel
def margin(d, pad):
    """Slack on a distance d for the rounding of the quantities compared with it: 1e-6 d + 4 pad."""
    return 1e-6 * d + 4 * pad


@kernel
def ray_cast(px, py, hx, hy, tmin, tmax, grid, cells, edges, buf_cell, buf_exit):
    """Distance along the ray p + t h (h unit) to its first edge crossing within tmax; inf if none.
    No edge may come nearer p than tmin (the walk starts there).

    Walks the cells the ray meets and stops after the first cell whose exit lies beyond the best
    hit (every edge meeting the ray before that point is listed in a cell already visited).
    """
    n = cells_along(px, py, hx, hy, tmin, tmax, grid, buf_cell, buf_exit)
    best = np.inf
    for k in range(n):
        c = buf_cell[k]
        for s in range(cells[c], cells[c + 1]):
            e = cells[s]
            t = ray_segment(px, py, hx, hy, edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3], tmax)
            if t < best:
                best = t
        if best <= buf_exit[k]:
            break
    return best


@kernel
def track_crosses(px, py, qx, qy, grid, cells, edges, buf_cell, buf_exit):
    """Does the segment p -> q meet any edge (touching counts)?  Tests the edges of the cells it passes."""
    n = cells_along(px, py, qx - px, qy - py, 0.0, 1.0, grid, buf_cell, buf_exit)
    for k in range(n):
        c = buf_cell[k]
        for s in range(cells[c], cells[c + 1]):
            e = cells[s]
            if segments_cross(px, py, qx, qy, edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]):
                return True
    return False


@kernel
def cell_of(px, py, grid):
    """Cell indices (i, j) of p, not clamped to the grid (p may lie outside it; finite p only)."""
    fi = min(max(math.floor((px - grid[0]) / grid[2]), -_FAR), _FAR)
    fj = min(max(math.floor((py - grid[1]) / grid[2]), -_FAR), _FAR)
    return int(fi), int(fj)


@kernel
def ring_span(ci, cj, grid):
    """Radii (first, last) of the rings of cells about (ci, cj) that meet the grid."""
    nx, ny = int(grid[3]), int(grid[4])
    first = max(0, -ci, ci - (nx - 1), -cj, cj - (ny - 1))
    last = max(ci, nx - 1 - ci, cj, ny - 1 - cj)
    return first, last


@kernel
def ring(ci, cj, r, grid, out):
    """Grid cells at Chebyshev distance r from cell (ci, cj) into out; returns how many."""
    nx, ny = int(grid[3]), int(grid[4])
    n = 0
    for j in range(max(cj - r, 0), min(cj + r, ny - 1) + 1):
        if j == cj - r or j == cj + r:
            for i in range(max(ci - r, 0), min(ci + r, nx - 1) + 1):
                out[n] = j * nx + i
                n += 1
        else:
            if 0 <= ci - r < nx:
                out[n] = j * nx + ci - r
                n += 1
            if r > 0 and 0 <= ci + r < nx:
                out[n] = j * nx + ci + r
                n += 1
    return n


@kernel
def ring_bound(px, py, ci, cj, r, grid):
    """Lower bound on the distance from p to any grid cell outside rings 0..r about (ci, cj): the
    nearest side of that square of cells that still has grid beyond it (inf when none has)."""
    x0, y0, cell = grid[0], grid[1], grid[2]
    nx, ny = int(grid[3]), int(grid[4])
    b = np.inf
    if ci - r > 0:
        b = min(b, px - (x0 + (ci - r) * cell))
    if ci + r < nx - 1:
        b = min(b, x0 + (ci + r + 1) * cell - px)
    if cj - r > 0:
        b = min(b, py - (y0 + (cj - r) * cell))
    if cj + r < ny - 1:
        b = min(b, y0 + (cj + r + 1) * cell - py)
    return b


@kernel
def box_distance(px, py, grid):
    """Distance from p to the grid's box (0 inside)."""
    x1, y1 = grid[0] + grid[3] * grid[2], grid[1] + grid[4] * grid[2]
    return math.hypot(max(grid[0] - px, 0.0, px - x1), max(grid[1] - py, 0.0, py - y1))


@kernel
def nearest_edge(px, py, limit, grid, cells, edges, buf):
    """Nearest point on any edge within limit of p: (d, qx, qy, k), lowest edge index k among equal
    distances; (inf, nan, nan, -1) when none.

    Ring search: rings of cells of growing radius about p's cell, until the unvisited cells lie
    farther away than the best distance (strictly, so ties are all seen) or than the limit.
    """
    best, bx, by, bk = np.inf, np.nan, np.nan, -1
    if not (math.isfinite(px) and math.isfinite(py)) or box_distance(px, py, grid) > limit:
        return best, bx, by, bk
    ci, cj = cell_of(px, py, grid)
    first, last = ring_span(ci, cj, grid)
    for r in range(first, last + 1):
        for q in range(ring(ci, cj, r, grid, buf)):
            c = buf[q]
            for s in range(cells[c], cells[c + 1]):
                e = cells[s]
                d, qx, qy = point_segment(px, py, edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3])
                if d <= limit and (d < best or (d == best and e < bk)):
                    best, bx, by, bk = d, qx, qy, e
        b = ring_bound(px, py, ci, cj, r, grid)
        if best < b or b > limit:
            break
    return best, bx, by, bk


@kernel
def nearest_vertex_ahead(px, py, heading, cutoff, limit, dmin, grid, vertex_cells, edges, buf):
    """The seed's shore point: nearest boundary vertex (first end of edge k) within limit whose
    relative bearing is forward of cutoff on either bow (rb < cutoff or rb > 360 - cutoff).
    Returns (k, distance, relative bearing), lowest k among equal distances; (-1, inf, nan) if none.
    Same ring search as nearest_edge; no vertex lies nearer than dmin (the nearest edge), so the
    rings wholly inside that distance (ring r reaches at most sqrt(2) (r + 1) cells away) are skipped.

    Forward or not is first read from the cosine of the angle off the bow, (v - p) . (sin h, cos h) / d,
    against cos(cutoff): a margin of 1e-9 in cosine is far wider than the rounding of either
    computation, so only a vertex inside that margin needs the relative-bearing (atan2) test, and
    the outcome is always that test's.
    """
    best, bk = np.inf, -1
    if not (math.isfinite(px) and math.isfinite(py)) or dmin > limit or box_distance(px, py, grid) > limit:
        return bk, best, np.nan
    rad = heading * RAD
    hx, hy = math.sin(rad), math.cos(rad)
    quick = 0.0 < cutoff < 180.0  # (beyond that the two tests differ: rb > 360 - cutoff covers the rest)
    cos_cut = math.cos(cutoff * RAD)
    ci, cj = cell_of(px, py, grid)
    first, last = ring_span(ci, cj, grid)
    first = max(first, int(min(dmin, 2.0 ** 40) / (1.4143 * grid[2])) - 1)
    for r in range(first, last + 1):
        for q in range(ring(ci, cj, r, grid, buf)):
            c = buf[q]
            for s in range(vertex_cells[c], vertex_cells[c + 1]):
                k = vertex_cells[s]
                dx, dy = edges[k, 0] - px, edges[k, 1] - py
                d = math.hypot(dx, dy)
                if d <= limit and (d < best or (d == best and k < bk)):
                    cosine = (dx * hx + dy * hy) / d if d > 0 else 0.0
                    if quick and d > 0 and cosine > cos_cut + 1e-9:
                        fwd = True
                    elif quick and d > 0 and cosine < cos_cut - 1e-9:
                        fwd = False
                    else:
                        rb = norm360(bearing(dx, dy) - heading)
                        fwd = rb < cutoff or rb > 360.0 - cutoff
                    if fwd:
                        best, bk = d, k
        b = ring_bound(px, py, ci, cj, r, grid)
        if best < b or b > limit:
            break
    if bk < 0:
        return bk, best, np.nan
    return bk, best, norm360(bearing(edges[bk, 0] - px, edges[bk, 1] - py) - heading)


@kernel
def first_odd_group(px, py, grid, rows, edges, group, parity):
    """Even-odd test per edge group: the first group whose rings contain p (an odd number of edges
    cross the ray from p towards +x), -1 if none.  Only p's row of cells is read: an edge the ray
    crosses straddles p's y.  parity is scratch space, one slot per group."""
    parity[:] = 0
    y0, cell, ny = grid[1], grid[2], int(grid[4])
    if not (py >= y0 and py < y0 + ny * cell):
        return -1
    j = min(int((py - y0) / cell), ny - 1)
    for s in range(rows[j], rows[j + 1]):
        e = rows[s]
        if crosses_right(px, py, edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]):
            parity[group[e]] ^= 1
    for g in range(len(parity)):
        if parity[g]:
            return g
    return -1


@kernel
def first_odd_groups(x, y, grid, index, edges, group, n_groups):
    """first_odd_group for each point (x, y 1-D) -> int64 array."""
    rows = grid_lists(grid, index)[2]
    out = np.empty(len(x), np.int64)
    parity = np.zeros(max(n_groups, 1), np.int64)
    for i in range(len(x)):
        out[i] = first_odd_group(x[i], y[i], grid, rows, edges, group, parity)
    return out
