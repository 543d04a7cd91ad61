"""Maneuvering zones (the seed's boxes I-V) and channel beacons, per ship."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..units import bearing_to, relative_bearing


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
    """Zone membership, zone-centre and beacon bearings for N ships on chart."""
    x, y, heading = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (x, y, heading))
    idx = chart.zone_index(x, y)
    names = chart.zone_names
    cx = np.array([chart.zone_centers[z][0] for z in names] + [np.nan])[idx]
    cy = np.array([chart.zone_centers[z][1] for z in names] + [np.nan])[idx]
    restricted = np.array([chart.zone_water.get(z) == "restricted" for z in names] + [False])[idx]
    inside = idx >= 0
    ctb = np.where(inside, bearing_to(cx - x, cy - y), np.nan)
    btb, brb, brg = {}, {}, {}
    for b, (bx, by) in chart.beacons.items():  # a handful of beacons, vectorised over ships
        btb[b] = bearing_to(bx - x, by - y)
        brb[b] = relative_bearing(btb[b], heading)
        brg[b] = np.hypot(bx - x, by - y)
    return ZoneTable(
        zone=np.array([*names, ""], dtype=object)[idx], zone_index=idx, restricted=restricted,
        center_x=cx, center_y=cy, center_true_bearing=ctb,
        center_rel_bearing=np.where(inside, relative_bearing(ctb, heading), np.nan),
        center_range_yd=np.hypot(cx - x, cy - y),
        beacon_true_bearing=btb, beacon_rel_bearing=brb, beacon_range_yd=brg,
    )
