#!/usr/bin/env python3
"""Recompute a chart's GeoJSON lon/lat geometry from its design coordinates (`properties.xy_yd`, yards
about the chart origin) with the same WGS-84 ENU frame the simulator and DIS use (oodsim.geo).

    python scripts/chart_lonlat.py src/oodsim/world/charts/roys_lake.geojson
"""

import json
import sys

import numpy as np

from oodsim.world.chart import local_to_lonlat


def convert(ring, origin):
    xy = np.asarray(ring, dtype=float)
    lon, lat = local_to_lonlat(xy[:, 0], xy[:, 1], origin)
    return [[round(float(a), 8), round(float(b), 8)] for a, b in zip(lon, lat)]


def main(path):
    doc = json.load(open(path, encoding="utf-8"))
    o = doc["properties"]["origin"]
    origin = (o["lat"], o["lon"], o.get("alt_m", 0.0))
    doc["properties"]["frame"] = ("xy_yd = local ENU about origin (oodsim.geo.Frame, WGS-84): x yards east, "
                                  "y yards north; geometry = lon/lat degrees WGS-84")
    for f in doc["features"]:
        xy = f["properties"].get("xy_yd")
        if xy is None:
            continue
        g = f["geometry"]
        if g["type"] == "Polygon":
            g["coordinates"] = [convert(ring, origin) for ring in xy]
        elif g["type"] == "Point":
            g["coordinates"] = convert([xy], origin)[0]
    with open(path, "w", encoding="utf-8") as out:
        json.dump(doc, out, indent=1)
        out.write("\n")


if __name__ == "__main__":
    main(sys.argv[1])
