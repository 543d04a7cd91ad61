"""Shared air kinematics: exact path integrals, rate-limited ramps, class files with sources."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oodsim.dynamics import air
from oodsim.errors import UserError


@settings(max_examples=60, deadline=None)
@given(v0=st.floats(0, 1500), acc=st.floats(-200, 200), phase=st.floats(-7, 7), omega=st.floats(-3, 3),
       t=st.floats(0.01, 2.0))
def test_phase_integral_matches_quadrature(v0, acc, phase, omega, t):
    s = np.linspace(0.0, t, 4001)
    f = (v0 + acc * s) * np.exp(1j * (phase + omega * s))
    ref = np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(s))  # trapezoid, error ~ t^3 omega^2 / n^2
    got = air.phase_integral(v0, acc, phase, omega, t)
    assert abs(got - ref) <= 1e-6 * (abs(v0) + abs(acc) * t + 1.0) * t


def test_series_and_closed_form_moments_agree_at_the_switch():
    theta = np.array([0.0099, 0.0101])  # series below 1e-2, closed form above
    f0, f1 = air._phase_moments(theta)
    it = 1j * theta
    np.testing.assert_allclose(f0, (np.exp(it) - 1) / it, rtol=1e-11)
    np.testing.assert_allclose(f1, (np.exp(it) - (np.exp(it) - 1) / it) / it, rtol=1e-9)


def test_horizontal_path_of_a_steady_turn_is_the_circle_chord():
    # V = 50 yd/s, r = 6 deg/s for 10 s from heading 000: centre at (R, 0), chord to heading 060
    v, r, t = 50.0, 6.0, 10.0
    dx, dy = air.horizontal_path(np.array([0.0]), np.array([v]), 0.0, 0.0, np.array([r]), np.array([t]), t)
    radius = v / np.radians(r)
    assert dx[0] == pytest.approx(radius * (1 - np.cos(np.radians(60))), rel=1e-12)
    assert dy[0] == pytest.approx(radius * np.sin(np.radians(60)), rel=1e-12)


def test_ramp_stops_at_the_target_and_reports_when():
    x1, slope, t = air.ramp(np.array([0.0, 10.0, 5.0]), np.array([4.0, 0.0, 5.0]), 2.0, 5.0, 3.0)
    np.testing.assert_allclose(x1, [4.0, 0.0, 5.0])
    np.testing.assert_allclose(t, [2.0, 2.0, 0.0])
    np.testing.assert_allclose(slope, [2.0, -5.0, 0.0])
    # mean over the step of 0 -> 4 at 2/s then held: (0.5*2*4 + 4*1)/3
    assert air.ramp_mean(0.0, 2.0, 2.0, 3.0) == pytest.approx(8.0 / 3.0)


@pytest.mark.parametrize("name", air.AIR_CLASSES)
def test_every_class_number_has_a_source(name):
    c = air.load_air_class(name)
    assert set(c.values) == set(air.REQUIRED[name])
    for key, src in c.sources.items():
        assert len(src) > 10, key


def test_class_file_errors_name_the_entry(tmp_path):
    bad = tmp_path / "x.toml"
    bad.write_text('[performance]\nmax_speed_kts = 145\n')
    with pytest.raises(UserError, match=r"max_speed_kts: expected \{ value"):
        air.load_air_class("HELO", str(bad))
    bad.write_text('[performance]\nmax_speed_kts = { value = 145, source = "x" }\n')
    with pytest.raises(UserError, match="missing entries"):
        air.load_air_class("HELO", str(bad))
    with pytest.raises(UserError, match="unknown air class"):
        air.load_air_class("B52")


def test_take_and_concat_keep_rows_together():
    from oodsim.dynamics.missile import MissileParams, MissileState
    p = MissileParams.create(3)
    s = MissileState.launch(p, [0, 1, 2], 0, 5, [0, 90, 180])
    both = air.concat(air.take(s, [2]), air.take(s, np.array([True, False, False])))
    np.testing.assert_array_equal(both.x, [2, 0])
    np.testing.assert_array_equal(both.heading, [180, 0])
