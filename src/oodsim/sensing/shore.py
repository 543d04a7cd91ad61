"""Shore hazards per ship: the seed's forward-of-beam/DR-line check and robust ray-casts.

One kernel (geometry.shore_kernel) per call: candidate segments come from the chart's edge grid
(chart.edge_grid: rays walk the cells they cross, nearest-point searches visit rings of cells).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache

import numpy as np

from ..units import norm360
from . import geometry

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
    """Shore hazards for N ships at (x, y) yd, heading deg true, on chart.

    Rays: ahead plus the side rays, each to its first shore crossing within the look-ahead.  Nearest:
    the closest point of any segment within the look-ahead.  Seed check: the nearest boundary vertex
    forward of the beam (relative bearing inside +-beam_cutoff_deg), its two segments, and the range
    along the heading to where the DR line (dr_length_yd) meets one of them.
    """
    x, y, heading = geometry.ship_arrays(x, y, heading)
    rays, angles = _ray_angles(rays_rel_deg)
    g = chart.edge_grid()
    f, ints, wet = geometry.shore_kernel(x, y, heading, angles, float(lookahead_yd), float(dr_length_yd),
                                         float(beam_cutoff_deg), g.params, g.index, g.edges, chart.vertex_segments)
    k = len(angles)
    return ShoreTable(  # positional, in field order (checked below): keywords cost 0.6 us here
        wet, f[0], rays.copy(), f[1:k].T, f[k], f[k + 1], f[k + 2], f[k + 3], ints[0], f[k + 4], f[k + 5], f[k + 6],
        f[k + 7], ints[1], ints[2], f[k + 8], float(dr_length_yd), float(lookahead_yd))


assert [f.name for f in fields(ShoreTable)] == [
    "in_water", "ahead_range_yd", "ray_rel_deg", "ray_range_yd", "nearest_yd", "nearest_rel_bearing", "nearest_x",
    "nearest_y", "point_index", "point_x", "point_y", "point_range_yd", "point_rel_bearing", "seg_a", "seg_b",
    "dr_range_yd", "dr_length_yd", "lookahead_yd"], "shore_ahead builds ShoreTable positionally"


def _ray_angles(rays_rel_deg):
    """Side-ray angles normalised to [0, 360) and the kernel's angle list (0 = ahead, then the rays),
    cached for the usual tuple of angles."""
    try:
        return _rays(rays_rel_deg if type(rays_rel_deg) is tuple else
                     tuple(np.asarray(rays_rel_deg, dtype=float).reshape(-1).tolist()))
    except TypeError:  # unhashable items
        return _rays.__wrapped__(np.asarray(rays_rel_deg, dtype=float).reshape(-1))


@lru_cache(maxsize=32)
def _rays(rays_rel_deg):
    rays = norm360(np.asarray(rays_rel_deg, dtype=float).reshape(-1))
    angles = np.concatenate([[0.0], rays])
    rays.flags.writeable = False  # handed out as copies; angles stays writeable (numba types read-only apart)
    return rays, angles


def crosses_shore(x0, y0, x1, y1, chart):
    """True where the straight track (x0, y0) -> (x1, y1) meets any shore segment (touching counts; vectorised)."""
    x0, y0, x1, y1 = geometry.ship_arrays(x0, y0, x1, y1)
    g = chart.edge_grid()
    return geometry.tracks_cross(x0, y0, x1, y1, g.params, g.index, g.edges)
