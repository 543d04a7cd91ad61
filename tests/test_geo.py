"""Geodesy: WGS-84 <-> ECEF, local yards <-> ECEF, heading/pitch/roll <-> DIS psi/theta/phi."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oodsim import geo, units

LATS = [0.0, 36.6, 60.0, -45.0, 89.0]
lon_s = st.floats(-180.0, 180.0)
yd_s = st.floats(-60000.0, 60000.0)  # +-30 nmi: a chart and more


def test_ecef_of_reference_points():
    """(0N,0E) lies on +X at a, (0N,90E) on +Y, the north pole on +Z at b (WGS-84 semi-axes)."""
    np.testing.assert_allclose(geo.geodetic_to_ecef(0, 0, 0), [6378137.0, 0, 0], atol=1e-6)
    np.testing.assert_allclose(geo.geodetic_to_ecef(0, 90, 0), [0, 6378137.0, 0], atol=1e-6)
    np.testing.assert_allclose(geo.geodetic_to_ecef(90, 0, 0), [0, 0, 6356752.314245], atol=1e-5)
    np.testing.assert_allclose(geo.geodetic_to_ecef(0, 0, 100.0), [6378237.0, 0, 0], atol=1e-6)


@pytest.mark.parametrize("lat", LATS)
@settings(max_examples=60, deadline=None)
@given(lon=lon_s, alt=st.floats(-500.0, 20000.0), dlat=st.floats(-0.5, 0.5))
def test_geodetic_ecef_round_trip(lat, lon, alt, dlat):
    """geodetic -> ECEF -> geodetic returns the point within 1e-9 deg and 1 mm."""
    la = float(np.clip(lat + dlat, -90, 90))
    lat2, lon2, alt2 = geo.ecef_to_geodetic(geo.geodetic_to_ecef(la, lon, alt))
    assert abs(lat2 - la) < 1e-9
    assert abs(alt2 - alt) < 1e-3
    if abs(la) < 89.999:
        assert abs(units.norm180(lon2 - lon)) < 1e-8


@pytest.mark.parametrize("lat", LATS)
@settings(max_examples=60, deadline=None)
@given(lon=lon_s, x=yd_s, y=yd_s, z=st.floats(-100.0, 10000.0))
def test_local_ecef_round_trip(lat, lon, x, y, z):
    """local yards -> ECEF -> local yards within 1e-6 yd, at origins from the equator to 89N."""
    f = geo.Frame(lat, lon, 10.0)
    x2, y2, z2 = f.from_ecef(f.to_ecef(x, y, z))
    np.testing.assert_allclose([x2, y2, z2], [x, y, z], atol=1e-6)


@pytest.mark.parametrize("lat", LATS)
def test_local_frame_is_metric_and_oriented(lat):
    """Yards map to metres at 0.9144 exactly; +y is north (latitude grows), +x east, +z up the normal."""
    f = geo.Frame(lat, -121.9)
    a, b = f.to_ecef(100.0, -250.0, 3.0), f.to_ecef(-4000.0, 7000.0, 50.0)
    assert np.linalg.norm(a - b) == pytest.approx(units.yd_to_m(np.linalg.norm([4100.0, -7250.0, -47.0])), rel=1e-12)
    la0, lo0, h0 = f.to_geodetic(0.0, 0.0, 0.0)
    assert (la0, lo0, h0) == pytest.approx((lat, -121.9, 0.0), abs=1e-9)
    la, lo, h = f.to_geodetic(0.0, 1000.0, 0.0)
    assert la > lat and abs(units.norm180(lo + 121.9)) < 1e-9
    la, lo, h = f.to_geodetic(1000.0, 0.0, 0.0)
    assert units.norm180(lo + 121.9) > 0 and abs(la - lat) < 1e-3
    la, lo, h = f.to_geodetic(0.0, 0.0, 1000.0)
    assert (la, units.norm180(lo + 121.9), h) == pytest.approx((lat, 0.0, 914.4), abs=1e-6)


def test_one_nautical_mile_north_is_one_minute_of_latitude_near_45():
    """A sanity fact of geodesy: 1 nmi north ~ 1' of latitude (the nmi's definition, 1852 m ~ 1' at 45N)."""
    f = geo.Frame(45.0, 0.0)
    la, _, _ = f.to_geodetic(0.0, units.YARDS_PER_NMI, 0.0)
    assert (la - 45.0) * 60.0 == pytest.approx(1.0, abs=0.002)


def test_dis_euler_at_null_island():
    """At (0N, 0E) NED is (N, E, D) = (+Z, +Y, -X): level heading east is psi 90, theta 0, phi -90 deg;
    level heading north points body x along +Z, theta = -90 deg (the classic DIS worked example)."""
    psi, theta, phi = geo.hpr_to_euler(0.0, 0.0, 90.0, 0.0, 0.0)
    assert np.degrees([psi, theta, phi]) == pytest.approx([90.0, 0.0, -90.0], abs=1e-9)
    _, theta, _ = geo.hpr_to_euler(0.0, 0.0, 0.0, 0.0, 0.0)
    assert np.degrees(theta) == pytest.approx(-90.0, abs=1e-9)


def _dcm_close(h1, p1, r1, h2, p2, r2):
    c1 = geo.euler_to_dcm(*np.radians([h1, p1, r1]))
    c2 = geo.euler_to_dcm(*np.radians([h2, p2, r2]))
    return np.abs(c1 - c2).max()


@pytest.mark.parametrize("lat", LATS)
@settings(max_examples=80, deadline=None)
@given(lon=lon_s, h=st.floats(0.0, 359.999), p=st.floats(-85.0, 85.0), r=st.floats(-179.0, 179.0))
def test_hpr_euler_round_trip(lat, lon, h, p, r):
    """heading/pitch/roll -> psi/theta/phi -> heading/pitch/roll: the same rotation (DCM within 1e-12) and
    angles within 1e-7 deg, also at the ECEF gimbal lock (level, heading north on the equator)."""
    psi, theta, phi = geo.hpr_to_euler(lat, lon, h, p, r)
    h2, p2, r2 = geo.euler_to_hpr(lat, lon, psi, theta, phi)
    assert _dcm_close(h, p, r, h2, p2, r2) < 1e-12
    assert abs(units.norm180(h2 - h)) < 1e-7
    assert abs(p2 - p) < 1e-7
    assert abs(units.norm180(r2 - r)) < 1e-7


@pytest.mark.parametrize("lat", LATS)
@settings(max_examples=40, deadline=None)
@given(h=st.floats(0.0, 359.999), p=st.floats(-89.0, 89.0))
def test_body_x_axis_points_along_heading_and_pitch(lat, h, p):
    """Row 0 of the ECEF->body DCM is the nose: ENU (sin h cos p, cos h cos p, sin p) rotated to ECEF."""
    f = geo.Frame(lat, 20.0)
    nose = f.dcm(h, p, 0.0)[0]
    hr, pr = np.radians(h), np.radians(p)
    np.testing.assert_allclose(nose, f.velocity_to_ecef(np.sin(hr) * np.cos(pr), np.cos(hr) * np.cos(pr), np.sin(pr)),
                               atol=1e-12)


def test_vertical_missile_points_up():
    """Pitch 90 deg (the SAM leaving the VLS): body x is the local up; the round trip keeps pitch 90."""
    f = geo.Frame(36.6, -121.9)
    np.testing.assert_allclose(f.dcm(123.0, 90.0, 0.0)[0], f.r_enu[:, 2], atol=1e-12)
    _, p2, _ = f.euler_to_hpr(*f.hpr_to_euler(123.0, 90.0, 0.0))
    assert p2 == pytest.approx(90.0, abs=1e-6)


def test_frame_methods_are_vectorised():
    """Arrays in, arrays out: 1000 positions and orientations in one call, same as one by one."""
    f = geo.Frame(36.6, -121.9)
    rng = np.random.default_rng(1)
    x, y, z = rng.uniform(-2e4, 2e4, (3, 1000))
    h = rng.uniform(0, 360, 1000)
    e = f.to_ecef(x, y, z)
    assert e.shape == (1000, 3)
    np.testing.assert_allclose(e[17], f.to_ecef(x[17], y[17], z[17]))
    psi, theta, phi = f.hpr_to_euler(h, 0.0, 0.0)
    assert psi.shape == (1000,)
    h2, _, _ = f.euler_to_hpr(psi, theta, phi)
    assert np.abs(units.norm180(h2 - h)).max() < 1e-7


def test_frame_rejects_impossible_origin():
    with pytest.raises(ValueError):
        geo.Frame(91.0, 0.0)
