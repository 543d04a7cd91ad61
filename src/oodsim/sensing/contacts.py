"""Ship-to-ship contacts: bearings, range, target angle, CPA/TCPA and the seed's course-line intercept.

One row per ordered pair (own, other) within max range; pairs from a cKDTree (direct for <= 64 ships).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from ..units import bearing_to, heading_vector, kts_to_yds, relative_bearing, yds_to_kts
from .geometry import EPS, cross, pairs_within

DEFAULT_MAX_RANGE_YD = 20_000.0  # about 10 nmi: the whole of roys_lake


@dataclass
class ContactTable:
    """Contacts, one row per ordered pair (own, other), sorted by own then other. Degrees, yards, s, kt."""

    own: np.ndarray  # index of the observing ship
    other: np.ndarray  # index of the contact
    range_yd: np.ndarray
    true_bearing: np.ndarray  # own -> other, degrees true [0, 360)
    rel_bearing: np.ndarray  # from own heading, [0, 360): 0-180 starboard
    target_angle: np.ndarray  # own ship's relative bearing as seen from the contact
    cpa_yd: np.ndarray  # closest point of approach on present courses and speeds
    tcpa_s: np.ndarray  # time to CPA; negative when opening, 0 when relative motion is nil
    rel_speed_kts: np.ndarray  # |v_other - v_own|
    range_rate_kts: np.ndarray  # d(range)/dt; negative when closing
    intercept_range_yd: np.ndarray  # own ship's distance to the course-line crossing (seed); inf if invalid
    intercept_other_yd: np.ndarray  # the contact's distance to the same point; inf if invalid

    def __len__(self):
        return len(self.own)

    def select(self, mask):
        """Rows where mask (bool array or index array) holds, as a new table."""
        return ContactTable(**{f.name: getattr(self, f.name)[mask] for f in fields(self)})

    def of(self, i):
        """The contacts seen by ship i."""
        return self.select(self.own == i)


def contacts(x, y, heading, speed_kts, max_range_yd=DEFAULT_MAX_RANGE_YD) -> ContactTable:
    """Contacts between N ships (arrays of x, y yd, heading deg true, speed kt)."""
    x, y, heading, speed_kts = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (x, y, heading, speed_kts))
    pairs = pairs_within(x, y, max_range_yd)
    own = np.concatenate([pairs[:, 0], pairs[:, 1]])
    other = np.concatenate([pairs[:, 1], pairs[:, 0]])
    order = np.lexsort((other, own))
    own, other = own[order], other[order]
    return _pair_table(x, y, heading, speed_kts, own, other)


def _pair_table(x, y, heading, speed_kts, own, other):
    """Contact quantities for given (own, other) index arrays."""
    dx, dy = x[other] - x[own], y[other] - y[own]
    rng = np.hypot(dx, dy)
    tb = bearing_to(dx, dy)
    hox, hoy = heading_vector(heading[own])
    htx, hty = heading_vector(heading[other])
    so, st = kts_to_yds(speed_kts[own]), kts_to_yds(speed_kts[other])
    # relative velocity of the contact seen from own ship, yd/s
    rvx, rvy = st * htx - so * hox, st * hty - so * hoy
    rv2 = rvx * rvx + rvy * rvy
    moving = rv2 > EPS
    # t_cpa = -(r . v)/|v|^2, cpa = |r + v t_cpa|  (relative-motion plot)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        tcpa = np.where(moving, -(dx * rvx + dy * rvy) / rv2, 0.0)
        rrate = np.where(rng > 0, (dx * rvx + dy * rvy) / rng, 0.0)
    cpa = np.hypot(dx + rvx * tcpa, dy + rvy * tcpa)
    # seed intercept: p_own + t1 h_own = p_other + t2 h_other; valid only ahead of both (t1, t2 > 0)
    den = cross(hox, hoy, htx, hty)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t1 = cross(dx, dy, htx, hty) / den
        t2 = cross(dx, dy, hox, hoy) / den
    ok = (np.abs(den) > 1e-9) & (t1 > 0) & (t2 > 0)
    return ContactTable(
        own=own, other=other, range_yd=rng, true_bearing=tb,
        rel_bearing=relative_bearing(tb, heading[own]),
        target_angle=relative_bearing(bearing_to(-dx, -dy), heading[other]),
        cpa_yd=cpa, tcpa_s=tcpa, rel_speed_kts=yds_to_kts(np.sqrt(rv2)), range_rate_kts=yds_to_kts(rrate),
        intercept_range_yd=np.where(ok, t1, np.inf), intercept_other_yd=np.where(ok, t2, np.inf),
    )
