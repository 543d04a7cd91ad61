"""PDU codec: golden bytes built from the IEEE 1278.1-2012 field layouts with struct, and round trips."""

import struct

import numpy as np
import pytest

from oodsim.dis import codec, enums, timestamp
from oodsim.dis.enums import EntityType
from oodsim.dis.pdus import Detonation, EntityId, EntityState, Fire, Munition

CG = EntityType(1, 3, 225, 3, 1, 1, 0)
SM2 = EntityType(2, 1, 225, 1, 27, 1, 0)


def header(pdu_type, family, length, exercise=3, ts=0x12345679):
    """PDU Header record 6.2.66: version 7, exercise, type, family, timestamp, length, status, padding."""
    return struct.pack(">BBBBIHBB", 7, exercise, pdu_type, family, ts, length, 0, 0)


def etype(t):
    """Entity Type record 6.2.30: kind, domain (u8), country (u16), category, subcategory, specific, extra."""
    return struct.pack(">BBHBBBB", *t)


def entity_state_pdu():
    return EntityState(
        entity_id=EntityId(7, 4242, 3), entity_type=CG, force=enums.FORCE_FRIENDLY,
        location=(-2706181.25, -4261070.5, 3885726.125), velocity=(1.5, -2.25, 0.125),
        orientation=(0.5, -0.25, 1.0), appearance=enums.APPEARANCE_DEACTIVATED, drm=enums.DRM_RPW,
        acceleration=(0.0, 0.5, 0.0), angular_velocity=(0.0, 0.0, 0.0625), marking="CG-52",
        exercise=3, timestamp=0x12345679)


def test_entity_state_golden_bytes():
    """Entity State PDU, 7.2.2 / Table 133: 144 bytes, fields in the standard's order."""
    want = (header(1, 1, 144)
            + struct.pack(">HHH", 7, 4242, 3) + struct.pack(">BB", 1, 0)  # entity id, force, # var params
            + etype(CG) + etype(CG)  # entity type, alternative entity type
            + struct.pack(">fff", 1.5, -2.25, 0.125)  # linear velocity, float32
            + struct.pack(">ddd", -2706181.25, -4261070.5, 3885726.125)  # location, float64
            + struct.pack(">fff", 0.5, -0.25, 1.0)  # psi, theta, phi
            + struct.pack(">I", 1 << 23)  # appearance: state = deactivated
            + struct.pack(">B15x", 3) + struct.pack(">fff", 0.0, 0.5, 0.0) + struct.pack(">fff", 0.0, 0.0, 0.0625)
            + struct.pack(">B11s", 1, b"CG-52")  # marking: ASCII, 11 chars zero-padded
            + struct.pack(">I", 0))  # capabilities
    assert len(want) == 144
    assert codec.encode(entity_state_pdu()) == want


def munition():
    return Munition(SM2, enums.WARHEAD_HE, enums.FUSE_PROXIMITY, 1, 0)


def test_fire_golden_bytes():
    """Fire PDU, 7.3.2: 96 bytes; munition id and event id precede the fire mission index."""
    pdu = Fire(firing_id=EntityId(7, 4242, 1), target_id=EntityId(9, 8, 7), munition_id=EntityId(7, 4242, 5),
               event_id=(7, 4242, 11), location=(1.0, 2.0, 3.0), descriptor=munition(),
               velocity=(0.0, 0.0, 30.0), range_m=9144.0, fire_mission=0, exercise=3, timestamp=0x12345679)
    want = (header(2, 2, 96)
            + struct.pack(">HHH", 7, 4242, 1) + struct.pack(">HHH", 9, 8, 7) + struct.pack(">HHH", 7, 4242, 5)
            + struct.pack(">HHH", 7, 4242, 11) + struct.pack(">I", 0)
            + struct.pack(">ddd", 1.0, 2.0, 3.0)
            + etype(SM2) + struct.pack(">HHHH", 1000, 3000, 1, 0)  # munition descriptor 6.2.19.2
            + struct.pack(">fff", 0.0, 0.0, 30.0) + struct.pack(">f", 9144.0))
    assert len(want) == 96
    assert codec.encode(pdu) == want


def test_detonation_golden_bytes():
    """Detonation PDU, 7.3.3: 104 bytes; velocity precedes location; result, # var params, 16-bit pad."""
    pdu = Detonation(firing_id=EntityId(7, 4242, 1), target_id=EntityId(9, 8, 7), munition_id=EntityId(7, 4242, 5),
                     event_id=(7, 4242, 11), location=(4.0, 5.0, 6.0), descriptor=munition(),
                     result=enums.DET_ENTITY_PROXIMATE, velocity=(10.0, 0.0, -1.0), location_entity=(2.0, 0.0, -1.0),
                     exercise=3, timestamp=0x12345679)
    want = (header(3, 2, 104)
            + struct.pack(">HHH", 7, 4242, 1) + struct.pack(">HHH", 9, 8, 7) + struct.pack(">HHH", 7, 4242, 5)
            + struct.pack(">HHH", 7, 4242, 11)
            + struct.pack(">fff", 10.0, 0.0, -1.0) + struct.pack(">ddd", 4.0, 5.0, 6.0)
            + etype(SM2) + struct.pack(">HHHH", 1000, 3000, 1, 0)
            + struct.pack(">fff", 2.0, 0.0, -1.0) + struct.pack(">BBH", 2, 0, 0))
    assert len(want) == 104
    assert codec.encode(pdu) == want


def test_entity_state_encoder_gives_encode_bytes_for_a_stream_of_updates():
    """The publisher's encoder keeps each entity's opendis PDU and sets only what moves: byte for byte
    what encode() makes, through moving values, a deactivation and a changed marking."""
    import dataclasses

    enc = codec.EntityStateEncoder()
    rng = np.random.default_rng(3)
    base = [dataclasses.replace(entity_state_pdu(), entity_id=EntityId(7, 4242, n)) for n in (1, 2, 3)]
    for step in range(40):
        for pdu in base:
            moved = dataclasses.replace(
                pdu, location=tuple(rng.normal(0, 1e6, 3)), velocity=tuple(rng.normal(0, 9, 3)),
                orientation=tuple(rng.uniform(-3, 3, 3)), acceleration=tuple(rng.normal(0, 1, 3)),
                angular_velocity=tuple(rng.normal(0, 0.1, 3)), timestamp=int(rng.integers(2 ** 32)),
                drm=int(rng.choice([enums.DRM_STATIC, enums.DRM_RPW, enums.DRM_RVW])),
                appearance=enums.APPEARANCE_DEACTIVATED if step == 39 else 0,
                marking="CG-52" if step < 20 else "CG-53", exercise=3 + step % 2)
            assert enc.encode(moved) == codec.encode(moved)


def test_round_trip_keeps_every_field():
    """decode(encode(p)) == p for all three kinds (values exact in float32 here)."""
    es = entity_state_pdu()
    fire = Fire(EntityId(1, 2, 3), EntityId(0, 0, 0), EntityId(1, 2, 4), (1, 2, 9), (1.5, 2.5, 3.5), munition())
    det = Detonation(EntityId(1, 2, 3), EntityId(4, 5, 6), EntityId(1, 2, 4), (1, 2, 9), (1.5, 2.5, 3.5),
                     munition(), enums.DET_NONE)
    for pdu in (es, fire, det):
        (back,) = codec.decode(codec.encode(pdu))
        assert back.header.length == len(codec.encode(pdu))
        if isinstance(pdu, EntityState):
            pdu.alt_entity_type = pdu.entity_type
        assert back == pdu


def test_our_streams_give_opendis_streams_bytes_and_fields():
    """dis/streams.py against opendis's DataOutputStream and DataInputStream: the same bytes out, the
    same fields in, for all three kinds (with variable parameters on the Entity State)."""
    import io
    from opendis import dis7
    from opendis.DataInputStream import DataInputStream
    from opendis.DataOutputStream import DataOutputStream
    from oodsim.dis.streams import PackingOutputStream, UnpackingInputStream

    es = codec._to_opendis(entity_state_pdu())
    vp = dis7.VariableParameter()
    vp.recordType, vp.variableParameterFields1, vp.variableParameterFields2 = 1, 2.5, 7
    es.variableParameters = [vp]
    fire = codec._to_opendis(Fire(EntityId(1, 2, 3), EntityId(0, 0, 0), EntityId(1, 2, 4), (1, 2, 9),
                                  (1.5, 2.5, 3.5), munition()))
    det = codec._to_opendis(Detonation(EntityId(1, 2, 3), EntityId(4, 5, 6), EntityId(1, 2, 4), (1, 2, 9),
                                       (1.5, 2.5, 3.5), munition(), enums.DET_NONE))
    for p in (es, fire, det):
        buf, ours = io.BytesIO(), PackingOutputStream()
        p.serialize(DataOutputStream(buf))
        p.serialize(ours)
        data = ours.getvalue()
        assert data == buf.getvalue() and len(data) > 90
        a, b = type(p)(), type(p)()
        a.parse(DataInputStream(io.BytesIO(data)))
        b.parse(UnpackingInputStream(data))
        assert codec._from_opendis(p.pduType, a, codec.peek_header(data)) == \
            codec._from_opendis(p.pduType, b, codec.peek_header(data))
        with pytest.raises(struct.error):
            type(p)().parse(UnpackingInputStream(data[:-3]))  # short: as opendis's stream fails


def test_bundled_pdus_split_by_their_lengths():
    """PDU bundling: several PDUs in one datagram are read back to back by each header's length."""
    es = codec.encode(entity_state_pdu())
    fire = codec.encode(Fire(EntityId(1, 2, 3), EntityId(0, 0, 0), EntityId(1, 2, 4), (1, 2, 9), (0, 0, 0), munition()))
    kinds = [type(p).__name__ for p in codec.decode(es + fire + es)]
    assert kinds == ["EntityState", "Fire", "EntityState"]


@pytest.mark.parametrize("mangle, reason", [
    (lambda b: b[:11], "truncated"),
    (lambda b: b[:100], "truncated"),  # header says 144
    (lambda b: b[:8] + struct.pack(">H", 100) + b[10:100], "truncated"),  # a 100-byte ES cannot hold its fields
    (lambda b: b[:2] + bytes([26]) + b[3:], "unknown_type"),  # Signal PDU: not ours
    (lambda b: b[:3] + bytes([2]) + b[4:], "malformed"),  # family 2 for an Entity State
    (lambda b: bytes([1]) + b[1:], "malformed"),  # protocol version 1
    (lambda b: b[:8] + struct.pack(">H", 4) + b[10:], "malformed"),  # length below a header
    (lambda b: b[:19] + bytes([1]) + b[20:], "malformed"),  # claims a variable parameter that is absent
    (lambda b: b[:48] + struct.pack(">d", float("nan")) + b[56:], "malformed"),
    (lambda b: b * 60, "oversized"),  # 8640 bytes > MAX_PDU_SIZE 8192
])
def test_bad_datagrams_raise_decode_error_with_reason(mangle, reason):
    good = codec.encode(entity_state_pdu())
    with pytest.raises(codec.DecodeError) as err:
        codec.decode(mangle(good))
    assert err.value.reason == reason


def test_marking_is_ascii_eleven_characters():
    """6.2.29: 11 characters; longer ids are cut, non-ASCII becomes '?'."""
    pdu = entity_state_pdu()
    pdu.marking = "HELO-ÄRGER-123456"
    (back,) = codec.decode(codec.encode(pdu))
    assert back.marking == "HELO-?RGER-"


def test_encode_rejects_out_of_range_fields():
    pdu = entity_state_pdu()
    pdu.entity_id = EntityId(70000, 1, 1)
    with pytest.raises(ValueError):
        codec.encode(pdu)


def test_timestamps_count_2_to_the_31_units_per_hour():
    """6.2.88: seconds past the hour in units of 3600/2^31 s in bits 31-1, bit 0 = absolute."""
    assert timestamp.encode(0.0) == 0
    assert timestamp.encode(1800.0, absolute=True) == (1 << 30 << 1) | 1
    assert timestamp.encode(3600.0 + 12.5) == timestamp.encode(12.5)  # only the part past the hour
    secs, absolute = timestamp.decode(timestamp.encode(1234.56789, absolute=True))
    assert absolute and secs == pytest.approx(1234.56789, abs=2e-6)
    assert timestamp.decode(timestamp.encode(1234.0))[1] is False
    assert 0 <= timestamp.absolute_now() < 1 << 32


def test_class_table_matches_siso_ref_010():
    """Our classes on DIS: entity types from SISO-REF-010, ships RPW, air and missile RVW, the fighter hostile."""
    c = enums.CLASSES
    assert str(c["CG"].entity_type) == "1.3.225.3.1.1.0"
    assert str(c["CV"].entity_type) == "1.3.225.1.1.1.0"
    assert str(c["AOR"].entity_type) == "1.3.225.16.8.1.0"
    assert str(c["HELO"].entity_type) == "1.2.225.22.3.1.0"
    assert str(c["SAM"].entity_type) == "2.1.225.1.27.1.0"
    assert c["AIR"].force == enums.FORCE_OPPOSING and c["AIR"].entity_type.kind == 1 and c["AIR"].entity_type.domain == 2
    assert {c[k].drm for k in ("CG", "CV", "AOR")} == {enums.DRM_RPW}
    assert {c[k].drm for k in ("HELO", "SAM", "AIR")} == {enums.DRM_RVW}
    for name, info in c.items():
        assert enums.guess_class(info.entity_type) == name
    assert enums.guess_class((1, 3, 222, 4, 2, 0, 0)) == "CG"  # a foreign destroyer looks like a combatant
    assert enums.guess_class((1, 2, 826, 20, 1, 0, 0)) == "HELO"
    assert enums.guess_class((3, 1, 225, 1, 0, 0, 0)) == enums.UNKNOWN_CLASS


def test_opendis_unpatched_sends_no_valid_pdu():
    """Why the adapter exists (docs/dis.md): opendis 1.0 instances carry PDU type 0 and fail to serialise."""
    import io

    from opendis import dis7
    from opendis.DataOutputStream import DataOutputStream

    p = dis7.EntityStatePdu()
    assert p.pduType == 0 and p.protocolFamily == 0 and p.length == 0
    with pytest.raises(struct.error):
        p.serialize(DataOutputStream(io.BytesIO()))
    assert np.isclose(timestamp.SECONDS_PER_UNIT, 1.6763806343e-6)
