"""Vectorised helicopter kinematics (class HELO, an SH-60B Seahawk): flight orders and riding a deck.

Point mass over N helicopters, rate-limited toward the orders and integrated exactly (air.fly):
  speed     |V'| <= a_max (accelerating), d_max (decelerating); 0 <= V <= V_max (V = 0 is the hover)
  heading   short way at r_max(V) = min(r_hover, g tan(phi_max) / V) (coordinated turn; pedal turn at hover)
  altitude  climb <= w_c(V) = w_vert + (w_max - w_vert) min(V / V_y, 1) (power-curve shape), descent <= w_d
  roll      phi = atan(V r / g) (coordinated turn, right turn = starboard side down, positive)
  pitch     theta = -atan(V' / g) + gamma V / (V + V_tl), gamma = atan2(w, V) (estimate: the disc tilts
            forward to accelerate, the fuselage follows the flight path only once in translational lift)
Ride mode ("on deck"): position, heading and speed are slaved to a deck whose pose at the end of the step
is given with the orders, keeping the deck-frame offset the helicopter had when it touched down.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import units
from .air import AirClass, arr, column, fly, fpm_to_yds, load_air_class


@dataclass
class HeloParams:
    """Per-helicopter limits as arrays (yd/s, yd/s^2, deg/s, yards)."""

    max_speed: np.ndarray  # yd/s
    accel: np.ndarray  # yd/s^2
    decel: np.ndarray  # yd/s^2
    lat_accel: np.ndarray  # yd/s^2, g tan(max bank)
    hover_yaw_rate: np.ndarray  # deg/s
    vertical_climb: np.ndarray  # yd/s at V = 0
    max_climb: np.ndarray  # yd/s at V >= best_climb_speed
    best_climb_speed: np.ndarray  # yd/s
    max_descent: np.ndarray  # yd/s
    ceiling: np.ndarray  # yd
    translational_lift: np.ndarray  # yd/s
    length: np.ndarray  # yd

    @classmethod
    def from_classes(cls, classes: list[AirClass]) -> "HeloParams":
        c = lambda fn: column(classes, fn)  # noqa: E731
        return cls(
            max_speed=c(lambda k: units.kts_to_yds(k.max_speed_kts)),
            accel=c(lambda k: units.m_to_yd(k.max_accel_ms2)),
            decel=c(lambda k: units.m_to_yd(k.max_decel_ms2)),
            lat_accel=c(lambda k: units.G_YDS2 * np.tan(np.radians(k.max_bank_deg))),
            hover_yaw_rate=c(lambda k: k.hover_yaw_rate_dps),
            vertical_climb=c(lambda k: fpm_to_yds(k.vertical_climb_fpm)),
            max_climb=c(lambda k: fpm_to_yds(k.max_climb_fpm)),
            best_climb_speed=c(lambda k: units.kts_to_yds(k.best_climb_speed_kts)),
            max_descent=c(lambda k: fpm_to_yds(k.max_descent_fpm)),
            ceiling=c(lambda k: units.ft_to_yd(k.service_ceiling_ft)),
            translational_lift=c(lambda k: units.kts_to_yds(k.translational_lift_kts)),
            length=c(lambda k: units.m_to_yd(k.length_m)),
        )

    @classmethod
    def create(cls, n: int, name: str = "HELO") -> "HeloParams":
        """n helicopters of the built-in class."""
        return cls.from_classes([load_air_class(name)] * n)


@dataclass
class HeloState:
    """N helicopters (yards, degrees true, knots; climb_rate yd/s up)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    heading: np.ndarray
    speed: np.ndarray  # knots, horizontal
    climb_rate: np.ndarray  # yd/s
    pitch: np.ndarray  # deg, nose up positive
    roll: np.ndarray  # deg, starboard side down positive
    riding: np.ndarray  # bool: slaved to a deck
    ride_fwd: np.ndarray  # yd ahead of the deck reference point while riding
    ride_stbd: np.ndarray  # yd to starboard of it
    ride_dhdg: np.ndarray  # deg, heading relative to the deck's

    @classmethod
    def create(cls, x, y, z, heading, speed_kts, n: int | None = None) -> "HeloState":
        """Helicopters in steady level flight (speed 0 = hover)."""
        n = n if n is not None else max(np.size(v) for v in (x, y, z, heading, speed_kts))
        zeros = np.zeros(n)
        return cls(x=arr(n, x), y=arr(n, y), z=arr(n, z), heading=units.norm360(arr(n, heading)),
                   speed=arr(n, speed_kts), climb_rate=zeros.copy(), pitch=zeros.copy(), roll=zeros.copy(),
                   riding=np.zeros(n, dtype=bool), ride_fwd=zeros.copy(), ride_stbd=zeros.copy(),
                   ride_dhdg=zeros.copy())


@dataclass
class HeloOrders:
    """What the helicopter is told to do this step (degrees true, knots, yards).

    ride: slave to the deck whose end-of-step pose is deck_x/y/z (yd), deck_heading (deg), deck_speed (kt);
    otherwise fly toward heading, speed, altitude.  NaN in an order holds the current value.
    """

    heading: np.ndarray
    speed: np.ndarray
    altitude: np.ndarray
    ride: np.ndarray  # bool
    deck_x: np.ndarray
    deck_y: np.ndarray
    deck_z: np.ndarray
    deck_heading: np.ndarray
    deck_speed: np.ndarray

    @classmethod
    def hold(cls, state: HeloState) -> "HeloOrders":
        """Orders that keep each helicopter as it is (fly on, or stay riding)."""
        n = len(state.x)
        nan = np.full(n, np.nan)
        return cls(heading=state.heading.copy(), speed=state.speed.copy(), altitude=state.z.copy(),
                   ride=state.riding.copy(), deck_x=nan.copy(), deck_y=nan.copy(), deck_z=nan.copy(),
                   deck_heading=nan.copy(), deck_speed=nan.copy())


def climb_limit(speed_yds, p: HeloParams):
    """Best climb rate at forward speed V: w_vert + (w_max - w_vert) min(V / V_y, 1) (estimate)."""
    return p.vertical_climb + (p.max_climb - p.vertical_climb) * np.minimum(speed_yds / p.best_climb_speed, 1.0)


def deck_point(deck_x, deck_y, deck_heading, fwd, stbd):
    """Chart position of the point `fwd` ahead and `stbd` to starboard of a deck reference point."""
    s, c = np.sin(np.radians(deck_heading)), np.cos(np.radians(deck_heading))
    return deck_x + fwd * s + stbd * c, deck_y + fwd * c - stbd * s


def deck_offset(x, y, deck_x, deck_y, deck_heading):
    """(fwd, stbd) of chart point (x, y) in the deck frame (inverse of deck_point)."""
    s, c = np.sin(np.radians(deck_heading)), np.cos(np.radians(deck_heading))
    dx, dy = x - deck_x, y - deck_y
    return dx * s + dy * c, dx * c - dy * s


def step(state: HeloState, p: HeloParams, orders: HeloOrders, dt: float) -> HeloState:
    """Advance N helicopters by dt seconds under `orders`; returns a new state (inputs untouched)."""
    pick = lambda order, now: np.where(np.isnan(order), now, order)  # noqa: E731
    v0 = units.kts_to_yds(state.speed)
    v_cmd = np.clip(units.kts_to_yds(pick(orders.speed, state.speed)), 0.0, p.max_speed)
    z_cmd = np.clip(pick(orders.altitude, state.z), 0.0, p.ceiling)
    # climb limit from the mid-step speed of the speed ramp (exact when the speed is steady)
    v_mid = 0.5 * (v0 + np.clip(v_cmd, v0 - p.decel * dt, v0 + p.accel * dt))
    f = fly(state.x, state.y, state.z, state.heading, v0, pick(orders.heading, state.heading), v_cmd, z_cmd,
            p.accel, p.decel, p.lat_accel, p.hover_yaw_rate, climb_limit(v_mid, p), p.max_descent, dt)
    roll = np.degrees(np.arctan(f.speed * np.radians(f.turn_rate) / units.G_YDS2))
    gamma = np.degrees(np.arctan2(f.climb_rate, np.maximum(f.speed, 1e-9)))
    pitch = -np.degrees(np.arctan(f.accel / units.G_YDS2)) + gamma * f.speed / (f.speed + p.translational_lift)

    # ride mode: on touch-down capture the deck-frame offset of the end-of-step position as flown (both
    # move alike when the helo has matched the deck), then follow the deck rigidly
    ride = orders.ride.astype(bool)
    engage = ride & ~state.riding
    fwd0, stbd0 = deck_offset(f.x, f.y, orders.deck_x, orders.deck_y, orders.deck_heading)
    fwd = np.where(engage, fwd0, state.ride_fwd)
    stbd = np.where(engage, stbd0, state.ride_stbd)
    dhdg = np.where(engage, units.norm180(f.heading - orders.deck_heading), state.ride_dhdg)
    rx, ry = deck_point(orders.deck_x, orders.deck_y, orders.deck_heading, fwd, stbd)
    w = lambda riding, flying: np.where(ride, riding, flying)  # noqa: E731
    zero = np.zeros_like(state.x)
    return HeloState(
        x=w(rx, f.x), y=w(ry, f.y), z=w(orders.deck_z, f.z),
        heading=units.norm360(w(orders.deck_heading + dhdg, f.heading)),
        speed=w(orders.deck_speed, units.yds_to_kts(f.speed)), climb_rate=w(zero, f.climb_rate),
        pitch=w(zero, pitch), roll=w(zero, roll), riding=ride,
        ride_fwd=np.where(ride, fwd, 0.0), ride_stbd=np.where(ride, stbd, 0.0), ride_dhdg=np.where(ride, dhdg, 0.0))
