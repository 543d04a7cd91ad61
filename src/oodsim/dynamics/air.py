"""Shared kinematics of air entities (HELO, SAM, AIR): class files, exact path integrals, turning.

Every model here is a point mass whose speed and angles change at limited, constant rates within a
step (rate-limited, piecewise linear in time).  Between the break points (a speed or an angle reaching
its order) speed v and each angle are linear in t, so the path is integrated in closed form:
  integral of (v0 + a t) exp(i (phi0 + w t)) dt over [0, T]  (phase_integral)
with north = Re, east = Im of exp(i heading).  A trajectory therefore depends on the step only through
where the rate limits are evaluated (mid-step speed), not through an integration scheme.

Class files: `oodsim/classes/{HELO,SAM,AIR}.toml`, every number `{ value, source }` like the ship
classes (a source beginning "estimate" says how the number was derived).
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from .. import units
from ..errors import UserError
from ..shipclass import sourced

AIR_CLASSES = ("HELO", "SAM", "AIR")
SECTIONS = ("particulars", "performance", "guidance")
# Numbers each class file must give (checked by the loader; extra entries are an error too).
REQUIRED = {
    "HELO": ("length_m", "rotor_diameter_m", "max_speed_kts", "cruise_speed_kts", "max_accel_ms2",
             "max_decel_ms2", "max_bank_deg", "hover_yaw_rate_dps", "vertical_climb_fpm", "max_climb_fpm",
             "best_climb_speed_kts", "max_descent_fpm", "service_ceiling_ft", "translational_lift_kts"),
    "AIR": ("length_m", "max_speed_kts", "cruise_speed_kts", "min_speed_kts", "max_accel_ms2",
            "max_decel_ms2", "max_load_factor_g", "max_yaw_rate_dps", "max_climb_fpm", "max_descent_fpm",
            "service_ceiling_ft"),
    "SAM": ("length_m", "mass_kg", "cruise_speed_kts", "accel_g", "boost_height_yd", "launch_pitch_deg",
            "max_lateral_g", "max_body_rate_dps", "max_flight_time_s", "max_range_nmi", "lethal_radius_yd",
            "nav_gain"),
}


@dataclass(frozen=True)
class AirClass:
    """One air class as its TOML file gives it: values (units in the key names) and their sources."""

    name: str
    description: str
    values: dict
    sources: dict

    def __getattr__(self, key):
        try:
            return self.__dict__["values"][key]
        except KeyError:
            raise AttributeError(key) from None


def parse_air_class(label: str, text: str, kind: str) -> AirClass:
    """Validate a class file of kind HELO/SAM/AIR: every entry `{ value = number, source = "..." }`."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{label}: not valid TOML: {exc}") from None
    head = data.get("class", {})
    values, sources = {}, {}
    for section in SECTIONS:
        for key, entry in data.get(section, {}).items():
            values[key] = sourced(label, section, key, entry)
            sources[key] = str(entry["source"])
    missing = [k for k in REQUIRED[kind] if k not in values]
    if missing:
        raise UserError(f"{label}: missing entries {', '.join(missing)}")
    unknown = [k for k in values if k not in REQUIRED[kind]]
    if unknown:
        raise UserError(f"{label}: unknown entries {', '.join(unknown)}")
    return AirClass(name=str(head.get("name", kind)), description=str(head.get("description", "")),
                    values=values, sources=sources)


@lru_cache(maxsize=None)
def load_air_class(name: str, path: str | None = None) -> AirClass:
    """The built-in air class `name` (HELO, SAM, AIR), or a file of that kind at `path`."""
    if name not in AIR_CLASSES:
        raise UserError(f"unknown air class {name!r}: expected one of {', '.join(AIR_CLASSES)}")
    if path is not None:
        return parse_air_class(str(path), Path(path).read_text(encoding="utf-8"), name)
    res = resources.files("oodsim.classes").joinpath(f"{name}.toml")
    return parse_air_class(f"classes/{name}.toml", res.read_text(encoding="utf-8"), name)


def column(classes, fn) -> np.ndarray:
    """One parameter array from a list of classes (row i = entity i)."""
    return np.array([fn(c) for c in classes], dtype=float)


def fpm_to_yds(fpm):
    """Feet per minute to yards per second."""
    return units.ft_to_yd(np.asarray(fpm, dtype=float)) / 60.0


def arr(n: int, v) -> np.ndarray:
    """Broadcast a scalar or sequence to a fresh float array of length n."""
    return np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()


# ---------------------------------------------------------------- state containers (any dataclass of arrays)

def take(state, index):
    """Rows `index` (indices or boolean mask) of a dataclass of equal-length arrays."""
    return dataclasses.replace(state, **{f.name: getattr(state, f.name)[index] for f in dataclasses.fields(state)})


def concat(a, b):
    """Rows of a followed by rows of b (same dataclass type), e.g. a newly launched missile."""
    return dataclasses.replace(a, **{f.name: np.concatenate([getattr(a, f.name), getattr(b, f.name)])
                                     for f in dataclasses.fields(a)})


# ---------------------------------------------------------------- exact path integrals

def _phase_moments(theta):
    """F0 = int_0^1 e^{i theta s} ds and F1 = int_0^1 s e^{i theta s} ds (series near theta = 0)."""
    theta = np.asarray(theta, dtype=float)
    small = np.abs(theta) < 1e-2
    it = 1j * np.where(small, 1.0, theta)
    e = np.exp(it)
    f0 = (e - 1.0) / it
    f1 = (e - f0) / it
    # series: F0 = sum (i t)^k / (k+1)!, F1 = sum (i t)^k / (k! (k+2)), error < 1e-13 for |t| < 1e-2
    z = 1j * np.where(small, theta, 0.0)
    s0 = np.zeros_like(z)
    s1 = np.zeros_like(z)
    term = np.ones_like(z)
    fact = 1.0
    for k in range(6):
        if k:
            term = term * z
            fact *= k
        s0 = s0 + term / (fact * (k + 1))
        s1 = s1 + term / (fact * (k + 2))
    return np.where(small, s0, f0), np.where(small, s1, f1)


def phase_integral(v0, acc, phase0, omega, t):
    """Exact integral of (v0 + acc s) e^{i (phase0 + omega s)} ds over [0, t] (radians, per second)."""
    f0, f1 = _phase_moments(np.asarray(omega) * t)
    return np.exp(1j * np.asarray(phase0)) * (v0 * t * f0 + acc * t * t * f1)


def ramp(x0, target, rate_up, rate_down, h):
    """Move x toward target at rate_up (increasing) / rate_down (decreasing), both > 0, over h.

    Returns (x1, slope, t_reach): end value, signed slope while moving, time the target is reached
    (clipped to h; h while still moving).
    """
    diff = np.asarray(target, dtype=float) - x0
    rate = np.where(diff >= 0, rate_up, rate_down)
    t_reach = np.minimum(np.abs(diff) / np.maximum(rate, 1e-12), h)
    slope = np.sign(diff) * rate
    return x0 + slope * t_reach, slope, t_reach


def ramp_mean(x0, slope, t_reach, h):
    """Mean over [0, h] of a ramp of `slope` that stops at t_reach (h > 0)."""
    x_end = x0 + slope * t_reach
    return (x0 * t_reach + 0.5 * slope * t_reach * t_reach + x_end * (h - t_reach)) / np.maximum(h, 1e-300)


def _breaks(h, t_a, t_b):
    """Segment limits [0, t1], [t1, t2], [t2, h] between two break times (each clipped to h)."""
    t1 = np.minimum(np.minimum(t_a, t_b), h)
    t2 = np.minimum(np.maximum(t_a, t_b), h)
    return (np.zeros_like(t1), t1), (t1, t2), (t2, h)


def horizontal_path(heading0, v0, acc, t_speed, rate, t_turn, h):
    """Exact (east, north) displacement: speed v0 + acc t until t_speed, heading0 + rate t until t_turn.

    Degrees, deg/s, yd/s, yd/s^2, s; arrays over N entities (h may be an array).
    """
    h = np.broadcast_to(np.asarray(h, dtype=float), np.shape(heading0))
    psi0, w = np.radians(heading0), np.radians(rate)
    total = np.zeros(np.shape(heading0), dtype=complex)
    for ta, tb in _breaks(h, t_speed, t_turn):
        va = v0 + acc * np.minimum(ta, t_speed)
        pa = psi0 + w * np.minimum(ta, t_turn)
        total = total + phase_integral(va, np.where(ta < t_speed, acc, 0.0), pa,
                                       np.where(ta < t_turn, w, 0.0), tb - ta)
    return total.imag, total.real


def unit_vector(heading, pitch):
    """(N, 3) unit vector east/north/up of a heading (deg true) and pitch (deg up)."""
    psi, th = np.radians(heading), np.radians(pitch)
    return np.stack(np.broadcast_arrays(np.cos(th) * np.sin(psi), np.cos(th) * np.cos(psi), np.sin(th)), axis=-1)


def rotating_path(u0, n0, v0, acc, t_speed, w, t_turn, h):
    """Exact 3-D path of a point whose direction turns on a great circle: u(t) = u0 cos(wt) + n0 sin(wt)
    (n0 the unit turn direction, normal to u0; w rad/s until t_turn, then straight) while the speed is
    v0 + acc t until t_speed.  Returns (displacement (N, 3) yd, end direction u, end normal n)."""
    h = np.broadcast_to(np.asarray(h, dtype=float), np.shape(v0))
    disp = np.zeros(np.shape(u0))
    for ta, tb in _breaks(h, t_speed, t_turn):
        va = v0 + acc * np.minimum(ta, t_speed)
        phi = (w * np.minimum(ta, t_turn))[..., None]
        ua = u0 * np.cos(phi) + n0 * np.sin(phi)
        na = n0 * np.cos(phi) - u0 * np.sin(phi)
        i = phase_integral(va, np.where(ta < t_speed, acc, 0.0), 0.0, np.where(ta < t_turn, w, 0.0), tb - ta)
        disp = disp + ua * i.real[..., None] + na * i.imag[..., None]
    phi = (w * np.minimum(t_turn, h))[..., None]
    return disp, u0 * np.cos(phi) + n0 * np.sin(phi), n0 * np.cos(phi) - u0 * np.sin(phi)


def velocity(heading, pitch, speed_kts):
    """(N, 3) velocity, yd/s east/north/up, of speed along heading (deg true) and pitch (deg up)."""
    return unit_vector(heading, pitch) * np.asarray(units.kts_to_yds(np.asarray(speed_kts, dtype=float)))[..., None]


# ---------------------------------------------------------------- level flight (HELO and AIR)

@dataclass
class Flight:
    """End-of-step values of the shared level-flight core (yards, degrees, yd/s)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    heading: np.ndarray
    speed: np.ndarray  # yd/s, horizontal
    climb_rate: np.ndarray  # yd/s, end of step
    accel: np.ndarray  # yd/s^2, end of step (0 once the ordered speed is reached)
    turn_rate: np.ndarray  # deg/s, end of step


def fly(x, y, z, heading, speed, ordered_heading, ordered_speed, ordered_altitude, accel, decel,
        lat_accel, yaw_rate_max, climb_limit, descent_limit, h) -> Flight:
    """Point mass in level-ish flight: speed, heading and altitude each rate-limited toward their order.

    Speed: |v'| <= accel/decel.  Heading: short way at r = min(yaw_rate_max, a_lat / v_mid) (a_lat =
    g tan(bank) for a coordinated turn); altitude: |z'| <= climb/descent limits.  Path exact.
    """
    v1, dv, t_speed = ramp(speed, ordered_speed, accel, decel, h)
    v_mid = ramp_mean(speed, dv, t_speed, h)
    r_max = np.minimum(yaw_rate_max, np.degrees(lat_accel / np.maximum(v_mid, 1e-6)))
    err = units.heading_error(ordered_heading, heading)
    t_turn = np.minimum(np.abs(err) / np.maximum(r_max, 1e-12), h)
    rate = np.sign(err) * r_max
    dx, dy = horizontal_path(heading, speed, dv, t_speed, rate, t_turn, h)
    z1, dz, t_climb = ramp(z, ordered_altitude, climb_limit, descent_limit, h)
    still = lambda t, s: np.where(t < h, 0.0, s)  # noqa: E731  rate at the end of the step
    return Flight(x=x + dx, y=y + dy, z=z1, heading=units.norm360(heading + rate * t_turn), speed=v1,
                  climb_rate=still(t_climb, dz), accel=still(t_speed, dv), turn_rate=still(t_turn, rate))
