"""Zone membership and bearings to zone centres and channel beacons."""

import math

import numpy as np
import pytest

from oodsim.sensing.zones import zone_info
from oodsim.world.chart import load_chart

LAKE = load_chart("roys_lake")


def test_zone_of_each_centre_and_outside():
    names = LAKE.zone_names
    x = np.array([LAKE.zone_centers[z][0] for z in names] + [20000.0])
    y = np.array([LAKE.zone_centers[z][1] for z in names] + [0.0])
    t = zone_info(x + 100, y, np.zeros(len(x)), LAKE)
    assert list(t.zone) == names + [""]
    assert t.zone_index.tolist() == [0, 1, 2, 3, 4, -1]
    assert t.restricted.tolist() == [False, False, False, True, True, False]
    # 100 yd east of its centre heading north: the centre bears 270 true, 270 relative
    assert t.center_true_bearing[:5] == pytest.approx([270.0] * 5)
    assert t.center_range_yd[:5] == pytest.approx([100.0] * 5)
    assert math.isnan(t.center_rel_bearing[5])


def test_beacon_bearings_and_ranges():
    (dx, dy) = LAKE.beacons["D"]
    t = zone_info([dx, dx + 1000], [dy - 1000, dy], [0.0, 90.0], LAKE)
    assert t.beacon_true_bearing["D"] == pytest.approx([0.0, 270.0])
    assert t.beacon_rel_bearing["D"] == pytest.approx([0.0, 180.0])
    assert t.beacon_range_yd["D"] == pytest.approx([1000.0, 1000.0])
    assert set(t.beacon_range_yd) == {"D", "F"}


def test_relative_bearing_to_centre_follows_heading():
    cx, cy = LAKE.zone_centers["II"]
    t = zone_info([cx - 500, cx - 500], [cy, cy], [0.0, 45.0], LAKE)
    assert t.center_rel_bearing == pytest.approx([90.0, 45.0])
