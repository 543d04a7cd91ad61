"""Remote entities from DIS: Entity State PDUs of other applications become dead-reckoned tracks.

A track is keyed by its entity id; it is dead-reckoned from its latest PDU with the sender's
algorithm (Annex E) at the local simulation time, dropped when deactivated or after a timeout
(default 12 s = 2.4 heartbeats, 1278.1-2012 5.2.5 "ESPDU timeout"; configurable per class).
Our own PDUs (same site and application) and other exercises are ignored.  Any datagram that is
not a PDU we accept is counted under a reason and dropped; nothing here raises on bad input.

Storage is struct-of-arrays: each track owns a slot in arrays of its last PDU's values (ECEF
location, velocity, acceleration, angular velocity, Euler angles, receive time), written on
receipt; :meth:`Receiver.snapshot` dead-reckons all of them with a few vectorised calls.  The
per-track strings (ids, markings, classes) are rebuilt only when the set of tracks or one of
those strings changes.
"""

from __future__ import annotations

import math
import socket
import struct
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from .. import geo
from . import codec, enums, kernels, net
from .pdus import Detonation, EntityId, EntityState, Fire

TIMEOUT_S = 12.0
DROP_REASONS = ("truncated", "malformed", "unknown_type", "oversized")

# columns of Receiver._num: the received values of one track's latest PDU
_P0, _V0, _A0, _W, _EUL, _T = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12), slice(12, 15), 15
_NCOL = 16
_SITE_APP = struct.Struct(">HH")  # an Entity State PDU's site and application numbers, at byte 12 (7.2.2)


def _plausible(pdu: EntityState) -> bool:
    """Finite, within 10^8 m of Earth's centre, and rates a vehicle could have."""
    x, y, z = pdu.location
    return (math.sqrt(x * x + y * y + z * z) < 1e8 and max(map(abs, pdu.velocity + pdu.acceleration)) < 1e5
            and max(map(abs, pdu.angular_velocity + pdu.orientation)) < 1e3)


class Track:
    """The latest Entity State of one remote entity, as received.

    The strings and enumerations live here; the vectors (``p0``, ``v0``, ``a0``, ``w``, ``c0``,
    ``t_recv``) are read from the receiver's arrays at the track's slot.
    """

    __slots__ = ("key", "marking", "cls", "entity_type", "force", "drm", "t_first", "updates", "slot", "_rx")

    def __init__(self, rx: Receiver, key: EntityId, marking: str, cls: str, entity_type: enums.EntityType,
                 force: int, drm: int, t_first: float, slot: int):
        self._rx, self.key, self.marking, self.cls, self.entity_type = rx, key, marking, cls, entity_type
        self.force, self.drm, self.t_first, self.updates, self.slot = force, drm, t_first, 1, slot

    def _col(self, c):
        return self._rx._num[self.slot, c].copy()

    p0 = property(lambda self: self._col(_P0))
    v0 = property(lambda self: self._col(_V0))
    a0 = property(lambda self: self._col(_A0))
    w = property(lambda self: self._col(_W))
    c0 = property(lambda self: geo.euler_to_dcm(*self._rx._num[self.slot, _EUL]))
    t_recv = property(lambda self: float(self._rx._num[self.slot, _T]))

    def __repr__(self):
        return f"Track({self.key}, {self.marking!r}, {self.cls}, updates={self.updates})"


@dataclass
class RemoteTracks:
    """Remote entities in our local frame at one time; arrays are aligned with ``ids``."""

    ids: list[str] = field(default_factory=list)
    keys: list[EntityId] = field(default_factory=list)
    markings: list[str] = field(default_factory=list)
    classes: list[str] = field(default_factory=list)
    force: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    x: np.ndarray = field(default_factory=lambda: np.zeros(0))  # yards east
    y: np.ndarray = field(default_factory=lambda: np.zeros(0))  # yards north
    z: np.ndarray = field(default_factory=lambda: np.zeros(0))  # yards up
    heading: np.ndarray = field(default_factory=lambda: np.zeros(0))  # deg true
    pitch: np.ndarray = field(default_factory=lambda: np.zeros(0))  # deg
    roll: np.ndarray = field(default_factory=lambda: np.zeros(0))  # deg
    speed: np.ndarray = field(default_factory=lambda: np.zeros(0))  # kts over the ground
    course: np.ndarray = field(default_factory=lambda: np.zeros(0))  # deg true
    climb: np.ndarray = field(default_factory=lambda: np.zeros(0))  # kts up
    age: np.ndarray = field(default_factory=lambda: np.zeros(0))  # s since the last PDU
    # the same object in every snapshot while the set of tracks and their strings stay the same (so a
    # caller may keep what it derived from ids and classes)
    view: object = field(default=None, repr=False, compare=False)

    def __len__(self):
        return len(self.ids)


class _View:
    """The per-track strings of the live tracks in ``Receiver.tracks`` order, and their slots."""

    __slots__ = ("slots", "ids", "keys", "markings", "classes", "force", "_names")

    def __init__(self, tracks):
        trs = list(tracks.values())
        self.slots = np.fromiter((tr.slot for tr in trs), dtype=np.intp, count=len(trs))
        self.keys = [tr.key for tr in trs]
        self.markings = [tr.marking for tr in trs]
        self.classes = [tr.cls for tr in trs]
        self.force = np.fromiter((tr.force for tr in trs), dtype=int, count=len(trs))
        ids = [m or f"DIS-{k}" for m, k in zip(self.markings, self.keys)]
        n = Counter(ids)
        self.ids = [f"{i}@{k}" if n[i] > 1 else i for i, k in zip(ids, self.keys)]
        self._names = None

    def entity_id_of(self, name: str) -> EntityId | None:
        if self._names is None:  # the first track answering to a marking, DIS-key or marking@key wins
            names: dict[str, EntityId] = {}
            for m, k in zip(self.markings, self.keys):
                for form in (m, f"DIS-{k}", f"{m}@{k}"):
                    names.setdefault(form, k)
            self._names = names
        return self._names.get(name)


class Receiver:
    """Listens on a UDP port and keeps the remote entities of one exercise."""

    def __init__(self, frame: geo.Frame, *, address: str = net.DEFAULT_ADDRESS, port: int = net.DEFAULT_PORT,
                 exercise: int = 1, site: int | None = None, application: int | None = None,
                 timeout_s: float = TIMEOUT_S, timeouts: dict[str, float] | None = None,
                 sock: socket.socket | None = None, max_per_poll: int = 100_000, keep_events: int = 1000):
        self.frame = frame
        self.exercise = int(exercise)
        self.own = (site, application) if site is not None and application is not None else None
        self.timeout_s = float(timeout_s)
        self.timeouts = dict(timeouts or {})
        self._sock = sock if sock is not None else net.receiver(address, port)
        self.max_per_poll = int(max_per_poll)
        self.keep_events = int(keep_events)
        self.tracks: dict[EntityId, Track] = {}
        self._events: list[tuple[float, Fire | Detonation]] = []
        self.counts = dict.fromkeys(
            ("datagrams", "pdus", "entity_state", "fire", "detonation", "own", "other_exercise",
             "deactivated", "timed_out", *DROP_REASONS), 0)
        # struct-of-arrays, one slot per track (freed slots are reused)
        self._cap = 0
        self._num = np.zeros((0, _NCOL))
        self._c0 = np.zeros((0, 3, 3))
        self._c_stale = np.zeros(0, bool)  # Euler angles newer than the cached DCM
        self._drm = np.zeros(0, np.int64)
        self._timeout = np.zeros(0)
        self._free: list[int] = []
        self._slot_key: list[EntityId | None] = []
        self._view: _View | None = None
        self._classes: dict[enums.EntityType, str] = {}
        self._ned = geo.ned_to_ecef_matrix(frame.lat_deg, frame.lon_deg)  # our NED axes in ECEF
        kernels.load_kernels()

    # ------------------------------------------------------------ slots
    def _grow(self) -> None:
        old, n = self._cap, max(64, 2 * self._cap)
        for name, shape, dtype in (("_num", (_NCOL,), float), ("_c0", (3, 3), float), ("_c_stale", (), bool),
                                   ("_drm", (), np.int64), ("_timeout", (), float)):
            arr = np.zeros((n,) + shape, dtype)
            arr[:old] = getattr(self, name)
            setattr(self, name, arr)
        self._slot_key += [None] * (n - old)
        self._free.extend(range(n - 1, old - 1, -1))  # pop() hands out the lowest slot first
        self._cap = n

    def _drop(self, key: EntityId) -> None:
        tr = self.tracks.pop(key)
        self._slot_key[tr.slot] = None
        self._free.append(tr.slot)
        self._view = None

    def _class_of(self, et: enums.EntityType) -> str:
        cls = self._classes.get(et)
        if cls is None:
            cls = self._classes[et] = enums.guess_class(et)
        return cls

    # ------------------------------------------------------------ input
    def poll(self, t: float) -> int:
        """Drain the socket (non-blocking), apply every datagram at time t, expire old tracks."""
        n = 0
        recv, feed = self._sock.recv, self.feed
        while n < self.max_per_poll:
            try:
                data = recv(65536)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                if self._sock.fileno() == -1:  # closed under us: the run must hear of it, not go deaf
                    raise
                break
            feed(data, t)
            n += 1
        self.expire(t)
        return n

    def feed(self, data: bytes, t: float) -> None:
        """Apply one datagram received at time t; bad ones are counted by reason, never raised."""
        counts = self.counts
        counts["datagrams"] += 1
        try:
            chunks = codec.split(data)
        except codec.DecodeError as exc:
            counts[exc.reason] += 1
            return
        own, exercise = self.own, self.exercise
        for header, chunk in chunks:
            if (own is not None and header.pdu_type == enums.PDU_ENTITY_STATE and header.exercise == exercise
                    and len(chunk) >= 16 and _SITE_APP.unpack_from(chunk, 12) == own):
                counts["pdus"] += 1  # our own Entity State (looped back): known by its id, not decoded
                counts["own"] += 1
                continue
            try:
                pdu = codec.decode_pdu(header, chunk)
            except codec.DecodeError as exc:
                counts[exc.reason] += 1
                continue
            counts["pdus"] += 1
            if pdu.exercise != self.exercise:
                counts["other_exercise"] += 1
            elif isinstance(pdu, EntityState):
                self._entity_state(pdu, t)
            else:
                origin = pdu.event_id[:2]
                if self.own is not None and tuple(origin) == self.own:
                    counts["own"] += 1
                    continue
                counts["fire" if isinstance(pdu, Fire) else "detonation"] += 1
                self._events.append((t, pdu))
                del self._events[:-self.keep_events]

    def _entity_state(self, pdu: EntityState, t: float) -> None:
        key = pdu.entity_id  # (our own were set aside in feed, by their id bytes)
        if not _plausible(pdu):
            self.counts["malformed"] += 1
            return
        self.counts["entity_state"] += 1
        if pdu.appearance & enums.APPEARANCE_DEACTIVATED:
            self.counts["deactivated"] += 1
            if key in self.tracks:
                self._drop(key)
            return
        cls = self._class_of(pdu.entity_type)
        tr = self.tracks.get(key)
        if tr is None:
            if not self._free:
                self._grow()
            slot = self._free.pop()
            self._slot_key[slot] = key
            self.tracks[key] = tr = Track(self, key, pdu.marking, cls, pdu.entity_type, pdu.force, pdu.drm, t, slot)
            self._view = None
        else:
            if tr.marking != pdu.marking or tr.cls != cls or tr.force != pdu.force:
                tr.marking, tr.cls, tr.force = pdu.marking, cls, pdu.force
                self._view = None
            tr.entity_type, tr.drm = pdu.entity_type, pdu.drm
            tr.updates += 1
            slot = tr.slot
        self._num[slot] = pdu.location + pdu.velocity + pdu.acceleration + pdu.angular_velocity + pdu.orientation + (t,)
        self._c_stale[slot] = True
        self._drm[slot] = pdu.drm
        self._timeout[slot] = self.timeouts.get(cls, self.timeout_s)

    def _live(self) -> _View:
        if self._view is None:
            self._view = _View(self.tracks)
        return self._view

    def expire(self, t: float) -> None:
        """Drop tracks not refreshed within their timeout (per class, else the default)."""
        if not self.tracks:
            return
        slots = self._live().slots
        old = t - self._num[slots, _T] > self._timeout[slots]
        if old.any():
            for slot in slots[old]:
                self._drop(self._slot_key[slot])
                self.counts["timed_out"] += 1

    def events(self) -> list[tuple[float, Fire | Detonation]]:
        """Fire/Detonation PDUs of other applications since the last call, with receive times."""
        out, self._events = self._events, []
        return out

    @property
    def drops(self) -> dict[str, int]:
        """Datagrams/PDUs dropped as bad input, by reason."""
        return {r: self.counts[r] for r in DROP_REASONS}

    # ------------------------------------------------------------ output
    def snapshot(self, t: float) -> RemoteTracks:
        """All live remote entities dead-reckoned to time t, in the local plane (yards, kts, deg)."""
        self.expire(t)
        if not self.tracks:
            return RemoteTracks()
        view = self._live()
        s = view.slots
        stale = np.flatnonzero(self._c_stale)
        if len(stale):  # DCMs of the Euler angles received since the last snapshot
            e = self._num[stale, _EUL]
            self._c0[stale] = geo.euler_to_dcm(e[:, 0], e[:, 1], e[:, 2])
            self._c_stale[stale] = False
        out = np.empty((10, len(s)))  # x y z heading pitch roll speed course climb age, kernels.py
        kernels.dead_reckon_local(float(t), s, self._num, self._drm, self._c0, self.frame.origin_ecef,
                                  self.frame.r_enu, self._ned, out)
        x, y, z, heading, pitch, roll, speed, course, climb, age = out
        return RemoteTracks(
            ids=list(view.ids), keys=list(view.keys), markings=list(view.markings), classes=list(view.classes),
            force=view.force.copy(), x=x, y=y, z=z, heading=heading, pitch=pitch, roll=roll, speed=speed,
            course=course, climb=climb, age=age, view=view)

    def entity_id_of(self, our_view_id: str) -> EntityId | None:
        """The DIS entity id behind a remote id/marking (for Fire/Detonation targets)."""
        if not self.tracks:
            return None
        return self._live().entity_id_of(our_view_id)

    def close(self) -> None:
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
