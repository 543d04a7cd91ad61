"""numba's on-disk cache, keyed on every source a compiled kernel depends on.

numba's own ``cache=True`` stamps a kernel's cache with its own file only, yet the machine code it
saves holds the code of every kernel it calls and the values of the globals they read.  Edit a
kernel in another file, or a constant it reads, and the caller goes on loading the old code.  Here
the stamp is a hash over the kernel's dependency closure: the files of the kernel and of every
kernel (or intrinsic) it calls, directly or not, and the values of the globals they read.  Whatever
changes in that closure makes the stamp differ, and numba recompiles and overwrites its index.

The stamp is computed when the kernel is first loaded or compiled (all its callees exist by then),
not when it is decorated.  Files go where numba puts them (``__pycache__`` beside the source, or
``NUMBA_CACHE_DIR``).
"""

from __future__ import annotations

import enum
import hashlib
import inspect
import os
import types
from functools import lru_cache

import numpy as np
from numba.core import caching
from numba.core import types as nbtypes
from numba.core.dispatcher import Dispatcher
from numba.extending import _Intrinsic


def dependency_stamp(py_func) -> str:
    """Hex digest of the sources and global values of py_func and of everything it calls, in order."""
    files, values = dependencies(py_func)
    h = hashlib.sha256()
    for path in sorted(files):
        h.update(path.encode() + b"\0" + _file_digest(path))
    for key in sorted(values):
        h.update(repr((key, values[key])).encode())
    return h.hexdigest()


def dependencies(py_func) -> tuple[set[str], dict]:
    """The files of py_func and of every kernel and intrinsic it calls, directly or not, and the
    fingerprints of the other globals they read, by qualified name."""
    files, values = set(), {}
    seen, todo = set(), [py_func]
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        files.add(inspect.getfile(f))
        for key, v in _globals_read(f):
            if isinstance(v, Dispatcher):
                todo.append(v.py_func)
            elif isinstance(v, _Intrinsic):
                files.add(inspect.getfile(v._defn))
            else:
                values[key] = _fingerprint(v)
    return files, values


def _globals_read(f):
    """(qualified name, value) of the globals and closure cells f's code can read, one attribute
    deep into modules (``geometry.contacts_kernel``); modules themselves are not values."""
    names = _code_names(f.__code__)
    g = f.__globals__
    found = []
    for name in names:
        if name in g:
            v = g[name]
            if isinstance(v, types.ModuleType):
                d = vars(v)  # (not getattr: a module's __getattr__ may warn)
                found += [(f"{v.__name__}.{a}", d[a]) for a in names
                          if a in d and not isinstance(d[a], types.ModuleType)]
            else:
                found.append((f"{f.__module__}.{name}", v))
    for k, cell in enumerate(f.__closure__ or ()):
        found.append((f"{f.__qualname__}.<cell {k}>", cell.cell_contents))
    return found


def _code_names(code) -> list[str]:
    """Names the code object and the code objects nested in it refer to, sorted."""
    names = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            names.update(_code_names(c))
    return sorted(names)


def _fingerprint(v):
    """What numba freezes of a global it reads, as a comparable value (numbers exactly, arrays by content)."""
    if isinstance(v, np.ndarray):
        return (v.dtype.str, v.shape, hashlib.sha256(np.ascontiguousarray(v).tobytes()).hexdigest())
    if isinstance(v, (bool, int, float, complex, str, bytes, type(None), np.generic)):
        return repr(v)
    if isinstance(v, (enum.Enum, nbtypes.Type)):
        return repr(v) if isinstance(v, enum.Enum) else str(v)
    if isinstance(v, tuple):
        return tuple(_fingerprint(x) for x in v)
    if isinstance(v, type):
        return (v.__module__, v.__qualname__, getattr(v, "_fields", None))
    return type(v).__qualname__  # a function, a numba type ...: its identity is its code, hashed with its file


@lru_cache(maxsize=None)
def _file_digest_at(path, mtime_ns, size):
    with open(path, "rb") as fh:
        return hashlib.sha256(fh.read()).digest()


def _file_digest(path) -> bytes:
    """sha256 of a file's bytes (re-read when its mtime or size changes)."""
    st = os.stat(path)
    return _file_digest_at(path, st.st_mtime_ns, st.st_size)


class _DependencyStamp:
    """Locator mixin: the source stamp is dependency_stamp of the kernel, not its file's hash."""

    def __init__(self, py_func, py_file):
        super().__init__(py_func, py_file)
        self._py_func = py_func

    def get_source_stamp(self):
        return dependency_stamp(self._py_func)


class _UserDirLocator(_DependencyStamp, caching.UserProvidedCacheLocator):
    """NUMBA_CACHE_DIR when set."""


class _InTreeLocator(_DependencyStamp, caching.InTreeCacheLocator):
    """``__pycache__`` beside the source."""


class _UserWideLocator(_DependencyStamp, caching.UserWideCacheLocator):
    """The user's cache directory, when the source tree is read-only."""


class _Impl(caching.CompileResultCacheImpl):
    _locator_classes = [_UserDirLocator, _InTreeLocator, _UserWideLocator]


class _Cache(caching.FunctionCache):
    _impl_class = _Impl


class DependencyCache:
    """A dispatcher's cache, made on first use: by then every kernel the function calls is defined."""

    def __init__(self, py_func):
        self._py_func = py_func
        self._cache = None

    def _get(self) -> _Cache:
        if self._cache is None:
            self._cache = _Cache(self._py_func)
        return self._cache

    def load_overload(self, sig, target_context):
        return self._get().load_overload(sig, target_context)

    def save_overload(self, sig, data):
        self._get().save_overload(sig, data)

    def enable(self):
        self._get().enable()

    def disable(self):
        self._get().disable()

    def flush(self):
        self._get().flush()

    @property
    def cache_path(self):
        return self._get().cache_path
