"""Send policy (IEEE 1278.1-2012 5.3.2.3 / 5.2.5): Entity State PDUs only when a receiver needs one.

Per entity, a PDU goes out when (a) it is new, (b) HBT_ESPDU = 5 s of simulation time passed since
the last one (heartbeat), (c) the position a receiver dead-reckons from the last PDU, with the same
algorithm, is more than 1 m from the true one, or (d) the dead-reckoned orientation is more than
3 deg off.  An entity that leaves (absent from a step, :meth:`remove`, :meth:`close`) gets a final
PDU with the deactivated appearance bit.  Fire and Detonation PDUs share one event id per shot.

A step is vectorised over all entities (the per-entity lookups are cached while the id list repeats);
only the PDUs that are due are built and encoded, optionally bundled several to a datagram.
"""

from __future__ import annotations

import socket
from typing import Callable, Sequence

import numpy as np

from .. import geo, units
from . import codec, enums, kernels, net, timestamp
from .enums import DRM_RVW, DRM_FVW
from .pdus import NO_ENTITY, Detonation, EntityId, EntityState, Fire, Munition

HEARTBEAT_S = 5.0
POSITION_THRESHOLD_M = 1.0
ORIENTATION_THRESHOLD_DEG = 3.0
_F32 = np.float32
_KIND = {EntityState: "entity_state", Fire: "fire", Detonation: "detonation"}


class Publisher:
    """Publishes our local entities (local-plane yards, knots, degrees) as DIS PDUs over UDP."""

    def __init__(self, frame: geo.Frame, *, address: str = net.DEFAULT_ADDRESS, port: int = net.DEFAULT_PORT,
                 exercise: int = 1, site: int = 1, application: int | None = None,
                 heartbeat_s: float = HEARTBEAT_S, position_threshold_m: float = POSITION_THRESHOLD_M,
                 orientation_threshold_deg: float = ORIENTATION_THRESHOLD_DEG, absolute_time: bool = False,
                 drm: dict[str, int] | None = None, loss: float = 0.0, seed: int | None = None,
                 sock: socket.socket | None = None,
                 resolve_remote: Callable[[str], EntityId | None] | None = None, bundle_bytes: int = 0):
        self.frame = frame
        self._c_local = np.ascontiguousarray(frame.dcm(0.0))  # heading 0's DCM: the local NED axes in ECEF, transposed
        self.exercise, self.site = int(exercise), int(site)
        self.application = int(application) if application is not None else net.default_application()
        self.heartbeat_s = float(heartbeat_s)
        self.pos_thr = float(position_threshold_m)
        self.ori_thr = np.radians(orientation_threshold_deg)
        self.absolute_time = absolute_time
        self.drm_override = dict(drm or {})
        self.loss = float(loss)
        self._rng = np.random.default_rng(seed)
        self.resolve_remote = resolve_remote
        if bundle_bytes and not enums.PDU_SIZE[enums.PDU_ENTITY_STATE] <= int(bundle_bytes) <= enums.MAX_PDU_SIZE:
            raise ValueError(f"bundle_bytes={bundle_bytes}: expected 0 (no bundling) or 144-{enums.MAX_PDU_SIZE}")
        self.bundle_bytes = int(bundle_bytes)
        if sock is None:
            self._sock, self.destination = net.sender(address, port)
        else:
            self._sock, self.destination = sock, (address, int(port))
        self._numbers: dict[str, int] = {}
        self._classes: dict[str, str] = {}
        self._live: set[str] = set()
        self._events: dict[str, tuple[int, int, int]] = {}
        self._shooters: dict[str, EntityId] = {}
        self._targets: dict[str, EntityId] = {}
        self._event_number = 0
        self._last_t = 0.0
        self._step_cache = None  # (ids, classes, per-entity arrays) of the last step
        self._encoder = codec.EntityStateEncoder()
        kernels.load_kernels()
        self._alloc(16)
        self.stats = {"entity_state": 0, "fire": 0, "detonation": 0, "lost_on_purpose": 0, "send_errors": 0, "bytes": 0}
        self.sent_by_entity: dict[str, int] = {}

    # ------------------------------------------------------------ state arrays, one slot per entity
    def _alloc(self, n: int) -> None:
        old = getattr(self, "_cap", 0)
        def grow(name, shape, fill=0.0):
            arr = np.full((n,) + shape, fill)
            if old:
                arr[:old] = getattr(self, name)
            setattr(self, name, arr)
        for name in ("_sent_p", "_sent_v", "_sent_a", "_sent_w", "_prev_v", "_true_p", "_true_v"):
            grow(name, (3,))
        grow("_sent_c", (3, 3))
        grow("_prev_c", (3, 3))
        grow("_sent_t", (), -np.inf)
        grow("_prev_t", (), np.nan)
        grow("_sent_drm", (), 0)
        self._cap = n

    def entity_id(self, our_id: str) -> EntityId:
        """The DIS entity id of one of our entities (numbers assigned 1, 2, ... in order first seen)."""
        n = self._numbers.get(our_id)
        if n is None:
            n = len(self._numbers) + 1
            if n > 0xFFFE:
                raise ValueError("more than 65534 entities in one DIS application")
            self._numbers[our_id] = n
            if n > self._cap:
                self._alloc(2 * self._cap)
        return EntityId(self.site, self.application, n)

    def _resolve(self, ref) -> EntityId:
        if ref is None:
            return NO_ENTITY
        if isinstance(ref, EntityId):
            return ref
        if ref in self._numbers:
            return self.entity_id(ref)
        if self.resolve_remote is not None:
            return self.resolve_remote(ref) or NO_ENTITY
        return NO_ENTITY

    def _stamp(self, t: float) -> int:
        return timestamp.absolute_now() if self.absolute_time else timestamp.encode(t)

    def _count(self, pdu, our_id: str | None) -> bool:
        """Count a PDU as sent; False if it is to be lost on purpose."""
        self.stats[_KIND[type(pdu)]] += 1
        if our_id is not None:
            self.sent_by_entity[our_id] = self.sent_by_entity.get(our_id, 0) + 1
        if self.loss > 0.0 and self._rng.random() < self.loss:
            self.stats["lost_on_purpose"] += 1
            return False
        return True

    def _emit(self, data: bytes) -> None:
        try:
            self._sock.sendto(data, self.destination)
            self.stats["bytes"] += len(data)
        except OSError:
            if self._sock.fileno() == -1:  # closed under us: the run must hear of it, not go mute
                raise
            self.stats["send_errors"] += 1

    def _send(self, pdu, our_id: str | None = None) -> None:
        data = codec.encode(pdu)
        if self._count(pdu, our_id):
            self._emit(data)

    def _send_all(self, items) -> None:
        """Send (pdu, our_id) pairs in order; bundled up to ``bundle_bytes`` per datagram if set."""
        bundle, size, limit = [], 0, self.bundle_bytes
        encode = self._encoder.encode
        for pdu, our_id in items:
            data = encode(pdu) if type(pdu) is EntityState else codec.encode(pdu)
            if not self._count(pdu, our_id):
                continue
            if not limit:
                self._emit(data)
                continue
            if size + len(data) > limit:  # PDU bundling: back-to-back PDUs in one datagram up to the limit
                self._emit(b"".join(bundle))
                bundle, size = [], 0
            bundle.append(data)
            size += len(data)
        if bundle:
            self._emit(b"".join(bundle))

    # ------------------------------------------------------------ the per-step call
    def _entities(self, t: float, ids: list[str], classes: Sequence[str]) -> tuple:
        """Slots, DR algorithms, entity types and forces of this step's id list (cached while it repeats);
        entities live before and absent now get their final PDU first."""
        cached = self._step_cache
        if cached is not None and cached[0] == ids and cached[1] == classes:
            return cached[2]
        self._send_all((self._deactivate(t, gone), gone) for gone in sorted(self._live - set(ids)))
        slots = np.array([self.entity_id(i).entity - 1 for i in ids], dtype=np.intp)
        infos = []
        for i, c in zip(ids, classes):
            self._classes[i] = c
            self._live.add(i)
            infos.append(enums.class_info(c))
        drm = np.array([self.drm_override.get(c, info.drm) for c, info in zip(classes, infos)], dtype=np.int64)
        ents = (slots, drm, [info.entity_type for info in infos], [info.force for info in infos],
                [self.entity_id(i) for i in ids])
        self._step_cache = (list(ids), list(classes), ents)
        return ents

    def step(self, t: float, ids: Sequence[str], classes: Sequence[str], x, y, z, heading, speed, *,
             course=None, climb=0.0, pitch=0.0, roll=0.0) -> int:
        """Publish one simulation step; returns the number of Entity State PDUs sent.

        x, y, z: yards (local plane); heading, course, pitch, roll: degrees; speed: knots over the
        ground (horizontal); climb: knots upward.  Course defaults to heading.  Entities published
        before and absent now get their final (deactivated) PDU.
        """
        ids = ids if isinstance(ids, list) else list(ids)
        classes = classes if isinstance(classes, list) else list(classes)
        self._last_t = t
        n = len(ids)
        if n == 0:
            self._send_all((self._deactivate(t, gone), gone) for gone in sorted(self._live))
            return 0
        slots, drm_of, types, forces, eids = self._entities(t, ids, classes)
        cols = np.empty((9, n))  # one float64 layout whatever the caller passed (one compiled kernel)
        for row, v in zip(cols, (x, y, z, heading, speed, heading if course is None else course, climb, pitch, roll)):
            row[:] = v
        x, y, z, heading, speed, course, climb, pitch, roll = cols

        p, v, c, w, a = (np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3)),
                         np.empty((n, 3)))
        need = np.empty(n, dtype=np.bool_)
        # true state, rates from the previous step (finite differences, for the DR parameters), and
        # whether a receiver's dead reckoning from our last PDU is off (one compiled loop, kernels.py)
        if not kernels.publish_check(
                float(t), slots, x, y, z, heading, speed, course, climb, pitch, roll, self.frame.origin_ecef,
                self.frame.r_enu, self._c_local, self._prev_t, self._prev_c, self._prev_v, self._true_p,
                self._true_v, self._sent_t, self._sent_drm, self._sent_p, self._sent_v, self._sent_a,
                self._sent_c, self._sent_w, self.heartbeat_s, self.pos_thr, self.ori_thr, p, v, c, w, a, need):
            return 0
        due = np.flatnonzero(need)

        # the due entities only: their values as float32 on the wire, then one PDU each
        sl, drm = slots[due], drm_of[due]
        euler = np.stack(geo.dcm_to_euler(c[due]), axis=-1).astype(_F32)
        vel = v[due].astype(_F32)
        acc = np.where(np.isin(drm, (DRM_RVW, DRM_FVW))[:, None], a[due], 0.0).astype(_F32)
        ang = w[due].astype(_F32)
        loc = p[due]
        stamp, exercise = self._stamp(t), self.exercise
        self._send_all(
            (EntityState(entity_id=eids[k], entity_type=types[k], force=forces[k], location=tuple(pk),
                         velocity=tuple(vk), orientation=tuple(ek), drm=dk, acceleration=tuple(ak),
                         angular_velocity=tuple(wk), marking=ids[k], exercise=exercise, timestamp=stamp), ids[k])
            for k, pk, vk, ek, ak, wk, dk in zip(due.tolist(), loc.tolist(), vel.tolist(), euler.tolist(),
                                                 acc.tolist(), ang.tolist(), drm.tolist()))
        # remember exactly what the receiver got (float32 on the wire)
        self._sent_t[sl], self._sent_drm[sl], self._sent_p[sl] = t, drm, loc
        self._sent_v[sl], self._sent_a[sl], self._sent_w[sl] = vel, acc, ang
        e = euler.astype(float)
        self._sent_c[sl] = geo.euler_to_dcm(e[:, 0], e[:, 1], e[:, 2])
        return len(due)

    publish = step  # the name the run loop may prefer

    def remove(self, t: float, our_id: str) -> bool:
        """Final Entity State PDU (deactivated appearance bit) for an entity that leaves; False if not live."""
        if our_id not in self._live:
            return False
        self._send(self._deactivate(t, our_id), our_id)
        return True

    def _deactivate(self, t: float, our_id: str) -> EntityState:
        """The final PDU of a live entity, which is no longer live."""
        self._live.discard(our_id)
        self._step_cache = None
        slot = self.entity_id(our_id).entity - 1
        info = enums.class_info(self._classes[our_id])
        psi, theta, phi = geo.dcm_to_euler(self._prev_c[slot])
        pdu = EntityState(
            entity_id=self.entity_id(our_id), entity_type=info.entity_type, force=info.force,
            location=tuple(self._true_p[slot]), velocity=(0.0, 0.0, 0.0), orientation=(psi, theta, phi),
            appearance=enums.APPEARANCE_DEACTIVATED, drm=enums.DRM_STATIC, marking=our_id,
            exercise=self.exercise, timestamp=self._stamp(t))
        self._sent_t[slot], self._prev_t[slot] = -np.inf, np.nan
        return pdu

    # ------------------------------------------------------------ weapons
    def _munition(self) -> Munition:
        return Munition(enums.CLASSES["SAM"].entity_type, enums.WARHEAD_HE, enums.FUSE_PROXIMITY, 1, 0)

    def _point(self, our_id, x, y, z):
        if x is not None:
            return tuple(float(c) for c in self.frame.to_ecef(x, y, 0.0 if z is None else z))
        if our_id in self._numbers:
            return tuple(self._true_p[self._numbers[our_id] - 1])
        return tuple(float(c) for c in self.frame.origin_ecef)

    def fire(self, t: float, shooter: str, munition: str, target=None, *, x=None, y=None, z=None,
             range_yd: float = 0.0) -> tuple[int, int, int]:
        """Fire PDU for a launch; returns the event id that the Detonation will carry.

        The munition id is the missile's own entity id (its Entity State PDUs follow); the launch
        point defaults to the missile's last published position, else the shooter's.
        """
        self._event_number = self._event_number % 0xFFFF + 1
        event = (self.site, self.application, self._event_number)
        self._events[munition] = event
        self._shooters[munition] = self._resolve(shooter)
        self._targets[munition] = self._resolve(target)
        where = munition if munition in self._numbers else shooter
        vel = tuple(self._true_v[self._numbers[munition] - 1]) if munition in self._numbers else (0.0, 0.0, 0.0)
        pdu = Fire(firing_id=self._shooters[munition], target_id=self._targets[munition],
                   munition_id=self.entity_id(munition), event_id=event, location=self._point(where, x, y, z),
                   descriptor=self._munition(), velocity=vel, range_m=units.yd_to_m(float(range_yd)),
                   exercise=self.exercise, timestamp=self._stamp(t))
        self._send(pdu)
        return event

    def detonate(self, t: float, munition: str, target=None, *, result: int | str = "impact",
                 x=None, y=None, z=None) -> tuple[int, int, int]:
        """Detonation PDU at impact or miss, with the event id of the munition's Fire PDU.

        result: "impact" (entity impact), "proximate" (proximity burst), "miss" (no detonation),
        or a SISO-REF-010 detonation-result number.
        """
        names = {v: k for k, v in enums.EVENT_KINDS.items()}
        res = names[result] if isinstance(result, str) else int(result)
        event = self._events.pop(munition, None)
        if event is None:
            self._event_number = self._event_number % 0xFFFF + 1
            event = (self.site, self.application, self._event_number)
        target_id = self._resolve(target) if target is not None else self._targets.pop(munition, NO_ENTITY)
        loc = np.asarray(self._point(munition, x, y, z))
        rel = (0.0, 0.0, 0.0)
        if isinstance(target, str) and target in self._numbers:
            ts = self._numbers[target] - 1
            rel = tuple(self._prev_c[ts] @ (loc - self._true_p[ts]))  # target body axes (6.2.95 b)
        vel = tuple(self._true_v[self._numbers[munition] - 1]) if munition in self._numbers else (0.0, 0.0, 0.0)
        pdu = Detonation(firing_id=self._shooters.pop(munition, NO_ENTITY), target_id=target_id,
                         munition_id=self.entity_id(munition), event_id=event, location=tuple(loc),
                         descriptor=self._munition(), result=res, velocity=vel, location_entity=rel,
                         exercise=self.exercise, timestamp=self._stamp(t))
        self._send(pdu)
        return event

    def close(self, t: float | None = None) -> None:
        """Deactivate every live entity (bundled if ``bundle_bytes``), then close the socket."""
        t = self._last_t if t is None else t
        self._send_all((self._deactivate(t, our_id), our_id) for our_id in sorted(self._live))
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
