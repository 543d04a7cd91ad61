"""Vectorised surface-to-air missile (class SAM, an SM-2MR from the VLS): boost, guided flight, fuel.

Phases (seed thesis ch. VI G, plus its future work):
  BOOST   pitch 90 deg, x and y fixed, rising until z = z_launch + 40 yd
  GUIDED  heading/pitch orders (tail chase: turn the short way, pitch toward the target's elevation) or
          commanded rates (proportional navigation).  The velocity direction u turns on a great circle
          (toward the ordered direction, or along u' = psi' cos(theta) e_psi + theta' e_theta for rate
          orders) at |u'| <= omega = min(omega_body, n g / V): lateral acceleration V |u'| <= n g
  MISS    flight time t >= t_max (fuel) or into the sea (z < 0); HIT is set by the caller on impact
Speed rises at a (boost motor) to the cruise speed, in both phases.  Within a step the speed is linear in
t and u rotates at a constant rate about a fixed axis between break points; the path is integrated
exactly (air.rotating_path), so a flight under fixed orders does not depend on the step rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import units
from .air import AirClass, arr, column, load_air_class, ramp, ramp_mean, rotating_path, unit_vector, velocity

BOOST, GUIDED, MISS, HIT = 0, 1, 2, 3
PHASES = {BOOST: "boost", GUIDED: "guided", MISS: "miss", HIT: "hit"}


@dataclass
class MissileParams:
    """Per-missile limits as arrays (yd/s, yd/s^2, deg/s, s, yards)."""

    cruise_speed: np.ndarray  # yd/s
    accel: np.ndarray  # yd/s^2
    boost_height: np.ndarray  # yd above the launcher
    launch_pitch: np.ndarray  # deg
    lat_accel: np.ndarray  # yd/s^2
    max_rate: np.ndarray  # deg/s
    max_time: np.ndarray  # s
    lethal_radius: np.ndarray  # yd
    nav_gain: np.ndarray

    @classmethod
    def from_classes(cls, classes: list[AirClass]) -> "MissileParams":
        c = lambda fn: column(classes, fn)  # noqa: E731
        return cls(
            cruise_speed=c(lambda k: units.kts_to_yds(k.cruise_speed_kts)),
            accel=c(lambda k: k.accel_g * units.G_YDS2),
            boost_height=c(lambda k: k.boost_height_yd),
            launch_pitch=c(lambda k: k.launch_pitch_deg),
            lat_accel=c(lambda k: k.max_lateral_g * units.G_YDS2),
            max_rate=c(lambda k: k.max_body_rate_dps),
            max_time=c(lambda k: k.max_flight_time_s),
            lethal_radius=c(lambda k: k.lethal_radius_yd),
            nav_gain=c(lambda k: k.nav_gain),
        )

    @classmethod
    def create(cls, n: int, name: str = "SAM") -> "MissileParams":
        return cls.from_classes([load_air_class(name)] * n)


@dataclass
class MissileState:
    """N missiles (yards, degrees true, knots; time = seconds since launch)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    heading: np.ndarray  # deg true of the velocity's horizontal part
    pitch: np.ndarray  # deg, flight-path elevation, [-90, 90]
    speed: np.ndarray  # knots, along the flight path
    phase: np.ndarray  # int: BOOST, GUIDED, MISS, HIT
    time: np.ndarray  # s since launch
    boost_top: np.ndarray  # yd: z at which the vertical rise ends

    @classmethod
    def launch(cls, p: MissileParams, x, y, z, heading) -> "MissileState":
        """Missiles at rest in the launcher (pitch 90, speed 0), `heading` the azimuth they will turn to."""
        n = len(p.cruise_speed)
        z0 = arr(n, z)
        return cls(x=arr(n, x), y=arr(n, y), z=z0, heading=units.norm360(arr(n, heading)),
                   pitch=p.launch_pitch.copy(), speed=np.zeros(n), phase=np.full(n, BOOST, dtype=int),
                   time=np.zeros(n), boost_top=z0 + p.boost_height)

    @property
    def flying(self) -> np.ndarray:
        return (self.phase == BOOST) | (self.phase == GUIDED)

    def position(self) -> np.ndarray:
        """(N, 3) positions, yards."""
        return np.stack([self.x, self.y, self.z], axis=-1)

    def velocity(self) -> np.ndarray:
        """(N, 3) velocities, yd/s east/north/up."""
        return velocity(self.heading, self.pitch, self.speed)


@dataclass
class MissileOrders:
    """Guided-phase orders: heading/pitch to steer to (deg), or turn_rate/pitch_rate (deg/s) when finite."""

    heading: np.ndarray
    pitch: np.ndarray
    turn_rate: np.ndarray
    pitch_rate: np.ndarray

    @classmethod
    def steer(cls, heading, pitch, n: int | None = None) -> "MissileOrders":
        n = n if n is not None else max(np.size(heading), np.size(pitch))
        return cls(heading=arr(n, heading), pitch=arr(n, pitch), turn_rate=np.full(n, np.nan),
                   pitch_rate=np.full(n, np.nan))

    @classmethod
    def rates(cls, turn_rate, pitch_rate, n: int | None = None) -> "MissileOrders":
        n = n if n is not None else max(np.size(turn_rate), np.size(pitch_rate))
        return cls(heading=np.full(n, np.nan), pitch=np.full(n, np.nan), turn_rate=arr(n, turn_rate),
                   pitch_rate=arr(n, pitch_rate))


def max_turn_rate(speed_yds, p: MissileParams):
    """Flight-path turn-rate limit, deg/s: min(omega_body, n g / V)."""
    return np.minimum(p.max_rate, np.degrees(p.lat_accel / np.maximum(speed_yds, 1e-6)))


def _time_to_rise(dist, v0, accel, v_max):
    """Time to cover `dist` starting at v0, accelerating at `accel` up to v_max (then steady)."""
    d_ramp = (v_max**2 - v0**2) / (2.0 * accel)
    t_ramp = (v_max - v0) / accel
    t_in = (np.sqrt(v0**2 + 2.0 * accel * dist) - v0) / accel
    return np.where(dist <= d_ramp, t_in, t_ramp + (dist - d_ramp) / v_max)


def step(state: MissileState, p: MissileParams, orders: MissileOrders, dt: float) -> MissileState:
    """Advance N missiles by dt seconds; returns a new state.  Finished missiles (MISS, HIT) stay put."""
    flying = state.flying
    h = np.where(flying, np.clip(p.max_time - state.time, 0.0, dt), 0.0)
    v0 = units.kts_to_yds(state.speed)

    # BOOST: vertical rise until boost_top (part of the step), then the rest of the step is guided
    boosting = flying & (state.phase == BOOST)
    rise = np.maximum(state.boost_top - state.z, 0.0)
    t_b = np.where(boosting, np.minimum(_time_to_rise(rise, v0, p.accel, p.cruise_speed), h), 0.0)
    vb, dvb, tsb = ramp(v0, p.cruise_speed, p.accel, p.accel, t_b)
    zb = state.z + ramp_mean(v0, dvb, tsb, t_b) * t_b
    top = boosting & (zb >= state.boost_top - 1e-9)
    zb = np.where(top, state.boost_top, zb)
    phase = np.where(top, GUIDED, state.phase)
    pitch_b = np.where(boosting, p.launch_pitch, state.pitch)

    # GUIDED: speed ramp; the velocity direction u turns on a great circle at w <= min(w_body, n g / V)
    h_g = np.where(flying & (phase == GUIDED), h - t_b, 0.0)
    v1, dv, t_speed = ramp(vb, p.cruise_speed, p.accel, p.accel, h_g)
    w_max = np.radians(max_turn_rate(ramp_mean(vb, dv, t_speed, h_g), p))
    u0 = unit_vector(state.heading, pitch_b)
    rate_mode = np.isfinite(orders.turn_rate) & np.isfinite(orders.pitch_rate)
    # rate orders (PN): u' = psi' cos(theta) e_psi + theta' e_theta, cut to |u'| <= w_max, held over the step
    psi, th = np.radians(state.heading), np.radians(pitch_b)
    e_psi = np.stack([np.cos(psi), -np.sin(psi), np.zeros_like(psi)], axis=-1)
    e_th = np.stack([-np.sin(th) * np.sin(psi), -np.sin(th) * np.cos(psi), np.cos(th)], axis=-1)
    du = (np.radians(np.nan_to_num(orders.turn_rate)) * np.cos(th))[:, None] * e_psi \
        + np.radians(np.nan_to_num(orders.pitch_rate))[:, None] * e_th
    du_mag = np.linalg.norm(du, axis=-1)
    # heading/pitch orders (tail chase): straight (great circle) toward the ordered direction
    u_t = unit_vector(np.nan_to_num(orders.heading), np.nan_to_num(orders.pitch))
    cos_a = np.clip(np.sum(u0 * u_t, axis=-1), -1.0, 1.0)
    towards = u_t - cos_a[:, None] * u0
    sin_a = np.linalg.norm(towards, axis=-1)
    angle = np.arctan2(sin_a, cos_a)
    # exactly opposite: turn right, i.e. about the downward axis (n = horizontal right of u)
    right = np.stack([u0[:, 1], -u0[:, 0], np.zeros_like(psi)], axis=-1)
    right = np.where((np.linalg.norm(right, axis=-1) > 1e-9)[:, None], right, e_psi)
    n_steer = np.where((sin_a > 1e-12)[:, None], towards, right)
    n_rate = np.where((du_mag > 1e-15)[:, None], du, right)
    n0 = np.where(rate_mode[:, None], n_rate, n_steer)
    n0 = n0 / np.linalg.norm(n0, axis=-1)[:, None]
    w = np.where(rate_mode, np.minimum(du_mag, w_max), np.where(angle > 1e-12, w_max, 0.0))
    t_turn = np.where(rate_mode, h_g, np.minimum(angle / np.maximum(w_max, 1e-12), h_g))
    disp, u1, _ = rotating_path(u0, n0, vb, dv, t_speed, w, t_turn, h_g)
    dx, dy, dz = disp[:, 0], disp[:, 1], disp[:, 2]
    horiz = np.hypot(u1[:, 0], u1[:, 1])
    # a missile pointing straight up has no heading of its own: keep the ordered (or previous) one
    fallback = np.where(rate_mode | ~np.isfinite(orders.heading), state.heading, np.nan_to_num(orders.heading))
    heading1 = np.where(horiz > 1e-9, units.bearing_to(u1[:, 0], u1[:, 1]), fallback)
    heading1 = np.where(h_g > 0, heading1, state.heading)
    pitch1 = np.where(h_g > 0, np.degrees(np.arctan2(u1[:, 2], horiz)), pitch_b)

    time1 = state.time + h
    x1, y1, z1 = state.x + dx, state.y + dy, zb + dz
    out_of_fuel = flying & (time1 >= p.max_time - 1e-9)
    in_sea = flying & (phase == GUIDED) & (z1 < 0.0)
    phase = np.where(out_of_fuel | in_sea, MISS, phase)
    return MissileState(x=x1, y=y1, z=z1, heading=units.norm360(heading1), pitch=pitch1,
                        speed=units.yds_to_kts(np.where(flying, v1, v0)), phase=phase.astype(int),
                        time=time1, boost_top=state.boost_top.copy())


# ---------------------------------------------------------------- guidance laws and the fuze

def line_of_sight(m_pos, t_pos):
    """True bearing (deg), elevation (deg) and range (yd) from missile(s) to target(s); (N, 3) inputs."""
    d = np.asarray(t_pos, dtype=float) - m_pos
    horiz = np.hypot(d[..., 0], d[..., 1])
    return units.bearing_to(d[..., 0], d[..., 1]), np.degrees(np.arctan2(d[..., 2], horiz)), np.hypot(horiz, d[..., 2])


def tail_chase(state: MissileState, t_pos) -> MissileOrders:
    """The seed's tail chase: steer at the target's present bearing and elevation (pure pursuit)."""
    bearing, elevation, _ = line_of_sight(state.position(), t_pos)
    return MissileOrders.steer(bearing, elevation)


def los_rates(m_pos, m_vel, t_pos, t_vel):
    """Line-of-sight rates: bearing rate and elevation rate (deg/s) and closing speed (yd/s)."""
    r = np.asarray(t_pos, dtype=float) - m_pos
    v = np.asarray(t_vel, dtype=float) - m_vel
    horiz2 = np.maximum(r[..., 0] ** 2 + r[..., 1] ** 2, 1e-12)
    rng2 = np.maximum(horiz2 + r[..., 2] ** 2, 1e-12)
    bearing_rate = (v[..., 0] * r[..., 1] - v[..., 1] * r[..., 0]) / horiz2  # d/dt atan2(x, y)
    horiz = np.sqrt(horiz2)
    horiz_rate = (r[..., 0] * v[..., 0] + r[..., 1] * v[..., 1]) / horiz
    elev_rate = (horiz * v[..., 2] - r[..., 2] * horiz_rate) / rng2
    closing = -np.sum(r * v, axis=-1) / np.sqrt(rng2)
    return np.degrees(bearing_rate), np.degrees(elev_rate), closing


def proportional_navigation(state: MissileState, t_pos, t_vel, nav_gain=None) -> MissileOrders:
    """Pure PN in 3-D: the velocity direction u turns at u' = N (Omega x u), Omega = (r x v) / |r|^2
    the line-of-sight rotation (Zarchan, Tactical and Strategic Missile Guidance, ch. 2).  Returned as
    heading and pitch rates: psi' cos(theta) = u'.e_psi, theta' = u'.e_theta."""
    n_gain = np.asarray(4.0 if nav_gain is None else nav_gain, dtype=float)
    m_pos, m_vel = state.position(), state.velocity()
    r = np.asarray(t_pos, dtype=float) - m_pos
    v = np.asarray(t_vel, dtype=float) - m_vel
    omega = np.cross(r, v) / np.maximum(np.sum(r * r, axis=-1), 1e-12)[..., None]
    psi, th = np.radians(state.heading), np.radians(state.pitch)
    u = np.stack([np.cos(th) * np.sin(psi), np.cos(th) * np.cos(psi), np.sin(th)], axis=-1)
    du = n_gain[..., None] * np.cross(omega, u)
    e_psi = np.stack([np.cos(psi), -np.sin(psi), np.zeros_like(psi)], axis=-1)
    e_th = np.stack([-np.sin(th) * np.sin(psi), -np.sin(th) * np.cos(psi), np.cos(th)], axis=-1)
    turn = np.sum(du * e_psi, axis=-1) / np.maximum(np.cos(th), 1e-3)
    return MissileOrders.rates(np.degrees(turn), np.degrees(np.sum(du * e_th, axis=-1)))


def closest_approach(m0, m1, t0, t1):
    """Closest missile-target distance within a step, both moving straight from *0 to *1 ((N, 3) yd).

    Relative position d(s) = d0 + s (d1 - d0), s in [0, 1]; minimum at s* = clip(-d0.(d1-d0)/|d1-d0|^2).
    Returns (distance, s*) so a fast missile that passes through the lethal radius between two steps
    still counts.
    """
    d0 = np.asarray(t0, dtype=float) - m0
    dd = (np.asarray(t1, dtype=float) - m1) - d0
    den = np.sum(dd * dd, axis=-1)
    s = np.clip(-np.sum(d0 * dd, axis=-1) / np.maximum(den, 1e-300), 0.0, 1.0)
    s = np.where(den > 0, s, 0.0)
    return np.linalg.norm(d0 + s[..., None] * dd, axis=-1), s


def impact(m0, m1, t0, t1, lethal_radius):
    """True where the target came within the lethal radius during the step (closest approach)."""
    dist, _ = closest_approach(m0, m1, t0, t1)
    return dist <= lethal_radius
