"""Small vectorised plane-geometry kernels shared by the sensing functions (yards, radians inside)."""

from __future__ import annotations

import numpy as np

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
    wx, wy = ax - px, ay - py
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = cross(wx, wy, ex, ey) / den
        u = cross(wx, wy, hx, hy) / den
    hit = (np.abs(den) > EPS) & (t >= 0) & (t <= tmax) & (u >= 0) & (u <= 1)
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
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = np.where(ll > 0, ((px - ax) * ex + (py - ay) * ey) / ll, 0.0)
    t = np.clip(t, 0.0, 1.0)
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
