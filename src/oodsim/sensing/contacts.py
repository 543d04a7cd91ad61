"""Ship-to-ship contacts: bearings, range, target angle, CPA/TCPA and the seed's course-line intercept.

One row per ordered pair (own, other) within max range.  The rows come from one kernel
(geometry.contacts_kernel, where the relative-motion and intercept geometry is written out); it
tests every pair itself for up to geometry.DENSE_SHIPS ships, above that a cKDTree supplies them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..units import KNOT_IN_YDS
from . import geometry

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


def contacts(x, y, heading, speed_kts, max_range_yd=DEFAULT_MAX_RANGE_YD, pairs=None,
             observers: int | None = None, ids=None) -> ContactTable:
    """Contacts between N ships (arrays of x, y yd, heading deg true, speed kt).  Above
    geometry.DENSE_SHIPS ships `pairs` may give geometry.pairs_within(x, y, max_range_yd), or `ids`
    the rows themselves ((2, R) own, other within max range, sorted: NeighbourList.contact_ids), if
    the caller has them already.  observers: only ships 0 .. observers-1 get rows of their own (the
    others, e.g. remote ships, are seen but decide elsewhere); default all."""
    x, y, heading, speed_kts = geometry.ship_arrays(x, y, heading, speed_kts)
    r = float(max_range_yd)
    n_own = len(x) if observers is None else int(observers)
    if ids is not None:
        ids = np.ascontiguousarray(ids, dtype=np.int64)
        f = geometry.contact_rows_kernel(ids, x, y, heading, speed_kts, KNOT_IN_YDS)
    elif len(x) <= geometry.DENSE_SHIPS:
        ids, f = geometry.contacts_kernel(x, y, heading, speed_kts, KNOT_IN_YDS, r, geometry.NO_PAIRS, True, n_own)
    else:
        ids, f = geometry.contacts_kernel(x, y, heading, speed_kts, KNOT_IN_YDS, r,
                                          geometry.pairs_within(x, y, r) if pairs is None else pairs, False, n_own)
    return ContactTable(ids[0], ids[1], *f)  # positional: the kernel's rows are in field order (checked below)


assert [f.name for f in fields(ContactTable)] == [
    "own", "other", "range_yd", "true_bearing", "rel_bearing", "target_angle", "cpa_yd", "tcpa_s", "rel_speed_kts",
    "range_rate_kts", "intercept_range_yd", "intercept_other_yd"], "contacts builds ContactTable positionally"
