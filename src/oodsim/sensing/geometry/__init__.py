"""Plane-geometry kernels for the sensing functions and the chart's queries (yards; degrees at the
interfaces, radians inside), one file per job; every public name is importable from here.

| file | kernels |
|---|---|
| `plane.py` | scalar geometry: cross product, norm360 (kernels/angles.py's), bearing, ray and segment tests, convex overlap |
| `edge_grid.py` | `EdgeGrid` (the chart's edge index) and its walks: rays, nearest edge/vertex, even-odd |
| `shore.py` | the shore picture of N ships (`shore_kernel`), track crossings |
| `zones.py` | the zone each ship is in and its beacons (`zone_kernel`) |
| `contacts.py` | contact rows per (own, other) pair: range, bearings, CPA/TCPA (`contacts_kernel`) |
| `hulls.py` | hull outlines, overlapping hull pairs, ships aground |

The kernels of sensing/X.py are in geometry/X.py; sensing's other modules, and world.chart, are thin
wrappers that shape the arrays, call one kernel and build their tables.  Kernels may call kernels of
any file: the cache (oodsim.kernels) is keyed on every file a kernel depends on.

The kernels are the scalar form of the oodsim.units conventions (bearing = atan2(dx, dy) in degrees
normalised to [0, 360), heading vector (sin h, cos h), relative bearing = true - heading normalised),
evaluated in the same order as the numpy versions they replaced, so results agree bit for bit except
where numpy's arctan2 loop and the C library's atan2 (which numba calls) differ, by one ulp at most.
No fastmath: contracting a * b + c into a fused multiply-add would change the last bits.

``broad_phase(dense)`` switches every query between its index (cKDTree for ship pairs above
DENSE_SHIPS / DENSE_HULLS ships, the chart's EdgeGrid) and testing all pairs / all edges, so tests
can check one against the other.
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np

from ...kernels import kernel, row_kernel
from .contacts import NO_PAIRS, contact_rows_kernel, contacts_kernel, pairs_within
from .edge_grid import (GRID_CELL_FACTOR, GRID_MAX_SIDE, EdgeGrid, box_distance, cell_of, cells_along,
                        first_odd_group, first_odd_groups, grid_lists, margin, nearest_edge, nearest_vertex_ahead,
                        ray_cast, ring, ring_bound, ring_span, track_crosses)
from .hulls import aground_kernel, hull_pairs_kernel, outline, outlines
from .plane import (DEG, EPS, RAD, bearing, convex_overlap, cross, crosses_right, inside_convex, norm360, orient,
                    point_segment, ray_segment, segments_cross)
from .shore import shore_kernel, tracks_cross
from .zones import zone_kernel

__all__ = [
    "DEG", "DENSE_CHART", "DENSE_HULLS", "DENSE_SHIPS", "EPS", "GRID_CELL_FACTOR", "GRID_MAX_SIDE", "NO_PAIRS", "RAD",
    "EdgeGrid", "aground_kernel", "bearing", "box_distance", "broad_phase", "cell_of", "cells_along",
    "contact_rows_kernel", "contacts_kernel", "convex_overlap", "cross", "crosses_right", "first_odd_group",
    "first_odd_groups", "grid_lists", "hull_pairs_kernel", "inside_convex", "kernel", "margin", "nearest_edge",
    "nearest_vertex_ahead", "norm360", "orient", "outline", "outlines", "pairs_within", "point_segment", "ray_cast",
    "ray_segment", "ring", "ring_bound", "ring_span", "row_kernel", "segments_cross", "ship_arrays", "shore_kernel",
    "track_crosses", "tracks_cross", "zone_kernel"]

DENSE_SHIPS = 64  # contacts: up to this many ships every pair is tested in the kernel; above, a cKDTree finds them
DENSE_HULLS = 32  # the same for hull overlaps (whose pair radius, two hull radii, is small)
DENSE_CHART = False  # True: chart queries test every edge (a one-cell grid); for tests and benchmarks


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
