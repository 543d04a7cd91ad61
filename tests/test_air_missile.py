"""SAM kinematics and guidance: vertical boost, short-way rate-limited turns, PN intercepts, the fuze."""

import numpy as np
import pytest

from oodsim import units
from oodsim.dynamics import aircraft, missile
from oodsim.dynamics.air import load_air_class

MP = missile.MissileParams.create(1)
SAM = load_air_class("SAM")


def launch(heading=0.0, z=10.0):
    return missile.MissileState.launch(MP, 0.0, 0.0, z, heading)


def test_boost_is_vertical_to_40_yd_at_pitch_90_then_guided():
    m = launch(heading=135.0)
    o = missile.MissileOrders.steer(135.0, 0.0)
    seen_boost = 0
    for _ in range(40):
        prev = m
        m = missile.step(m, MP, o, 0.02)
        if m.phase[0] == missile.BOOST:
            seen_boost += 1
            assert m.x[0] == 0.0 and m.y[0] == 0.0 and m.pitch[0] == 90.0
            assert 10.0 < m.z[0] < 50.0
        elif prev.phase[0] == missile.BOOST:  # the step in which the boost ends
            assert m.phase[0] == missile.GUIDED
    assert seen_boost >= 20  # ~0.6 s at 20 g from rest
    # the rise took sqrt(2 h / a) at 20 g from rest
    t_rise = np.sqrt(2 * 40.0 / (20.0 * units.G_YDS2))
    m = launch()
    m1 = missile.step(m, MP, o, t_rise - 1e-6)
    m2 = missile.step(m, MP, o, t_rise + 1e-3)
    assert m1.phase[0] == missile.BOOST and m2.phase[0] == missile.GUIDED
    assert m.pitch[0] == 90.0 and m2.pitch[0] < 90.0


def level_cruise(heading):
    """A missile flying level at cruise speed."""
    m = launch()
    m.phase[:] = missile.GUIDED
    m.pitch[:] = 0.0
    m.heading[:] = heading
    m.speed[:] = SAM.cruise_speed_kts
    m.z[:] = 3000.0
    return m


@pytest.mark.parametrize("start,order,sign", [(350.0, 20.0, +1), (20.0, 350.0, -1), (90.0, 271.0, -1)])
def test_guided_turns_the_short_way_at_no_more_than_n_g_over_v(start, order, sign):
    m = level_cruise(start)
    o = missile.MissileOrders.steer(order, 0.0)
    dt = 0.1
    w_max = np.degrees(SAM.max_lateral_g * units.G_YDS2 / units.kts_to_yds(SAM.cruise_speed_kts))
    assert w_max == pytest.approx(16.5, abs=0.2)  # 35 g at Mach 3.5
    hdg = [m.heading[0]]
    for _ in range(150):
        m = missile.step(m, MP, o, dt)
        hdg.append(m.heading[0])
    steps = units.norm180(np.diff(hdg))
    assert np.all(sign * steps >= -1e-9)
    assert np.abs(steps).max() <= w_max * dt + 1e-9
    assert hdg[-1] == pytest.approx(order)
    assert m.z[0] == pytest.approx(3000.0)  # level turn: pitch held at 0


def test_rate_orders_are_cut_to_the_lateral_acceleration_limit():
    m = level_cruise(0.0)
    m1 = missile.step(m, MP, missile.MissileOrders.rates(100.0, 100.0), 0.1)
    w_max = np.degrees(SAM.max_lateral_g * units.G_YDS2 / units.kts_to_yds(SAM.cruise_speed_kts))
    turned = np.degrees(np.arccos(np.clip(np.sum(m.velocity() * m1.velocity()) /
                                          (np.linalg.norm(m.velocity()) * np.linalg.norm(m1.velocity())), -1, 1)))
    assert turned == pytest.approx(w_max * 0.1, rel=1e-6)
    assert units.norm180(m1.heading[0]) == pytest.approx(m1.pitch[0], rel=1e-3)  # equal parts turn and climb


def test_speed_builds_to_cruise_at_the_boost_acceleration():
    m = launch()
    o = missile.MissileOrders.steer(0.0, 30.0)
    speeds = []
    for _ in range(100):
        m = missile.step(m, MP, o, 0.1)
        speeds.append(m.speed[0])
    a = units.kts_to_yds(np.diff(speeds)) / 0.1
    assert a.max() == pytest.approx(SAM.accel_g * units.G_YDS2)
    assert speeds[-1] == pytest.approx(SAM.cruise_speed_kts)


def engage(target, guidance, dt=0.05, seconds=150.0):
    """Fly one missile from (0, 0, 10) against one AIR target until the fuze fires or the missile ends.

    Returns (hit, time of the hit or None, first-pass miss distance, missile state).
    """
    ap = aircraft.AirParams.create(1)
    t = aircraft.AirState.create(*target)
    ao = aircraft.AirOrders.hold(t)
    brg, _, _ = missile.line_of_sight(np.array([[0.0, 0.0, 10.0]]), t.position())
    m = launch(brg[0])
    first_pass, prev = np.inf, np.inf
    for k in range(int(seconds / dt)):
        o = guidance(m, t)
        m0, t0 = m.position(), t.position()
        m = missile.step(m, MP, o, dt)
        t = aircraft.step(t, ap, ao, dt)
        d, s = missile.closest_approach(m0, m.position(), t0, t.position())
        if np.isinf(first_pass) and d[0] > prev:
            first_pass = prev
        prev = min(prev, d[0]) if np.isinf(first_pass) else prev
        if d[0] <= MP.lethal_radius[0]:
            return True, (k + s[0]) * dt, d[0] if np.isinf(first_pass) else first_pass, m
        if not m.flying[0]:
            break
    return False, None, first_pass, m


def pn(m, t):
    return missile.proportional_navigation(m, t.position(), t.velocity(), MP.nav_gain)


def tail(m, t):
    return missile.tail_chase(m, t.position())


CROSSING = (-8000.0, 15000.0, 3000.0, 90.0, 480.0)
HEAD_ON = (0.0, 30000.0, 2000.0, 180.0, 480.0)


@pytest.mark.parametrize("target", [CROSSING, HEAD_ON], ids=["crossing", "head-on"])
@pytest.mark.parametrize("guidance", [pn, tail], ids=["pn", "tail-chase"])
def test_guidance_intercepts_inside_the_lethal_radius(target, guidance):
    hit, t_int, _, m = engage(target, guidance)
    assert hit and 5.0 < t_int < 80.0 and m.phase[0] == missile.GUIDED


@pytest.mark.slow
def test_pn_beats_tail_chase_against_a_crossing_target():
    _, t_pn, miss_pn, _ = engage(CROSSING, pn)
    _, t_tc, miss_tc, _ = engage(CROSSING, tail)
    assert miss_pn < 1.0  # PN hits on the first pass
    assert miss_tc > 50.0  # pursuit cannot turn tightly enough at the end: overshoot ...
    assert t_pn < 0.5 * t_tc  # ... and a long stern chase


def test_pn_has_no_turn_command_on_a_collision_course():
    # target and missile converge on the same point at constant velocity: the LOS does not rotate
    m = level_cruise(45.0)
    v_m = m.velocity()[0]
    v_t = np.array([-300.0, 0.0, 0.0])
    t_pos = m.position()[0] + 20.0 * (v_m - v_t)
    o = missile.proportional_navigation(m, t_pos[None], v_t[None], 4.0)
    assert abs(o.turn_rate[0]) < 1e-9 and abs(o.pitch_rate[0]) < 1e-9
    b_rate, e_rate, closing = missile.los_rates(m.position(), v_m[None], t_pos[None], v_t[None])
    assert abs(b_rate[0]) < 1e-9 and abs(e_rate[0]) < 1e-9
    assert closing[0] == pytest.approx(np.linalg.norm(v_m - v_t))


def test_pn_turns_toward_a_target_drifting_right():
    m = level_cruise(0.0)
    o = missile.proportional_navigation(m, np.array([[0.0, 10000.0, 3000.0]]), np.array([[200.0, 0.0, 0.0]]), 4.0)
    assert o.turn_rate[0] > 0.0 and abs(o.pitch_rate[0]) < 1e-3


def test_closest_approach_catches_a_pass_through_between_steps():
    # Mach 3.5 for 0.1 s = 119 yd; a target 5 yd off the path at the middle of the step
    step_len = units.kts_to_yds(SAM.cruise_speed_kts) * 0.1
    m0, m1 = np.array([[0.0, 0.0, 100.0]]), np.array([[0.0, step_len, 100.0]])
    tgt = np.array([[5.0, step_len / 2, 100.0]])
    assert np.linalg.norm(m0 - tgt) > 50 and np.linalg.norm(m1 - tgt) > 50
    d, s = missile.closest_approach(m0, m1, tgt, tgt)
    assert d[0] == pytest.approx(5.0) and s[0] == pytest.approx(0.5)
    assert missile.impact(m0, m1, tgt, tgt, SAM.lethal_radius_yd)[0]
    far = tgt + np.array([[30.0, 0.0, 0.0]])
    assert not missile.impact(m0, m1, far, far, SAM.lethal_radius_yd)[0]
    # both moving: a head-on pass inside the step
    t0, t1 = np.array([[3.0, 200.0, 100.0]]), np.array([[3.0, 0.0, 100.0]])
    d, s = missile.closest_approach(m0, m1, t0, t1)
    assert d[0] == pytest.approx(3.0) and 0 < s[0] < 1


def test_a_target_out_of_reach_gives_a_miss_at_the_flight_time_limit():
    far = (0.0, units.nmi_to_yd(150.0), 5000.0, 0.0, 600.0)  # opening, 150 nmi away
    m = launch()
    t = aircraft.AirState.create(*far)
    ap = aircraft.AirParams.create(1)
    ao = aircraft.AirOrders.hold(t)
    dt = 0.5
    for k in range(400):
        m = missile.step(m, MP, tail(m, t), dt)
        t = aircraft.step(t, ap, ao, dt)
        if not m.flying[0]:
            break
    assert m.phase[0] == missile.MISS
    assert m.time[0] == pytest.approx(SAM.max_flight_time_s)
    frozen = missile.step(m, MP, tail(m, t), dt)
    assert frozen.x[0] == m.x[0] and frozen.y[0] == m.y[0] and frozen.phase[0] == missile.MISS


def test_diving_into_the_sea_is_a_miss():
    m = level_cruise(0.0)
    m.z[:] = 50.0
    m.pitch[:] = -30.0
    m = missile.step(m, MP, missile.MissileOrders.steer(0.0, -30.0), 1.0)
    assert m.phase[0] == missile.MISS


@pytest.mark.parametrize("orders", [missile.MissileOrders.steer(250.0, 5.0), missile.MissileOrders.rates(4.0, 0.5)],
                         ids=["steer", "rates"])
def test_flight_does_not_depend_on_the_step_rate(orders):
    # steering to a fixed direction is exact (0.07 yd in 22 km); rate orders are held per step (7 yd in 24 km)
    def run(dt):
        m = launch(heading=30.0) if np.isnan(orders.turn_rate[0]) else level_cruise(30.0)
        out = {}
        for k in range(1, int(round(20.0 / dt)) + 1):
            m = missile.step(m, MP, orders, dt)
            if abs(k * dt - round(k * dt)) < 1e-9 and round(k * dt) % 5 == 0:
                out[round(k * dt)] = m
        return out

    a, b = run(0.2), run(0.02)
    for t in (5, 10, 15, 20):
        gap = np.linalg.norm(a[t].position() - b[t].position())
        assert gap < 1e-3 * np.linalg.norm(b[t].position()) + 1.0
        assert a[t].speed[0] == pytest.approx(b[t].speed[0], rel=1e-9)


def test_several_missiles_fly_at_once_and_independently():
    p2 = missile.MissileParams.create(2)
    m = missile.MissileState.launch(p2, [0.0, 100.0], [0.0, 0.0], 10.0, [0.0, 180.0])
    o = missile.MissileOrders.steer([0.0, 180.0], [10.0, 20.0])
    for _ in range(50):
        m = missile.step(m, p2, o, 0.1)
    assert m.y[0] > 1000 and m.y[1] < -1000
    assert m.pitch[0] == pytest.approx(10.0) and m.pitch[1] == pytest.approx(20.0)
