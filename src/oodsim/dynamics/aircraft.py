"""Vectorised hostile air target (class AIR): fixed course, altitude and speed, or homing on a point.

Point mass over N aircraft, the same exact rate-limited core as the helicopter (air.fly):
  speed     |V'| <= a_max / d_max, V_min <= V <= V_max
  heading   short way at r_max = min(r_body, g sqrt(n^2 - 1) / V) (level turn at load factor n)
  altitude  climb <= w_c, descent <= w_d
  homing    ordered heading = true bearing to the home point at the start of each step (pure pursuit),
            ordered altitude = the home point's z when given
  attitude  roll = atan(V r / g) (coordinated), pitch = flight-path angle atan2(w, V)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import units
from .air import AirClass, arr, column, fly, fpm_to_yds, load_air_class


@dataclass
class AirParams:
    """Per-aircraft limits as arrays (yd/s, yd/s^2, deg/s, yards)."""

    max_speed: np.ndarray
    min_speed: np.ndarray
    accel: np.ndarray
    decel: np.ndarray
    lat_accel: np.ndarray  # yd/s^2, g sqrt(n_max^2 - 1)
    max_yaw_rate: np.ndarray  # deg/s
    max_climb: np.ndarray  # yd/s
    max_descent: np.ndarray  # yd/s
    ceiling: np.ndarray  # yd

    @classmethod
    def from_classes(cls, classes: list[AirClass]) -> "AirParams":
        c = lambda fn: column(classes, fn)  # noqa: E731
        return cls(
            max_speed=c(lambda k: units.kts_to_yds(k.max_speed_kts)),
            min_speed=c(lambda k: units.kts_to_yds(k.min_speed_kts)),
            accel=c(lambda k: units.m_to_yd(k.max_accel_ms2)),
            decel=c(lambda k: units.m_to_yd(k.max_decel_ms2)),
            lat_accel=c(lambda k: units.G_YDS2 * np.sqrt(k.max_load_factor_g**2 - 1.0)),
            max_yaw_rate=c(lambda k: k.max_yaw_rate_dps),
            max_climb=c(lambda k: fpm_to_yds(k.max_climb_fpm)),
            max_descent=c(lambda k: fpm_to_yds(k.max_descent_fpm)),
            ceiling=c(lambda k: units.ft_to_yd(k.service_ceiling_ft)),
        )

    @classmethod
    def create(cls, n: int, name: str = "AIR") -> "AirParams":
        return cls.from_classes([load_air_class(name)] * n)


@dataclass
class AirState:
    """N air targets (yards, degrees true, knots; climb_rate yd/s up)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    heading: np.ndarray
    speed: np.ndarray  # knots, horizontal
    climb_rate: np.ndarray  # yd/s
    pitch: np.ndarray  # deg, flight-path angle
    roll: np.ndarray  # deg, starboard side down positive

    @classmethod
    def create(cls, x, y, z, heading, speed_kts, n: int | None = None) -> "AirState":
        n = n if n is not None else max(np.size(v) for v in (x, y, z, heading, speed_kts))
        zeros = np.zeros(n)
        return cls(x=arr(n, x), y=arr(n, y), z=arr(n, z), heading=units.norm360(arr(n, heading)),
                   speed=arr(n, speed_kts), climb_rate=zeros.copy(), pitch=zeros.copy(), roll=zeros.copy())

    def position(self) -> np.ndarray:
        """(N, 3) positions, yards."""
        return np.stack([self.x, self.y, self.z], axis=-1)

    def velocity(self) -> np.ndarray:
        """(N, 3) velocities, yd/s east/north/up."""
        psi = np.radians(self.heading)
        v = units.kts_to_yds(self.speed)
        return np.stack([v * np.sin(psi), v * np.cos(psi), self.climb_rate], axis=-1)


@dataclass
class AirOrders:
    """Ordered heading (deg), speed (kt), altitude (yd); home_x/y/z (yd) override heading/altitude when
    finite (home on that point).  NaN in an order holds the current value."""

    heading: np.ndarray
    speed: np.ndarray
    altitude: np.ndarray
    home_x: np.ndarray
    home_y: np.ndarray
    home_z: np.ndarray

    @classmethod
    def hold(cls, state: AirState) -> "AirOrders":
        nan = np.full(len(state.x), np.nan)
        return cls(heading=state.heading.copy(), speed=state.speed.copy(), altitude=state.z.copy(),
                   home_x=nan.copy(), home_y=nan.copy(), home_z=nan.copy())

    @classmethod
    def home_on(cls, state: AirState, x, y, z=np.nan, speed=np.nan) -> "AirOrders":
        """Home every aircraft on point(s) (x, y[, z]) at `speed` (NaN: hold speed)."""
        n = len(state.x)
        o = cls.hold(state)
        o.home_x, o.home_y, o.home_z = arr(n, x), arr(n, y), arr(n, z)
        o.speed = np.where(np.isnan(arr(n, speed)), state.speed, arr(n, speed))
        return o


def step(state: AirState, p: AirParams, orders: AirOrders, dt: float) -> AirState:
    """Advance N air targets by dt seconds; returns a new state."""
    pick = lambda order, now: np.where(np.isnan(order), now, order)  # noqa: E731
    homing = np.isfinite(orders.home_x) & np.isfinite(orders.home_y)
    with np.errstate(invalid="ignore"):
        bearing = units.bearing_to(orders.home_x - state.x, orders.home_y - state.y)
    hdg_cmd = np.where(homing, bearing, pick(orders.heading, state.heading))
    z_cmd = np.where(np.isfinite(orders.home_z), orders.home_z, pick(orders.altitude, state.z))
    v_cmd = np.clip(units.kts_to_yds(pick(orders.speed, state.speed)), p.min_speed, p.max_speed)
    f = fly(state.x, state.y, state.z, state.heading, units.kts_to_yds(state.speed), hdg_cmd, v_cmd,
            np.clip(z_cmd, 0.0, p.ceiling), p.accel, p.decel, p.lat_accel, p.max_yaw_rate, p.max_climb,
            p.max_descent, dt)
    roll = np.degrees(np.arctan(f.speed * np.radians(f.turn_rate) / units.G_YDS2))
    pitch = np.degrees(np.arctan2(f.climb_rate, np.maximum(f.speed, 1e-9)))
    return AirState(x=f.x, y=f.y, z=f.z, heading=f.heading, speed=units.yds_to_kts(f.speed),
                    climb_rate=f.climb_rate, pitch=pitch, roll=roll)
