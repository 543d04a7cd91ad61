"""Compiled scalar angles: units.norm360 and units.norm180 for one value, to call from any kernel.

The one numba definition of each (sensing/geometry, dynamics/ship_kernels.py and dis/kernels.py call
these); the numpy forms for arrays stay in units.py.  Both give numpy's bits: a value already in range
skips the float modulo (~35 ns), which is all the saving.
"""

from __future__ import annotations

from . import kernel

__all__ = ["norm180", "norm360"]


@kernel
def norm360(deg):
    """Degrees to [0, 360): units.norm360 for one value (numpy's floor modulo, then 360 from rounding -> 0).

    On (-360, 720) the modulo is exactly deg, deg + 360 or deg - 360 (the last exact by Sterbenz's
    lemma), and a zero of either sign gives +0, as numpy does; only other values pay for fmod.
    """
    if deg == 0.0:
        return 0.0
    if 0.0 < deg < 360.0:
        return deg
    if -360.0 < deg < 0.0:
        m = deg + 360.0
    elif 360.0 <= deg < 720.0:
        m = deg - 360.0
    else:
        m = deg % 360.0
    return 0.0 if m >= 360.0 else m


@kernel
def norm180(deg):
    """Degrees to [-180, 180): the signed short-way difference (units.norm180 for one value; the same
    bits, without the float modulo when deg + 180 is inside (0, 360))."""
    t = deg + 180.0
    if 0.0 < t < 360.0:
        return t - 180.0
    return t % 360.0 - 180.0
