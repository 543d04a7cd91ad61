"""IMO Standards for Ship Manoeuvrability, Resolution MSC.137(76) (2002), criteria as functions.

Turning ability: advance <= 4.5 L, tactical diameter <= 5 L (hard-over turn at test speed).
Initial turning: with 10 deg rudder, track distance <= 2.5 L by the time heading changed 10 deg.
Yaw checking: 10/10 first overshoot <= 10 deg (L/V < 10 s), 5 + 0.5 L/V (10 <= L/V < 30), 20 deg (>= 30);
10/10 second overshoot 15 deg above those (25, 17.5 + 0.75 L/V, 40); 20/20 first overshoot <= 25 deg.
Stopping: track reach in a full-astern stop <= 15 L (up to 20 L allowed for large, low-power ships).
Test speed: 90 % of the speed at 85 % MCR; here u ~ P^(1/3), so 0.9 * 0.85^(1/3) u_max.
"""

from __future__ import annotations

from .. import units
from ..shipclass import ShipClass

ADVANCE_L = 4.5
TACTICAL_DIAMETER_L = 5.0
INITIAL_TURNING_L = 2.5
STOPPING_L = 15.0
ZIGZAG20_FIRST_DEG = 25.0


def test_speed_kts(cls: ShipClass) -> float:
    """IMO test speed: 90 % of the speed at 85 % of maximum continuous rating (u ~ P^(1/3))."""
    return 0.9 * 0.85 ** (1.0 / 3.0) * cls.max_speed_kts


def l_over_v(cls: ShipClass, speed_kts: float) -> float:
    """Ship length over test speed, seconds (L in m, V in m/s)."""
    return cls.length_m / units.kts_to_ms(speed_kts)


def zigzag10_first_limit(lv: float) -> float:
    if lv < 10.0:
        return 10.0
    if lv < 30.0:
        return 5.0 + 0.5 * lv
    return 20.0


def zigzag10_second_limit(lv: float) -> float:
    if lv < 10.0:
        return 25.0
    if lv < 30.0:
        return 17.5 + 0.75 * lv
    return 40.0
