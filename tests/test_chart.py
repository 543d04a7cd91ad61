"""roys_lake chart facts and load_chart validation."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path as MplPath
from scipy import ndimage

from oodsim.errors import UserError
from oodsim.sensing.geometry import broad_phase
from oodsim.units import YARDS_PER_NMI, bearing_to
from oodsim.world.chart import (builtin_charts, load_chart, local_to_lonlat, lonlat_to_local,
                                points_in_polygon, ring_segments)

CHANNEL_MIN_YD = 2000.0


@pytest.fixture(scope="module")
def lake():
    return load_chart("roys_lake")


@pytest.fixture(scope="module")
def grid(lake):
    xs = np.arange(-8800, 8800, 50.0)
    ys = np.arange(-7000, 6800, 50.0)
    gx, gy = np.meshgrid(xs, ys)
    return gx, gy, lake.is_water(gx, gy)


def _ring_gap(a, b):
    """Smallest distance between two rings (vertex-to-edge both ways), brute force."""
    def one(pts, segs):
        best = math.inf
        for px, py in pts:
            for x1, y1, x2, y2 in segs:
                ex, ey = x2 - x1, y2 - y1
                t = max(0.0, min(1.0, ((px - x1) * ex + (py - y1) * ey) / (ex * ex + ey * ey)))
                best = min(best, math.hypot(px - x1 - t * ex, py - y1 - t * ey))
        return best
    return min(one(a, ring_segments(b)), one(b, ring_segments(a)))


def test_builtin_by_name_and_path(lake):
    assert "roys_lake" in builtin_charts()
    assert lake.name == "roys_lake"
    again = load_chart(lake.source)
    assert np.array_equal(again.shore, lake.shore)


def test_origin_is_geodetic(lake):
    lat, lon, alt = lake.origin
    assert -90 < lat < 90 and -180 <= lon <= 180 and alt > 0


def test_lake_is_a_few_nautical_miles(lake):
    xmin, ymin, xmax, ymax = lake.bounds
    assert 7.5 <= (xmax - xmin) / YARDS_PER_NMI <= 9
    assert 5.5 <= (ymax - ymin) / YARDS_PER_NMI <= 6.5
    assert 24 <= len(lake.shore) <= 60


def test_one_island_in_sw_corner(lake):
    assert len(lake.islands) == 1
    cx, cy = lake.islands[0].mean(axis=0)
    assert cx < 0 and cy < 0


def test_water_is_connected(grid):
    _, _, wet = grid
    labels, count = ndimage.label(wet)  # 4-connected
    assert count == 1


def test_channel_is_wide_enough_for_a_carrier(lake):
    assert _ring_gap(lake.islands[0], lake.shore) >= CHANNEL_MIN_YD


def test_channel_centreline_from_f_to_d_is_clear_water(lake):
    (fx, fy), (dx, dy) = lake.beacons["F"], lake.beacons["D"]
    s = np.linspace(0, 1, 200)
    nx, ny = -(dy - fy), dx - fx
    nx, ny = nx / math.hypot(nx, ny), ny / math.hypot(nx, ny)
    for off in (-750.0, 0.0, 750.0):  # a 1,500 yd lane around the centreline
        assert lake.is_water(fx + s * (dx - fx) + off * nx, fy + s * (dy - fy) + off * ny).all()


def test_beacons_in_water_and_in_the_channel_zones(lake):
    assert set(lake.beacons) >= {"D", "F"}
    bx = np.array([lake.beacons[b][0] for b in "FD"])
    by = np.array([lake.beacons[b][1] for b in "FD"])
    assert lake.is_water(bx, by).all()
    assert list(lake.zone_of(bx, by)) == ["IV", "V"]


def test_beacon_rule_geometry(lake):
    """Heading 340-160 steers at D, 160-340 at F: the F->D line must fall in the first set."""
    (fx, fy), (dx, dy) = lake.beacons["F"], lake.beacons["D"]
    to_d = bearing_to(dx - fx, dy - fy)
    assert to_d >= 340 or to_d < 160
    assert 160 <= bearing_to(fx - dx, fy - dy) < 340


def test_zone_names_kinds_and_centres(lake):
    assert lake.zone_names == ["I", "II", "III", "IV", "V"]
    assert [lake.zone_water[z] for z in lake.zone_names] == ["open"] * 3 + ["restricted"] * 2
    cx = np.array([lake.zone_centers[z][0] for z in lake.zone_names])
    cy = np.array([lake.zone_centers[z][1] for z in lake.zone_names])
    assert lake.is_water(cx, cy).all()
    assert list(lake.zone_of(cx, cy)) == lake.zone_names


def test_zones_cover_the_water_without_overlap(lake, grid):
    gx, gy, wet = grid
    count = sum(points_in_polygon(gx, gy, p).astype(int) for p in lake.zones.values())
    assert (count[wet] == 1).all()
    assert (lake.zone_of(gx[wet], gy[wet]) != "").all()


def test_segments_and_vertex_adjacency(lake):
    assert lake.segments.shape == (len(lake.vertices), 4)
    assert np.array_equal(lake.segments[:, :2], lake.vertices)
    a, b = lake.vertex_segments.T
    assert np.allclose(lake.segments[a, 2:], lake.vertices)  # previous edge ends at the vertex
    assert np.allclose(lake.segments[b, :2], lake.vertices)  # next edge starts there


def test_lonlat_geometry_agrees_with_local_yards(lake):
    doc = json.loads(open(lake.source).read())
    for f in doc["features"]:
        if f["geometry"]["type"] == "Polygon":
            ll = np.array(f["geometry"]["coordinates"][0])
            x, y = lonlat_to_local(ll[:, 0], ll[:, 1], lake.origin)
            assert np.allclose(np.column_stack([x, y]), f["properties"]["xy_yd"][0], atol=0.05)


@given(st.floats(-20000, 20000), st.floats(-20000, 20000), st.floats(-60, 60), st.floats(-179, 179))
def test_local_lonlat_round_trip(x, y, lat0, lon0):
    org = (lat0, lon0, 0.0)
    lon, lat = local_to_lonlat(x, y, org)
    bx, by = lonlat_to_local(lon, lat, org)
    assert abs(bx - x) < 1e-6 and abs(by - y) < 1e-6


def test_one_minute_of_latitude_is_about_a_nautical_mile():
    x, y = lonlat_to_local(0.0, 45.0 + 1 / 60, (45.0, 0.0, 0.0))
    assert abs(y - YARDS_PER_NMI) / YARDS_PER_NMI < 0.002


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(st.floats(-9000, 9000), st.floats(-7000, 7000)), min_size=1, max_size=50))
def test_is_water_matches_reference(lake, pts):
    p = np.array(pts)
    ref = MplPath(lake.shore).contains_points(p) & ~MplPath(lake.islands[0]).contains_points(p)
    # points within a hair of an edge may go either way
    d = np.array([_edge_distance(px, py, lake.segments) for px, py in p])
    for dense in (True, False):  # the row index of the edge grid, and every edge
        with broad_phase(dense):
            got = lake.is_water(p[:, 0], p[:, 1])
        assert np.array_equal(got[d > 1e-6], ref[d > 1e-6])


def _edge_distance(px, py, segs):
    """Distance from p to the nearest of segs (M, 4), brute force."""
    a, e = segs[:, :2], segs[:, 2:] - segs[:, :2]
    t = np.clip(((px - a[:, 0]) * e[:, 0] + (py - a[:, 1]) * e[:, 1]) / (e * e).sum(axis=1), 0.0, 1.0)
    return float(np.hypot(px - a[:, 0] - t * e[:, 0], py - a[:, 1] - t * e[:, 1]).min())


# ---------------------------------------------------------------- bad charts


def _doc():
    ring = [[-120.0, 39.0], [-119.9, 39.0], [-119.9, 39.1], [-120.0, 39.0]]
    return {"type": "FeatureCollection", "properties": {"name": "t", "origin": {"lat": 39.0, "lon": -120.0}},
            "features": [{"type": "Feature", "properties": {"kind": "shore"},
                          "geometry": {"type": "Polygon", "coordinates": [ring]}}]}


def _write(tmp_path, doc, name="bad.geojson"):
    p = tmp_path / name
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return p


def _err(path):
    with pytest.raises(UserError) as e:
        load_chart(path)
    msg = str(e.value)
    assert "\n" not in msg
    return msg


def test_good_minimal_chart_loads(tmp_path):
    c = load_chart(_write(tmp_path, _doc()))
    assert len(c.shore) == 3 and c.islands == [] and c.zones == {}


def test_missing_file(tmp_path):
    msg = _err(tmp_path / "nope.geojson")
    assert "nope.geojson" in msg and "cannot read" in msg


def test_unknown_builtin_name():
    msg = _err("no_such_lake")
    assert "no_such_lake" in msg and "roys_lake" in msg


def test_invalid_json(tmp_path):
    msg = _err(_write(tmp_path, '{"type": "FeatureCollection",\n "features": [}'))
    assert "bad.geojson" in msg and "line 2" in msg and "invalid JSON" in msg


def test_missing_origin(tmp_path):
    d = _doc()
    del d["properties"]["origin"]
    msg = _err(_write(tmp_path, d))
    assert "bad.geojson" in msg and "properties.origin" in msg and "lat" in msg


def test_polygon_with_two_points(tmp_path):
    d = _doc()
    d["features"].append({"type": "Feature", "properties": {"kind": "zone", "name": "I"},
                          "geometry": {"type": "Polygon", "coordinates": [[[-120, 39], [-119.95, 39], [-120, 39]]]}})
    msg = _err(_write(tmp_path, d))
    assert "bad.geojson" in msg and "feature 1" in msg and "'I'" in msg and "at least 3" in msg


def test_unknown_feature_kind(tmp_path):
    d = _doc()
    d["features"][0]["properties"]["kind"] = "reef"
    msg = _err(_write(tmp_path, d))
    assert "bad.geojson" in msg and "feature 0" in msg and "'reef'" in msg and "shore" in msg


def test_no_shore(tmp_path):
    d = _doc()
    d["features"][0]["properties"]["kind"] = "island"
    assert "kind = 'shore'" in _err(_write(tmp_path, d))


def test_wrong_geometry_type(tmp_path):
    d = _doc()
    d["features"].append({"type": "Feature", "properties": {"kind": "beacon", "name": "D"},
                          "geometry": {"type": "Polygon", "coordinates": []}})
    msg = _err(_write(tmp_path, d))
    assert "feature 1" in msg and "Point" in msg


def test_xy_yd_disagreeing_with_lonlat(tmp_path):
    d = _doc()
    d["features"].append({"type": "Feature", "properties": {"kind": "beacon", "name": "D", "xy_yd": [5000, 0]},
                          "geometry": {"type": "Point", "coordinates": [-120.0, 39.0]}})
    msg = _err(_write(tmp_path, d))
    assert "feature 1" in msg and "xy_yd" in msg and "5000 yd" in msg
