"""The kept neighbour list gives exactly the pairs a fresh tree search gives, cycle after cycle."""

import numpy as np
import pytest

from oodsim.sensing.contacts import contacts
from oodsim.sensing.geometry import pairs_within
from oodsim.sensing.neighbours import NeighbourList


def as_set(pairs):
    return {(min(i, j), max(i, j)) for i, j in pairs.tolist()}


@pytest.mark.slow
def test_same_pairs_as_a_fresh_search_while_ships_move_and_fewer_searches():
    rng = np.random.default_rng(7)
    n, radius = 400, 3000.0
    x, y = rng.uniform(-20000, 20000, n), rng.uniform(-20000, 20000, n)
    vx, vy = rng.uniform(-15, 15, n), rng.uniform(-15, 15, n)  # yd/s: up to ~40 kt, head-on closing ~80 kt
    ids = object()
    nl = NeighbourList(skin_yd=600.0)
    cycles = 300
    for _ in range(cycles):  # 0.1 s a cycle: 30 s, ships move up to 640 yd
        assert as_set(nl.pairs(ids, x, y, radius)) == as_set(pairs_within(x, y, radius))
        x, y = x + 0.1 * vx, y + 0.1 * vy
    assert 1 <= nl.searches < cycles / 10  # the search is kept between cycles ...
    assert nl.searches >= 2  # ... and made again once a ship has moved half the skin


def test_contact_rows_are_the_contact_kernels_rows_in_its_order():
    rng = np.random.default_rng(5)
    n, n_own, radius = 300, 180, 4000.0  # ships from n_own on are remote: seen, no rows of their own
    x, y = rng.uniform(-15000, 15000, n), rng.uniform(-15000, 15000, n)
    vx, vy = rng.uniform(-12, 12, n), rng.uniform(-12, 12, n)
    heading, speed = rng.uniform(0, 360, n), rng.uniform(0, 30, n)
    nl = NeighbourList(skin_yd=500.0)
    ids = object()
    for _ in range(100):
        want = contacts(x, y, heading, speed, radius, observers=n_own)
        got = contacts(x, y, heading, speed, radius, observers=n_own, ids=nl.contact_ids(ids, x, y, radius, n_own))
        assert np.array_equal(got.own, want.own) and np.array_equal(got.other, want.other)
        assert np.array_equal(got.cpa_yd, want.cpa_yd) and np.array_equal(got.range_yd, want.range_yd)
        assert len(want) and want.own.max() < n_own
        x, y = x + 0.5 * vx, y + 0.5 * vy
    assert 2 <= nl.searches < 50


def test_a_new_ship_list_or_radius_searches_again():
    rng = np.random.default_rng(3)
    x, y = rng.uniform(0, 5000, 50), rng.uniform(0, 5000, 50)
    nl = NeighbourList()
    key = object()
    nl.pairs(key, x, y, 1000.0)
    nl.pairs(key, x, y, 1000.0)
    assert nl.searches == 1
    x2, y2 = x[::-1].copy(), y[::-1].copy()  # the same points in another order: other indices
    got = nl.pairs(object(), x2, y2, 1000.0)
    assert nl.searches == 2 and as_set(got) == as_set(pairs_within(x2, y2, 1000.0))
    got = nl.pairs(key, x, y, 2000.0)
    assert nl.searches == 3 and as_set(got) == as_set(pairs_within(x, y, 2000.0))


def test_a_jump_beyond_half_the_skin_is_seen():
    x, y = np.array([0.0, 10000.0]), np.array([0.0, 0.0])
    nl = NeighbourList(skin_yd=1000.0)
    key = object()
    assert len(nl.pairs(key, x, y, 2000.0)) == 0
    x[1] = 1500.0  # a DIS entity may jump: far beyond the skin in one cycle
    assert as_set(nl.pairs(key, x, y, 2000.0)) == {(0, 1)}


def test_bad_skin():
    with pytest.raises(ValueError, match="skin"):
        NeighbourList(skin_yd=-1.0)
