"""Slot writes and fact assertions from compiled code straight into CLIPS's C API.

A decision cycle of a big fleet rewrites a few hundred facts.  Done from Python, each changed
slot costs two cffi crossings (CreateFloat, FMPutSlot) and each fact two more (FMSetFact,
FMModify), plus the loop around them.  `FactWriter.write` makes the same calls from one numba kernel:
the C functions are reached through their addresses (looked up in the library clipspy has loaded),
so the compiled kernel can be cached on disk (no address is baked into it).  CLIPS 6.4 API:
`FactModifierError FMSetFact(FactModifier *, Fact *)`, `PutSlotError FMPutSlotFloat(FactModifier *, const char *,
double)`, `Fact *FMModify(FactModifier *)`; `FactWriter.assert_rows` likewise asserts new facts
through `FBPutSlotCLIPSLexeme`, `FBPutSlotFloat` and `FBAssert` (symbols made once and retained)
(clips.h, Advanced Programming Guide sections 4.5-4.6).

A wrong signature would crash the process, so `usable()` first checks, once per process, that
clipspy is a release these signatures were written for, that its library has every function and
declares the ones it exposes as expected, and that a fact asserted, modified and read back through
this path equals clipspy's own; if not, the engine writes through clipspy, with a warning.
"""

from __future__ import annotations

import ctypes
import importlib.metadata
import warnings

import clips
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from .clipsapi import ffi as _ffi, lib as _lib, release

try:
    from clips import _clips
except ImportError:  # pragma: no cover - other clipspy layouts: the engine writes through Python
    _clips = None
_C_FUNCTIONS = ("FMSetFact", "FMPutSlotFloat", "FMModify", "FBPutSlotCLIPSLexeme", "FBPutSlotFloat", "FBAssert")
_WALK_FUNCTIONS = ("GetNextFactInTemplate", "GetFactSlot")
_SO = None
CLIPSPY_VERSIONS = ("1.0.",)  # clipspy releases (CLIPS 6.4) whose C functions have the signatures used here
_DECLARED = {  # the prototypes clipspy's cffi module declares, as the kernels below call them
    "FMSetFact": "FactModifierError(*)(struct factModifier *, struct fact *)",
    "FMModify": "struct fact *(*)(struct factModifier *)",
    "FBAssert": "struct fact *(*)(struct factBuilder *)",
    "GetNextFactInTemplate": "struct fact *(*)(struct deftemplate *, struct fact *)",
    "GetFactSlot": "GetSlotError(*)(struct fact *, char *, struct clipsValue *)",
}
_UNCHECKED = object()
_PROBLEM = _UNCHECKED  # check()'s answer, once per process


def _so():
    """clipspy's C library through ctypes (dlopen hands back the one already loaded)."""
    global _SO
    if _SO is None:
        _SO = ctypes.CDLL(_clips.__file__)
        _SO.RetainLexeme.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
        _SO.RetainLexeme.restype = None
    return _SO


_I64 = ir.IntType(64)


@intrinsic
def _call2(typingctx, fn, a, b):
    """fn(a, b) for FMSetFact: two pointers, returning an int enum (0: no error)."""
    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(32), [_I64, _I64])
        res = builder.call(builder.inttoptr(args[0], fnty.as_pointer()), [args[1], args[2]])
        return builder.sext(res, _I64)
    return types.int64(types.int64, types.int64, types.int64), codegen


@intrinsic
def _call_put(typingctx, fn, a, b, v):
    """fn(a, b, v) for FMPutSlotFloat: two pointers and a double, returning an int enum (0: no error)."""
    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(32), [_I64, _I64, ir.DoubleType()])
        res = builder.call(builder.inttoptr(args[0], fnty.as_pointer()), [args[1], args[2], args[3]])
        return builder.sext(res, _I64)
    return types.int64(types.int64, types.int64, types.int64, types.float64), codegen


@intrinsic
def _call_put_ptr(typingctx, fn, a, b, c):
    """fn(a, b, c) for FBPutSlotCLIPSLexeme: three pointers, returning an int enum (0: no error)."""
    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(32), [_I64, _I64, _I64])
        res = builder.call(builder.inttoptr(args[0], fnty.as_pointer()), [args[1], args[2], args[3]])
        return builder.sext(res, _I64)
    return types.int64(types.int64, types.int64, types.int64, types.int64), codegen


@intrinsic
def _call2p(typingctx, fn, a, b):
    """fn(a, b) for GetNextFactInTemplate: two pointers, returning a pointer."""
    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(_I64, [_I64, _I64])
        return builder.call(builder.inttoptr(args[0], fnty.as_pointer()), [args[1], args[2]])
    return types.int64(types.int64, types.int64, types.int64), codegen


@intrinsic
def _call1(typingctx, fn, a):
    """fn(a) for a C function taking one pointer and returning a pointer (FMModify, FBAssert)."""
    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(_I64, [_I64])
        return builder.call(builder.inttoptr(args[0], fnty.as_pointer()), [args[1]])
    return types.int64(types.int64, types.int64), codegen


@njit(cache=True)
def _write_numbers(fns, mod, facts, names, cells, k, num):
    """Modify fact facts[r] for each run of cells (row * k + column, in row order) with num[r, c]
    in slot names[c]; returns the facts written, or -(1 + row) for the row CLIPS refused."""
    n = cells.shape[0]
    i = 0
    written = 0
    while i < n:
        r = cells[i] // k
        if _call2(fns[0], mod, facts[r]) != 0:
            return -(1 + r)
        while i < n and cells[i] // k == r:
            c = cells[i] - r * k
            if _call_put(fns[1], mod, names[c], num[r, c]) != 0:
                return -(1 + r)
            i += 1
        if _call1(fns[2], mod) == 0:
            return -(1 + r)
        written += 1
    return written


@njit(cache=True)
def _assert_rows(fns, fb, lex_names, lex, num_names, num, out):
    """Assert one fact per row through fact builder fb: symbol slots lex_names[c] = lex[r, c]
    (retained CLIPSLexeme pointers), numbers num_names[c] = num[r, c]; out[r] = the Fact pointer.
    Returns the rows asserted, or -(1 + row) for the row CLIPS refused."""
    for r in range(num.shape[0]):
        for c in range(lex_names.shape[0]):
            if _call_put_ptr(fns[3], fb, lex_names[c], lex[r, c]) != 0:
                return -(1 + r)
        for c in range(num_names.shape[0]):
            if _call_put(fns[4], fb, num_names[c], num[r, c]) != 0:
                return -(1 + r)
        out[r] = _call1(fns[5], fb)
        if out[r] == 0:
            return -(1 + r)
    return num.shape[0]


@njit(cache=True)
def _pair_codes(fns, templates, own_name, other_name, lexemes, index, n, value, out):
    """out[:m] = index[i] * n + index[j] for every fact of `templates` (Deftemplate pointers) whose
    own and other slots hold lexemes[i] and lexemes[j] (sorted pointers; `index`: their ship rows);
    returns m, or -1 when `out` is too short.  `value` is the CLIPSValue GetFactSlot fills in."""
    at = value.ctypes.data
    nl = lexemes.shape[0]
    m = 0
    for t in range(templates.shape[0]):
        f = _call2p(fns[0], templates[t], 0)
        while f != 0:
            if _call_put_ptr(fns[1], f, own_name, at) == 0:
                i = np.searchsorted(lexemes, value[0])
                if i < nl and lexemes[i] == value[0] and _call_put_ptr(fns[1], f, other_name, at) == 0:
                    j = np.searchsorted(lexemes, value[0])
                    if j < nl and lexemes[j] == value[0]:
                        if m == out.shape[0]:
                            return -1
                        out[m] = index[i] * n + index[j]
                        m += 1
            f = _call2p(fns[0], templates[t], f)
    return m


def address(cdata) -> int:
    """A cffi pointer as an integer."""
    return int(_ffi.cast("intptr_t", cdata))


class FactWriter:
    """Writes the numeric slots of one template's facts from changed cells (see `write`), and
    asserts its new facts (`assert_rows`); `usable()` says whether it may be used here."""

    def __init__(self, env, modifier, builder, lexeme_slots: list[bytes], slot_names: list[bytes]):
        so = _so()
        self.fns = np.array([ctypes.cast(getattr(so, f), ctypes.c_void_p).value for f in _C_FUNCTIONS], dtype=np.int64)
        self.env, self.mod, self.fb = env, address(modifier), address(builder)
        self._names = [_ffi.new("char[]", s) for s in slot_names + lexeme_slots]  # kept alive while we write
        ptrs = [address(s) for s in self._names]
        self.names = np.array(ptrs[:len(slot_names)], dtype=np.int64)
        self.lex_names = np.array(ptrs[len(slot_names):], dtype=np.int64)
        self._lexemes: dict[str, int] = {}

    def lexeme(self, text: str) -> int:
        """The CLIPS symbol `text` (made once and retained for the environment's life)."""
        p = self._lexemes.get(text)
        if p is None:
            lex = _lib.CreateSymbol(self.env, text.encode())
            _so().RetainLexeme(address(self.env), address(lex))
            p = self._lexemes[text] = address(lex)
        return p

    def assert_rows(self, lexemes: list[tuple], num: np.ndarray) -> np.ndarray:
        """Assert one fact per row (symbol slots from `lexemes`' strings, numbers from `num`); their
        Fact pointers.  RuntimeError naming the row when CLIPS refuses one."""
        lex = np.array([[self.lexeme(v) for v in row] for row in lexemes], dtype=np.int64).reshape(
            len(lexemes), len(self.lex_names))
        out = np.zeros(len(lexemes), dtype=np.int64)
        done = _assert_rows(self.fns, self.fb, self.lex_names, lex, self.names,
                            np.ascontiguousarray(num, dtype=float).reshape(len(lexemes), len(self.names)), out)
        if done < 0:
            raise RuntimeError(f"CLIPS could not assert a fact for {lexemes[-done - 1]}")
        return out

    def write(self, facts: np.ndarray, cells: np.ndarray, num: np.ndarray) -> int:
        """Modify facts (C pointers, one per row of num) in the slots of `cells`; returns the facts
        written, or -(1 + row) for a row CLIPS refused."""
        return _write_numbers(self.fns, self.mod, facts, self.names, cells, num.shape[1], num)

    @staticmethod
    def load() -> None:
        """Compile (or load from the cache) the kernel now, not in the first decision cycle."""
        if _lib is not None:
            none = np.zeros(0, dtype=np.int64)
            _write_numbers(np.zeros(6, dtype=np.int64), 0, none, none, none, 1, np.zeros((0, 1)))
            _assert_rows(np.zeros(6, dtype=np.int64), 0, none, np.zeros((0, 0), dtype=np.int64), none,
                         np.zeros((0, 0)), none)
            _pair_codes(np.zeros(2, dtype=np.int64), none, 0, 0, none, none, 1, np.zeros(2, dtype=np.int64), none)


class PairReader:
    """The (own, other) pairs that facts of some templates name, read from compiled code: as the
    codes own * n + other of a frame's ship list (GetNextFactInTemplate, GetFactSlot; APG 4.4)."""

    def __init__(self, env, writer: FactWriter, templates: tuple[str, ...]):
        so = _so()
        self.fns = np.array([ctypes.cast(getattr(so, f), ctypes.c_void_p).value for f in _WALK_FUNCTIONS],
                            dtype=np.int64)
        found = [_lib.FindDeftemplate(env, t.encode()) for t in templates]
        self.templates = np.array([address(t) for t in found if t != _ffi.NULL], dtype=np.int64)
        self._names = [_ffi.new("char[]", b"own"), _ffi.new("char[]", b"other")]
        self.own_name, self.other_name = (address(s) for s in self._names)
        self.writer = writer  # its retained symbols: a pointer stays the id's while we hold it
        self.value = np.zeros(2, dtype=np.int64)
        self.out = np.empty(1024, dtype=np.int64)
        self._space, self._lexemes, self._index = None, None, None

    def codes(self, space) -> np.ndarray:
        """Sorted unique codes of the pairs whose both ships are in `space` (a sequence of ids)."""
        if space is not self._space:
            ptrs = np.array([self.writer.lexeme(str(i)) for i in space], dtype=np.int64)
            order = np.argsort(ptrs, kind="stable")
            self._space, self._lexemes, self._index = space, ptrs[order], order.astype(np.int64)
        while True:
            m = _pair_codes(self.fns, self.templates, self.own_name, self.other_name, self._lexemes,
                            self._index, len(space), self.value, self.out)
            if m >= 0:
                return np.unique(self.out[:m])
            self.out = np.empty(2 * self.out.shape[0], dtype=np.int64)


class NativePathWarning(RuntimeWarning):
    """The compiled fact writer failed its start-up check; facts go through clipspy instead."""


def _clipspy_version() -> str:
    try:
        return importlib.metadata.version("clipspy")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - an unpackaged clipspy
        return str(getattr(clips, "__version__", "?"))


def check() -> str | None:
    """Why the compiled path must not be used with this clipspy (None: it may)."""
    if _lib is None:
        return "clipspy has no cffi module"
    version = _clipspy_version()
    if not version.startswith(CLIPSPY_VERSIONS):
        return f"clipspy {version}; the compiled fact writer knows {', '.join(v + 'x' for v in CLIPSPY_VERSIONS)}"
    so = _so()
    missing = [f for f in _C_FUNCTIONS + _WALK_FUNCTIONS + ("RetainLexeme",) if not hasattr(so, f)]
    if missing:
        return f"clipspy's CLIPS library has no {missing[0]}"
    for name, proto in _DECLARED.items():
        fn = getattr(_lib, name, None)
        declared = None if fn is None else _ffi.typeof(fn).cname
        if declared != proto:
            return f"clipspy declares {name} as {declared}, not {proto}"
    return _round_trip()


def _round_trip() -> str | None:
    """Assert, modify and read back one fact through the compiled path in a scratch environment; it
    must equal the fact clipspy asserts with the same slots (None), else what differed."""
    env = clips.Environment()
    env.build("(deftemplate oodsim-probe (slot own) (slot other) (slot a) (slot b))")
    cenv = env._env
    mod, fb = _lib.CreateFactModifier(cenv, _ffi.NULL), _lib.CreateFactBuilder(cenv, b"oodsim-probe")
    try:
        writer = FactWriter(cenv, mod, fb, [b"own", b"other"], [b"a", b"b"])
        ptrs = writer.assert_rows([("P-1", "Q-2")], np.array([[1.5, -2.25]]))
        written = writer.write(ptrs, np.array([1], dtype=np.int64), np.array([[1.5, 7.0]]))
        pairs = PairReader(cenv, writer, ("oodsim-probe",)).codes(["P-1", "Q-2"]).tolist()
        env.find_template("oodsim-probe").assert_fact(own=clips.Symbol("P-0"), other=clips.Symbol("Q-2"),
                                                       a=1.5, b=7.0)
        texts = {}
        for f in env.facts():
            texts[str(f["own"])] = str(f).replace("(own P-0)", "(own P-1)")
            release(f)
    except RuntimeError as exc:
        return f"the probe fact failed: {exc}"
    finally:
        _lib.FMDispose(mod)
        _lib.FBDispose(fb)
    if written != 1 or pairs != [1] or texts.get("P-1") != texts.get("P-0"):
        return f"the probe fact read back as {texts.get('P-1')!r} (pairs {pairs}), clipspy's {texts.get('P-0')!r}"
    return None


def usable() -> bool:
    """The compiled path may be used (check() once per process; a NativePathWarning when not)."""
    global _PROBLEM
    if _PROBLEM is _UNCHECKED:
        _PROBLEM = check()
        if _PROBLEM is not None:
            warnings.warn(f"the compiled CLIPS fact writer is off ({_PROBLEM}): facts are written through "
                          "clipspy instead (the same facts, slower)", NativePathWarning, stacklevel=3)
    return _PROBLEM is None
