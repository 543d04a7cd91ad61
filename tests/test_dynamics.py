"""Ship dynamics against analytic solutions: Nomoto step response, exact hold, helmsman, propulsion."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oodsim import units
from oodsim.dynamics.ship import (FleetParams, FleetState, helmsman, norrbin_steady_rate,
                                  propagate_speed, step)
from oodsim.shipclass import load_class
from oodsim.trials import imo, manoeuvres


def fleet(names=("CG",), **overrides):
    params = FleetParams.from_classes([load_class(n) for n in names])
    return dataclasses.replace(params, **{k: np.full(len(names), v, dtype=float) for k, v in overrides.items()})


def test_norrbin_root_solves_the_cubic():
    delta = np.radians(np.linspace(-35, 35, 71))
    r = norrbin_steady_rate(delta, 2.0, 2.9)
    np.testing.assert_allclose(r + 2.9 * r**3, 2.0 * delta, atol=1e-12)
    # hard-over gain is well below the small-rudder gain: one linear K cannot fit both
    assert r[-1] / delta[-1] < 0.55 * 2.0


def test_steady_turn_rate_and_time_constant_match_the_first_order_solution():
    # instant rudder, no speed loss, engine held: r(t) = r_ss (1 - exp(-t/T)), T = T'L/U, r_ss = r' U/L
    p = fleet(rudder_rate=1e9, speed_loss_coeff=0.0, drift_coeff=0.0)
    s = FleetState.create(p, 0, 0, 0, 20.0)
    s.rpm_order[:] = s.n
    s.rudder_order[:] = 15.0
    u = units.kts_to_yds(20.0)
    tau = p.t_prime[0] * p.length_yd[0] / u
    r_ss = np.degrees(norrbin_steady_rate(np.radians(15.0), p.k_prime[0], p.alpha[0]) * u / p.length_yd[0])
    h = 0.1
    step(s, p, h)  # rudder goes over during this first step (ramp from 0 to 15 within h)
    samples = {}
    for k in range(2, int(5 * tau / h) + 1):
        step(s, p, h)
        samples[k * h] = s.r[0]
    t_check = round(tau / h) * h
    expected = r_ss * (1 - np.exp(-(t_check - h / 2) / tau))  # the ramp over the first step delays by h/2
    assert samples[t_check] == pytest.approx(expected, rel=2e-3)
    assert samples[max(samples)] == pytest.approx(r_ss * (1 - np.exp(-(max(samples) - h / 2) / tau)), rel=1e-3)


def test_one_long_step_equals_many_short_steps_under_held_orders():
    p = fleet(speed_loss_coeff=0.0)
    a, b = (FleetState.create(p, 0, 0, 30.0, 18.0) for _ in range(2))
    for s in (a, b):
        s.rudder = np.array([20.0])
        s.rudder_order[:] = 20.0
        s.rpm_order[:] = s.n  # engine matched to the speed: U (and so K, T) constant
    step(a, p, 10.0)
    for _ in range(1000):
        step(b, p, 0.01)
    assert a.heading[0] == pytest.approx(b.heading[0], abs=1e-9)
    assert a.r[0] == pytest.approx(b.r[0], rel=1e-9)
    assert a.u[0] == pytest.approx(b.u[0], rel=1e-9)
    # one arc between the end courses vs 1000 short arcs: within 1 % of the distance run
    assert np.hypot(a.x[0] - b.x[0], a.y[0] - b.y[0]) < 0.01 * np.hypot(b.x[0], b.y[0])


def test_tactical_diameter_does_not_depend_on_step_rate():
    cls = load_class("CG")
    v = imo.test_speed_kts(cls)
    slow, _ = manoeuvres.turn(cls, v, 35.0, 5.0)
    fast, _ = manoeuvres.turn(cls, v, 35.0, 100.0)
    assert slow["tactical_diameter_yd"] == pytest.approx(fast["tactical_diameter_yd"], rel=0.01)
    assert slow["advance_yd"] == pytest.approx(fast["advance_yd"], rel=0.01)


@settings(max_examples=300, deadline=None)
@given(heading=st.floats(0, 359.99), ordered=st.floats(0, 359.99), r=st.floats(-3, 3),
       speed=st.floats(0, 32), order=st.one_of(st.just(np.nan), st.floats(-90, 90)))
def test_helmsman_never_exceeds_its_rudder_limit(heading, ordered, r, speed, order):
    p = fleet()
    s = FleetState.create(p, 0, 0, heading, speed)
    s.ordered_heading[:] = ordered
    s.r[:] = r
    s.rudder_order[:] = order
    rudder = helmsman(s, p)[0]
    limit = p.rudder_normal[0] if np.isnan(order) else p.rudder_hard[0]
    assert abs(rudder) <= limit + 1e-12


def test_helmsman_turns_the_short_way_across_north():
    p = fleet()
    s = FleetState.create(p, 0, 0, 350.0, 20.0)
    s.ordered_heading[:] = 10.0
    assert helmsman(s, p)[0] > 0  # right rudder, through 000
    lowest = 0.0
    for _ in range(600):
        step(s, p, 0.2)
        lowest = min(lowest, units.norm180(s.heading[0] - 350.0))
        assert -1e-9 <= units.norm180(s.heading[0] - 350.0) <= 30.0
    assert abs(units.heading_error(10.0, s.heading[0])) < 0.5
    s.ordered_heading[:] = 340.0  # and back left through north
    assert helmsman(s, p)[0] < 0


def test_lee_helmsman_reaches_the_ordered_speed_with_no_steady_error():
    p = fleet()
    s = FleetState.create(p, 0, 0, 0.0, 10.0)
    s.ordered_speed[:] = 25.0
    for _ in range(int(600 / 0.5)):
        step(s, p, 0.5)
    assert s.speed_kts[0] == pytest.approx(25.0, abs=0.05)
    assert 0 < s.n[0] <= p.n_max[0]


def _rk4_speed(u0, thrust, drag, h, n=20000):
    u = u0
    dt = h / n
    dist = 0.0
    f = lambda v: thrust - drag * v * abs(v)  # noqa: E731
    for _ in range(n):
        k1 = f(u); k2 = f(u + dt / 2 * k1); k3 = f(u + dt / 2 * k2); k4 = f(u + dt * k3)  # noqa: E702
        un = u + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        dist += dt * (u + un) / 2
        u = un
    return u, dist


@pytest.mark.parametrize("u0,thrust", [(5.0, 0.2), (15.0, 0.05), (15.0, -0.08), (2.0, -0.1), (-3.0, 0.1), (0.0, -0.05)])
def test_speed_closed_form_matches_numerical_integration(u0, thrust):
    drag = 0.22 / 18.0**2
    u1, d1 = propagate_speed(np.array([u0]), np.array([thrust]), np.array([drag]), 60.0)
    u_ref, d_ref = _rk4_speed(u0, thrust, drag, 60.0)
    assert u1[0] == pytest.approx(u_ref, abs=1e-4)
    assert d1[0] == pytest.approx(d_ref, abs=0.05)


TERMINAL = np.sqrt(0.025 / (0.22 / 18.0**2))  # yd/s, where thrust 0.025 meets that drag


@pytest.mark.parametrize("u0,thrust", [(TERMINAL * (1 - 1e-9), 0.025), (TERMINAL * (1 + 1e-9), 0.025),
                                       (8.0, -1e-10), (8.0, -0.02), (2.0, 0.05)])
def test_speed_solution_does_not_depend_on_the_step_size(u0, thrust):
    # the closed form is the exact flow of u' = thrust - drag u|u|: 100 s in one step or in 10,000 steps agree to
    # rounding, also a hair off the terminal speed and coasting down against a trace of astern thrust (an
    # ill-conditioned evaluation there drifts by 4e-8 yd/s and 1e-5 yd over these 100 s)
    drag = 0.22 / 18.0**2
    u1, d1 = propagate_speed(np.array([u0]), np.array([thrust]), np.array([drag]), 100.0)
    u, dists = np.array([u0]), []
    for _ in range(10000):
        u, d = propagate_speed(u, np.array([thrust]), np.array([drag]), 0.01)
        dists.append(d[0])
    assert u1[0] == pytest.approx(u[0], abs=1e-11)
    assert d1[0] == pytest.approx(math.fsum(dists), abs=1e-9)


def test_crash_stop_reverses_and_backs_astern():
    p = fleet()
    s = FleetState.create(p, 0, 0, 0.0, 25.0)
    s.rpm_order[:] = -p.astern_rpm
    for _ in range(int(150 / 0.2)):
        step(s, p, 0.2)
    assert s.n[0] == pytest.approx(-p.astern_rpm[0])
    assert s.u[0] < 0  # making sternway
    assert s.y[0] > 0  # but it first carried its headway forward


def test_a_stop_order_with_headway_backs_full_astern():
    # an ordered speed of 0 is a stop: full astern while she has way on.  The lee helmsman's feedback
    # alone backs in proportion to her speed: the carrier ordered to stop at 7.9 kt still made 3.8 kt
    # seven minutes later and grounded (lake seed 82)
    p = fleet(("CV",))
    s = FleetState.create(p, 0, 0, 0.0, 7.5)
    s.ordered_speed[:] = 0.0
    for _ in range(int(60 / 0.2)):
        step(s, p, 0.2)
    assert s.n[0] == pytest.approx(-p.astern_rpm[0])  # full astern (the shaft's rate limit took a minute)
    for _ in range(int(240 / 0.2)):
        step(s, p, 0.2)
    assert units.yds_to_kts(s.u[0]) < 0.5  # way off in five minutes (as the IMO stop trial: 544 yd, 242 s)
    assert s.y[0] < 600.0


def test_ship_heels_outward_in_a_turn_by_the_steady_heel_formula():
    p = fleet()
    s = FleetState.create(p, 0, 0, 0.0, 25.0)
    s.rudder_order[:] = 20.0
    s.rpm_order[:] = s.n
    for _ in range(int(600 / 0.2)):
        step(s, p, 0.2)
    assert s.r[0] > 0 and s.roll[0] < 0  # starboard turn, heel to port
    u_ms = units.yd_to_m(s.u[0])
    expected = np.degrees(np.arctan(u_ms * np.radians(s.r[0]) * p.heel_arm[0] / units.G_MS2))
    assert -s.roll[0] == pytest.approx(expected, rel=1e-3)


def test_speed_is_lost_and_drift_appears_in_a_turn():
    p = fleet()
    s = FleetState.create(p, 0, 0, 0.0, 25.0)
    s.rudder_order[:] = 35.0
    s.rpm_order[:] = s.n
    for _ in range(int(300 / 0.2)):
        step(s, p, 0.2)
    assert s.speed_kts[0] < 0.8 * 25.0
    drift = units.norm180(s.heading[0] - s.course[0])
    assert 5.0 < drift < 20.0  # bow inside the turn


def test_the_block_path_steps_exactly_as_the_per_array_path():
    """FleetState/FleetParams made by create/from_classes hold their arrays as one block (one kernel
    argument); copies without it take the per-array path; both must give the same ships."""
    p = FleetParams.from_classes([load_class(n) for n in ("CG", "CV", "AOR")])
    a = FleetState.create(p, [0, 500, 900], [0, 0, 100], [0, 90, 200], [10.0, 25.0, 5.0])
    b = dataclasses.replace(a, **{f.name: getattr(a, f.name).copy() for f in dataclasses.fields(a)})
    q = dataclasses.replace(p)
    assert a.block is not None and p.block is not None
    assert b.__dict__.get("block") is None and q.__dict__.get("block") is None
    a.ordered_heading[:] = b.ordered_heading[:] = [45.0, 300.0, 180.0]
    a.ordered_speed[:] = b.ordered_speed[:] = [20.0, 10.0, 15.0]
    for _ in range(300):
        step(a, p, 0.1)
        step(b, q, 0.1)
    for f in dataclasses.fields(a):
        np.testing.assert_array_equal(getattr(a, f.name), getattr(b, f.name))
    assert 5.0 < a.heading[0] < 45.0  # (and they really turn, to starboard, towards 045)
    a.x = a.x.copy()  # a field replaced: the block no longer holds it, so it is dropped
    assert a.block is None
