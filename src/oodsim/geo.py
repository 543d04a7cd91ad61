"""Geodesy: WGS-84 geodetic <-> ECEF metres, local ENU yards <-> ECEF, heading/pitch/roll <-> DIS Euler.

Frames (all right-handed):
- ECEF (DIS world coordinates, IEEE 1278.1 6.2.97): origin at Earth's centre, X through (0N, 0E), Z north.
- Local plane of a chart: x yards east, y yards north, z yards up, the tangent plane (ENU) at the
  chart's geodetic origin.  `Frame` maps it to ECEF exactly (a rotation and a shift), so straight
  lines stay straight and a constant local velocity is a constant ECEF velocity.
- Body: x forward, y starboard, z down.  Heading/pitch/roll (degrees, our convention) are the
  Tait-Bryan Z-Y-X angles of the body relative to local NED; DIS psi/theta/phi (radians,
  IEEE 1278.1 6.2.32 and Annex, "Euler angles") are the same Z-Y-X angles relative to ECEF.

Everything is vectorised over numpy arrays; angles are radians only inside this module.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import units

# WGS-84 defining constants (NIMA TR8350.2, 3rd ed., table 3.1)
WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_B = WGS84_A * (1.0 - WGS84_F)
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)  # first eccentricity squared
WGS84_EP2 = WGS84_E2 / (1.0 - WGS84_E2)  # second eccentricity squared

_NED_FROM_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def geodetic_to_ecef(lat_deg, lon_deg, alt_m):
    """WGS-84 geodetic (deg, deg, m above the ellipsoid) to ECEF metres, shape (..., 3).

    X = (N + h) cos(lat) cos(lon), Y = (N + h) cos(lat) sin(lon), Z = (N (1 - e^2) + h) sin(lat),
    N = a / sqrt(1 - e^2 sin^2 lat)  (TR8350.2 eq. 4-14).
    """
    lat = np.radians(lat_deg)
    lon = np.radians(lon_deg)
    h = np.asarray(alt_m, dtype=float)
    sl, cl = np.sin(lat), np.cos(lat)
    n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * sl * sl)
    return np.stack(np.broadcast_arrays((n + h) * cl * np.cos(lon), (n + h) * cl * np.sin(lon),
                                        (n * (1.0 - WGS84_E2) + h) * sl), axis=-1)


def ecef_to_geodetic(ecef):
    """ECEF metres (..., 3) to WGS-84 (lat_deg, lon_deg, alt_m).

    Bowring's method (Bowring 1976, Survey Review 23:181) iterated three times: sub-millimetre
    for |h| < 1000 km; height by h = p cos(lat) + z sin(lat) - a sqrt(1 - e^2 sin^2 lat), which
    stays well conditioned at the poles.
    """
    ecef = np.asarray(ecef, dtype=float)
    x, y, z = ecef[..., 0], ecef[..., 1], ecef[..., 2]
    lon = np.arctan2(y, x)
    p = np.hypot(x, y)
    beta = np.arctan2(z, (1.0 - WGS84_F) * p)
    for _ in range(3):
        sb, cb = np.sin(beta), np.cos(beta)
        lat = np.arctan2(z + WGS84_EP2 * WGS84_B * sb**3, p - WGS84_E2 * WGS84_A * cb**3)
        beta = np.arctan2((1.0 - WGS84_F) * np.sin(lat), np.cos(lat))
    sl = np.sin(lat)
    h = p * np.cos(lat) + z * sl - WGS84_A * np.sqrt(1.0 - WGS84_E2 * sl * sl)
    return np.degrees(lat), np.degrees(lon), h


def enu_to_ecef_matrix(lat_deg, lon_deg):
    """Rotation (..., 3, 3) whose columns are the east, north, up unit vectors in ECEF."""
    lat = np.radians(np.asarray(lat_deg, dtype=float))
    lon = np.radians(np.asarray(lon_deg, dtype=float))
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    zero = np.zeros_like(sl * so)
    east = np.stack(np.broadcast_arrays(-so, co, zero), axis=-1)
    north = np.stack(np.broadcast_arrays(-sl * co, -sl * so, cl), axis=-1)
    up = np.stack(np.broadcast_arrays(cl * co, cl * so, sl), axis=-1)
    return np.stack([east, north, up], axis=-1)


def euler_to_dcm(psi, theta, phi):
    """Z-Y-X Euler angles (rad) to the direction-cosine matrix (..., 3, 3) reference -> body.

    C = Rx(phi) Ry(theta) Rz(psi); row 0 is the body x axis in reference coordinates
    (IEEE 1278.1-2012 Annex E / Kuipers, "Quaternions and Rotation Sequences", 1999, 4.3).
    """
    psi, theta, phi = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (psi, theta, phi)))
    cps, sps = np.cos(psi), np.sin(psi)
    cth, sth = np.cos(theta), np.sin(theta)
    cph, sph = np.cos(phi), np.sin(phi)
    row0 = np.stack([cth * cps, cth * sps, -sth], axis=-1)
    row1 = np.stack([sph * sth * cps - cph * sps, sph * sth * sps + cph * cps, sph * cth], axis=-1)
    row2 = np.stack([cph * sth * cps + sph * sps, cph * sth * sps - sph * cps, cph * cth], axis=-1)
    return np.stack([row0, row1, row2], axis=-2)


def dcm_to_euler(c):
    """Inverse of :func:`euler_to_dcm`: (psi, theta, phi) radians, theta in [-pi/2, pi/2].

    At gimbal lock (|theta| = 90 deg) roll is set to 0 and the whole rotation goes into psi.
    """
    c = np.asarray(c, dtype=float)
    cth = np.hypot(c[..., 0, 0], c[..., 0, 1])  # cos(theta) >= 0; atan2 stays accurate near +-90 deg
    theta = np.arctan2(-c[..., 0, 2], cth)
    lock = cth < 1e-12
    psi = np.where(lock, np.arctan2(-c[..., 1, 0], c[..., 1, 1]), np.arctan2(c[..., 0, 1], c[..., 0, 0]))
    phi = np.where(lock, 0.0, np.arctan2(c[..., 1, 2], c[..., 2, 2]))
    return psi, theta, phi


def ned_to_ecef_matrix(lat_deg, lon_deg):
    """Rotation (..., 3, 3) whose columns are the north, east, down unit vectors in ECEF."""
    return enu_to_ecef_matrix(lat_deg, lon_deg) @ _NED_FROM_ENU


def hpr_to_euler(lat_deg, lon_deg, heading_deg, pitch_deg, roll_deg):
    """Heading/pitch/roll (deg, relative to NED at lat/lon) to DIS psi/theta/phi (rad, ECEF).

    C_ecef->body = C_ned->body(heading, pitch, roll) @ C_ecef->ned.
    """
    c_nb = euler_to_dcm(np.radians(heading_deg), np.radians(pitch_deg), np.radians(roll_deg))
    c_en = np.swapaxes(ned_to_ecef_matrix(lat_deg, lon_deg), -1, -2)
    return dcm_to_euler(c_nb @ c_en)


def euler_to_hpr(lat_deg, lon_deg, psi, theta, phi):
    """DIS psi/theta/phi (rad, ECEF) to heading [0, 360), pitch, roll (deg) relative to NED at lat/lon."""
    c_eb = euler_to_dcm(psi, theta, phi)
    h, p, r = dcm_to_euler(c_eb @ ned_to_ecef_matrix(lat_deg, lon_deg))
    return units.norm360(np.degrees(h)), np.degrees(p), np.degrees(r)


@dataclass(frozen=True)
class Frame:
    """A chart's local plane (x east, y north, z up, yards) tangent to WGS-84 at a geodetic origin.

    Positions map by ecef = origin + R_enu (yd_to_m(xyz)); velocities by the same rotation.
    Orientation uses the NED axes of the origin, i.e. the local plane's own north, so a body's
    x axis lies along its local velocity (the grid/true difference is the meridian convergence,
    0.1 deg at 10 km from the origin).
    """

    lat_deg: float
    lon_deg: float
    alt_m: float = 0.0
    origin_ecef: np.ndarray = field(init=False, repr=False, compare=False)
    r_enu: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if not (-90.0 <= self.lat_deg <= 90.0 and np.isfinite(self.lon_deg) and np.isfinite(self.alt_m)):
            raise ValueError(f"Frame origin ({self.lat_deg}, {self.lon_deg}, {self.alt_m}) is not a geodetic point")
        object.__setattr__(self, "origin_ecef", geodetic_to_ecef(self.lat_deg, self.lon_deg, self.alt_m))
        object.__setattr__(self, "r_enu", enu_to_ecef_matrix(self.lat_deg, self.lon_deg))

    def to_ecef(self, x, y, z=0.0):
        """Local yards (x east, y north, z up) to ECEF metres, shape (..., 3)."""
        enu = np.stack(np.broadcast_arrays(*(units.yd_to_m(np.asarray(v, dtype=float)) for v in (x, y, z))), axis=-1)
        return self.origin_ecef + enu @ self.r_enu.T

    def from_ecef(self, ecef):
        """ECEF metres (..., 3) to local yards (x, y, z)."""
        enu = (np.asarray(ecef, dtype=float) - self.origin_ecef) @ self.r_enu
        return tuple(units.m_to_yd(enu[..., i]) for i in range(3))

    def to_geodetic(self, x, y, z=0.0):
        """Local yards to WGS-84 (lat_deg, lon_deg, alt_m)."""
        return ecef_to_geodetic(self.to_ecef(x, y, z))

    def from_geodetic(self, lat_deg, lon_deg, alt_m=0.0):
        """WGS-84 geodetic to local yards (x, y, z)."""
        return self.from_ecef(geodetic_to_ecef(lat_deg, lon_deg, alt_m))

    def velocity_to_ecef(self, ve, vn, vu=0.0):
        """A local (east, north, up) vector to ECEF in the same units, shape (..., 3)."""
        enu = np.stack(np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (ve, vn, vu))), axis=-1)
        return enu @ self.r_enu.T

    def velocity_from_ecef(self, v):
        """An ECEF vector (..., 3) to local (east, north, up) in the same units."""
        enu = np.asarray(v, dtype=float) @ self.r_enu
        return enu[..., 0], enu[..., 1], enu[..., 2]

    def hpr_to_euler(self, heading_deg, pitch_deg=0.0, roll_deg=0.0):
        """Heading/pitch/roll (deg, local plane) to DIS psi/theta/phi (rad)."""
        return hpr_to_euler(self.lat_deg, self.lon_deg, heading_deg, pitch_deg, roll_deg)

    def euler_to_hpr(self, psi, theta, phi):
        """DIS psi/theta/phi (rad) to heading [0, 360), pitch, roll (deg) in the local plane."""
        return euler_to_hpr(self.lat_deg, self.lon_deg, psi, theta, phi)

    def dcm(self, heading_deg, pitch_deg=0.0, roll_deg=0.0):
        """ECEF -> body direction-cosine matrices (..., 3, 3) for local heading/pitch/roll."""
        c_nb = euler_to_dcm(np.radians(heading_deg), np.radians(pitch_deg), np.radians(roll_deg))
        return c_nb @ (self.r_enu @ _NED_FROM_ENU).T
