"""Maneuvering zones (the seed's boxes I-V) and channel beacons, per ship."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from . import geometry


@dataclass
class ZoneTable:
    """Per ship: its zone, the zone centre and every beacon as bearings (deg) and ranges (yd)."""

    zone: np.ndarray  # zone name, '' outside every zone
    zone_index: np.ndarray  # index into chart.zone_names, -1 outside
    restricted: np.ndarray  # zone's water is "restricted" (the channel, IV-V)
    center_x: np.ndarray
    center_y: np.ndarray
    center_true_bearing: np.ndarray  # nan outside every zone
    center_rel_bearing: np.ndarray
    center_range_yd: np.ndarray
    beacon_true_bearing: dict  # beacon name -> (N,) degrees true
    beacon_rel_bearing: dict  # beacon name -> (N,) degrees relative
    beacon_range_yd: dict  # beacon name -> (N,) yards


def zone_info(x, y, heading, chart) -> ZoneTable:
    """Zone membership, zone-centre and beacon bearings for N ships on chart (geometry.zone_kernel:
    the even-odd test against the chart's zone grid, then bearings and ranges)."""
    x, y, heading = geometry.ship_arrays(x, y, heading)
    g, za = chart.zone_grid(), chart.zone_arrays
    idx, f = geometry.zone_kernel(x, y, heading, g.params, g.index, g.edges, g.group, g.n_groups, za["centers"],
                                  za["beacons"])
    names, nb = za["beacon_names"], len(za["beacon_names"])
    return ZoneTable(  # positional, in field order (checked below)
        za["names"][idx], idx, za["restricted"][idx], f[0], f[1], f[2], f[3], f[4],
        dict(zip(names, f[5:5 + nb])), dict(zip(names, f[5 + nb:5 + 2 * nb])), dict(zip(names, f[5 + 2 * nb:])))


assert [f.name for f in fields(ZoneTable)] == [
    "zone", "zone_index", "restricted", "center_x", "center_y", "center_true_bearing", "center_rel_bearing",
    "center_range_yd", "beacon_true_bearing", "beacon_rel_bearing", "beacon_range_yd"], \
    "zone_info builds ZoneTable positionally"
