"""Contacts: bearings, target angle, CPA/TCPA and the seed intercept against a per-pair reference."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oodsim.sensing.geometry import broad_phase
from oodsim.sensing.contacts import contacts
from oodsim.units import KNOT_IN_YDS



coord = st.floats(-20000, 20000, allow_nan=False)
ship = st.tuples(coord, coord, st.floats(0, 359.999), st.floats(0, 35))


def ref_pair(a, b):
    """Brute-force, scalar reference for own a, other b (x, y, heading, speed)."""
    (x1, y1, h1, s1), (x2, y2, h2, s2) = a, b
    dx, dy = x2 - x1, y2 - y1
    tb = math.degrees(math.atan2(dx, dy)) % 360
    rb = (tb - h1) % 360
    ta = ((tb + 180) - h2) % 360
    v1 = (s1 * KNOT_IN_YDS * math.sin(math.radians(h1)), s1 * KNOT_IN_YDS * math.cos(math.radians(h1)))
    v2 = (s2 * KNOT_IN_YDS * math.sin(math.radians(h2)), s2 * KNOT_IN_YDS * math.cos(math.radians(h2)))
    rvx, rvy = v2[0] - v1[0], v2[1] - v1[1]
    rv2 = rvx * rvx + rvy * rvy
    t = -(dx * rvx + dy * rvy) / rv2 if rv2 > 1e-12 else 0.0
    cpa = math.hypot(dx + rvx * t, dy + rvy * t)
    # seed intercept: intersection of the course lines, kept only if forward of both beams
    e1 = (math.sin(math.radians(h1)), math.cos(math.radians(h1)))
    e2 = (math.sin(math.radians(h2)), math.cos(math.radians(h2)))
    den = e1[0] * e2[1] - e1[1] * e2[0]
    icpt, margin = math.inf, math.inf  # margin: how far from the validity edge (yd); skip near-ties
    if abs(den) > 1e-6:
        t1 = (dx * e2[1] - dy * e2[0]) / den
        ix, iy = x1 + t1 * e1[0], y1 + t1 * e1[1]
        t2 = math.hypot(ix - x2, iy - y2)

        def fwd(x, y, h):
            r = (math.degrees(math.atan2(ix - x, iy - y)) - h) % 360
            return r < 90 or r > 270

        margin = min(abs(t1), t2)
        if t1 > 0 and fwd(x1, y1, h1) and fwd(x2, y2, h2):
            icpt = math.hypot(ix - x1, iy - y1)
    return math.hypot(dx, dy), tb, rb, ta, cpa, t, icpt, margin


def angle_close(a, b, tol=1e-6):
    return abs((a - b + 180) % 360 - 180) < tol


def _arrays(ships):
    return [np.array([s[k] for s in ships]) for k in range(4)]


@settings(max_examples=150, deadline=None)
@given(st.lists(ship, min_size=0, max_size=8), st.floats(100, 40000))
def test_matches_brute_force(ships, max_range):
    for dense in (True, False):
        with broad_phase(dense):
            _test_matches_brute_force(ships, max_range)


def _test_matches_brute_force(ships, max_range):
    t = contacts(*_arrays(ships), max_range_yd=max_range)
    expect = {(i, j) for i in range(len(ships)) for j in range(len(ships))
              if i != j and math.dist(ships[i][:2], ships[j][:2]) <= max_range}
    got = list(zip(t.own.tolist(), t.other.tolist()))
    assert set(got) == expect and len(got) == len(expect)
    assert got == sorted(got)
    for k, (i, j) in enumerate(got):
        rng, tb, rb, ta, cpa, tcpa, icpt, margin = ref_pair(ships[i], ships[j])
        assert t.range_yd[k] == pytest.approx(rng, abs=1e-6)
        if rng > 1e-3:
            assert angle_close(t.true_bearing[k], tb) and angle_close(t.rel_bearing[k], rb)
            assert angle_close(t.target_angle[k], ta)
        assert t.cpa_yd[k] == pytest.approx(cpa, rel=1e-6, abs=1e-3)
        assert t.tcpa_s[k] == pytest.approx(tcpa, rel=1e-6, abs=1e-3)
        assert 0 <= t.rel_bearing[k] < 360 and 0 <= t.target_angle[k] < 360
        if margin > 1e-3 and margin < 1e9:
            assert t.intercept_range_yd[k] == pytest.approx(icpt, rel=1e-6)


@settings(max_examples=100, deadline=None)
@given(ship, ship)
def test_cpa_is_the_minimum_of_range_over_time(a, b):
    t = contacts(*_arrays([a, b]), max_range_yd=1e6)
    k = 0  # own 0, other 1
    (x1, y1, h1, s1), (x2, y2, h2, s2) = a, b
    ts = t.tcpa_s[k] + np.linspace(-600, 600, 41)
    hv = lambda h: np.array([math.sin(math.radians(h)), math.cos(math.radians(h))])
    p1 = np.array([x1, y1]) + np.outer(ts, hv(h1) * s1 * KNOT_IN_YDS)
    p2 = np.array([x2, y2]) + np.outer(ts, hv(h2) * s2 * KNOT_IN_YDS)
    assert (np.hypot(*(p2 - p1).T) >= t.cpa_yd[k] - 1e-3).all()


def test_head_on_on_the_same_line():
    t = contacts([0, 0], [0, 10000], [0, 180], [15, 10])
    assert t.cpa_yd[0] == pytest.approx(0, abs=1e-6)
    assert t.tcpa_s[0] == pytest.approx(10000 / (25 * KNOT_IN_YDS))
    assert t.range_rate_kts[0] == pytest.approx(-25)
    assert t.rel_bearing.tolist() == [0, 0] and t.target_angle.tolist() == [0, 0]


def test_crossing_from_starboard_bearings_and_intercept():
    # own heading north; contact 3,000 yd east and 3,000 north heading west: course lines meet at (0, 3000)
    t = contacts([0, 3000], [0, 3000], [0, 270], [12, 12]).of(0)
    assert t.true_bearing[0] == pytest.approx(45) and t.rel_bearing[0] == pytest.approx(45)
    assert t.target_angle[0] == pytest.approx(315)  # own ship is on the contact's port bow
    assert t.intercept_range_yd[0] == pytest.approx(3000) and t.intercept_other_yd[0] == pytest.approx(3000)
    assert t.cpa_yd[0] == pytest.approx(0, abs=1e-6)  # same speed, same distance: collision course


def test_intercept_behind_either_ship_is_invalid():
    # contact heading east from 3,000 yd east of own's track: the crossing point is astern of the contact
    t = contacts([0, 3000], [0, 3000], [0, 90], [12, 12])
    assert np.isinf(t.intercept_range_yd).all()


def test_opening_contact_has_negative_tcpa():
    t = contacts([0, 0], [0, 1000], [180, 0], [10, 10])
    assert (t.tcpa_s < 0).all() and (t.range_rate_kts > 0).all()


def test_no_relative_motion():
    t = contacts([0, 500], [0, 0], [45, 45], [10, 10])
    assert t.tcpa_s.tolist() == [0, 0] and t.cpa_yd == pytest.approx([500, 500])
    assert np.isinf(t.intercept_range_yd).all()  # parallel course lines


def test_empty_and_single():
    assert len(contacts([], [], [], [])) == 0
    assert len(contacts([1.0], [2.0], [0.0], [5.0])) == 0


def test_many_ships_use_the_index():
    rng = np.random.default_rng(1)
    n = 2000
    t = contacts(rng.uniform(0, 1e5, n), rng.uniform(0, 1e5, n), rng.uniform(0, 360, n), rng.uniform(0, 30, n),
                 max_range_yd=2000)
    assert 0 < len(t) < n * (n - 1) / 20 and (t.range_yd <= 2000).all()


@pytest.mark.parametrize("n, dense", [(40, True), (2000, False)])
def test_observers_get_the_rows_of_all_ships_for_themselves_only(n, dense):
    """observers=k (our own ships first, remote ones after): exactly the rows of the full table whose
    observing ship is < k -- every other ship is still seen -- in the same order, both search paths."""
    rng = np.random.default_rng(n)
    side = 3e4 if dense else 1e5
    arrays = rng.uniform(0, side, n), rng.uniform(0, side, n), rng.uniform(0, 360, n), rng.uniform(0, 30, n)
    full = contacts(*arrays, max_range_yd=5000)
    for k in (0, 1, n // 2, n):
        part = contacts(*arrays, max_range_yd=5000, observers=k)
        want = full.select(full.own < k)
        assert len(part) == len(want) and (k == 0 or (part.other >= k).any() or n == k)
        for name in ("own", "other", "range_yd", "cpa_yd", "tcpa_s", "rel_bearing", "intercept_range_yd"):
            assert np.array_equal(getattr(part, name), getattr(want, name)), name
