"""Hostile air target: straight flight, homing on a point at a limited turn rate, climb limits."""

import numpy as np
import pytest

from oodsim import units
from oodsim.dynamics import aircraft
from oodsim.dynamics.air import load_air_class

AIR = load_air_class("AIR")


def run(state, orders, dt, seconds, params=None):
    params = params or aircraft.AirParams.create(len(state.x))
    out = [state]
    for _ in range(int(round(seconds / dt))):
        state = aircraft.step(state, params, orders, dt)
        out.append(state)
    return out


def test_fixed_course_altitude_and_speed_is_a_straight_line():
    s = aircraft.AirState.create(1000.0, -2000.0, 150.0, 300.0, 480.0)
    states = run(s, aircraft.AirOrders.hold(s), 0.5, 60)
    v = units.kts_to_yds(480.0)
    end = states[-1]
    assert end.x[0] == pytest.approx(1000.0 + 60 * v * np.sin(np.radians(300.0)), abs=1e-6)
    assert end.y[0] == pytest.approx(-2000.0 + 60 * v * np.cos(np.radians(300.0)), abs=1e-6)
    assert end.z[0] == 150.0 and end.heading[0] == pytest.approx(300.0) and end.speed[0] == pytest.approx(480.0)
    np.testing.assert_allclose(end.velocity()[0], [v * np.sin(np.radians(300)), v * np.cos(np.radians(300)), 0.0])


def test_homing_on_a_ship_turns_the_short_way_within_the_load_factor_and_passes_over_it():
    # heading 200 (SSW) with the ship due east (bearing 090): the short way is a 110 deg left turn
    s = aircraft.AirState.create(-20000.0, 0.0, 50.0, 200.0, 480.0)
    o = aircraft.AirOrders.home_on(s, 0.0, 0.0)
    dt = 0.1
    states = run(s, o, dt, 120)
    hdg = np.array([st.heading[0] for st in states])
    turn = units.norm180(np.diff(hdg))
    r_max = np.degrees(units.G_YDS2 * np.sqrt(AIR.max_load_factor_g**2 - 1) / units.kts_to_yds(480.0))
    assert np.abs(turn).max() <= r_max * dt + 1e-9
    assert turn[0] < 0  # bearing 090 from heading 200: left (110 deg) is the short way
    dist = np.array([np.hypot(st.x[0], st.y[0]) for st in states])
    assert dist.min() < 50.0  # pure pursuit passes over the ship
    assert all(st.z[0] == 50.0 for st in states)
    assert np.min([st.roll[0] for st in states]) == pytest.approx(-np.degrees(np.arccos(1 / AIR.max_load_factor_g)), abs=0.5)


def test_homing_to_a_point_with_altitude_climbs_within_its_limit():
    s = aircraft.AirState.create(0.0, 0.0, 100.0, 0.0, 400.0)
    o = aircraft.AirOrders.home_on(s, 0.0, 60000.0, 5000.0)
    dt = 1.0
    states = run(s, o, dt, 60)
    dz = np.diff([st.z[0] for st in states])
    w = units.ft_to_yd(AIR.max_climb_fpm) / 60.0
    assert dz.max() == pytest.approx(w * dt) and dz.min() >= 0
    assert states[-1].z[0] == pytest.approx(5000.0)
    assert states[5].pitch[0] == pytest.approx(np.degrees(np.arctan2(w, units.kts_to_yds(400.0))))


def test_speed_orders_are_clipped_to_the_flight_envelope():
    s = aircraft.AirState.create(0, 0, 100, 0, 300.0)
    o = aircraft.AirOrders.hold(s)
    o.speed[:] = 50.0  # below the minimum
    end = run(s, o, 1.0, 120)[-1]
    assert end.speed[0] == pytest.approx(AIR.min_speed_kts)


def test_many_targets_step_together():
    n = 50
    rng = np.random.default_rng(3)
    s = aircraft.AirState.create(rng.uniform(-3e4, 3e4, n), rng.uniform(-3e4, 3e4, n), 100.0,
                                 rng.uniform(0, 360, n), rng.uniform(300, 700, n))
    o = aircraft.AirOrders.home_on(s, 0.0, 0.0)
    end = run(s, o, 0.5, 300)[-1]
    assert np.all(np.hypot(end.x, end.y) < 1.5e4)  # all have turned in (and are circling over the ship)
