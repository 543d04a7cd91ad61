"""Byte streams for opendis's `serialize` and `parse`, with the methods of its DataOutputStream and
DataInputStream (big-endian, IEEE 1278.1 6.1.4) but cheaper per field.

opendis writes and reads a PDU one field at a time, and its streams pay a `struct.pack` and a
`BytesIO.write` (or a read and an unpack) for each: an Entity State PDU has about ninety fields, and
that was most of its ~60 us encode and decode.  `PackingOutputStream` only notes each field's format
and value and packs them all in one call; `UnpackingInputStream` unpacks each field in place from the
datagram.  opendis still decides every field, its order and its type: the bytes are the same
(tests/test_dis_codec.py compares them with opendis's own streams).
"""

from __future__ import annotations

import struct

from opendis.DataInputStream import DataInputStream
from opendis.DataOutputStream import DataOutputStream

_PACKERS: dict[str, struct.Struct] = {}


class PackingOutputStream(DataOutputStream):
    """Collects the fields opendis writes; `getvalue()` packs them (struct.error for a field out of
    its range, as opendis's stream raises)."""

    def __init__(self):  # (no underlying stream)
        self.fmt: list[str] = []
        self.values: list = []

    def getvalue(self) -> bytes:
        fmt = "".join(self.fmt)
        packer = _PACKERS.get(fmt)
        if packer is None:
            packer = _PACKERS[fmt] = struct.Struct(">" + fmt)
        return packer.pack(*self.values)

    def write_boolean(self, val) -> None:
        self.fmt.append("?")
        self.values.append(val)

    def write_byte(self, val) -> None:
        self.fmt.append("b")
        self.values.append(val)

    def write_unsigned_byte(self, val) -> None:
        self.fmt.append("B")
        self.values.append(val)

    def write_char(self, val) -> None:
        self.fmt.append("H")
        self.values.append(ord(val))

    def write_double(self, val) -> None:
        self.fmt.append("d")
        self.values.append(val)

    def write_float(self, val) -> None:
        self.fmt.append("f")
        self.values.append(val)

    def write_short(self, val) -> None:
        self.fmt.append("h")
        self.values.append(val)

    def write_unsigned_short(self, val) -> None:
        self.fmt.append("H")
        self.values.append(val)

    def write_long(self, val) -> None:
        self.fmt.append("q")
        self.values.append(val)

    def write_int(self, val) -> None:
        self.fmt.append("i")
        self.values.append(val)

    def write_unsigned_int(self, val) -> None:
        self.fmt.append("I")
        self.values.append(val)

    def write_utf(self, string: bytes) -> None:
        self.fmt.append(f"H{len(string)}s")
        self.values += (len(string), string)


_BOOL, _I8, _U8, _U16, _F64, _F32, _I16, _I64, _I32, _U32 = (struct.Struct(">" + c).unpack_from
                                                          for c in "?bBHdfhqiI")


class UnpackingInputStream(DataInputStream):
    """Reads the fields opendis asks for straight out of `data` (struct.error past its end, as
    opendis's stream raises)."""

    def __init__(self, data: bytes):  # (no underlying stream)
        self.data = data
        self.pos = 0

    def read_boolean(self) -> bool:
        v = _BOOL(self.data, self.pos)[0]
        self.pos += 1
        return v

    def read_byte(self) -> int:
        v = _I8(self.data, self.pos)[0]
        self.pos += 1
        return v

    def read_unsigned_byte(self) -> int:
        v = _U8(self.data, self.pos)[0]
        self.pos += 1
        return v

    def read_char(self) -> str:
        v = _U16(self.data, self.pos)[0]
        self.pos += 2
        return chr(v)

    def read_double(self) -> float:
        v = _F64(self.data, self.pos)[0]
        self.pos += 8
        return v

    def read_float(self) -> float:
        v = _F32(self.data, self.pos)[0]
        self.pos += 4
        return v

    def read_short(self) -> int:
        v = _I16(self.data, self.pos)[0]
        self.pos += 2
        return v

    def read_unsigned_short(self) -> int:
        v = _U16(self.data, self.pos)[0]
        self.pos += 2
        return v

    def read_long(self) -> int:
        v = _I64(self.data, self.pos)[0]
        self.pos += 8
        return v

    def read_int(self) -> int:
        v = _I32(self.data, self.pos)[0]
        self.pos += 4
        return v

    def read_unsigned_int(self) -> int:
        v = _U32(self.data, self.pos)[0]
        self.pos += 4
        return v

    def read_utf(self) -> bytes:
        n = _U16(self.data, self.pos)[0]
        self.pos += 2
        out = bytes(self.data[self.pos:self.pos + n])
        if len(out) != n:
            raise struct.error(f"read_utf needs {n} bytes, {len(out)} remain")
        self.pos += n
        return out
