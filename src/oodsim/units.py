"""The one conventions module: units, frames and angles used everywhere in oodsim.

Local plane: x = yards east, y = yards north, z = yards up.  Headings, courses and bearings are
degrees true (0 = north, clockwise) normalised to [0, 360).  Speeds are knots at every interface.
1 nautical mile = 1852 m exactly (international definition, 1929); 1 yd = 0.9144 m exactly (1959).
The seed thesis used the "3-minute rule" (10 kt = 1000 yd per 3 min, i.e. 1 kt = 0.5556 yd/s);
it is 1.3 % short and is not used here.
"""

from __future__ import annotations

import numpy as np

METRES_PER_YARD = 0.9144
METRES_PER_NMI = 1852.0
YARDS_PER_NMI = METRES_PER_NMI / METRES_PER_YARD  # 2025.37 yd
YARDS_PER_FOOT = 1.0 / 3.0
KNOT_IN_YDS = YARDS_PER_NMI / 3600.0  # 0.56260 yd/s
KNOT_IN_MS = METRES_PER_NMI / 3600.0  # 0.51444 m/s
G_MS2 = 9.80665  # standard gravity, m/s^2
G_YDS2 = G_MS2 / METRES_PER_YARD


def kts_to_yds(kts):
    """Knots to yards per second."""
    return np.asarray(kts, dtype=float) * KNOT_IN_YDS if np.ndim(kts) else float(kts) * KNOT_IN_YDS


def yds_to_kts(yds):
    """Yards per second to knots."""
    return np.asarray(yds, dtype=float) / KNOT_IN_YDS if np.ndim(yds) else float(yds) / KNOT_IN_YDS


def kts_to_ms(kts):
    """Knots to metres per second."""
    return np.asarray(kts, dtype=float) * KNOT_IN_MS if np.ndim(kts) else float(kts) * KNOT_IN_MS


def ms_to_kts(ms):
    """Metres per second to knots."""
    return np.asarray(ms, dtype=float) / KNOT_IN_MS if np.ndim(ms) else float(ms) / KNOT_IN_MS


def m_to_yd(m):
    """Metres to yards."""
    return m / METRES_PER_YARD


def yd_to_m(yd):
    """Yards to metres."""
    return yd * METRES_PER_YARD


def ft_to_yd(ft):
    """Feet to yards."""
    return ft * YARDS_PER_FOOT


def nmi_to_yd(nmi):
    """Nautical miles to yards."""
    return nmi * YARDS_PER_NMI


def norm360(deg):
    """Normalise degrees to [0, 360)."""
    out = np.mod(deg, 360.0)
    # np.mod can return 360.0 for tiny negative inputs through rounding
    return np.where(out >= 360.0, 0.0, out) if np.ndim(out) else (0.0 if out >= 360.0 else float(out))


def norm180(deg):
    """Normalise degrees to [-180, 180): the signed short-way difference."""
    out = np.mod(np.asarray(deg, dtype=float) + 180.0, 360.0) - 180.0
    return out if np.ndim(out) else float(out)


def heading_error(ordered, actual):
    """Short-way turn from `actual` to `ordered`, degrees in [-180, 180); positive = turn right."""
    return norm180(np.asarray(ordered, dtype=float) - actual)


def relative_bearing(true_bearing, own_heading):
    """Relative bearing in [0, 360): 0-180 starboard, 180-360 port."""
    return norm360(np.asarray(true_bearing, dtype=float) - own_heading)


def bearing_to(dx, dy):
    """True bearing (deg, [0, 360)) of the vector (dx east, dy north)."""
    return norm360(np.degrees(np.arctan2(dx, dy)))


def heading_vector(heading_deg):
    """Unit vector (east, north) of a true heading in degrees."""
    h = np.radians(heading_deg)
    return np.sin(h), np.cos(h)
