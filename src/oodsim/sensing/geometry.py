"""Plane-geometry kernels for the sensing functions and the chart's queries (yards; degrees at the
interfaces, radians inside).

Every numba kernel lives in this one file.  numba's on-disk cache (``cache=True``, files under
``__pycache__``) is invalidated only by a change to the file that defines the kernel being loaded, so
a kernel that inlined helpers from another file would go on running stale machine code after that
file changed.  contacts, shore, zones, hulls and world.chart are thin wrappers: they shape the
arrays, call one kernel and build their tables.

The kernels are the scalar form of the oodsim.units conventions (bearing = atan2(dx, dy) in degrees
normalised to [0, 360), heading vector (sin h, cos h), relative bearing = true - heading normalised),
evaluated in the same order as the numpy versions they replaced, so results agree bit for bit except
where numpy's arctan2 loop and the C library's atan2 (which numba calls) differ, by one ulp at most.
No fastmath: contracting a * b + c into a fused multiply-add would change the last bits.

``broad_phase(dense)`` switches every query between its index (cKDTree for ship pairs above
DENSE_SHIPS / DENSE_HULLS ships, the chart's EdgeGrid) and testing all pairs / all edges, so tests
can check one against the other.

Chart edges are found through an :class:`EdgeGrid`: a uniform grid of square cells over the edges'
bounding box, listing per cell the edges (and boundary vertices) that touch it and per row of cells
the edges whose y-extent reaches that row.  Rays walk the cells they pass through, nearest-point
queries search rings of cells of growing radius, and the even-odd point-in-polygon test reads one row.
"""

from __future__ import annotations

import math
from contextlib import contextmanager

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

EPS = 1e-12
DEG = 180.0 / math.pi  # the same double as numpy's degrees() factor
RAD = math.pi / 180.0  # and radians()
_FAR = 2.0 ** 40  # cell indices are clamped to +-_FAR before int conversion (points absurdly far away)

kernel = njit(cache=True, error_model="numpy")  # error_model: IEEE inf/nan on division, as numpy
# per-row helpers of the big loops, inlined into their callers: a call passing arrays costs their
# reference counting (~100 ns with eight arrays), more than a row's arithmetic
row_kernel = njit(cache=True, error_model="numpy", inline="always")

DENSE_SHIPS = 64  # contacts: up to this many ships every pair is tested in the kernel; above, a cKDTree finds them
DENSE_HULLS = 32  # the same for hull overlaps (whose pair radius, two hull radii, is small)
DENSE_CHART = False  # True: chart queries test every edge (a one-cell grid); for tests and benchmarks
GRID_CELL_FACTOR = 0.7  # cell side = factor * sqrt(bounding-box area / number of edges)
GRID_MAX_SIDE = 512  # at most this many cells along either side


# ---------------------------------------------------------------- scalar geometry


@kernel
def cross(ax, ay, bx, by):
    """z-component of the 2-D cross product a x b."""
    return ax * by - ay * bx


@kernel
def norm360(deg):
    """Degrees to [0, 360): units.norm360 for one value (numpy's floor modulo, then 360 from rounding -> 0).

    On (-360, 720) the modulo is exactly deg, deg + 360 or deg - 360 (the last exact by Sterbenz's
    lemma), and a zero of either sign gives +0, as numpy does; only other values pay for fmod.
    """
    if deg == 0.0:
        return 0.0
    if 0.0 < deg < 360.0:
        return deg
    if -360.0 < deg < 0.0:
        m = deg + 360.0
    elif 360.0 <= deg < 720.0:
        m = deg - 360.0
    else:
        m = deg % 360.0
    return 0.0 if m >= 360.0 else m


@kernel
def bearing(dx, dy):
    """True bearing (deg, [0, 360)) of the vector (dx east, dy north)."""
    return norm360(math.atan2(dx, dy) * DEG)


@kernel
def ray_segment(px, py, hx, hy, ax, ay, bx, by, tmax):
    """Distance t >= 0 along the ray p + t h (h unit) to segment a-b; inf if missed or t > tmax.

    Solves p + t h = a + u (b - a) with Cramer's rule: t = ((a-p) x e)/(h x e), u = ((a-p) x h)/(h x e).
    """
    ex, ey = bx - ax, by - ay
    den = cross(hx, hy, ex, ey)
    if not abs(den) > EPS:  # parallel (or nan)
        return np.inf
    wx, wy = ax - px, ay - py
    t = cross(wx, wy, ex, ey) / den
    u = cross(wx, wy, hx, hy) / den
    if t >= 0 and t <= tmax and u >= 0 and u <= 1:
        return t
    return np.inf


@kernel
def point_segment(px, py, ax, ay, bx, by):
    """Distance and closest point (d, qx, qy) from p to segment a-b: q = a + clip(t, 0, 1) e,
    t = (p - a) . e / |e|^2, e = b - a."""
    ex, ey = bx - ax, by - ay
    ll = ex * ex + ey * ey
    t = ((px - ax) * ex + (py - ay) * ey) / (ll if ll > 0 else 1.0)
    t = min(max(t, 0.0), 1.0)
    qx, qy = ax + t * ex, ay + t * ey
    return math.hypot(px - qx, py - qy), qx, qy


@kernel
def orient(ax, ay, bx, by, cx, cy):
    """Sign of (b - a) x (c - a): +1 left turn, -1 right, 0 collinear."""
    return np.sign(cross(bx - ax, by - ay, cx - ax, cy - ay))


@kernel
def segments_cross(px, py, qx, qy, ax, ay, bx, by):
    """True when segment p-q and segment a-b intersect (touching counts).

    Proper or touching crossing: a and b are not strictly on one side of p-q, nor p and q of a-b;
    collinear segments need their extents to overlap too.
    """
    d1 = orient(ax, ay, bx, by, px, py)
    d2 = orient(ax, ay, bx, by, qx, qy)
    if d1 == 0 and d2 == 0:
        return (min(px, qx) <= max(ax, bx) and min(ax, bx) <= max(px, qx)
                and min(py, qy) <= max(ay, by) and min(ay, by) <= max(py, qy))
    d3 = orient(px, py, qx, qy, ax, ay)
    d4 = orient(px, py, qx, qy, bx, by)
    return d1 * d2 <= 0 and d3 * d4 <= 0


@kernel
def crosses_right(px, py, ax, ay, bx, by):
    """Does the ray from p towards +x cross edge a-b?  Half-open rule: the edge must straddle p's y
    (one end above, the other not) and meet that line right of p.  An odd count over a set of
    closed rings means p is inside (even-odd rule)."""
    if (ay > py) == (by > py):
        return False
    return px < ax + (py - ay) * (bx - ax) / (by - ay)


@kernel
def inside_convex(px, py, poly):
    """True when p is strictly inside convex polygon poly (K, 2) of either orientation: p is on the
    same strict side of every edge."""
    k = poly.shape[0]
    pos = neg = True
    for m in range(k):
        n = (m + 1) % k
        c = cross(poly[n, 0] - poly[m, 0], poly[n, 1] - poly[m, 1], px - poly[m, 0], py - poly[m, 1])
        pos = pos and c > 0
        neg = neg and c < 0
    return pos or neg


@kernel
def _separated_by_edges_of(p, a, b):
    """Does an edge normal of p separate the projections of a and b (touching counts as separated)?"""
    k = p.shape[0]
    for m in range(k):
        n = (m + 1) % k
        nx, ny = -(p[n, 1] - p[m, 1]), p[n, 0] - p[m, 0]
        amin = bmin = np.inf
        amax = bmax = -np.inf
        for v in range(a.shape[0]):
            s = nx * a[v, 0] + ny * a[v, 1]
            amin, amax = min(amin, s), max(amax, s)
        for v in range(b.shape[0]):
            s = nx * b[v, 0] + ny * b[v, 1]
            bmin, bmax = min(bmin, s), max(bmax, s)
        if amax <= bmin or bmax <= amin:
            return True
    return False


@kernel
def convex_overlap(a, b):
    """Separating-axis test for convex polygons a (K, 2), b (L, 2): True when their interiors overlap.

    Two convex sets are disjoint iff some edge normal of either separates their projections
    (Gottschalk et al. 1996; Ericson, Real-Time Collision Detection, 2005, sec. 5.2.1).
    """
    return not (_separated_by_edges_of(a, a, b) or _separated_by_edges_of(b, a, b))


# ---------------------------------------------------------------- the edge grid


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


# ---------------------------------------------------------------- shore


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


# ---------------------------------------------------------------- zones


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


# ---------------------------------------------------------------- contacts


@kernel
def contacts_kernel(x, y, heading, speed, kts, max_range, pairs, dense, n_own):
    """Contacts, one row per ordered pair (own, other) with centres within max_range and own < n_own
    (the ships that decide; the others, e.g. remote ships, are contacts only), sorted by own then
    other.  dense: test every pair; else pairs (P, 2), i < j in any order, are the candidates.

    Returns (ids (2, R): own, other; f (10, R): range, true bearing, relative bearing, target angle,
    CPA, TCPA, relative speed (kt), range rate (kt), intercept range of own and of the other).
    Speeds are converted to yd/s with kts (yd/s per knot).

    The pairs are placed in (i, j) order (dense: as enumerated; else after two stable counting
    sorts), each at the write heads of ships i and j, so every ship's rows come out in order of the
    other ship; then the rows are computed in sequence (_contact_row; computing both rows of a pair
    at once is cheaper in arithmetic, but writing them far apart costs more).
    """
    n = len(x)
    deg = np.zeros(n + 1, np.int64)
    if dense:
        for i in range(n):
            for j in range(i + 1, n):
                if math.hypot(x[j] - x[i], y[j] - y[i]) <= max_range:
                    deg[i + 1] += 1
                    deg[j + 1] += 1
    else:
        for p in range(len(pairs)):
            deg[pairs[p, 0] + 1] += 1
            deg[pairs[p, 1] + 1] += 1
    deg[n_own + 1:] = 0  # no rows of their own for ships from n_own on
    head = np.cumsum(deg)[:n]
    rows = deg.sum()
    ids = np.empty((2, rows), np.int64)
    if dense:
        for i in range(n):
            for j in range(i + 1, n):
                if math.hypot(x[j] - x[i], y[j] - y[i]) <= max_range:
                    _place(i, j, head, ids, n_own)
    else:
        order = _counting_sort(pairs[:, 1], n, np.arange(len(pairs)))
        for p in _counting_sort(pairs[:, 0], n, order):
            _place(pairs[p, 0], pairs[p, 1], head, ids, n_own)
    return ids, contact_rows_kernel(ids, x, y, heading, speed, kts)


@kernel
def contact_rows_kernel(ids, x, y, heading, speed, kts):
    """contacts_kernel's f for given rows ids (2, R) (own, other)."""
    n = len(x)
    hx, hy, v = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        r = heading[i] * RAD
        hx[i], hy[i], v[i] = math.sin(r), math.cos(r), speed[i] * kts
    f = np.empty((10, ids.shape[1]))
    for k in range(ids.shape[1]):
        _contact_row(k, ids[0, k], ids[1, k], f, x, y, heading, hx, hy, v, kts)
    return f


@row_kernel
def _place(i, j, head, ids, n_own):
    """Rows (i, j) and (j, i) at the write heads of ships i and j (each only if that ship is < n_own)."""
    if i < n_own:
        k = head[i]
        head[i] += 1
        ids[0, k], ids[1, k] = i, j
    if j < n_own:
        m = head[j]
        head[j] += 1
        ids[0, m], ids[1, m] = j, i


@kernel
def _counting_sort(key, n, order):
    """order (indices into key, values 0..n-1) stably sorted by key."""
    start = np.zeros(n + 1, np.int64)
    for p in order:
        start[key[p] + 1] += 1
    start = np.cumsum(start)
    out = np.empty_like(order)
    for p in order:
        out[start[key[p]]] = p
        start[key[p]] += 1
    return out


@row_kernel
def _contact_row(k, o, t, f, x, y, heading, hx, hy, v, kts):
    """Row k: own ship o, contact t (hx, hy heading vectors, v speeds in yd/s).

    Relative-motion plot: r = p_t - p_o, v = v_t - v_o, t_cpa = -(r . v)/|v|^2 (0 without relative
    motion), cpa = |r + v t_cpa|, range rate = r . v / |r|.  Seed intercept: p_o + t1 h_o = p_t + t2 h_t
    by Cramer's rule, t1 = (r x h_t)/(h_o x h_t), t2 = (r x h_o)/(h_o x h_t), valid only ahead of
    both (t1, t2 > 0; course lines not parallel), else inf.  Target angle: own ship's relative
    bearing seen from the contact.
    """
    dx, dy = x[t] - x[o], y[t] - y[o]
    rng = math.hypot(dx, dy)
    tb = bearing(dx, dy)
    rvx, rvy = v[t] * hx[t] - v[o] * hx[o], v[t] * hy[t] - v[o] * hy[o]
    rv2 = rvx * rvx + rvy * rvy
    rdv = dx * rvx + dy * rvy
    tcpa = -rdv / rv2 if rv2 > EPS else 0.0
    den = cross(hx[o], hy[o], hx[t], hy[t])
    t1 = cross(dx, dy, hx[t], hy[t]) / den
    t2 = cross(dx, dy, hx[o], hy[o]) / den
    ok = abs(den) > 1e-9 and t1 > 0 and t2 > 0
    f[0, k] = rng
    f[1, k] = tb
    f[2, k] = norm360(tb - heading[o])
    f[3, k] = norm360(bearing(-dx, -dy) - heading[t])
    f[4, k] = math.hypot(dx + rvx * tcpa, dy + rvy * tcpa)
    f[5, k] = tcpa
    f[6, k] = math.sqrt(rv2) / kts
    f[7, k] = (rdv / rng if rng > 0 else 0.0) / kts
    f[8, k] = t1 if ok else np.inf
    f[9, k] = t2 if ok else np.inf


def pairs_within(x, y, radius):
    """Unordered ship pairs (i < j, any order) with centres within radius, (P, 2) int64, from a cKDTree."""
    if len(x) < 2:
        return np.empty((0, 2), np.int64)
    tree = cKDTree(np.column_stack([x, y]))
    return np.ascontiguousarray(tree.query_pairs(radius, output_type="ndarray"), dtype=np.int64).reshape(-1, 2)


NO_PAIRS = np.empty((0, 2), np.int64)


# ---------------------------------------------------------------- hulls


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


# ---------------------------------------------------------------- argument handling


_F64 = np.dtype(np.float64)


def ship_arrays(*values):
    """1-D contiguous, writeable float64 arrays of one common length (numpy broadcasting of scalars
    and length-1 arrays); arrays that already are pass through untouched.  (numba compiles a kernel
    separately for read-only arrays, so read-only inputs are copied.)"""
    n = None
    for v in values:
        if not (type(v) is np.ndarray and v.dtype is _F64 and v.ndim == 1 and (n is None or len(v) == n)):
            break
        fl = v.flags
        if not (fl.c_contiguous and fl.writeable):
            break
        n = len(v)
    else:
        return values
    arrs = [np.asarray(v, dtype=np.float64) for v in values]
    if any(a.ndim > 1 for a in arrs):
        raise ValueError(f"expected 1-D arrays of ship values, got shapes {[a.shape for a in arrs]}")
    lengths = {a.size for a in arrs if a.ndim == 1} - {1}
    if len(lengths) > 1:
        raise ValueError(f"ship arrays of different lengths {sorted(lengths)}")
    n = lengths.pop() if lengths else 1
    out = []
    for a in arrs:
        if a.size == n and a.ndim == 1:
            fl = a.flags
            out.append(a if fl.c_contiguous and fl.writeable else np.array(a, order="C"))
        else:
            b = np.empty(n)
            b[:] = a.reshape(-1)[0] if a.size else np.nan
            out.append(b)
    return tuple(out)


@contextmanager
def broad_phase(dense):
    """Force the all-pairs / all-edges path (dense=True) or the cKDTree / grid path, for tests and benchmarks."""
    global DENSE_SHIPS, DENSE_HULLS, DENSE_CHART
    old = DENSE_SHIPS, DENSE_HULLS, DENSE_CHART
    DENSE_SHIPS, DENSE_HULLS, DENSE_CHART = (1 << 62, 1 << 62, True) if dense else (0, 0, False)
    try:
        yield
    finally:
        DENSE_SHIPS, DENSE_HULLS, DENSE_CHART = old
