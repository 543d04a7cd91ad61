"""Hull outlines, ship-ship overlap (SAT) and grounding against brute-force polygon references."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oodsim.sensing.geometry import broad_phase
from oodsim.sensing.hulls import hull_aground, hull_outline, hull_overlaps
from oodsim.units import m_to_yd
from oodsim.world.chart import load_chart


LAKE = load_chart("roys_lake")
# length x waterline beam, yards: CG-47 173 x 16.8 m, CVN-68 333 x 40.8 m, AOE/AOR 201 x 32 m
CG, CV, AOR = (m_to_yd(173.0), m_to_yd(16.8)), (m_to_yd(333.0), m_to_yd(40.8)), (m_to_yd(201.0), m_to_yd(32.0))


def _seg_x(p1, p2, q1, q2):
    def o(a, b, c):
        v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        return (v > 1e-9) - (v < -1e-9)
    return o(p1, p2, q1) * o(p1, p2, q2) < 0 and o(q1, q2, p1) * o(q1, q2, p2) < 0


def _inside(p, poly):
    s = [(b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) for a, b in zip(poly, poly[1:] + poly[:1])]
    return all(v > 1e-9 for v in s) or all(v < -1e-9 for v in s)


def ref_overlap(a, b):
    """Convex polygons overlap iff two edges cross properly or a vertex of one is inside the other."""
    ea, eb = list(zip(a, a[1:] + a[:1])), list(zip(b, b[1:] + b[:1]))
    return (any(_seg_x(*e, *f) for e in ea for f in eb) or any(_inside(p, b) for p in a)
            or any(_inside(p, a) for p in b))


ship = st.tuples(st.floats(-400, 400), st.floats(-400, 400), st.floats(0, 359.99),
                 st.floats(20, 350), st.floats(5, 80))


@settings(max_examples=150, deadline=None)
@given(st.lists(ship, min_size=0, max_size=7), st.sampled_from(["rect", "pointed"]))
def test_overlaps_match_brute_force(ships, shape):
    for dense in (True, False):
        with broad_phase(dense):
            _test_overlaps_match_brute_force(ships, shape)


def _test_overlaps_match_brute_force(ships, shape):
    if not ships:
        assert hull_overlaps([], [], [], [], [], shape).shape == (0, 2)
        return
    x, y, h, ln, bm = (np.array(v) for v in zip(*ships))
    got = {tuple(p) for p in hull_overlaps(x, y, h, ln, bm, shape).tolist()}
    polys = [[tuple(v) for v in p] for p in hull_outline(x, y, h, ln, bm, shape).tolist()]
    for i in range(len(ships)):
        for j in range(i + 1, len(ships)):
            ref = ref_overlap(polys[i], polys[j])
            if ref != ((i, j) in got):
                # only grazing contacts may differ: nudging apart by a hair must separate them
                assert _grazing(polys[i], polys[j])


def _grazing(a, b):
    ea, eb = list(zip(a, a[1:] + a[:1])), list(zip(b, b[1:] + b[:1]))
    dist = min(_pt_seg(p, *e) for p in a for e in eb)
    return min(dist, min(_pt_seg(p, *e) for p in b for e in ea)) < 1e-6


def _pt_seg(p, a, b):
    ex, ey = b[0] - a[0], b[1] - a[1]
    t = max(0.0, min(1.0, ((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (ex * ex + ey * ey)))
    return math.hypot(p[0] - a[0] - t * ex, p[1] - a[1] - t * ey)


def test_outline_dimensions_and_orientation():
    p = hull_outline(100.0, 200.0, 90.0, 200.0, 30.0, "pointed")[0]
    assert p[0] == pytest.approx([200.0, 200.0])  # bow 100 yd east of the reference point
    assert p[:, 0].max() - p[:, 0].min() == pytest.approx(200.0)
    assert p[:, 1].max() - p[:, 1].min() == pytest.approx(30.0)
    assert p[1, 1] < 200.0  # first shoulder is to starboard: south when heading east
    r = hull_outline([0.0], [0.0], [0.0], [100.0], [20.0], "rect")[0]
    assert sorted(map(tuple, r.round(9).tolist())) == [(-10, -50), (-10, 50), (10, -50), (10, 50)]


def test_side_by_side_ships_overlap_only_when_beams_touch():
    for gap, hit in ((20.0, True), (30.0, False)):  # half beams 9.2 + 17.5 yd: touching at 26.7 yd
        got = hull_overlaps([0.0, gap], [0.0, 0.0], [0.0, 0.0], [CG[0], AOR[0]], [CG[1], AOR[1]], "rect")
        assert (len(got) == 1) is hit


def test_bow_to_stern_in_line():
    # a CG ahead of a CV: half lengths 182.1 + 94.6 yd -> bow meets stern at 276.7 yd
    assert len(hull_overlaps([0, 0], [0, 280], [0, 0], [CV[0], CG[0]], [CV[1], CG[1]])) == 0
    assert len(hull_overlaps([0, 0], [0, 270], [0, 0], [CV[0], CG[0]], [CV[1], CG[1]])) == 1


def test_many_hulls_broad_phase():
    rng = np.random.default_rng(3)
    n = 3000
    x, y = rng.uniform(0, 60000, n), rng.uniform(0, 60000, n)
    pairs = hull_overlaps(x, y, rng.uniform(0, 360, n), 200.0, 30.0)
    assert pairs.shape[1] == 2 and (pairs[:, 0] < pairs[:, 1]).all()
    d = np.hypot(x[pairs[:, 0]] - x[pairs[:, 1]], y[pairs[:, 0]] - y[pairs[:, 1]])
    assert (d <= 2 * math.hypot(100, 15)).all()


def test_aground_in_open_water_and_on_the_shore():
    # north shore vertex (0, 6050): a carrier (364 yd) heading north at y = 5900 has her bow on it
    got = hull_aground([0, 0, 0, -4000], [0, 5900, 5700, -1700], [0, 0, 0, 0], CV[0], CV[1], LAKE)
    assert got.tolist() == [False, True, False, True]


def test_aground_when_beam_brushes_the_shore():
    # parallel to the north shore segment (0,6050)-(-1500,5700): move the hull towards it until it touches
    x1, y1, x2, y2 = 0.0, 6050.0, -1500.0, 5700.0
    ln = math.hypot(x2 - x1, y2 - y1)
    mx, my = (x1 + x2) / 2, (y1 + y2) / 2
    nx, ny = (y1 - y2) / ln, (x2 - x1) / ln  # unit normal
    if not LAKE.is_water(mx + 100 * nx, my + 100 * ny)[()]:
        nx, ny = -nx, -ny
    hdg = math.degrees(math.atan2(x2 - x1, y2 - y1)) % 360
    clear = hull_aground([mx + 25 * nx], [my + 25 * ny], [hdg], CV[0], CV[1], LAKE, "rect")  # half beam 22.3
    touch = hull_aground([mx + 21 * nx], [my + 21 * ny], [hdg], CV[0], CV[1], LAKE, "rect")
    assert clear.tolist() == [False] and touch.tolist() == [True]


def test_carrier_transits_the_channel_without_grounding():
    (fx, fy), (dx, dy) = LAKE.beacons["F"], LAKE.beacons["D"]
    s = np.linspace(0, 1, 60)
    hdg = math.degrees(math.atan2(dx - fx, dy - fy)) % 360
    assert not hull_aground(fx + s * (dx - fx), fy + s * (dy - fy), hdg, CV[0], CV[1], LAKE).any()
    # and with a 90-degree turn anywhere on the centreline (the hull swept broadside)
    assert not hull_aground(fx + s * (dx - fx), fy + s * (dy - fy), hdg + 90, CV[0], CV[1], LAKE).any()


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-8500, 8500), st.floats(-6500, 6500), st.floats(0, 359.99)), min_size=1,
                max_size=6))
def test_aground_matches_brute_force(pts):
    for dense in (True, False):
        with broad_phase(dense):
            _test_aground_matches_brute_force(pts)


def _test_aground_matches_brute_force(pts):
    x, y, h = (np.array(v) for v in zip(*pts))
    got = hull_aground(x, y, h, CV[0], CV[1], LAKE)
    polys = hull_outline(x, y, h, CV[0], CV[1]).tolist()
    segs = LAKE.segments.tolist()
    for i, poly in enumerate(polys):
        poly = [tuple(p) for p in poly]
        corners_dry = not LAKE.is_water(*np.array(poly).T).all()
        edges = list(zip(poly, poly[1:] + poly[:1]))
        crossing = any(_seg_x(a, b, (s[0], s[1]), (s[2], s[3])) for a, b in edges for s in segs)
        if got[i] != (corners_dry or crossing):
            assert min(_pt_seg(p, (s[0], s[1]), (s[2], s[3])) for p in poly for s in segs) < 1e-6 or \
                min(_pt_seg((s[0], s[1]), a, b) for a, b in edges for s in segs) < 1e-6


def test_rock_entirely_under_the_hull_is_a_grounding():
    from oodsim.world.chart import Chart
    sea = np.array([[-5000.0, -5000.0], [5000.0, -5000.0], [5000.0, 5000.0], [-5000.0, 5000.0]])
    rock = np.array([[-3.0, -3.0], [3.0, -3.0], [0.0, 4.0]])
    chart = Chart("rock", (0.0, 0.0, 0.0), sea, [rock], {}, {}, {})
    assert hull_aground([0.0, 0.0, 300.0], [0.0, 60.0, 0.0], [0.0, 0.0, 0.0], CG[0], CG[1], chart).tolist() == \
        [True, True, False]
