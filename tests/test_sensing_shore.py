"""Shore sensing: ray-casts, nearest shore and the seed's forward-of-beam DR check vs per-segment references."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oodsim.sensing.geometry import broad_phase
from oodsim.sensing.shore import crosses_shore, shore_ahead
from oodsim.world.chart import Chart, load_chart



LAKE = load_chart("roys_lake")
SEGS = LAKE.segments.tolist()


def ref_ray(x, y, h, tmax):
    """First crossing along heading h (deg) with any segment, brute force."""
    hx, hy = math.sin(math.radians(h)), math.cos(math.radians(h))
    best = math.inf
    for x1, y1, x2, y2 in SEGS:
        ex, ey = x2 - x1, y2 - y1
        den = hx * ey - hy * ex
        if abs(den) < 1e-12:
            continue
        t = ((x1 - x) * ey - (y1 - y) * ex) / den
        u = ((x1 - x) * hy - (y1 - y) * hx) / den
        if 0 <= u <= 1 and 0 <= t <= tmax:
            best = min(best, t)
    return best


def ref_nearest(x, y):
    best = math.inf
    for x1, y1, x2, y2 in SEGS:
        ex, ey = x2 - x1, y2 - y1
        t = max(0.0, min(1.0, ((x - x1) * ex + (y - y1) * ey) / (ex * ex + ey * ey)))
        best = min(best, math.hypot(x - x1 - t * ex, y - y1 - t * ey))
    return best


def ref_seed(x, y, h, dr, lookahead):
    """The seed checklist: vertices forward of the beam, nearest one, its two segments, DR-line crossing."""
    best, bi = math.inf, -1
    for k, (vx, vy) in enumerate(LAKE.vertices.tolist()):
        rb = (math.degrees(math.atan2(vx - x, vy - y)) - h) % 360
        d = math.hypot(vx - x, vy - y)
        if (rb < 80 or rb > 280) and d <= lookahead and d < best:
            best, bi = d, k
    if bi < 0:
        return -1, math.inf
    hx, hy = math.sin(math.radians(h)), math.cos(math.radians(h))
    out = math.inf
    for s in LAKE.vertex_segments[bi].tolist():
        x1, y1, x2, y2 = SEGS[s]
        ex, ey = x2 - x1, y2 - y1
        den = hx * ey - hy * ex
        if abs(den) > 1e-12:
            t = ((x1 - x) * ey - (y1 - y) * ex) / den
            u = ((x1 - x) * hy - (y1 - y) * hx) / den
            if 0 <= u <= 1 and 0 <= t <= dr:
                out = min(out, t)
    return bi, out


ships = st.lists(st.tuples(st.floats(-8500, 8500), st.floats(-6500, 6500), st.floats(0, 359.99)),
                 min_size=1, max_size=6)


@settings(max_examples=60, deadline=None)
@given(ships, st.floats(500, 9000))
def test_rays_and_nearest_match_brute_force(pts, look):
    for dense in (True, False):
        with broad_phase(dense):
            _test_rays_and_nearest_match_brute_force(pts, look)


def _test_rays_and_nearest_match_brute_force(pts, look):
    x, y, h = (np.array(v) for v in zip(*pts))
    t = shore_ahead(x, y, h, LAKE, lookahead_yd=look)
    for i, (px, py, ph) in enumerate(pts):
        assert t.ahead_range_yd[i] == pytest.approx(ref_ray(px, py, ph, look), rel=1e-9, abs=1e-6)
        for k, a in enumerate(t.ray_rel_deg):
            assert t.ray_range_yd[i, k] == pytest.approx(ref_ray(px, py, ph + a, look), rel=1e-9, abs=1e-6)
        n = ref_nearest(px, py)
        assert t.nearest_yd[i] == pytest.approx(n if n <= look else math.inf, rel=1e-9, abs=1e-6)
        if math.isfinite(t.nearest_yd[i]):
            assert math.hypot(t.nearest_x[i] - px, t.nearest_y[i] - py) == pytest.approx(t.nearest_yd[i], abs=1e-6)
            assert 0 <= t.nearest_rel_bearing[i] < 360


@settings(max_examples=60, deadline=None)
@given(ships, st.floats(200, 4000), st.floats(1000, 9000))
def test_seed_dr_check_matches_the_checklist(pts, dr, look):
    for dense in (True, False):
        with broad_phase(dense):
            _test_seed_dr_check_matches_the_checklist(pts, dr, look)


def _test_seed_dr_check_matches_the_checklist(pts, dr, look):
    x, y, h = (np.array(v) for v in zip(*pts))
    t = shore_ahead(x, y, h, LAKE, dr_length_yd=dr, lookahead_yd=look)
    for i, (px, py, ph) in enumerate(pts):
        k, rng = ref_seed(px, py, ph, dr, look)
        if k >= 0 and t.point_index[i] != k:  # a tie between equidistant vertices may pick either
            assert t.point_range_yd[i] == pytest.approx(math.dist((px, py), LAKE.vertices[k]), abs=1e-6)
            continue
        assert t.point_index[i] == k
        assert t.dr_range_yd[i] == pytest.approx(rng, rel=1e-9, abs=1e-6)
        if k >= 0:
            assert not (80 <= t.point_rel_bearing[i] <= 280)
            assert {t.seg_a[i], t.seg_b[i]} == set(LAKE.vertex_segments[k].tolist())


far_ships = st.lists(st.tuples(st.floats(-30000, 30000), st.floats(-30000, 30000), st.floats(0, 359.99)),
                    min_size=1, max_size=6)


@settings(max_examples=40, deadline=None)
@given(far_ships, st.floats(500, 40000))
def test_far_outside_the_chart_matches_brute_force(pts, look):
    """Ships well off the chart: rays clipped to the grid, ring searches starting outside it."""
    for dense in (True, False):
        with broad_phase(dense):
            _test_rays_and_nearest_match_brute_force(pts, look)
            _test_seed_dr_check_matches_the_checklist(pts, 1000.0, look)


def _orient(a, b, c):
    v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (v > 0) - (v < 0)


def ref_crosses(p, q):
    """Track p-q meets a shore segment (touching counts; collinear: the extents overlap), brute force."""
    for x1, y1, x2, y2 in SEGS:
        a, b = (x1, y1), (x2, y2)
        d1, d2, d3, d4 = _orient(a, b, p), _orient(a, b, q), _orient(p, q, a), _orient(p, q, b)
        if d1 == 0 and d2 == 0:
            if all(min(p[k], q[k]) <= max(a[k], b[k]) and min(a[k], b[k]) <= max(p[k], q[k]) for k in (0, 1)):
                return True
        elif d1 * d2 <= 0 and d3 * d4 <= 0:
            return True
    return False


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-12000, 12000), st.floats(-9000, 9000), st.floats(0, 359.99),
                          st.floats(0, 15000)), min_size=1, max_size=8))
def test_crosses_shore_matches_brute_force(tracks):
    x0, y0, h, ln = (np.array(v) for v in zip(*tracks))
    x1, y1 = x0 + ln * np.sin(np.radians(h)), y0 + ln * np.cos(np.radians(h))
    x1[::3], y1[::3] = LAKE.vertices[np.arange(len(x1))[::3] % len(LAKE.vertices)].T  # tracks ending on a vertex
    ref = [ref_crosses((a, b), (c, d)) for a, b, c, d in zip(x0.tolist(), y0.tolist(), x1.tolist(), y1.tolist())]
    for dense in (True, False):
        with broad_phase(dense):
            assert crosses_shore(x0, y0, x1, y1, LAKE).tolist() == ref


def _star_chart(seed, n):
    """A random star-shaped lake of n vertices with a small island: long and short edges mixed."""
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    rad = rng.uniform(2000, 9000, n) * (1 + (rng.random(n) < 0.1) * 2)
    shore = np.column_stack([rad * np.sin(ang), rad * np.cos(ang)])
    isl = np.array([[-300.0, -300.0], [300.0, -250.0], [0.0, 400.0]]) + rng.uniform(-500, 500, 2)
    return Chart("star", (0.0, 0.0, 0.0), shore, [isl], {}, {}, {})


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10 ** 6), st.integers(5, 300), st.floats(500, 20000), st.floats(0.0, 179.0))
def test_grid_matches_all_edges_on_random_charts(seed, n, look, cutoff):
    """The grid visits only some cells; on random charts (cells of every size relative to the edges)
    it must give exactly what testing every edge gives."""
    chart = _star_chart(seed, n)
    rng = np.random.default_rng(seed + 1)
    x, y, h = rng.uniform(-25000, 25000, 40), rng.uniform(-25000, 25000, 40), rng.uniform(0, 360, 40)
    x[:10], y[:10] = chart.vertices[rng.integers(0, len(chart.vertices), 10)].T  # on the boundary
    tracks = (x, y, x + rng.normal(0, 5000, 40), y + rng.normal(0, 5000, 40))
    out = {}
    for dense in (True, False):
        with broad_phase(dense):
            t = shore_ahead(x, y, h, chart, lookahead_yd=look, beam_cutoff_deg=cutoff, dr_length_yd=look / 2)
            out[dense] = {**vars(t), "cross": crosses_shore(*tracks, chart), "water": chart.is_water(x, y)}
    for k, v in out[True].items():
        assert np.array_equal(np.asarray(v), np.asarray(out[False][k]), equal_nan=True), k


def _inward_points(dist):
    """For each shore and island segment long enough: a point `dist` yd inside the water off its middle."""
    out = []
    for x1, y1, x2, y2 in SEGS:
        ln = math.hypot(x2 - x1, y2 - y1)
        if ln < 600:
            continue
        mx, my = (x1 + x2) / 2, (y1 + y2) / 2
        nx, ny = -(y2 - y1) / ln, (x2 - x1) / ln
        for sgn in (1, -1):
            px, py = mx + sgn * dist * nx, my + sgn * dist * ny
            if LAKE.is_water(px, py)[()] and ref_nearest(px, py) > dist - 1e-6:
                out.append((px, py, math.degrees(math.atan2(-sgn * nx, -sgn * ny)) % 360))
    return out


def test_pointing_at_the_shore_from_800_yd():
    pts = _inward_points(800.0)
    assert len(pts) >= 10
    x, y, h = (np.array(v) for v in zip(*pts))
    t = shore_ahead(x, y, h, LAKE)
    assert t.ahead_range_yd == pytest.approx(np.full(len(pts), 800.0), abs=1e-6)
    assert t.nearest_yd == pytest.approx(np.full(len(pts), 800.0), abs=1e-6)
    assert ((t.nearest_rel_bearing < 1e-6) | (t.nearest_rel_bearing > 360 - 1e-6)).all()
    assert t.in_water.all()
    # the seed's 1,000-yd DR line reaches that shore too when the nearest forward vertex is on that segment
    assert np.isfinite(t.dr_range_yd).sum() >= 1


def test_open_water_ahead_is_inf_and_side_rays_show_the_channel():
    (fx, fy), (dx, dy) = LAKE.beacons["F"], LAKE.beacons["D"]
    along = math.degrees(math.atan2(dx - fx, dy - fy)) % 360
    mx, my = (fx + dx) / 2, (fy + dy) / 2
    t = shore_ahead([mx], [my], [along], LAKE, lookahead_yd=2500)
    assert np.isinf(t.ahead_range_yd[0])
    port, stbd = t.ray(270)[0], t.ray(90)[0]
    assert 2000 <= port + stbd <= 2600  # channel width across the beam
    with pytest.raises(KeyError):
        t.ray(45)


def test_ship_on_land_is_flagged():
    t = shore_ahead([-4000, 0], [-1700, 0], [0, 0], LAKE)
    assert t.in_water.tolist() == [False, True]


def test_crosses_shore():
    (fx, fy), (dx, dy) = LAKE.beacons["F"], LAKE.beacons["D"]
    assert crosses_shore([fx, -6000, 0], [fy, 3000, 0], [dx, -2000, 0], [dy, -4000, 9000], LAKE).tolist() == \
        [False, True, True]


def test_many_ships_vectorised():
    rng = np.random.default_rng(0)
    n = 500
    t = shore_ahead(rng.uniform(-8000, 8000, n), rng.uniform(-6000, 6000, n), rng.uniform(0, 360, n), LAKE)
    assert t.ray_range_yd.shape == (n, 6) and t.ahead_range_yd.shape == (n,)
