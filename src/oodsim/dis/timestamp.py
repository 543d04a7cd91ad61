"""DIS timestamps (IEEE 1278.1-2012 6.2.88): time past the hour in 2^31 units, LSB = absolute flag.

One unit is 3600 / 2^31 s = 1.676 us.  Absolute = synchronised to UTC; relative = the
application's own clock (ours: simulation seconds).
"""

from __future__ import annotations

import time

UNITS_PER_HOUR = 1 << 31
SECONDS_PER_UNIT = 3600.0 / UNITS_PER_HOUR


def encode(seconds: float, absolute: bool = False) -> int:
    """Seconds (any epoch; only the part past the hour counts) to a 32-bit DIS timestamp."""
    units = int((seconds % 3600.0) / SECONDS_PER_UNIT) % UNITS_PER_HOUR
    return (units << 1) | int(bool(absolute))


def decode(ts: int) -> tuple[float, bool]:
    """32-bit DIS timestamp to (seconds past the hour, absolute?)."""
    return (ts >> 1) * SECONDS_PER_UNIT, bool(ts & 1)


def absolute_now() -> int:
    """An absolute timestamp for the current UTC time."""
    return encode(time.time(), absolute=True)
