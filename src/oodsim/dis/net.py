"""UDP sockets for DIS: loopback broadcast by default, multicast by option, loopback only.

Several processes on one machine share a port: receivers set SO_REUSEADDR + SO_REUSEPORT and bind
to the broadcast (or multicast group) address itself, so each gets a copy of every datagram and
nothing off this host is listened to.  Senders set SO_BROADCAST; multicast goes out on 127.0.0.1.
"""

from __future__ import annotations

import ipaddress
import os
import socket

from ..errors import UserError

DEFAULT_ADDRESS = "127.255.255.255"
DEFAULT_PORT = 3000
LOOPBACK_IF = "127.0.0.1"
RECV_BUFFER = 8 << 20  # asked for; the kernel caps it at net.core.rmem_max (and doubles that)


def check_address(address: str, what: str = "--dis-address") -> ipaddress.IPv4Address:
    """An IPv4 address on 127.0.0.0/8 or a multicast group (224.0.0.0/4); UserError otherwise."""
    try:
        ip = ipaddress.IPv4Address(address)
    except ValueError:
        raise UserError(f"{what}: {address!r} is not an IPv4 address (e.g. 127.255.255.255)") from None
    if not (ip.is_loopback or ip.is_multicast):
        raise UserError(f"{what}: {address} is neither on 127.0.0.0/8 nor multicast; oodsim keeps DIS on this host")
    return ip


def check_port(port: int, what: str = "--dis-port") -> int:
    if not 1 <= int(port) <= 65535:
        raise UserError(f"{what}: {port} is not a UDP port (1-65535)")
    return int(port)


def default_application() -> int:
    """An application number (1-65534) unlikely to clash between processes on one host: from the pid."""
    return os.getpid() % 65534 + 1


def sender(address: str = DEFAULT_ADDRESS, port: int = DEFAULT_PORT) -> tuple[socket.socket, tuple[str, int]]:
    """A UDP socket that may broadcast/multicast on loopback, and the destination to send to."""
    ip = check_address(address)
    port = check_port(port)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
    if ip.is_multicast:
        s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton(LOOPBACK_IF))
        s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
        s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)  # never leaves the host
    s.bind((LOOPBACK_IF, 0))
    return s, (str(ip), port)


def receiver(address: str = DEFAULT_ADDRESS, port: int = DEFAULT_PORT) -> socket.socket:
    """A non-blocking UDP socket that hears every datagram sent to address:port on this host."""
    ip = check_address(address)
    port = check_port(port)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
    try:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, RECV_BUFFER)
        s.bind((str(ip), port))
        if ip.is_multicast:
            s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, ip.packed + socket.inet_aton(LOOPBACK_IF))
    except OSError as exc:
        s.close()
        raise UserError(f"--dis-address {ip} --dis-port {port}: cannot listen ({exc.strerror})") from None
    s.setblocking(False)
    return s
