"""clipspy's own cffi handles, for the fast path's C calls, and the one workaround its wrappers need.

Every module of ood/ that calls CLIPS's C API through cffi takes `ffi` and `lib` from here; they
are None when clipspy is laid out otherwise, and callers then go through clipspy's Python API.
"""

from __future__ import annotations

import inspect

import clips

try:  # the same calls clipspy's own Python API makes (modify_slots, run ...), without its wrappers
    from clips._clips import ffi, lib
except ImportError:  # pragma: no cover - other clipspy layouts fall back to modify_slots
    ffi = lib = None

# clipspy 1.0.6's Fact.__del__ calls ReleaseFact(env, fact) on a one-argument C function; the
# TypeError is swallowed, so a wrapped fact is never released and leaks once retracted (CLIPS
# then reports "[ENVRNMNT8] Environment data not fully deallocated" on stdout at exit).  We
# release the facts we wrap ourselves when we retract them, and never wrap facts in hot paths.
try:
    MUST_RELEASE = lib is not None and "ReleaseFact(self._env" in inspect.getsource(clips.facts.Fact.__del__)
except (OSError, TypeError, AttributeError):  # pragma: no cover
    MUST_RELEASE = False


def release(fact) -> None:
    """Drop our hold on a wrapped fact that has been (or is being) retracted."""
    if MUST_RELEASE:
        lib.ReleaseFact(fact._fact)
