"""Scalar plane geometry of the kernels: cross products, bearings, rays and segments, convex polygons."""

from __future__ import annotations

import math

import numpy as np

from ...kernels import kernel
from ...kernels.angles import norm360  # (one definition for every kernel)

EPS = 1e-12
DEG = 180.0 / math.pi  # the same double as numpy's degrees() factor
RAD = math.pi / 180.0  # and radians()


@kernel
def cross(ax, ay, bx, by):
    """z-component of the 2-D cross product a x b."""
    return ax * by - ay * bx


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
