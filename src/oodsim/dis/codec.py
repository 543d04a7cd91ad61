"""The one place that turns PDUs into bytes and back: a thin adapter over opendis 1.0 (dis7).

opendis 1.0 cannot send a valid PDU unpatched (checked against it, see docs/dis.md): every
instance has pduType = protocolFamily = 0 (``PduSuperclass.__init__`` shadows the class
attributes), the defaults of pduStatus (a ``PduStatus`` object), entityAppearance and
capabilities (``b'0000'``) make ``serialize`` raise ``struct.error``, ``length`` is never set,
markings above 127 raise, and ``parse`` raises ``struct.error``/``ValueError`` on short or odd
input.  This module sets those fields itself, checks the header before opendis sees the bytes and
turns every failure into :class:`DecodeError` with a counted reason.
"""

from __future__ import annotations

import math
import struct

from opendis import dis7
from . import enums
from .enums import EntityType
from .pdus import Detonation, EntityId, EntityState, Fire, Header, Munition, Pdu
from .streams import PackingOutputStream, UnpackingInputStream

_HEADER = struct.Struct(">BBBBIHBB")  # 6.2.66: version, exercise, type, family, timestamp, length, status, pad


class DecodeError(ValueError):
    """A datagram that is not a PDU we accept; ``reason`` is the drop counter it belongs to."""

    def __init__(self, reason: str, detail: str = ""):
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason


# ---------------------------------------------------------------- records: ours <-> opendis
def _eid(e: EntityId) -> dis7.EntityID:
    return dis7.EntityID(*(int(v) for v in e))


def _from_eid(o) -> EntityId:
    return EntityId(o.siteID, o.applicationID, o.entityID)


def _etype(t: EntityType) -> dis7.EntityType:
    return dis7.EntityType(*(int(v) for v in t))


def _from_etype(o) -> EntityType:
    return EntityType(o.entityKind, o.domain, o.country, o.category, o.subcategory, o.specific, o.extra)


def _v3f(v) -> dis7.Vector3Float:
    return dis7.Vector3Float(*(float(c) for c in v))


def _v3d(v) -> dis7.Vector3Double:
    return dis7.Vector3Double(*(float(c) for c in v))


def _vec(o) -> tuple[float, float, float]:
    return (o.x, o.y, o.z)


def _event(ev) -> dis7.EventIdentifier:
    return dis7.EventIdentifier(dis7.SimulationAddress(int(ev[0]), int(ev[1])), int(ev[2]))


def _from_event(o) -> tuple[int, int, int]:
    return (o.simulationAddress.site, o.simulationAddress.application, o.eventNumber)


def _descriptor(m: Munition) -> dis7.MunitionDescriptor:
    return dis7.MunitionDescriptor(_etype(m.munition_type), int(m.warhead), int(m.fuse), int(m.quantity), int(m.rate))


def _from_descriptor(o) -> Munition:
    return Munition(_from_etype(o.munitionType), o.warhead, o.fuse, o.quantity, o.rate)


def marking_bytes(text: str) -> list[int]:
    """Our id as 11 ASCII characters (6.2.29): non-ASCII becomes '?', longer ids are cut."""
    raw = text.encode("ascii", errors="replace")[:11]
    return list(raw) + [0] * (11 - len(raw))


def _marking_text(chars) -> str:
    raw = bytes(c & 0xFF for c in chars).split(b"\0", 1)[0]
    return raw.decode("ascii", errors="replace")


# ---------------------------------------------------------------- encode
def _header(p, pdu_type: int, exercise: int, timestamp: int) -> None:
    """Fix the fields opendis leaves wrong (see module docstring)."""
    p.protocolVersion = enums.PROTOCOL_VERSION
    p.exerciseID = int(exercise)
    p.pduType = pdu_type
    p.protocolFamily = enums.FAMILY[pdu_type]
    p.timestamp = int(timestamp) & 0xFFFFFFFF
    p.pduStatus = 0
    p.padding = 0
    p.length = 0


def _to_opendis(pdu: Pdu):
    if isinstance(pdu, EntityState):
        p = dis7.EntityStatePdu()
        _header(p, enums.PDU_ENTITY_STATE, pdu.exercise, pdu.timestamp)
        p.entityID = _eid(pdu.entity_id)
        p.forceId = int(pdu.force)
        p.entityType = _etype(pdu.entity_type)
        p.alternativeEntityType = _etype(pdu.alt_entity_type or pdu.entity_type)
        p.entityLinearVelocity = _v3f(pdu.velocity)
        p.entityLocation = _v3d(pdu.location)
        p.entityOrientation = dis7.EulerAngles(*(float(a) for a in pdu.orientation))
        p.entityAppearance = int(pdu.appearance) & 0xFFFFFFFF
        p.deadReckoningParameters = dis7.DeadReckoningParameters(
            int(pdu.drm), [0] * 15, _v3f(pdu.acceleration), _v3f(pdu.angular_velocity))
        p.marking = dis7.EntityMarking(int(pdu.charset), marking_bytes(pdu.marking))
        p.capabilities = int(pdu.capabilities) & 0xFFFFFFFF
        return p
    if isinstance(pdu, Fire):
        p = dis7.FirePdu()
        _header(p, enums.PDU_FIRE, pdu.exercise, pdu.timestamp)
        p.firingEntityID, p.targetEntityID = _eid(pdu.firing_id), _eid(pdu.target_id)
        p.munitionExpendableID = _eid(pdu.munition_id)
        p.eventID = _event(pdu.event_id)
        p.fireMissionIndex = int(pdu.fire_mission)
        p.location = _v3d(pdu.location)
        p.descriptor = _descriptor(pdu.descriptor)
        p.velocity = _v3f(pdu.velocity)
        p.range = float(pdu.range_m)
        return p
    if isinstance(pdu, Detonation):
        p = dis7.DetonationPdu()
        _header(p, enums.PDU_DETONATION, pdu.exercise, pdu.timestamp)
        p.firingEntityID, p.targetEntityID = _eid(pdu.firing_id), _eid(pdu.target_id)
        p.explodingEntityID = _eid(pdu.munition_id)
        p.eventID = _event(pdu.event_id)
        p.velocity = _v3f(pdu.velocity)
        p.location = _v3d(pdu.location)
        p.descriptor = _descriptor(pdu.descriptor)
        p.locationInEntityCoordinates = _v3f(pdu.location_entity)
        p.detonationResult = int(pdu.result)
        return p
    raise TypeError(f"cannot encode {type(pdu).__name__}")


def encode(pdu: Pdu) -> bytes:
    """One PDU to its wire bytes (big-endian, 6.1.4), with the header's length field set."""
    return _serialize(_to_opendis(pdu), pdu)


def _serialize(p, pdu: Pdu) -> bytes:
    out = PackingOutputStream()
    try:
        p.serialize(out)
        data = bytearray(out.getvalue())
    except struct.error as exc:  # a field out of its integer range
        raise ValueError(f"cannot encode {type(pdu).__name__}: {exc}") from None
    struct.pack_into(">H", data, 8, len(data))
    return bytes(data)


def _set3(o, v) -> None:
    o.x, o.y, o.z = (float(c) for c in v)


class EntityStateEncoder:
    """:func:`encode` for the Entity State PDUs of a publisher's entities: each entity's opendis PDU is
    kept between its PDUs and only the fields that move are set again (building the nested opendis
    records was ~40 % of an encode).  The bytes are those of :func:`encode`."""

    def __init__(self):
        self._kept: dict[EntityId, tuple[tuple, object]] = {}

    def encode(self, pdu: EntityState) -> bytes:
        fixed = (pdu.entity_type, pdu.alt_entity_type, pdu.force, pdu.marking, pdu.charset, pdu.capabilities)
        kept = self._kept.get(pdu.entity_id)
        if kept is None or kept[0] != fixed:
            p = _to_opendis(pdu)
            self._kept[pdu.entity_id] = (fixed, p)
            return _serialize(p, pdu)
        p = kept[1]
        p.exerciseID = int(pdu.exercise)
        p.timestamp = int(pdu.timestamp) & 0xFFFFFFFF
        _set3(p.entityLinearVelocity, pdu.velocity)
        _set3(p.entityLocation, pdu.location)
        o = p.entityOrientation
        o.psi, o.theta, o.phi = (float(a) for a in pdu.orientation)
        p.entityAppearance = int(pdu.appearance) & 0xFFFFFFFF
        drp = p.deadReckoningParameters
        drp.deadReckoningAlgorithm = int(pdu.drm)
        _set3(drp.entityLinearAcceleration, pdu.acceleration)
        _set3(drp.entityAngularVelocity, pdu.angular_velocity)
        return _serialize(p, pdu)


# ---------------------------------------------------------------- decode
def peek_header(data: bytes, offset: int = 0) -> Header:
    """The PDU header at ``offset``; DecodeError('truncated') if fewer than 12 bytes remain."""
    if len(data) - offset < enums.HEADER_SIZE:
        raise DecodeError("truncated", f"{len(data) - offset} bytes, a header is {enums.HEADER_SIZE}")
    v, ex, t, fam, ts, length, status, _pad = _HEADER.unpack_from(data, offset)
    return Header(v, ex, t, fam, ts, length, status)


def split(data: bytes) -> list[tuple[Header, bytes]]:
    """Split a datagram into its PDUs (5.3.x PDU bundling: PDUs back to back, each its own length)."""
    if len(data) > enums.MAX_PDU_SIZE:
        raise DecodeError("oversized", f"{len(data)} bytes > {enums.MAX_PDU_SIZE}")
    out, off = [], 0
    while off < len(data):
        h = peek_header(data, off)
        if h.version not in (5, 6, 7):
            raise DecodeError("malformed", f"protocol version {h.version}")
        if h.length < enums.HEADER_SIZE:
            raise DecodeError("malformed", f"length field {h.length}")
        if off + h.length > len(data):
            raise DecodeError("truncated", f"length field {h.length}, {len(data) - off} bytes present")
        out.append((h, data[off:off + h.length]))
        off += h.length
    return out


def _finite(*vals) -> bool:
    return all(math.isfinite(v) for v in vals)


_ES_TARGET = dis7.EntityStatePdu()


def decode_pdu(header: Header, data: bytes) -> Pdu:
    """One PDU's bytes (as cut by :func:`split`) to our record; DecodeError on anything odd."""
    kind = header.pdu_type
    if kind not in enums.PDU_SIZE:
        raise DecodeError("unknown_type", f"PDU type {kind}")
    if header.family != enums.FAMILY[kind]:
        raise DecodeError("malformed", f"family {header.family} for PDU type {kind}")
    if len(data) < enums.PDU_SIZE[kind]:
        raise DecodeError("truncated", f"type {kind} needs {enums.PDU_SIZE[kind]} bytes, got {len(data)}")
    nvar = data[19] if kind == enums.PDU_ENTITY_STATE else data[101] if kind == enums.PDU_DETONATION else 0
    if len(data) != enums.PDU_SIZE[kind] + 16 * nvar:  # each Variable Parameter record is 16 bytes (6.2.94)
        raise DecodeError("malformed", f"length {len(data)} disagrees with {nvar} variable parameters")
    if kind == enums.PDU_ENTITY_STATE:  # one parse target for all (its records are parsed over; ~15 % of a decode)
        p = _ES_TARGET
        p.variableParameters = []
    else:
        p = dis7.FirePdu() if kind == enums.PDU_FIRE else dis7.DetonationPdu()
    try:
        p.parse(UnpackingInputStream(data))
    except (struct.error, ValueError, IndexError, TypeError) as exc:  # opendis raises these on odd bytes
        raise DecodeError("malformed", f"opendis: {exc}") from None
    try:
        pdu = _from_opendis(kind, p, header)
    except (ValueError, TypeError, AttributeError) as exc:
        raise DecodeError("malformed", str(exc)) from None
    return pdu


def _from_opendis(kind: int, p, header: Header) -> Pdu:
    if kind == enums.PDU_ENTITY_STATE:
        drp = p.deadReckoningParameters
        pdu = EntityState(
            entity_id=_from_eid(p.entityID), entity_type=_from_etype(p.entityType), force=p.forceId,
            location=_vec(p.entityLocation), velocity=_vec(p.entityLinearVelocity),
            orientation=(p.entityOrientation.psi, p.entityOrientation.theta, p.entityOrientation.phi),
            appearance=p.entityAppearance, drm=drp.deadReckoningAlgorithm,
            acceleration=_vec(drp.entityLinearAcceleration), angular_velocity=_vec(drp.entityAngularVelocity),
            marking=_marking_text(p.marking.characters), charset=p.marking.characterSet,
            capabilities=p.capabilities, alt_entity_type=_from_etype(p.alternativeEntityType),
            exercise=p.exerciseID, timestamp=p.timestamp, header=header)
        vals = pdu.location + pdu.velocity + pdu.orientation + pdu.acceleration + pdu.angular_velocity
    elif kind == enums.PDU_FIRE:
        pdu = Fire(
            firing_id=_from_eid(p.firingEntityID), target_id=_from_eid(p.targetEntityID),
            munition_id=_from_eid(p.munitionExpendableID), event_id=_from_event(p.eventID),
            location=_vec(p.location), descriptor=_from_descriptor(p.descriptor), velocity=_vec(p.velocity),
            range_m=p.range, fire_mission=p.fireMissionIndex, exercise=p.exerciseID, timestamp=p.timestamp,
            header=header)
        vals = pdu.location + pdu.velocity + (pdu.range_m,)
    else:
        pdu = Detonation(
            firing_id=_from_eid(p.firingEntityID), target_id=_from_eid(p.targetEntityID),
            munition_id=_from_eid(p.explodingEntityID), event_id=_from_event(p.eventID),
            location=_vec(p.location), descriptor=_from_descriptor(p.descriptor), result=p.detonationResult,
            velocity=_vec(p.velocity), location_entity=_vec(p.locationInEntityCoordinates),
            exercise=p.exerciseID, timestamp=p.timestamp, header=header)
        vals = pdu.location + pdu.velocity + pdu.location_entity
    if not _finite(*vals):
        raise ValueError("non-finite vector")
    return pdu


def decode(data: bytes) -> list[Pdu]:
    """All PDUs of one datagram; DecodeError (with ``reason``) at the first bad one."""
    return [decode_pdu(h, chunk) for h, chunk in split(data)]
