"""Shore hazards per ship: the seed's forward-of-beam/DR-line check and robust ray-casts.

Candidate (ship, segment) pairs: all of them for small fleets and charts, else the chart's
segment-midpoint cKDTree bounds them by the look-ahead (never a Python loop over ships or segments).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from ..units import bearing_to, heading_vector, norm360, relative_bearing
from .geometry import Candidates, point_segment, ray_segment, segments_cross

DR_LENGTH_YD = 1000.0  # the seed's dead-reckoning line; pass more for big ships
LOOKAHEAD_YD = 6000.0  # ray-cast and nearest-point search radius, about 3 nmi
BEAM_CUTOFF_DEG = 80.0  # the seed drops shore points from 080 to 280 relative
RAYS_REL_DEG = (30.0, 330.0, 60.0, 300.0, 90.0, 270.0)


@dataclass
class ShoreTable:
    """Shore picture per ship (arrays of length N; ray_range_yd is (N, K)). Yards, degrees."""

    in_water: np.ndarray  # ship's reference point is in water
    ahead_range_yd: np.ndarray  # along the heading to the first shore crossing; inf beyond look-ahead
    ray_rel_deg: np.ndarray  # (K,) relative angles of the side rays, [0, 360)
    ray_range_yd: np.ndarray  # (N, K) range along each side ray; inf beyond look-ahead
    nearest_yd: np.ndarray  # nearest shore in any direction; inf beyond look-ahead
    nearest_rel_bearing: np.ndarray  # relative bearing of that point; nan when none
    nearest_x: np.ndarray
    nearest_y: np.ndarray
    point_index: np.ndarray  # seed: nearest boundary vertex forward of the beam (index into chart.vertices); -1 none
    point_x: np.ndarray
    point_y: np.ndarray
    point_range_yd: np.ndarray
    point_rel_bearing: np.ndarray
    seg_a: np.ndarray  # the two segments meeting at that vertex (index into chart.segments); -1 none
    seg_b: np.ndarray
    dr_range_yd: np.ndarray  # seed: range to where the DR line meets seg_a/seg_b; inf if it does not
    dr_length_yd: float
    lookahead_yd: float

    def ray(self, rel_deg):
        """Range column of the side ray at relative angle rel_deg (0 gives ahead_range_yd)."""
        r = norm360(rel_deg)
        if r == 0.0:
            return self.ahead_range_yd
        k = np.flatnonzero(np.isclose(self.ray_rel_deg, r))
        if not len(k):
            raise KeyError(f"no ray at {rel_deg} deg relative (have {self.ray_rel_deg.tolist()})")
        return self.ray_range_yd[:, k[0]]


def shore_ahead(x, y, heading, chart, dr_length_yd=DR_LENGTH_YD, lookahead_yd=LOOKAHEAD_YD,
                rays_rel_deg=RAYS_REL_DEG, beam_cutoff_deg=BEAM_CUTOFF_DEG) -> ShoreTable:
    """Shore hazards for N ships at (x, y) yd, heading deg true, on chart."""
    x, y, heading = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (x, y, heading))
    rays = norm360(np.asarray(rays_rel_deg, dtype=float).reshape(-1))
    reach = max(lookahead_yd, dr_length_yd)
    c = Candidates(x, y, len(chart.segments), chart.segment_tree, reach + chart.max_half_segment)
    px, py, s = x[c.i], y[c.i], chart.segments[c.j]

    # ray-casts: ahead plus side rays, (P, 1 + K) distances reduced per ship with a minimum
    ang = np.concatenate([[0.0], rays])
    hx, hy = heading_vector(heading[c.i][:, None] + ang[None, :])
    cast = c.min(ray_segment(px[:, None], py[:, None], hx, hy, s[:, None, :], tmax=lookahead_yd))

    # nearest shore point in any direction (within the look-ahead)
    d, qx, qy = point_segment(px, py, s)
    k = c.argmin(np.where(d <= lookahead_yd, d, np.inf))
    near, nx, ny = _take(d, k, np.inf), _take(qx, k, np.nan), _take(qy, k, np.nan)
    nrb = np.where(k >= 0, relative_bearing(bearing_to(nx - x, ny - y), heading), np.nan)

    seed = _seed_check(x, y, heading, chart, dr_length_yd, lookahead_yd, beam_cutoff_deg)
    return ShoreTable(
        in_water=chart.is_water(x, y), ahead_range_yd=cast[:, 0], ray_rel_deg=rays, ray_range_yd=cast[:, 1:],
        nearest_yd=near, nearest_rel_bearing=nrb, nearest_x=nx, nearest_y=ny, **seed,
        dr_length_yd=float(dr_length_yd), lookahead_yd=float(lookahead_yd),
    )


def _seed_check(x, y, heading, chart, dr_length_yd, lookahead_yd, beam_cutoff_deg):
    """Seed method: nearest vertex forward of the beam, its two segments, their crossing with the DR line."""
    c = Candidates(x, y, len(chart.vertices), chart.vertex_tree, lookahead_yd)
    vx, vy = chart.vertices[c.j, 0], chart.vertices[c.j, 1]
    dx, dy = vx - x[c.i], vy - y[c.i]
    vd = np.hypot(dx, dy)
    rb = relative_bearing(bearing_to(dx, dy), heading[c.i])
    fwd = ((rb < beam_cutoff_deg) | (rb > 360.0 - beam_cutoff_deg)) & (vd <= lookahead_yd)
    k = c.argmin(np.where(fwd, vd, np.inf))
    has = k >= 0
    v = _take(c.j, k, -1)
    segs = np.where(has[:, None], chart.vertex_segments[np.maximum(v, 0)], -1)
    hx, hy = heading_vector(heading)
    two = chart.segments[np.maximum(segs, 0)]  # (N, 2, 4)
    dr = ray_segment(x[:, None], y[:, None], hx[:, None], hy[:, None], two, tmax=dr_length_yd).min(axis=1)
    return dict(
        point_index=v, point_x=_take(vx, k, np.nan), point_y=_take(vy, k, np.nan),
        point_range_yd=_take(vd, k, np.inf), point_rel_bearing=_take(rb, k, np.nan),
        seg_a=segs[:, 0], seg_b=segs[:, 1], dr_range_yd=np.where(has, dr, np.inf),
    )


def _take(a, k, fill):
    """a[k] where k >= 0, else fill (k from Candidates.argmin; a may be empty)."""
    if len(a) == 0:
        return np.full(k.shape, fill, dtype=np.result_type(a, np.asarray(fill)))
    return np.where(k >= 0, a[np.maximum(k, 0)], fill)


def crosses_shore(x0, y0, x1, y1, chart):
    """True where the straight track (x0, y0) -> (x1, y1) meets any shore segment (vectorised)."""
    x0, y0, x1, y1 = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (x0, y0, x1, y1))
    half = float(np.hypot(x1 - x0, y1 - y0).max(initial=0)) / 2
    c = Candidates((x0 + x1) / 2, (y0 + y1) / 2, len(chart.segments), chart.segment_tree,
                   half + chart.max_half_segment)
    p, q = np.column_stack([x0[c.i], y0[c.i]]), np.column_stack([x1[c.i], y1[c.i]])
    return c.any(segments_cross(p, q, chart.segments[c.j]))
