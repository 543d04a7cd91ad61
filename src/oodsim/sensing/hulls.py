"""Hull outlines (length x beam, oriented by heading) and their overlaps with each other and the land."""

from __future__ import annotations

import numpy as np

from ..units import heading_vector
from .geometry import Candidates, convex_overlap, inside_convex, pairs_within, point_segment, segments_cross

BOW_FRACTION = 0.2  # pointed bow: the entrance runs over the forward 20 % of the length


def hull_outline(x, y, heading, length, beam, shape="pointed"):
    """Hull vertices (N, K, 2), yards, centred on the reference point: "rect" (K=4) or "pointed" (K=5).

    Local (forward a, starboard b) -> world: p + a f + b s, f = heading vector, s = heading + 90 deg.
    """
    x, y, heading, length, beam = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, float))
                                                         for v in (x, y, heading, length, beam)))
    h, w = length / 2, beam / 2
    if shape == "rect":
        a = np.stack([h, -h, -h, h], axis=1)
        b = np.stack([w, w, -w, -w], axis=1)
    elif shape == "pointed":
        sh = h - BOW_FRACTION * length
        a = np.stack([h, sh, -h, -h, sh], axis=1)
        b = np.stack([0 * w, w, w, -w, -w], axis=1)
    else:
        raise ValueError(f"hull shape {shape!r}: expected 'rect' or 'pointed'")
    fx, fy = heading_vector(heading)
    sx, sy = fy, -fx  # starboard: heading + 90 degrees
    px = x[:, None] + a * fx[:, None] + b * sx[:, None]
    py = y[:, None] + a * fy[:, None] + b * sy[:, None]
    return np.stack([px, py], axis=-1)


def _radius(length, beam):
    """Circumscribed radius of the outline about the reference point."""
    return np.hypot(np.asarray(length, float) / 2, np.asarray(beam, float) / 2)


def hull_overlaps(x, y, heading, length, beam, shape="pointed"):
    """(P, 2) pairs i < j whose hull outlines overlap: circle/cKDTree broad phase, separating-axis narrow phase."""
    x, y, heading, length, beam = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, float))
                                                         for v in (x, y, heading, length, beam)))
    r = _radius(length, beam)
    pairs = pairs_within(x, y, 2 * float(r.max(initial=0.0)))
    i, j = pairs[:, 0], pairs[:, 1]
    near = np.hypot(x[i] - x[j], y[i] - y[j]) < r[i] + r[j]
    if not near.any():
        return np.empty((0, 2), dtype=np.intp)
    i, j = i[near], j[near]
    ships = np.union1d(i, j)
    poly = np.zeros((len(x), 5 if shape == "pointed" else 4, 2))
    poly[ships] = hull_outline(x[ships], y[ships], heading[ships], length[ships], beam[ships], shape)
    hit = convex_overlap(poly[i], poly[j])
    return np.column_stack([i[hit], j[hit]])


def hull_aground(x, y, heading, length, beam, chart, shape="pointed"):
    """True per ship when a hull vertex is on land, a hull edge crosses the shore, or land lies inside the hull.

    Only ships whose circumscribed circle reaches a shore segment get the polygon tests.
    """
    x, y, heading, length, beam = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, float))
                                                         for v in (x, y, heading, length, beam)))
    r = _radius(length, beam)
    out = ~chart.is_water(x, y)
    c = Candidates(x, y, len(chart.segments), chart.segment_tree, float(r.max(initial=0.0)) + chart.max_half_segment)
    seg = chart.segments[c.j]
    close = point_segment(x[c.i], y[c.i], seg)[0] <= r[c.i]
    if not close.any():
        return out
    si, seg = c.i[close], seg[close]
    ships = np.unique(si)
    poly = hull_outline(x[ships], y[ships], heading[ships], length[ships], beam[ships], shape)
    out[ships] |= ~chart.is_water(poly[..., 0], poly[..., 1]).all(axis=1)
    p = poly[np.searchsorted(ships, si)]
    crossing = segments_cross(p, np.roll(p, -1, axis=1), seg[:, None, :]).any(axis=1)
    ends = inside_convex(seg[:, 0], seg[:, 1], p) | inside_convex(seg[:, 2], seg[:, 3], p)
    np.logical_or.at(out, si, crossing | ends)
    return out
