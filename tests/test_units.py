"""The conventions module: real nautical mile, angle normalisation, short-way heading error."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from oodsim import units
from oodsim.kernels import angles


def test_knot_uses_the_real_nautical_mile():
    assert abs(units.YARDS_PER_NMI - 2025.37) < 0.01
    assert abs(units.kts_to_yds(1.0) - 0.5626) < 1e-4
    # the seed's 3-minute rule (10 kt = 1000 yd in 3 min) is 1.3 % short of the truth
    assert abs(units.kts_to_yds(10.0) * 180.0 - 1012.7) < 0.1


@given(st.floats(-1e6, 1e6, allow_nan=False))
def test_norm360_range(deg):
    out = units.norm360(deg)
    assert 0.0 <= out < 360.0
    assert abs(units.norm180(out - deg)) < 1e-6


_EDGES = [0.0, -0.0, 360.0, -360.0, 720.0, -1e-300, 359.99999999999994, 180.0, -180.0, 540.0, 1e17]


@settings(deadline=None)  # (the first call loads the kernels)
@given(st.one_of(st.floats(-1e6, 1e6, allow_nan=False), st.sampled_from(_EDGES)))
def test_compiled_angles_give_the_numpy_bits(deg):
    """kernels/angles.py, which every kernel calls, is units.norm360/norm180 to the bit (sign of zero too)."""
    for compiled, numpy_form in ((angles.norm360, units.norm360), (angles.norm180, units.norm180)):
        assert np.float64(compiled(deg)).tobytes() == np.float64(numpy_form(np.array([deg]))[0]).tobytes(), deg


@given(st.floats(0, 360, exclude_max=True), st.floats(0, 360, exclude_max=True))
def test_heading_error_is_the_short_way(ordered, actual):
    err = units.heading_error(ordered, actual)
    assert -180.0 <= err < 180.0
    assert abs(units.norm180(actual + err - ordered)) < 1e-6


def test_heading_error_across_north():
    assert units.heading_error(10.0, 350.0) == 20.0
    assert units.heading_error(350.0, 10.0) == -20.0


def test_bearing_and_relative_bearing():
    assert units.bearing_to(1.0, 0.0) == 90.0
    assert units.bearing_to(0.0, -1.0) == 180.0
    assert units.relative_bearing(45.0, 90.0) == 315.0  # port bow
    np.testing.assert_allclose(units.heading_vector(90.0), (1.0, 0.0), atol=1e-12)
