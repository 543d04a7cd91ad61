"""The kernel cache follows edits in other files: kernel A calls kernel B of another module."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import oodsim
from oodsim.kernels import dependencies, dependency_stamp

SRC = str(Path(oodsim.__file__).resolve().parents[1])

CALLEE = """
{decorator}
def g(x):
    return x * {factor}
"""
CALLER = """
from {callee} import g
from limits import OFFSET
{decorator}
def f(x):
    return g(x) + OFFSET
"""
OURS, PLAIN = "from oodsim.kernels import jit\n@jit", "from numba import njit\n@njit(cache=True)"
PROBE = """
import json, a, a_plain
print(json.dumps([a.f(2.0), a_plain.f(2.0), a.f.stats.cache_hits.get((a.f.signatures[0]), 0)]))
"""


def _write(tmp: Path, factor: float, offset: float) -> None:
    """Modules a -> b (our cache) and a_plain -> b_plain (numba's cache=True); both read limits.OFFSET."""
    (tmp / "b.py").write_text(CALLEE.format(decorator=OURS, factor=factor))
    (tmp / "b_plain.py").write_text(CALLEE.format(decorator=PLAIN, factor=factor))
    (tmp / "a.py").write_text(CALLER.format(decorator=OURS, callee="b"))
    (tmp / "a_plain.py").write_text(CALLER.format(decorator=PLAIN, callee="b_plain"))
    (tmp / "limits.py").write_text(f"OFFSET = {offset}\n")


def _probe(tmp: Path) -> list:
    """f(2.0) through our cache, through numba's, and our cache's hits for f, from a fresh process."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp), SRC]), PYTHONDONTWRITEBYTECODE="1")
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", PROBE], cwd=tmp, env=env, capture_output=True, text=True,
                         timeout=120, check=True)
    return json.loads(out.stdout.splitlines()[-1])


@pytest.mark.slow  # four fresh processes, each compiling
def test_edit_of_a_callee_in_another_file_recompiles_the_caller(tmp_path):
    """numba's cache=True loads the caller's stale machine code (old callee inlined: a_plain keeps
    answering 5.0); ours recompiles on an edited callee body and on an edited constant of another
    module, and loads from disk when nothing changed."""
    _write(tmp_path, factor=2.0, offset=1.0)
    assert _probe(tmp_path)[:2] == [5.0, 5.0]
    assert _probe(tmp_path) == [5.0, 5.0, 1]  # unchanged: loaded from the cache, not compiled again
    _write(tmp_path, factor=30.0, offset=1.0)
    ours, plain, _ = _probe(tmp_path)
    assert ours == 61.0
    assert plain == 5.0  # numba's own cache is stale: what this module exists for
    _write(tmp_path, factor=30.0, offset=7.0)
    assert _probe(tmp_path)[0] == 67.0


def test_dependencies_of_the_fused_cycle_span_the_files_it_calls_into():
    """The fused cycle kernel's closure reaches the sensing, fact-row and fact-layout files and
    freezes their constants; its stamp is the same when computed twice."""
    from oodsim.sim import cycle

    files, values = dependencies(cycle.packed_cycle.py_func)
    names = {Path(f).relative_to(SRC).as_posix() for f in files}
    assert {"oodsim/sim/cycle.py", "oodsim/sim/situation.py", "oodsim/ood/facts.py"} <= names
    assert any(n.startswith("oodsim/sensing/geometry") for n in names)
    assert values["oodsim.sim.cycle._NS"] == repr(cycle._NS)
    assert dependency_stamp(cycle.packed_cycle.py_func) == dependency_stamp(cycle.packed_cycle.py_func)
