"""Hull outlines (length x beam, oriented by heading) and their overlaps with each other and the land."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..units import heading_vector
from .geometry import convex_overlap, inside_convex, segments_cross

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
    """(P, 2) pairs i < j whose hull outlines overlap: cKDTree broad phase, separating-axis narrow phase."""
    poly = hull_outline(x, y, heading, length, beam, shape)
    n = len(poly)
    if n < 2:
        return np.empty((0, 2), dtype=np.intp)
    r = np.broadcast_to(_radius(length, beam), (n,))
    centres = np.column_stack([np.broadcast_to(x, (n,)), np.broadcast_to(y, (n,))]).astype(float)
    pairs = cKDTree(centres).query_pairs(2 * float(r.max()), output_type="ndarray").astype(np.intp)
    if not len(pairs):
        return pairs
    i, j = pairs[:, 0], pairs[:, 1]
    near = np.hypot(*(centres[i] - centres[j]).T) < r[i] + r[j]
    i, j = i[near], j[near]
    hit = convex_overlap(poly[i], poly[j])
    out = np.column_stack([i[hit], j[hit]])
    return out[np.lexsort((out[:, 1], out[:, 0]))]


def hull_aground(x, y, heading, length, beam, chart, shape="pointed"):
    """True per ship when a hull vertex is on land, a hull edge crosses the shore, or land lies inside the hull."""
    poly = hull_outline(x, y, heading, length, beam, shape)
    n, k = poly.shape[:2]
    out = ~chart.is_water(poly[..., 0], poly[..., 1]).all(axis=1)
    r = float(np.max(_radius(length, beam)))
    ships = cKDTree(np.column_stack([np.broadcast_to(x, (n,)), np.broadcast_to(y, (n,))]))
    pr = ships.sparse_distance_matrix(chart.segment_tree, r + chart.max_half_segment, output_type="ndarray")
    si, sj = pr["i"].astype(np.intp), pr["j"].astype(np.intp)
    if len(si):
        p, q, seg = poly[si], np.roll(poly[si], -1, axis=1), chart.segments[sj][:, None, :]
        crossing = segments_cross(p, q, seg).any(axis=1)
        s0 = chart.segments[sj]
        ends = inside_convex(s0[:, 0], s0[:, 1], poly[si]) | inside_convex(s0[:, 2], s0[:, 3], poly[si])
        bad = crossing | ends
        out[si[bad]] = True
    return out
