"""Surface-ship dynamics kernels: helmsman, Nomoto-Norrbin turning, propulsion, roll, drift.

`step_kernel` loops over the N ships in scalar arithmetic: a fleet of three costs a few microseconds a
step, not a numpy call per term.  Every state change over a step of length h is integrated in closed
form with the controls held over the step (zero-order hold; the rudder and its steady turn rate vary
linearly over the step, first-order hold), so a trajectory does not depend on the step rate.  The
per-ship pieces (`_helm`, `_lee`, `_norrbin`, `_propagate_speed`, ...) are scalar compiled functions;
the array loops here (`helm_loop`, `lee_loop`, `norrbin_loop`, `speed_loop`) behind ship.py's helpers
call the same functions, so there is one implementation.  The fleet's arrays, their named block rows
and the public API are in ship.py.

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

import math

from .. import units
from ..kernels import jit
from ..kernels.angles import norm180, norm360

U_MIN_YDS = 0.05  # below this the speed-scaled Nomoto constants are evaluated at U_MIN

# numba freezes these globals into the compiled code (the kernel cache is keyed on their values too)
_DEG = 180.0 / math.pi  # rad -> deg (as np.degrees)
_RAD = math.pi / 180.0  # deg -> rad (as np.radians)
_KNOT_IN_YDS = units.KNOT_IN_YDS
_M_PER_YD = units.METRES_PER_YARD
_G_MS2 = units.G_MS2


# -- scalar pieces (compiled) ---------------------------------------------------------------------
@jit
def _clip(x, lo, hi):
    """np.clip for one number (NaN passes through)."""
    if x < lo:
        x = lo
    if x > hi:
        x = hi
    return x


@jit
def _norrbin(delta_rad, k_prime, alpha):
    """Real root r' of alpha r'^3 + r' = K' delta (stable hyperbolic form of Cardano's formula)."""
    rhs = k_prime * delta_rad
    if not alpha > 1e-12:
        return rhs
    # t^3 + p t + q = 0 with p = 1/alpha > 0, q = -rhs/alpha: t = 2 sqrt(p/3) sinh(asinh(-q/2 (3/p)^1.5 ... )/3)
    p = 1.0 / alpha
    amp = 2.0 * math.sqrt(p / 3.0)
    arg = (3.0 * rhs / alpha) / (p * amp)
    return amp * math.sinh(math.asinh(arg) / 3.0)


@jit
def _helm(ordered_heading, heading, r, u, rudder_order, rudder_limit, k1, helm_zeta, k_prime, t_prime,
          length, rudder_hard):
    """Rudder the helmsman orders: k1 * heading error (short way) - k2 * r, within the rudder limit.

    k2 = (2 zeta sqrt(K' T' k1) - 1) L / (K' U) places the closed-loop heading response at damping
    ratio zeta (from T s^2 + (1 + K k2) s + K k1 = 0 with K = K'U/L, T = T'L/U).  A rudder order
    (not NaN) is held instead, within hard over.
    """
    if not math.isnan(rudder_order):
        return _clip(rudder_order, -rudder_hard, rudder_hard)
    speed = abs(u)
    if speed < U_MIN_YDS:
        speed = U_MIN_YDS
    err = norm180(ordered_heading - heading)
    k2 = max(2.0 * helm_zeta * math.sqrt(k_prime * t_prime * k1) - 1.0, 0.0) * length / (k_prime * speed)
    return _clip(k1 * err - k2 * r, -rudder_limit, rudder_limit)


STOP_HEADWAY_KTS = 0.5  # kt: a stop order backs full astern while she makes more headway than this


@jit
def _lee(ordered_speed_kts, u, rpm_order, u_max, n_max, feedback_gain, astern_rpm):
    """Shaft rpm ordered: seed feedback + feed-forward n = k (u - u_c) + k0, or an rpm order.

    An ordered speed of 0 with more than STOP_HEADWAY_KTS of headway is a stop: full astern until
    she has lost it (the feedback alone backs in proportion to her speed, so way came off ever more
    slowly: a carrier ordered to stop at 7.9 kt still made 3.8 kt seven minutes later and grounded,
    lake seed 82)."""
    if math.isnan(rpm_order):
        if ordered_speed_kts <= 0.0 and u > STOP_HEADWAY_KTS * _KNOT_IN_YDS:
            return -astern_rpm
        u_c = ordered_speed_kts * _KNOT_IN_YDS
        k0 = u_c * n_max / u_max
        k = -feedback_gain * n_max / u_max
        n_cmd = k * (u - u_c) + k0
    else:
        n_cmd = rpm_order
    return _clip(n_cmd, -astern_rpm, n_max)


@jit
def _ramp_first_order(x0, w0, slope, tau, h):
    """Exact solution of tau x' + x = w0 + slope t over [0, h]: returns (x(h), integral of x)."""
    decay = math.exp(-h / tau)
    c = x0 - w0 + slope * tau
    x1 = w0 + slope * (h - tau) + c * decay
    integral = w0 * h + slope * (0.5 * h * h - tau * h) + c * tau * (1.0 - decay)
    return x1, integral


@jit
def _riccati_positive(u0, a, b, h):
    """Exact u(h) and distance for u' = a - b u^2 from u0 >= 0 (b > 0), valid while u stays >= 0.

    Returns (u1, dist, t_zero) where t_zero is when u reaches 0 (inf if it does not in (0, h]).
    The solutions are evaluated through the addition theorems of tanh and tan: no inverse function of a
    ratio near 1 (atanh(u0/u_inf) at the terminal speed) and no difference of large logarithms, which
    would turn a rounding error into 1e-11 yd/s a step.
    """
    if a > 1e-12:
        # a > 0: approach u_inf = sqrt(a/b) by tanh (below) or coth (above), k = sqrt(a b):
        # u = u_inf tanh(k t + atanh(u0/u_inf)), or coth(k t + acoth(u0/u_inf)); with x = u0/u_inf and
        # T = tanh(k h) both are u(h) = u_inf (T + x) / (1 + x T), distance log(cosh kh + x sinh kh) / b
        u_inf = math.sqrt(a / b)
        kh = math.sqrt(a * b) * h
        x = u0 / u_inf
        t = math.tanh(kh)
        if kh < 20.0:
            sh = math.sinh(0.5 * kh)
            dist = math.log1p(2.0 * sh * sh + x * math.sinh(kh)) / b  # cosh kh - 1 = 2 sinh^2(kh/2)
        else:
            dist = (kh + math.log(0.5 * ((1.0 + x) + (1.0 - x) * math.exp(-2.0 * kh)))) / b
        return u_inf * (t + x) / (1.0 + x * t), dist, math.inf
    if a < -1e-12:
        # a < 0: decelerate through u = s tan(c - k t), s = sqrt(-a/b), k = sqrt(-a b), c = atan(u0/s),
        # stopped at t_zero = c/k.  Before it, with x = u0/s and T = tan(k h): u(h) = s (x - T) / (1 + x T),
        # distance log(cos kh + x sin kh) / b; by the stop the distance is log(1 / cos c) / b
        s = math.sqrt(-a / b)
        k = math.sqrt(-a * b)
        x = u0 / s
        tz = math.atan(x) / k
        if tz <= h:
            return 0.0, 0.5 * math.log1p(x * x) / b, tz
        kh = k * h
        t = math.tan(kh)
        sh = math.sin(0.5 * kh)
        return s * (x - t) / (1.0 + x * t), math.log1p(x * math.sin(kh) - 2.0 * sh * sh) / b, math.inf
    # a == 0: u = u0 / (1 + b u0 t)
    return u0 / (1.0 + b * u0 * h), math.log1p(b * u0 * h) / b, math.inf


@jit
def _propagate_speed(u0, thrust, drag, h):
    """Exact signed speed and distance over h for u' = thrust - drag u|u| (thrust, drag held).

    At most one change of direction can happen in a step; after it the ship accelerates the other way.
    """
    if u0 > 0:
        sgn = 1.0
    elif u0 < 0:
        sgn = -1.0
    else:
        sgn = 1.0 if thrust >= 0 else -1.0
    # in the frame where speed is non-negative: v' = sgn*thrust - drag v^2
    v1, d1, tz = _riccati_positive(sgn * u0, sgn * thrust, drag, h)
    rest = h - tz if math.isfinite(tz) else 0.0
    if rest > 0:  # stopped within the step: the rest of it the other way from rest
        v2, d2, _ = _riccati_positive(0.0, -sgn * thrust, drag, rest)
        return -sgn * v2, sgn * d1 - sgn * d2
    return sgn * v1, sgn * d1


@jit
def _roll_step(phi0, phidot0, phi_ss, omega, zeta, h):
    """Exact step of phi'' + 2 zeta w phi' + w^2 (phi - phi_ss) = 0 (underdamped, zeta < 1)."""
    wd = omega * math.sqrt(1.0 - zeta * zeta)
    e0 = phi0 - phi_ss
    decay = math.exp(-zeta * omega * h)
    cs, sn = math.cos(wd * h), math.sin(wd * h)
    e1 = decay * (e0 * cs + (phidot0 + zeta * omega * e0) / wd * sn)
    edot1 = decay * (phidot0 * cs - (omega * omega * e0 + zeta * omega * phidot0) / wd * sn)
    return phi_ss + e1, edot1


@jit
def step_kernel(h, x, y, heading, course, r, u, n, rudder, roll, roll_rate, ordered_heading, ordered_speed,
                rudder_order, rudder_limit, rpm_order, length, k_prime, t_prime, alpha, drift_coeff,
                speed_loss_coeff, rudder_hard, rudder_rate, k1, helm_zeta, u_max, n_max, accel_max,
                feedback_gain, astern_thrust, astern_rpm, shaft_rate, roll_omega, roll_zeta, heel_arm):
    """Advance every ship by h seconds in place (see ship.step; state then parameter arrays of FleetState
    and FleetParams)."""
    for i in range(x.shape[0]):
        L = length[i]
        r0, u0, n0, rudder0, course0 = r[i], u[i], n[i], rudder[i], course[i]
        speed0 = abs(u0)
        if speed0 < U_MIN_YDS:
            speed0 = U_MIN_YDS
        direction = -1.0 if u0 < 0 else 1.0

        # rudder: helmsman's order through a rate-limited steering gear (linear in time over the step)
        rudder_cmd = _helm(ordered_heading[i], heading[i], r0, u0, rudder_order[i], rudder_limit[i], k1[i],
                           helm_zeta[i], k_prime[i], t_prime[i], L, rudder_hard[i])
        rudder1 = rudder0 + _clip(rudder_cmd - rudder0, -rudder_rate[i] * h, rudder_rate[i] * h)

        # turning: first-order Nomoto toward the Norrbin steady rate, input linear over the step
        to_rate = (speed0 / L) * _DEG * direction  # r' (rad) -> r (deg/s)
        w0 = _norrbin(rudder0 * _RAD, k_prime[i], alpha[i]) * to_rate
        w1 = _norrbin(rudder1 * _RAD, k_prime[i], alpha[i]) * to_rate
        tau = t_prime[i] * L / speed0
        r1, dpsi = _ramp_first_order(r0, w0, (w1 - w0) / h, tau, h)

        # propulsion: shaft rpm rate-limited toward the lee helmsman's order; thrust and drag held
        n_cmd = _lee(ordered_speed[i], u0, rpm_order[i], u_max[i], n_max[i], feedback_gain[i], astern_rpm[i])
        n1 = n0 + _clip(n_cmd - n0, -shaft_rate[i] * h, shaft_rate[i] * h)
        nu = 0.5 * (n0 + n1) / n_max[i]
        thrust = accel_max[i] * nu * abs(nu) * (astern_thrust[i] if nu < 0 else 1.0)
        r_nd = (0.5 * (r0 + r1)) * _RAD * L / speed0  # r' = r L / U
        drag = accel_max[i] / u_max[i] ** 2 * (1.0 + speed_loss_coeff[i] * r_nd * r_nd)
        u1, dist = _propagate_speed(u0, thrust, drag, h)

        # drift and track: course = heading - beta; the path is an arc between the step's end courses
        heading1 = heading[i] + dpsi
        speed1 = abs(u1)
        if speed1 < U_MIN_YDS:
            speed1 = U_MIN_YDS
        r_nd1 = r1 * _RAD * L / speed1
        beta1 = _clip(drift_coeff[i] * r_nd1, -0.5, 0.5) * _DEG * (-1.0 if u1 < 0 else 1.0)
        course1 = heading1 - beta1
        dchi = norm180(course1 - course0)
        mid = (course0 + 0.5 * dchi) * _RAD
        half = 0.5 * dchi * _RAD
        chord = dist * (math.sin(half) / half if half != 0.0 else 1.0)  # arc length -> chord: sin(d/2)/(d/2)
        x[i] += chord * math.sin(mid)
        y[i] += chord * math.cos(mid)

        # roll toward the steady heel of the turn
        accel_c = u1 * _M_PER_YD * (r1 * _RAD)  # centripetal acceleration U r, m/s^2
        phi_ss = -(math.atan(accel_c * heel_arm[i] / _G_MS2) * _DEG)
        roll[i], roll_rate[i] = _roll_step(roll[i], roll_rate[i], phi_ss, roll_omega[i], roll_zeta[i], h)

        heading[i] = norm360(heading1)
        course[i] = norm360(course1)
        r[i] = r1
        u[i] = u1
        n[i] = n1
        rudder[i] = rudder1


# -- array loops behind the public helpers ----------------------------------------------------------
@jit
def norrbin_loop(delta_rad, k_prime, alpha, out):
    for i in range(out.shape[0]):
        out[i] = _norrbin(delta_rad[i], k_prime[i], alpha[i])


@jit
def helm_loop(ordered_heading, heading, r, u, rudder_order, rudder_limit, k1, helm_zeta, k_prime, t_prime,
              length, rudder_hard, out):
    for i in range(out.shape[0]):
        out[i] = _helm(ordered_heading[i], heading[i], r[i], u[i], rudder_order[i], rudder_limit[i], k1[i],
                       helm_zeta[i], k_prime[i], t_prime[i], length[i], rudder_hard[i])


@jit
def lee_loop(ordered_speed, u, rpm_order, u_max, n_max, feedback_gain, astern_rpm, out):
    for i in range(out.shape[0]):
        out[i] = _lee(ordered_speed[i], u[i], rpm_order[i], u_max[i], n_max[i], feedback_gain[i], astern_rpm[i])


@jit
def speed_loop(u0, thrust, drag, h, u1, dist):
    for i in range(u1.shape[0]):
        u1[i], dist[i] = _propagate_speed(u0[i], thrust[i], drag[i], h)
