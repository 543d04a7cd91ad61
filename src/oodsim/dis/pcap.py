"""PDU streams on disk as classic pcap files (raw IPv4/UDP), so Wireshark/tshark read them too.

Format: libpcap 2.4 (https://www.tcpdump.org/manpages/pcap-savefile.5.html), link type
LINKTYPE_IPV4 (228); each record is an IPv4 header (RFC 791) + UDP header (RFC 768) + one datagram.
The reader also accepts Ethernet (1) and Linux cooked (113) captures.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import BinaryIO, Iterator

from ..errors import UserError

MAGIC_US = 0xA1B2C3D4
LINKTYPE_ETHERNET, LINKTYPE_SLL, LINKTYPE_IPV4 = 1, 113, 228
SNAPLEN = 65535
_GLOBAL = struct.Struct("<IHHiIII")
_RECORD = struct.Struct("<IIII")


def _checksum(data: bytes) -> int:
    """Internet checksum (RFC 1071)."""
    if len(data) % 2:
        data += b"\0"
    s = sum(struct.unpack(f"!{len(data) // 2}H", data))
    while s >> 16:
        s = (s & 0xFFFF) + (s >> 16)
    return ~s & 0xFFFF


def ipv4_udp(payload: bytes, src: tuple[str, int], dst: tuple[str, int], ident: int = 0) -> bytes:
    """An IPv4 packet carrying one UDP datagram (UDP checksum 0 = none, allowed over IPv4)."""
    s, d = bytes(map(int, src[0].split("."))), bytes(map(int, dst[0].split(".")))
    udp = struct.pack("!HHHH", src[1], dst[1], 8 + len(payload), 0) + payload
    hdr = struct.pack("!BBHHHBBH4s4s", 0x45, 0, 20 + len(udp), ident & 0xFFFF, 0x4000, 64, 17, 0, s, d)
    hdr = hdr[:10] + struct.pack("!H", _checksum(hdr)) + hdr[12:]
    return hdr + udp


class Writer:
    """Append datagrams with their (wall-clock) receive times to a pcap file."""

    def __init__(self, path: str | Path):
        try:
            self._f: BinaryIO = open(path, "wb")
        except OSError as exc:
            raise UserError(f"{path}: cannot write ({exc.strerror})") from None
        self._f.write(_GLOBAL.pack(MAGIC_US, 2, 4, 0, 0, SNAPLEN, LINKTYPE_IPV4))
        self.count = 0

    def write(self, t: float, payload: bytes, src=("127.0.0.1", 3000), dst=("127.255.255.255", 3000)) -> None:
        pkt = ipv4_udp(payload, src, dst, self.count)
        sec = int(t)
        self._f.write(_RECORD.pack(sec, int(round((t - sec) * 1e6)) % 1000000, len(pkt), len(pkt)) + pkt)
        self.count += 1

    def close(self) -> None:
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def read(path: str | Path) -> Iterator[tuple[float, bytes, tuple[str, int]]]:
    """(time s, UDP payload, (dst address, dst port)) for each UDP/IPv4 packet of a pcap file."""
    try:
        f = open(path, "rb")
    except OSError as exc:
        raise UserError(f"{path}: cannot read ({exc.strerror})") from None
    with f:
        head = f.read(_GLOBAL.size)
        if len(head) < _GLOBAL.size:
            raise UserError(f"{path}: not a pcap file (too short)")
        magic = struct.unpack("<I", head[:4])[0]
        if magic in (MAGIC_US, 0xA1B23C4D):
            endian = "<"
        elif magic in (0xD4C3B2A1, 0x4D3CB2A1):
            endian = ">"
        else:
            raise UserError(f"{path}: not a pcap file (magic {magic:#010x}; pcapng is not supported)")
        nano = magic in (0xA1B23C4D, 0x4D3CB2A1)
        linktype = struct.unpack(endian + "I", head[20:24])[0] & 0xFFFF
        rec = struct.Struct(endian + "IIII")
        while True:
            r = f.read(rec.size)
            if len(r) < rec.size:
                return
            sec, frac, incl, _orig = rec.unpack(r)
            pkt = f.read(incl)
            if len(pkt) < incl:
                return
            got = _udp_payload(linktype, pkt)
            if got is not None:
                yield sec + frac * (1e-9 if nano else 1e-6), got[0], got[1]


def _udp_payload(linktype: int, pkt: bytes):
    if linktype == LINKTYPE_ETHERNET:
        if len(pkt) < 14 or pkt[12:14] != b"\x08\x00":
            return None
        pkt = pkt[14:]
    elif linktype == LINKTYPE_SLL:
        if len(pkt) < 16 or pkt[14:16] != b"\x08\x00":
            return None
        pkt = pkt[16:]
    elif linktype not in (LINKTYPE_IPV4, 101):  # 101 = LINKTYPE_RAW
        return None
    if len(pkt) < 28 or pkt[0] >> 4 != 4 or pkt[9] != 17:
        return None
    ihl = (pkt[0] & 0x0F) * 4
    dst = ".".join(str(b) for b in pkt[16:20])
    _sport, dport, ulen = struct.unpack("!HHH", pkt[ihl:ihl + 6])
    return pkt[ihl + 8:ihl + max(ulen, 8)], (dst, dport)
