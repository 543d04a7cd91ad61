"""One cycle's fact frames cut into each own ship's share: her `ship` row, her contacts (the other
ships as she perceives them), her `shore` and `zone` rows.

Used by `ood/per_ship.py`, where every OOD-driven ship decides in a CLIPS environment of her own.
A share's rows index her one-row ship frame (`own` = 0), and a share's signature is the same from
cycle to cycle while its keys are, so her engine re-keys only when her own facts come and go.  Her
numbers are views of the whole frame's where they can be (contacts come sorted by own ship), so when
the caller hands over last cycle's frame objects again (the fused cycle does while no key changed),
`FrameSplitter` hands over last cycle's shares again: her engine's quiet-cycle test is one identity
check, as the shared engine's is.
"""

from __future__ import annotations

import numpy as np

from .facts import Frame

_ZERO = np.zeros(1, dtype=np.int64)


def _one_row(frame: Frame, r: int, sid: str) -> Frame:
    """Row r of a frame keyed by one ship id, as a frame of its own."""
    return Frame((sid, "row"), lambda: [(sid,)], frame.num[r:r + 1], [frame.sym[r]], _ZERO)


def _contact_share(contacts: Frame, idx: np.ndarray | slice) -> Frame:
    """The contact rows idx (one own ship's; a slice keeps her numbers a view) as a frame of their own."""
    rows = np.arange(len(contacts))[idx] if isinstance(idx, slice) else idx
    codes = None if contacts.codes is None else contacts.codes()[idx]
    key = contacts.key
    if key is not None:
        keys = lambda: [key(int(j)) for j in rows]  # noqa: E731
        sub_key = lambda j: key(int(rows[j]))  # noqa: E731
    else:
        keys, sub_key = (lambda: [contacts.keys()[j] for j in rows.tolist()]), None
    sig = (contacts.space, codes.tobytes()) if codes is not None else (contacts.sig, rows.tobytes())
    return Frame(sig, keys, contacts.num[idx], [contacts.sym[j] for j in rows.tolist()],
                 np.zeros(len(rows), dtype=np.int64), None, None if codes is None else (lambda: codes),
                 contacts.space, sub_key, contacts.sym_key)


def _rows_by_own(frame: Frame | None, n: int) -> np.ndarray:
    """row[i]: the frame's row of ship i, -1 where she has none."""
    row = np.full(n, -1, dtype=np.int64)
    if frame is not None and len(frame):
        row[frame.own] = np.arange(len(frame))
    return row


def split_frames(ships: Frame, contacts: Frame | None, shore: Frame | None,
                 zones: Frame | None) -> list[tuple[str, tuple]]:
    """[(ship id, (ship, contacts, shore, zones) frames of her own)] for every ship the OOD drives
    (`ships.ood`; None = all), in ship order; None where she has no such facts."""
    n = len(ships)
    ids = [k[0] for k in ships.keys()]
    driven = range(n) if ships.ood is None else np.flatnonzero(ships.ood).tolist()
    bounds = None
    if contacts is not None and len(contacts):
        own = contacts.own
        order = None if (own[1:] >= own[:-1]).all() else np.argsort(own, kind="stable")
        bounds = (order, np.searchsorted(own if order is None else own[order], np.arange(n + 1), side="left"))
    shore_row, zone_row = _rows_by_own(shore, n), _rows_by_own(zones, n)
    out = []
    for i in driven:
        sid = ids[i]
        mine = None
        if bounds is not None and bounds[1][i] < bounds[1][i + 1]:
            lo, hi = bounds[1][i], bounds[1][i + 1]
            mine = _contact_share(contacts, slice(lo, hi) if bounds[0] is None else bounds[0][lo:hi])
        out.append((sid, (_one_row(ships, i, sid), mine,
                          _one_row(shore, shore_row[i], sid) if shore_row[i] >= 0 else None,
                          _one_row(zones, zone_row[i], sid) if zone_row[i] >= 0 else None)))
    return out


class FrameSplitter:
    """split_frames, handing back last cycle's shares when given last cycle's frame objects."""

    def __init__(self):
        self._last: tuple = ()
        self._shares: list = []

    def split(self, ships: Frame, contacts: Frame | None, shore: Frame | None,
              zones: Frame | None) -> list[tuple[str, tuple]]:
        frames = (ships, contacts, shore, zones, None if ships.ood is None else ships.ood.tobytes())
        views = contacts is None or len(contacts) < 2 or bool((contacts.own[1:] >= contacts.own[:-1]).all())
        if not views or len(self._last) != 5 or any(a is not b for a, b in zip(frames[:4], self._last)) \
                or frames[4] != self._last[4]:  # (contacts out of own order: the shares hold copies)
            self._last, self._shares = frames, split_frames(*frames[:4])
        return self._shares
