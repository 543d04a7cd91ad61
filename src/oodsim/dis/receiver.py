"""Remote entities from DIS: Entity State PDUs of other applications become dead-reckoned tracks.

A track is keyed by its entity id; it is dead-reckoned from its latest PDU with the sender's
algorithm (Annex E) at the local simulation time, dropped when deactivated or after a timeout
(default 12 s = 2.4 heartbeats, 1278.1-2012 5.2.5 "ESPDU timeout"; configurable per class).
Our own PDUs (same site and application) and other exercises are ignored.  Any datagram that is
not a PDU we accept is counted under a reason and dropped; nothing here raises on bad input.
"""

from __future__ import annotations

import socket
from dataclasses import dataclass, field

import numpy as np

from .. import geo, units
from . import codec, deadreckon, enums, net
from .pdus import Detonation, EntityId, EntityState, Fire

TIMEOUT_S = 12.0
DROP_REASONS = ("truncated", "malformed", "unknown_type", "oversized")


def _plausible(pdu: EntityState) -> bool:
    """Finite, within 10^8 m of Earth's centre, and rates a vehicle could have."""
    return (np.linalg.norm(pdu.location) < 1e8 and max(map(abs, pdu.velocity + pdu.acceleration)) < 1e5
            and max(map(abs, pdu.angular_velocity + pdu.orientation)) < 1e3)


@dataclass
class Track:
    """The latest Entity State of one remote entity, as received."""

    key: EntityId
    marking: str
    cls: str
    entity_type: enums.EntityType
    force: int
    drm: int
    p0: np.ndarray
    v0: np.ndarray
    a0: np.ndarray
    w: np.ndarray
    c0: np.ndarray
    t_recv: float
    t_first: float
    updates: int = 1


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

    def __len__(self):
        return len(self.ids)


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

    # ------------------------------------------------------------ input
    def poll(self, t: float) -> int:
        """Drain the socket (non-blocking), apply every datagram at time t, expire old tracks."""
        n = 0
        while n < self.max_per_poll:
            try:
                data = self._sock.recv(65536)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                break
            self.feed(data, t)
            n += 1
        self.expire(t)
        return n

    def feed(self, data: bytes, t: float) -> None:
        """Apply one datagram received at time t; bad ones are counted by reason, never raised."""
        self.counts["datagrams"] += 1
        try:
            chunks = codec.split(data)
        except codec.DecodeError as exc:
            self.counts[exc.reason] += 1
            return
        for header, chunk in chunks:
            try:
                pdu = codec.decode_pdu(header, chunk)
            except codec.DecodeError as exc:
                self.counts[exc.reason] += 1
                continue
            self.counts["pdus"] += 1
            if pdu.exercise != self.exercise:
                self.counts["other_exercise"] += 1
            elif isinstance(pdu, EntityState):
                self._entity_state(pdu, t)
            else:
                origin = pdu.event_id[:2]
                if self.own is not None and tuple(origin) == self.own:
                    self.counts["own"] += 1
                    continue
                self.counts["fire" if isinstance(pdu, Fire) else "detonation"] += 1
                self._events.append((t, pdu))
                del self._events[:-self.keep_events]

    def _entity_state(self, pdu: EntityState, t: float) -> None:
        key = pdu.entity_id
        if self.own is not None and (key.site, key.application) == self.own:
            self.counts["own"] += 1
            return
        if not _plausible(pdu):
            self.counts["malformed"] += 1
            return
        self.counts["entity_state"] += 1
        if pdu.appearance & enums.APPEARANCE_DEACTIVATED:
            self.counts["deactivated"] += 1
            self.tracks.pop(key, None)
            return
        old = self.tracks.get(key)
        self.tracks[key] = Track(
            key=key, marking=pdu.marking, cls=enums.guess_class(pdu.entity_type), entity_type=pdu.entity_type,
            force=pdu.force, drm=pdu.drm, p0=np.array(pdu.location), v0=np.array(pdu.velocity),
            a0=np.array(pdu.acceleration), w=np.array(pdu.angular_velocity),
            c0=geo.euler_to_dcm(*pdu.orientation), t_recv=t, t_first=old.t_first if old else t,
            updates=old.updates + 1 if old else 1)

    def expire(self, t: float) -> None:
        """Drop tracks not refreshed within their timeout (per class, else the default)."""
        for key in [k for k, tr in self.tracks.items() if t - tr.t_recv > self.timeouts.get(tr.cls, self.timeout_s)]:
            del self.tracks[key]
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
        trs = list(self.tracks.values())
        if not trs:
            return RemoteTracks()
        drm = np.array([tr.drm for tr in trs])
        dt = np.array([t - tr.t_recv for tr in trs])
        p = deadreckon.position(drm, np.stack([tr.p0 for tr in trs]), np.stack([tr.v0 for tr in trs]),
                                np.stack([tr.a0 for tr in trs]), dt)
        c = deadreckon.orientation(drm, np.stack([tr.c0 for tr in trs]), np.stack([tr.w for tr in trs]), dt)
        v = np.stack([tr.v0 for tr in trs])
        moving_acc = np.isin(drm, deadreckon.ACCELERATING)[:, None]
        v = v + moving_acc * np.stack([tr.a0 for tr in trs]) * dt[:, None]
        x, y, z = self.frame.from_ecef(p)
        heading, pitch, roll = self.frame.euler_to_hpr(*geo.dcm_to_euler(c))
        ve, vn, vu = self.frame.velocity_from_ecef(v)
        markings = [tr.marking for tr in trs]
        ids = [m or f"DIS-{tr.key}" for m, tr in zip(markings, trs)]
        dup = {i for i in ids if ids.count(i) > 1}
        ids = [f"{i}@{tr.key}" if i in dup else i for i, tr in zip(ids, trs)]
        return RemoteTracks(
            ids=ids, keys=[tr.key for tr in trs], markings=markings, classes=[tr.cls for tr in trs],
            force=np.array([tr.force for tr in trs]), x=x, y=y, z=z, heading=heading, pitch=pitch, roll=roll,
            speed=units.ms_to_kts(np.hypot(ve, vn)), course=units.bearing_to(ve, vn), climb=units.ms_to_kts(vu),
            age=dt)

    def entity_id_of(self, our_view_id: str) -> EntityId | None:
        """The DIS entity id behind a remote id/marking (for Fire/Detonation targets)."""
        for tr in self.tracks.values():
            if tr.marking == our_view_id or f"DIS-{tr.key}" == our_view_id or f"{tr.marking}@{tr.key}" == our_view_id:
                return tr.key
        return None

    def close(self) -> None:
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
