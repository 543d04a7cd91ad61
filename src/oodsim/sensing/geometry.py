"""Small vectorised plane-geometry kernels shared by the sensing functions (yards, radians inside)."""

from __future__ import annotations

from contextlib import contextmanager
from functools import lru_cache

import numpy as np
from scipy.spatial import cKDTree

EPS = 1e-12


def cross(ax, ay, bx, by):
    """z-component of the 2-D cross product a x b."""
    return ax * by - ay * bx


def ray_segment(px, py, hx, hy, seg, tmax=np.inf):
    """Distance t >= 0 along the ray p + t h (h unit) to segment seg (.., 4); inf if missed or t > tmax.

    Solves p + t h = a + u (b - a) with Cramer's rule: t = ((a-p) x e)/(h x e), u = ((a-p) x h)/(h x e).
    """
    ax, ay, ex, ey = seg[..., 0], seg[..., 1], seg[..., 2] - seg[..., 0], seg[..., 3] - seg[..., 1]
    den = cross(hx, hy, ex, ey)
    ok = np.abs(den) > EPS
    den = np.where(ok, den, 1.0)  # parallel: masked below; avoids errstate's per-call cost
    wx, wy = ax - px, ay - py
    t = cross(wx, wy, ex, ey) / den
    u = cross(wx, wy, hx, hy) / den
    hit = ok & (t >= 0) & (t <= tmax) & (u >= 0) & (u <= 1)
    return np.where(hit, t, np.inf)


def segments_cross(p, q, seg):
    """True where segment p->q (.., 2 each) and segment seg (.., 4) intersect (touching counts)."""
    a, b = seg[..., :2], seg[..., 2:]
    d1 = _orient(a, b, p)
    d2 = _orient(a, b, q)
    d3 = _orient(p, q, a)
    d4 = _orient(p, q, b)
    proper = (d1 * d2 <= 0) & (d3 * d4 <= 0)
    # collinear segments need their extents to overlap too
    col = (d1 == 0) & (d2 == 0)
    lo = np.minimum(p, q)
    hi = np.maximum(p, q)
    lo2 = np.minimum(a, b)
    hi2 = np.maximum(a, b)
    ext = np.all((lo <= hi2) & (lo2 <= hi), axis=-1)
    return np.where(col, ext, proper)


def _orient(a, b, c):
    """Sign of (b - a) x (c - a): +1 left turn, -1 right, 0 collinear."""
    return np.sign(cross(b[..., 0] - a[..., 0], b[..., 1] - a[..., 1], c[..., 0] - a[..., 0], c[..., 1] - a[..., 1]))


def point_segment(px, py, seg):
    """Distance and closest point (d, qx, qy) from p to segment seg (.., 4)."""
    ax, ay, ex, ey = seg[..., 0], seg[..., 1], seg[..., 2] - seg[..., 0], seg[..., 3] - seg[..., 1]
    ll = ex * ex + ey * ey
    t = np.clip(((px - ax) * ex + (py - ay) * ey) / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
    qx, qy = ax + t * ex, ay + t * ey
    return np.hypot(px - qx, py - qy), qx, qy


def group_argmin(group, values, n):
    """For each group 0..n-1 the index (into values) of its smallest value; -1 for empty groups."""
    out = np.full(n, -1, dtype=np.intp)
    if len(values) == 0:
        return out
    order = np.lexsort((values, group))
    g = group[order]
    first = np.r_[True, g[1:] != g[:-1]]
    out[g[first]] = order[first]
    return out


def convex_overlap(a, b):
    """Separating-axis test for convex polygons a, b (P, K, 2): True where interiors overlap.

    Two convex sets are disjoint iff some edge normal of either separates their projections
    (Gottschalk et al. 1996; Ericson, Real-Time Collision Detection, 2005, sec. 5.2.1).
    """
    axes = np.concatenate([_normals(a), _normals(b)], axis=1)  # (P, 2K, 2)
    pa = np.einsum("pmd,pkd->pmk", axes, a)
    pb = np.einsum("pmd,pkd->pmk", axes, b)
    sep = (pa.max(-1) <= pb.min(-1)) | (pb.max(-1) <= pa.min(-1))
    return ~sep.any(axis=1)


def _normals(poly):
    """Edge normals (unnormalised) of polygons (P, K, 2)."""
    e = np.roll(poly, -1, axis=1) - poly
    return np.stack([-e[..., 1], e[..., 0]], axis=-1)


def inside_convex(px, py, poly):
    """True where point p (..) is strictly inside convex polygon poly (.., K, 2) of either orientation."""
    e = np.roll(poly, -1, axis=-2) - poly
    c = cross(e[..., 0], e[..., 1], px[..., None] - poly[..., 0], py[..., None] - poly[..., 1])
    return np.all(c > 0, axis=-1) | np.all(c < 0, axis=-1)


# ---------------------------------------------------------------- candidate pairs (broad phase)

DENSE_PAIRS = 4096  # up to this many (ship, item) pairs, testing all of them beats building a tree
DENSE_SHIPS = 64  # up to this many ships, ship-ship pairs are enumerated directly


def pairs_within(x, y, radius):
    """Unordered ship pairs (i < j) with centre distance <= radius, (P, 2); cKDTree above DENSE_SHIPS."""
    n = len(x)
    if n < 2:
        return np.empty((0, 2), dtype=np.intp)
    if n <= DENSE_SHIPS:
        i, j = _triu(n)
        keep = np.hypot(x[j] - x[i], y[j] - y[i]) <= radius
        return np.column_stack([i[keep], j[keep]]).astype(np.intp)
    pairs = cKDTree(np.column_stack([x, y])).query_pairs(radius, output_type="ndarray").astype(np.intp)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


@lru_cache(maxsize=64)
def _triu(n):
    """Indices i < j of n ships, cached."""
    return np.triu_indices(n, 1)


@lru_cache(maxsize=64)
def _dense_index(n, m):
    """All (i, j) pairs of n ships and m items, row-major; cached (read-only arrays)."""
    i, j = np.repeat(np.arange(n), m), np.tile(np.arange(m), n)
    i.flags.writeable = j.flags.writeable = False
    return i, j


class Candidates:
    """(ship i, item j) pairs that may lie within radius: all N x M when small, else a cKDTree query.

    Values computed per pair (inf where not relevant) are reduced per ship with min / argmin.
    """

    def __init__(self, x, y, n_items, item_tree, radius):
        self.n, self.m = len(x), n_items
        self.dense = self.n * self.m <= DENSE_PAIRS
        if self.dense:
            self.i, self.j = _dense_index(self.n, self.m)
        else:
            pr = cKDTree(np.column_stack([x, y])).sparse_distance_matrix(item_tree, radius, output_type="ndarray")
            self.i, self.j = pr["i"].astype(np.intp), pr["j"].astype(np.intp)

    def min(self, values):
        """Per-ship minimum of per-pair values (P, ...) -> (N, ...); inf where a ship has no pair."""
        if self.dense:
            return values.reshape(self.n, self.m, *values.shape[1:]).min(axis=1, initial=np.inf)
        out = np.full((self.n, *values.shape[1:]), np.inf)
        np.minimum.at(out, self.i, values)
        return out

    def argmin(self, values):
        """Per ship, the pair index of its smallest finite value; -1 when none is finite."""
        if self.dense:
            v = values.reshape(self.n, self.m)
            col = v.argmin(axis=1) if self.m else np.zeros(self.n, np.intp)
            k = np.arange(self.n) * self.m + col
            ok = np.isfinite(v[np.arange(self.n), col]) if self.m else np.zeros(self.n, bool)
            return np.where(ok, k, -1)
        fin = np.isfinite(values)
        k = group_argmin(self.i[fin], values[fin], self.n)
        return np.where(k >= 0, np.flatnonzero(fin)[np.maximum(k, 0)] if fin.any() else -1, -1)

    def any(self, flags):
        """Per ship: does any of its pairs have flag set."""
        out = np.zeros(self.n, bool)
        out[self.i[flags]] = True
        return out


@contextmanager
def broad_phase(dense):
    """Force the all-pairs (dense=True) or the cKDTree candidate path, for tests and benchmarks."""
    global DENSE_PAIRS, DENSE_SHIPS
    old = DENSE_PAIRS, DENSE_SHIPS
    DENSE_PAIRS, DENSE_SHIPS = (1 << 62, 1 << 62) if dense else (0, 0)
    try:
        yield
    finally:
        DENSE_PAIRS, DENSE_SHIPS = old
