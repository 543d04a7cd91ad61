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


def _writer(code: str):
    """A write_* method that notes one field of struct format `code`."""
    def write(self, val) -> None:
        self.fmt.append(code)
        self.values.append(val)
    return write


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

    write_boolean, write_byte, write_unsigned_byte = _writer("?"), _writer("b"), _writer("B")
    write_short, write_unsigned_short, write_int = _writer("h"), _writer("H"), _writer("i")
    write_unsigned_int, write_long = _writer("I"), _writer("q")
    write_float, write_double = _writer("f"), _writer("d")

    def write_char(self, val) -> None:
        self.fmt.append("H")
        self.values.append(ord(val))

    def write_utf(self, string: bytes) -> None:
        self.fmt.append(f"H{len(string)}s")
        self.values += (len(string), string)


def _reader(code: str):
    """A read_* method that unpacks one field of struct format `code` where the stream stands."""
    unpack, size = struct.Struct(">" + code).unpack_from, struct.calcsize(">" + code)

    def read(self):
        v = unpack(self.data, self.pos)[0]
        self.pos += size
        return v
    return read


class UnpackingInputStream(DataInputStream):
    """Reads the fields opendis asks for straight out of `data` (struct.error past its end, as
    opendis's stream raises)."""

    def __init__(self, data: bytes):  # (no underlying stream)
        self.data = data
        self.pos = 0

    read_boolean, read_byte, read_unsigned_byte = _reader("?"), _reader("b"), _reader("B")
    read_short, read_unsigned_short, read_int = _reader("h"), _reader("H"), _reader("i")
    read_unsigned_int, read_long = _reader("I"), _reader("q")
    read_float, read_double = _reader("f"), _reader("d")

    def read_char(self) -> str:
        return chr(self.read_unsigned_short())

    def read_utf(self) -> bytes:
        n = self.read_unsigned_short()
        out = bytes(self.data[self.pos:self.pos + n])
        if len(out) != n:
            raise struct.error(f"read_utf needs {n} bytes, {len(out)} remain")
        self.pos += n
        return out
