"""The three standard manoeuvres: turning circle, zig-zag, crash stop (IMO MSC.137(76) definitions)."""

from __future__ import annotations

import numpy as np

from ..shipclass import ShipClass
from . import imo
from .runner import History, TrialShip, crossing_time, value_at


def turn(cls: ShipClass, speed_kts: float, rudder_deg: float, hz: float) -> tuple[dict, History]:
    """Turning circle: rudder put over at t = 0 from a steady approach on 000, held for 720 deg."""
    ship = TrialShip(cls, speed_kts, hz, max_seconds=3600.0)
    ship.state.rudder_order[:] = rudder_deg
    side = 1.0 if rudder_deg >= 0 else -1.0
    while side * ship.turned < 720.0 and ship.t < 3600.0:
        ship.advance()
    hist = ship.history()
    turned = side * hist.turned
    t90, t180, t360 = (crossing_time(hist.t, turned, a) for a in (90.0, 180.0, 360.0))
    if t180 is None:
        raise RuntimeError(f"{cls.name} did not turn 180 deg within the trial time")
    steady = hist.t >= (t360 if t360 is not None else t180)
    result = {
        "advance_yd": value_at(hist.t, hist.y, t90),
        "transfer_yd": side * value_at(hist.t, hist.x, t90),
        "tactical_diameter_yd": side * value_at(hist.t, hist.x, t180),
        "steady_turn_rate_dps": float(np.mean(np.abs(hist.r[steady]))),
        "speed_loss_kts": float(speed_kts - np.mean(hist.speed[steady])),
        "max_roll_deg": float(np.max(np.abs(hist.roll))),
        "time_to_90_s": t90,
        "time_to_180_s": t180,
    }
    L = cls.length_yd
    result["advance_L"] = result["advance_yd"] / L
    result["tactical_diameter_L"] = result["tactical_diameter_yd"] / L
    result["imo_advance_ok"] = result["advance_L"] <= imo.ADVANCE_L
    result["imo_tactical_diameter_ok"] = result["tactical_diameter_L"] <= imo.TACTICAL_DIAMETER_L
    return result, hist


def zigzag(cls: ShipClass, speed_kts: float, rudder_deg: float, hz: float) -> tuple[dict, History]:
    """Zig-zag delta/delta: rudder to starboard, reversed each time the heading change reaches delta."""
    delta = abs(rudder_deg)
    ship = TrialShip(cls, speed_kts, hz, max_seconds=1800.0)
    ship.state.rudder_order[:] = delta
    executes = [0.0]
    sign = 1.0
    extremes: list[float] = []
    peak = 0.0
    while len(extremes) < 2 and ship.t < 1800.0:
        ship.advance()
        turned = ship.turned
        if sign * turned >= delta and ship.state.rudder_order[0] * sign > 0:
            sign = -sign
            ship.state.rudder_order[:] = sign * delta
            executes.append(ship.t)
            peak = turned
        elif len(executes) > 1:
            # after an execute, follow the overshoot until the heading swings back
            if -sign * turned > -sign * peak:
                peak = turned
            elif -sign * (peak - turned) > 0 and len(extremes) < len(executes) - 1:
                extremes.append(abs(peak))
    hist = ship.history()
    if len(extremes) < 2:
        raise RuntimeError(f"{cls.name} zig-zag did not complete two overshoots")
    t_10 = crossing_time(hist.t, hist.turned, 10.0)
    dist = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(hist.x), np.diff(hist.y)))])
    lv = imo.l_over_v(cls, speed_kts)
    result = {
        "first_overshoot_deg": extremes[0] - delta,
        "second_overshoot_deg": extremes[1] - delta,
        "initial_turning_time_s": executes[1],
        "initial_turning_distance_L": (value_at(hist.t, dist, t_10) / cls.length_yd) if t_10 else None,
        "l_over_v_s": lv,
    }
    if round(delta) == 10:
        result["imo_first_overshoot_limit_deg"] = imo.zigzag10_first_limit(lv)
        result["imo_second_overshoot_limit_deg"] = imo.zigzag10_second_limit(lv)
        result["imo_initial_turning_limit_L"] = imo.INITIAL_TURNING_L
    elif round(delta) == 20:
        result["imo_first_overshoot_limit_deg"] = imo.ZIGZAG20_FIRST_DEG
    if "imo_first_overshoot_limit_deg" in result:
        result["imo_first_overshoot_ok"] = result["first_overshoot_deg"] <= result["imo_first_overshoot_limit_deg"]
    if "imo_second_overshoot_limit_deg" in result:
        result["imo_second_overshoot_ok"] = result["second_overshoot_deg"] <= result["imo_second_overshoot_limit_deg"]
    return result, hist


def stop(cls: ShipClass, speed_kts: float, hz: float) -> tuple[dict, History]:
    """Crash stop: full astern ordered at t = 0, rudder amidships, until the ship is dead in the water."""
    ship = TrialShip(cls, speed_kts, hz, max_seconds=3600.0)
    ship.state.rpm_order[:] = -ship.params.astern_rpm[0]
    ship.state.rudder_order[:] = 0.0
    path = 0.0
    while ship.state.u[0] > 0.0 and ship.t < 3600.0:
        x0, y0 = ship.state.x[0], ship.state.y[0]
        ship.advance()
        path += float(np.hypot(ship.state.x[0] - x0, ship.state.y[0] - y0))
    hist = ship.history()
    if ship.state.u[0] > 0.0:
        raise RuntimeError(f"{cls.name} did not stop within the trial time")
    # the last step overshoots zero speed by a fraction of a step: interpolate the stopping instant
    t_stop = float(np.interp(0.0, [hist.speed[-1], hist.speed[-2]], [hist.t[-1], hist.t[-2]]))
    result = {
        "track_reach_yd": path,
        "head_reach_yd": float(hist.y[-1]),
        "time_to_stop_s": t_stop,
        "track_reach_L": path / cls.length_yd,
    }
    result["imo_stopping_ok"] = result["track_reach_L"] <= imo.STOPPING_L
    return result, hist
