"""Hull outlines (length x beam, oriented by heading) and their overlaps with each other and the land."""

from __future__ import annotations

import numpy as np

from . import geometry

BOW_FRACTION = 0.2  # pointed bow: the entrance runs over the forward 20 % of the length
_SHAPES = ("rect", "pointed")


def _pointed(shape):
    if shape not in _SHAPES:
        raise ValueError(f"hull shape {shape!r}: expected 'rect' or 'pointed'")
    return shape == "pointed"


def hull_outline(x, y, heading, length, beam, shape="pointed"):
    """Hull vertices (N, K, 2), yards, centred on the reference point: "rect" (K=4) or "pointed" (K=5).

    Local (forward a, starboard b) -> world: p + a f + b s, f = heading vector, s = heading + 90 deg
    (geometry.outline).
    """
    pointed = _pointed(shape)
    x, y, heading, length, beam = geometry.ship_arrays(x, y, heading, length, beam)
    return geometry.outlines(x, y, heading, length, beam, pointed, BOW_FRACTION)


def hull_overlaps(x, y, heading, length, beam, shape="pointed", candidates=None, candidates_range=0.0):
    """(P, 2) pairs i < j whose hull outlines overlap, sorted: circumscribed-circle broad phase (all pairs
    up to geometry.DENSE_HULLS ships, a cKDTree above), separating-axis narrow phase (geometry.hull_pairs_kernel).
    `candidates`, every pair i < j within `candidates_range` (e.g. the contact search's), replace the
    cKDTree when that range covers two hull radii."""
    pointed = _pointed(shape)
    x, y, heading, length, beam = geometry.ship_arrays(x, y, heading, length, beam)
    if len(x) <= geometry.DENSE_HULLS:
        return geometry.hull_pairs_kernel(x, y, heading, length, beam, pointed, BOW_FRACTION, geometry.NO_PAIRS, True)
    reach = 2 * float(np.hypot(length / 2, beam / 2).max(initial=0.0))
    if candidates is None or not candidates_range >= reach:
        candidates = geometry.pairs_within(x, y, reach)
    pairs = geometry.hull_pairs_kernel(x, y, heading, length, beam, pointed, BOW_FRACTION, candidates, False)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def hull_aground(x, y, heading, length, beam, chart, shape="pointed"):
    """True per ship when a hull vertex is on land, a hull edge crosses the shore, or land lies inside the hull.

    Only ships whose circumscribed circle reaches a shore segment get the polygon tests
    (geometry.aground_kernel, candidates from the chart's edge grid).
    """
    pointed = _pointed(shape)
    x, y, heading, length, beam = geometry.ship_arrays(x, y, heading, length, beam)
    g = chart.edge_grid()
    return geometry.aground_kernel(x, y, heading, length, beam, pointed, BOW_FRACTION, g.params, g.index, g.edges)
