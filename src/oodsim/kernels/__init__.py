"""Compiled kernels: the decorators every numba kernel of oodsim is made with.

``kernel`` is ``numba.njit`` with numba's IEEE error model (inf/nan on division, as numpy) and an
on-disk cache that cannot go stale (kernels/cache.py): it is keyed on the sources of the kernel and
of every kernel it calls, so editing any of them, in any file, recompiles what depends on it.
``row_kernel`` is the same, inlined into its callers (a per-row helper of a big loop: a call passing
arrays costs their reference counting, more than a row's arithmetic).  No fastmath anywhere:
contracting a * b + c into a fused multiply-add would change the last bits of the results.
"""

from __future__ import annotations

import numba

from .cache import DependencyCache, dependencies, dependency_stamp

__all__ = ["DependencyCache", "dependencies", "dependency_stamp", "jit", "kernel", "row_kernel"]


def jit(function=None, **options):
    """numba.njit(**options) with the dependency-keyed cache, as ``@jit`` or ``@jit(...)``."""
    if options.pop("cache", True) is not True:
        raise ValueError("oodsim.kernels.jit always caches; use numba.njit for an uncached kernel")

    def decorate(f):
        dispatcher = numba.njit(**options)(f)
        dispatcher._cache = DependencyCache(dispatcher.py_func)  # what numba's enable_caching sets
        return dispatcher

    return decorate if function is None else decorate(function)


def _with(**options):
    return lambda f: jit(f, **options)


kernel = _with(error_model="numpy")
row_kernel = _with(error_model="numpy", inline="always")
