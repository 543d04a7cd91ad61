"""Vectorised surface-ship dynamics: helmsman, Nomoto-Norrbin turning, propulsion, roll, drift.

All functions work on numpy arrays over N ships; no per-ship Python loop inside a step.
Every state change over a step of length h is integrated in closed form with the controls held
over the step (zero-order hold; the rudder and its steady turn rate vary linearly over the step,
first-order hold), so a trajectory does not depend on the step rate.

Models (seed thesis ch. V structure, made dimensionally consistent):
  helmsman   delta_c = clip(k1 * dpsi - k2 * r, +-limit), dpsi the short way round
  rudder     |d delta/dt| <= rudder rate (steering gear)
  turning    T r' + r = K delta -> T r' + r = r_ss(delta), r_ss from Norrbin's steady state
             r'_ss + a r'_ss^3 = K' delta with K = K' U / L, T = T' L / U (Nomoto 1957; Norrbin 1963;
             Fossen 2011, eqs. 7.27, 7.41)
  propulsion m' u' = T(n) - R(u): thrust T = R_max nu|nu| (nu = n/n_max, astern scaled), resistance
             R = R_max (u/u_max)|u/u_max| (1 + c r'^2) (speed loss in a turn); linearised about u this is
             the seed's u' = a u + b n with a = -2 A/u_max.  rpm by the seed's feedback + feed-forward
             n = k (u - u_c) + k0, k0 = u_c n_max / u_max, k = -g n_max / u_max.
  drift      course = heading - beta, beta = c_beta r' (ship's bow inside the turn)
  roll       phi'' + 2 zeta w phi' + w^2 phi = w^2 phi_ss, tan(phi_ss) = -U r (KG - d/2) / (g GM)
             (steady heel in a turn, PNA Vol. III ch. 9; outward, so a turn to starboard heels to port)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import units
from ..shipclass import ShipClass

U_MIN_YDS = 0.05  # below this the speed-scaled Nomoto constants are evaluated at U_MIN


def norrbin_steady_rate(delta_rad, k_prime, alpha):
    """Real root r' of alpha r'^3 + r' = K' delta (stable hyperbolic form of Cardano's formula)."""
    delta_rad = np.asarray(delta_rad, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    rhs = np.asarray(k_prime, dtype=float) * delta_rad
    safe_alpha = np.where(alpha > 1e-12, alpha, 1.0)
    # t^3 + p t + q = 0 with p = 1/alpha > 0, q = -rhs/alpha: t = 2 sqrt(p/3) sinh(asinh(-q/2 (3/p)^1.5 ... )/3)
    p = 1.0 / safe_alpha
    amp = 2.0 * np.sqrt(p / 3.0)
    arg = (3.0 * rhs / safe_alpha) / (p * amp)
    root = amp * np.sinh(np.arcsinh(arg) / 3.0)
    return np.where(alpha > 1e-12, root, rhs)


@dataclass
class FleetParams:
    """Per-ship coefficients as arrays (yards, seconds, degrees, rpm)."""

    length_yd: np.ndarray
    beam_yd: np.ndarray
    k_prime: np.ndarray
    t_prime: np.ndarray
    alpha: np.ndarray
    drift_coeff: np.ndarray
    speed_loss_coeff: np.ndarray
    rudder_normal: np.ndarray
    rudder_hard: np.ndarray
    rudder_rate: np.ndarray
    k1: np.ndarray
    helm_zeta: np.ndarray
    u_max: np.ndarray  # yd/s
    n_max: np.ndarray
    accel_max: np.ndarray  # yd/s^2, full-power thrust over virtual mass
    feedback_gain: np.ndarray
    astern_thrust: np.ndarray
    astern_rpm: np.ndarray  # rpm (positive number)
    shaft_rate: np.ndarray  # rpm/s
    roll_omega: np.ndarray  # rad/s
    roll_zeta: np.ndarray
    heel_arm: np.ndarray  # (KG - d/2) / GM, dimensionless

    @classmethod
    def from_classes(cls, classes: list[ShipClass]) -> "FleetParams":
        def col(fn):
            return np.array([fn(c) for c in classes], dtype=float)

        return cls(
            length_yd=col(lambda c: c.length_yd),
            beam_yd=col(lambda c: c.beam_yd),
            k_prime=col(lambda c: c.nomoto_k),
            t_prime=col(lambda c: c.nomoto_t),
            alpha=col(lambda c: c.norrbin_alpha),
            drift_coeff=col(lambda c: c.drift_coeff),
            speed_loss_coeff=col(lambda c: c.speed_loss_coeff),
            rudder_normal=col(lambda c: c.rudder_normal_deg),
            rudder_hard=col(lambda c: c.rudder_hard_over_deg),
            rudder_rate=col(lambda c: c.rudder_rate_dps),
            k1=col(lambda c: c.helm_k1),
            helm_zeta=col(lambda c: c.helm_damping),
            u_max=col(lambda c: units.kts_to_yds(c.max_speed_kts)),
            n_max=col(lambda c: c.max_rpm),
            accel_max=col(lambda c: units.m_to_yd(c.max_accel_ms2)),
            feedback_gain=col(lambda c: c.speed_feedback_gain),
            astern_thrust=col(lambda c: c.astern_thrust_ratio),
            astern_rpm=col(lambda c: c.astern_rpm_ratio * c.max_rpm),
            shaft_rate=col(lambda c: c.shaft_rate_rpm_s),
            roll_omega=col(lambda c: 2.0 * np.pi / c.roll_period_s),
            roll_zeta=col(lambda c: c.roll_damping),
            heel_arm=col(lambda c: (c.kg_m - 0.5 * c.draft_m) / c.gm_m),
        )


@dataclass
class FleetState:
    """State and standing orders of N ships, one array each (yards, degrees true, knots at the API)."""

    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray  # deg true
    course: np.ndarray  # deg true, direction of motion (heading - drift)
    r: np.ndarray  # turn rate, deg/s, positive to starboard
    u: np.ndarray  # speed through the water along the course, yd/s (negative = astern)
    n: np.ndarray  # shaft rpm (negative = astern)
    rudder: np.ndarray  # deg, positive = right rudder
    roll: np.ndarray  # deg, positive = starboard side down
    roll_rate: np.ndarray  # deg/s
    ordered_heading: np.ndarray  # deg true
    ordered_speed: np.ndarray  # knots
    rudder_order: np.ndarray = field(default=None)  # deg; NaN = helmsman steers the ordered heading
    rudder_limit: np.ndarray = field(default=None)  # deg; helmsman's limit (normal 30, a rudder order may raise it)
    rpm_order: np.ndarray = field(default=None)  # rpm; NaN = lee helmsman makes the ordered speed

    @classmethod
    def create(cls, params: FleetParams, x, y, heading, speed_kts) -> "FleetState":
        """Ships steady on `heading` at `speed_kts`, shafts at the matching rpm."""
        n = len(params.length_yd)
        arr = lambda v: np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()  # noqa: E731
        u = units.kts_to_yds(arr(speed_kts))
        hdg = units.norm360(arr(heading))
        return cls(x=arr(x), y=arr(y), heading=hdg, course=hdg.copy(), r=np.zeros(n), u=u,
                   n=u / params.u_max * params.n_max, rudder=np.zeros(n), roll=np.zeros(n),
                   roll_rate=np.zeros(n), ordered_heading=hdg.copy(), ordered_speed=arr(speed_kts),
                   rudder_order=np.full(n, np.nan), rudder_limit=params.rudder_normal.copy(),
                   rpm_order=np.full(n, np.nan))

    @property
    def speed_kts(self) -> np.ndarray:
        return units.yds_to_kts(self.u)


def helmsman(state: FleetState, p: FleetParams) -> np.ndarray:
    """Rudder the helmsman orders: k1 * heading error (short way) - k2 * r, within the rudder limit.

    k2 = (2 zeta sqrt(K' T' k1) - 1) L / (K' U) places the closed-loop heading response at damping
    ratio zeta (from T s^2 + (1 + K k2) s + K k1 = 0 with K = K'U/L, T = T'L/U).
    """
    speed = np.maximum(np.abs(state.u), U_MIN_YDS)
    err = units.heading_error(state.ordered_heading, state.heading)
    k2 = np.maximum(2.0 * p.helm_zeta * np.sqrt(p.k_prime * p.t_prime * p.k1) - 1.0, 0.0) * p.length_yd / (
        p.k_prime * speed)
    steer = np.clip(p.k1 * err - k2 * state.r, -state.rudder_limit, state.rudder_limit)
    held = np.clip(state.rudder_order, -p.rudder_hard, p.rudder_hard)
    return np.where(np.isnan(state.rudder_order), steer, held)


def lee_helmsman(state: FleetState, p: FleetParams) -> np.ndarray:
    """Shaft rpm ordered: seed feedback + feed-forward n = k (u - u_c) + k0, or an rpm order."""
    u_c = units.kts_to_yds(state.ordered_speed)
    k0 = u_c * p.n_max / p.u_max
    k = -p.feedback_gain * p.n_max / p.u_max
    n_cmd = np.where(np.isnan(state.rpm_order), k * (state.u - u_c) + k0, state.rpm_order)
    return np.clip(n_cmd, -p.astern_rpm, p.n_max)


def _ramp_first_order(x0, w0, slope, tau, h):
    """Exact solution of tau x' + x = w0 + slope t over [0, h]: returns (x(h), integral of x)."""
    decay = np.exp(-h / tau)
    c = x0 - w0 + slope * tau
    x1 = w0 + slope * (h - tau) + c * decay
    integral = w0 * h + slope * (0.5 * h * h - tau * h) + c * tau * (1.0 - decay)
    return x1, integral


def _riccati_positive(u0, a, b, h):
    """Exact u(h) and distance for u' = a - b u^2 from u0 >= 0 (b > 0), valid while u stays >= 0.

    Returns (u1, dist, t_zero) where t_zero is when u reaches 0 (inf if it does not in (0, h]).
    """
    u1 = np.empty_like(u0)
    dist = np.empty_like(u0)
    t_zero = np.full_like(u0, np.inf)
    with np.errstate(all="ignore"):
        pos = a > 1e-12
        neg = a < -1e-12
        zer = ~(pos | neg)
        # a > 0: approach u_inf = sqrt(a/b) by tanh (below) or coth (above)
        u_inf = np.sqrt(np.where(pos, a, 1.0) / b)
        k = np.sqrt(np.where(pos, a, 1.0) * b)
        below = pos & (u0 < u_inf * (1 - 1e-12))
        above = pos & (u0 > u_inf * (1 + 1e-12))
        at = pos & ~below & ~above
        c_b = np.arctanh(np.clip(u0 / u_inf, 0.0, 1 - 1e-15))
        u1 = np.where(below, u_inf * np.tanh(k * h + c_b), u1)
        dist = np.where(below, (np.logaddexp(k * h + c_b, -(k * h + c_b)) - np.logaddexp(c_b, -c_b)) / b, dist)
        c_a = np.arctanh(np.clip(u_inf / np.where(above, u0, 2 * u_inf), 0.0, 1 - 1e-15))  # acoth(u0/u_inf)
        arg = k * h + c_a
        u1 = np.where(above, u_inf / np.tanh(arg), u1)
        dist = np.where(above, (np.log(np.sinh(arg)) - np.log(np.sinh(c_a))) / b, dist)
        u1 = np.where(at, u_inf, u1)
        dist = np.where(at, u_inf * h, dist)
        # a < 0: decelerate through u = s tan(c - k t), s = sqrt(-a/b), k = sqrt(-a b)
        s = np.sqrt(np.where(neg, -a, 1.0) / b)
        kn = np.sqrt(np.where(neg, -a, 1.0) * b)
        c_n = np.arctan(u0 / s)
        tz = c_n / kn
        hh = np.minimum(h, tz)
        u1 = np.where(neg, s * np.tan(c_n - kn * hh), u1)
        dist = np.where(neg, np.log(np.cos(c_n - kn * hh) / np.cos(c_n)) / b, dist)
        t_zero = np.where(neg & (tz <= h), tz, t_zero)
        # a == 0: u = u0 / (1 + b u0 t)
        u1 = np.where(zer, u0 / (1.0 + b * u0 * h), u1)
        dist = np.where(zer, np.log1p(b * u0 * h) / b, dist)
    return u1, dist, t_zero


def propagate_speed(u0, thrust, drag, h):
    """Exact signed speed and distance over h for u' = thrust - drag u|u| (thrust, drag held).

    At most one change of direction can happen in a step; after it the ship accelerates the other way.
    """
    sgn = np.where(u0 > 0, 1.0, np.where(u0 < 0, -1.0, np.where(thrust >= 0, 1.0, -1.0)))
    # in the frame where speed is non-negative: v' = sgn*thrust - drag v^2
    v1, d1, tz = _riccati_positive(sgn * u0, sgn * thrust, drag, h)
    rest = np.where(np.isfinite(tz), h - tz, 0.0)
    flip = rest > 0
    v2, d2, _ = _riccati_positive(np.zeros_like(u0), -sgn * thrust, drag, np.where(flip, rest, 0.0))
    u1 = np.where(flip, -sgn * v2, sgn * v1)
    dist = sgn * d1 - np.where(flip, sgn * d2, 0.0)
    return u1, dist


def _roll_step(phi0, phidot0, phi_ss, omega, zeta, h):
    """Exact step of phi'' + 2 zeta w phi' + w^2 (phi - phi_ss) = 0 (underdamped, zeta < 1)."""
    wd = omega * np.sqrt(1.0 - zeta * zeta)
    e0 = phi0 - phi_ss
    decay = np.exp(-zeta * omega * h)
    cs, sn = np.cos(wd * h), np.sin(wd * h)
    e1 = decay * (e0 * cs + (phidot0 + zeta * omega * e0) / wd * sn)
    edot1 = decay * (phidot0 * cs - (omega * omega * e0 + zeta * omega * phidot0) / wd * sn)
    return phi_ss + e1, edot1


def step(state: FleetState, p: FleetParams, h: float) -> None:
    """Advance every ship by h seconds in place (orders held over the step)."""
    speed0 = np.maximum(np.abs(state.u), U_MIN_YDS)
    direction = np.where(state.u < 0, -1.0, 1.0)

    # rudder: helmsman's order through a rate-limited steering gear (linear in time over the step)
    rudder_cmd = helmsman(state, p)
    rudder1 = state.rudder + np.clip(rudder_cmd - state.rudder, -p.rudder_rate * h, p.rudder_rate * h)

    # turning: first-order Nomoto toward the Norrbin steady rate, input linear over the step
    to_rate = np.degrees(speed0 / p.length_yd) * direction  # r' (rad) -> r (deg/s)
    w0 = norrbin_steady_rate(np.radians(state.rudder), p.k_prime, p.alpha) * to_rate
    w1 = norrbin_steady_rate(np.radians(rudder1), p.k_prime, p.alpha) * to_rate
    tau = p.t_prime * p.length_yd / speed0
    r1, dpsi = _ramp_first_order(state.r, w0, (w1 - w0) / h, tau, h)

    # propulsion: shaft rpm rate-limited toward the lee helmsman's order; thrust and drag held
    n_cmd = lee_helmsman(state, p)
    n1 = state.n + np.clip(n_cmd - state.n, -p.shaft_rate * h, p.shaft_rate * h)
    nu = 0.5 * (state.n + n1) / p.n_max
    thrust = p.accel_max * nu * np.abs(nu) * np.where(nu < 0, p.astern_thrust, 1.0)
    r_nd = np.radians(0.5 * (state.r + r1)) * p.length_yd / speed0  # r' = r L / U
    drag = p.accel_max / p.u_max**2 * (1.0 + p.speed_loss_coeff * r_nd * r_nd)
    u1, dist = propagate_speed(state.u, thrust, drag, h)

    # drift and track: course = heading - beta; the path is an arc between the step's end courses
    heading1 = state.heading + dpsi
    speed1 = np.maximum(np.abs(u1), U_MIN_YDS)
    r_nd1 = np.radians(r1) * p.length_yd / speed1
    beta1 = np.degrees(np.clip(p.drift_coeff * r_nd1, -0.5, 0.5)) * np.where(u1 < 0, -1.0, 1.0)
    course1 = heading1 - beta1
    dchi = units.norm180(course1 - state.course)
    mid = np.radians(state.course + 0.5 * dchi)
    chord = dist * np.sinc(np.radians(dchi) / (2.0 * np.pi))  # arc length -> chord: sin(d/2)/(d/2)
    state.x += chord * np.sin(mid)
    state.y += chord * np.cos(mid)

    # roll toward the steady heel of the turn
    accel_c = units.yd_to_m(u1) * np.radians(r1)  # centripetal acceleration U r, m/s^2
    phi_ss = -np.degrees(np.arctan(accel_c * p.heel_arm / units.G_MS2))
    state.roll, state.roll_rate = _roll_step(state.roll, state.roll_rate, phi_ss, p.roll_omega, p.roll_zeta, h)

    state.heading = units.norm360(heading1)
    state.course = units.norm360(course1)
    state.r = r1
    state.u = u1
    state.n = n1
    state.rudder = rudder1
