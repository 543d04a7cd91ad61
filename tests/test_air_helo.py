"""Helicopter kinematics: climb limits, short-way turns, hover, riding a turning deck, step-rate independence."""

import numpy as np
import pytest

from oodsim import units
from oodsim.dynamics import helo
from oodsim.dynamics.air import load_air_class

P1 = helo.HeloParams.create(1)


def fly(state, orders, dt, seconds, params=P1, deck=None):
    """Step `seconds` at `dt` (t = k dt); returns the list of states (first = start)."""
    out = [state]
    for k in range(1, int(round(seconds / dt)) + 1):
        if deck is not None:
            deck(orders, k * dt)
        state = helo.step(state, params, orders, dt)
        out.append(state)
    return out


def col(states, name):
    return np.array([getattr(s, name) for s in states])


def test_hover_climb_is_limited_to_the_vertical_rate_and_stops_at_the_ordered_altitude():
    s = helo.HeloState.create(0, 0, 20, 0, 0)
    o = helo.HeloOrders.hold(s)
    o.altitude[:] = 300.0
    dt = 0.2
    states = fly(s, o, dt, 120)
    z = col(states, "z")[:, 0]
    limit = units.ft_to_yd(load_air_class("HELO").vertical_climb_fpm) / 60.0
    assert np.all(np.diff(z) <= limit * dt + 1e-9)
    assert np.all(np.diff(z) >= 0) and z.max() == pytest.approx(300.0)
    t_reach = dt * np.argmax(z >= 300.0 - 1e-9)
    assert t_reach == pytest.approx(280.0 / limit, abs=dt)
    # position unchanged in a vertical climb from the hover
    assert col(states, "x")[-1, 0] == 0.0 and col(states, "y")[-1, 0] == 0.0


def test_climb_in_forward_flight_uses_the_forward_rate_but_no_more():
    s = helo.HeloState.create(0, 0, 50, 90, 100)
    o = helo.HeloOrders.hold(s)
    o.altitude[:] = 1000.0
    states = fly(s, o, 0.5, 60)
    rate = np.diff(col(states, "z")[:, 0]) / 0.5
    w_max = units.ft_to_yd(2000.0) / 60.0
    assert rate.max() == pytest.approx(w_max)  # 100 kt is above the best-climb speed
    assert np.all(col(states, "climb_rate") <= w_max + 1e-12)


@pytest.mark.parametrize("start,order,sign", [(350.0, 10.0, +1), (10.0, 350.0, -1), (5.0, 270.0, -1)])
def test_turns_the_short_way_across_north_at_no_more_than_the_bank_limited_rate(start, order, sign):
    s = helo.HeloState.create(0, 0, 100, start, 90)
    o = helo.HeloOrders.hold(s)
    o.heading[:] = order
    dt = 0.1
    states = fly(s, o, dt, 40)
    hdg = col(states, "heading")[:, 0]
    steps = units.norm180(np.diff(hdg))
    assert np.all(sign * steps >= -1e-12)  # never turns the other way
    r_max = np.degrees(P1.lat_accel[0] / units.kts_to_yds(90.0))
    assert np.abs(steps).max() <= r_max * dt + 1e-9
    assert hdg[-1] == pytest.approx(order)
    # roll into the turn: positive (starboard down) in a right turn, level when steady
    rolls = col(states, "roll")[:, 0]
    assert sign * rolls[5] == pytest.approx(30.0, abs=0.5)
    assert rolls[-1] == 0.0


def test_decelerates_to_a_hover_within_the_decel_limit_and_then_stays_put():
    s = helo.HeloState.create(0, 0, 100, 45, 120)
    o = helo.HeloOrders.hold(s)
    o.speed[:] = 0.0
    dt = 0.25
    states = fly(s, o, dt, 60)
    v = units.kts_to_yds(col(states, "speed")[:, 0])
    decel = units.m_to_yd(load_air_class("HELO").max_decel_ms2)
    assert np.all(-np.diff(v) <= decel * dt + 1e-9)
    stop = np.argmax(v == 0.0)
    assert stop * dt == pytest.approx(v[0] / decel, abs=dt)
    # distance to stop = v^2 / (2 d) along 045, then the hover holds position
    dist = np.hypot(states[-1].x[0], states[-1].y[0])
    assert dist == pytest.approx(v[0] ** 2 / (2 * decel), rel=1e-9)
    assert states[stop].x[0] == states[-1].x[0]
    assert col(states, "pitch")[1, 0] > 5.0  # flare: nose up while decelerating


def test_pedal_turn_in_the_hover_turns_in_place_at_the_hover_yaw_rate():
    s = helo.HeloState.create(100, 200, 30, 0, 0)
    o = helo.HeloOrders.hold(s)
    o.heading[:] = 170.0
    states = fly(s, o, 1.0, 10)
    assert states[1].heading[0] == pytest.approx(30.0)
    assert states[5].heading[0] == pytest.approx(150.0)
    assert states[6].heading[0] == pytest.approx(170.0)
    assert states[-1].x[0] == 100.0 and states[-1].y[0] == 200.0


def test_ride_mode_keeps_the_helo_on_the_deck_footprint_while_the_deck_turns():
    # a carrier at 20 kt turning at 1 deg/s: reference point on a circle, heading 000 -> 180
    u = units.kts_to_yds(20.0)
    rate = 1.0
    radius = u / np.radians(rate)

    def deck_pose(t):
        psi = rate * t
        return radius * (1 - np.cos(np.radians(psi))), radius * np.sin(np.radians(psi)), psi

    def deck(o, t):
        o.deck_x[:], o.deck_y[:], o.deck_heading[:] = deck_pose(t)

    s = helo.HeloState.create(-12.0, -40.0, 20.0, 2.0, 20.0)  # 40 yd aft, 12 yd to port, on deck height
    o = helo.HeloOrders.hold(s)
    o.ride[:] = True
    o.deck_z[:] = 20.0
    o.deck_speed[:] = 20.0
    states = fly(s, o, 0.2, 180, deck=deck)
    touch = helo.deck_offset(-12.0, -40.0, 0.0, 0.0, 0.0)
    fwd0, stbd0 = states[1].ride_fwd[0], states[1].ride_stbd[0]
    assert np.hypot(fwd0 - touch[0], stbd0 - touch[1]) < 0.5  # captured where it touched down
    for k, st in enumerate(states[1:], start=1):
        dx, dy, psi = deck_pose(0.2 * k)
        fwd, stbd = helo.deck_offset(st.x, st.y, dx, dy, psi)
        assert fwd[0] == pytest.approx(fwd0, abs=1e-6) and stbd[0] == pytest.approx(stbd0, abs=1e-6)
        assert st.z[0] == 20.0 and st.speed[0] == 20.0
        assert units.norm180(st.heading[0] - psi) == pytest.approx(states[1].ride_dhdg[0], abs=1e-9)
    # footprint of a carrier flight deck: well inside 333 m x 77 m
    assert abs(fwd0) < 150 and abs(stbd0) < 35
    assert states[-1].riding[0]


def test_leaving_the_deck_starts_from_the_deck_speed_and_climbs():
    s = helo.HeloState.create(0, 0, 20.0, 90.0, 15.0)
    s.riding[:] = True
    o = helo.HeloOrders.hold(s)
    o.ride[:] = False
    o.altitude[:] = 200.0
    o.speed[:] = 120.0
    s1 = helo.step(s, P1, o, 1.0)
    assert not s1.riding[0] and s1.z[0] > 20.0 and 15.0 < s1.speed[0] < 20.0


def test_trajectory_does_not_depend_on_the_step_rate():
    # turn, accelerate and climb at once: 5 Hz vs 50 Hz
    def run(dt):
        s = helo.HeloState.create([0, 0], [0, 0], [30, 500], [350, 120], [0, 140])
        o = helo.HeloOrders.hold(s)
        o.heading[:] = [100, 300]
        o.speed[:] = [130, 40]
        o.altitude[:] = [400, 100]
        return fly(s, o, dt, 90, params=helo.HeloParams.create(2))

    a, b = run(0.2), run(0.02)
    for t in (10, 30, 60, 90):
        sa, sb = a[int(t / 0.2)], b[int(t / 0.02)]
        np.testing.assert_allclose(np.hypot(sa.x - sb.x, sa.y - sb.y), 0.0, atol=2.0)
        np.testing.assert_allclose(sa.z, sb.z, atol=1e-6)
        np.testing.assert_allclose(units.norm180(sa.heading - sb.heading), 0.0, atol=0.2)
        np.testing.assert_allclose(sa.speed, sb.speed, atol=1e-9)


def test_vectorised_step_equals_one_helo_at_a_time():
    hs = helo.HeloState.create([0, 500, -300], [0, 100, 50], [30, 60, 300], [10, 200, 359], [0, 60, 130])
    o = helo.HeloOrders.hold(hs)
    o.heading[:] = [90, 100, 5]
    o.speed[:] = [50, 0, 145]
    o.altitude[:] = [100, 10, 300]
    p3 = helo.HeloParams.create(3)
    together = helo.step(hs, p3, o, 0.5)
    from oodsim.dynamics.air import take
    for i in range(3):
        alone = helo.step(take(hs, [i]), P1, take(o, [i]), 0.5)
        for name in ("x", "y", "z", "heading", "speed", "pitch", "roll"):
            assert getattr(alone, name)[0] == pytest.approx(getattr(together, name)[i], abs=1e-12)
