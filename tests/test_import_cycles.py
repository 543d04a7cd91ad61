"""The benchmark, kernels and sensing packages import one another without cycles (lazy imports included)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import oodsim

ROOT = Path(oodsim.__file__).parent


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def import_graph() -> dict[str, set[str]]:
    """oodsim module -> the oodsim modules it imports anywhere in its body (function-level too)."""
    modules = {_module_name(p): p for p in ROOT.rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        found = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = package
                for _ in range(node.level - 1):
                    base = base.rpartition(".")[0]
                target = (f"{base}.{node.module}" if node.module else base) if node.level else node.module
                for alias in node.names:  # `from . import x` names a module x, else the module itself
                    sub = f"{target}.{alias.name}"
                    found.add(sub if sub in modules else target)
            elif isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
        graph[name] = {m for m in found if m in modules and m != name}
    return graph


def cycle_through(graph: dict[str, set[str]], start: str) -> list[str] | None:
    """A path start -> ... -> start in graph, or None."""
    stack, seen = [(start, [start])], set()
    while stack:
        node, path = stack.pop()
        for nxt in graph.get(node, ()):
            if nxt == start:
                return path + [start]
            if nxt not in seen:
                seen.add(nxt)
                stack.append((nxt, path + [nxt]))
    return None


def test_graph_sees_lazy_imports():
    """The graph holds a function-level import (benchmark.command imports multiprocess inside run)."""
    assert "oodsim.benchmark.multiprocess" in import_graph()["oodsim.benchmark.command"]


@pytest.mark.parametrize("package", ["oodsim.benchmark", "oodsim.kernels", "oodsim.sensing"])
def test_no_import_cycle(package):
    graph = import_graph()
    cycles = [c for m in sorted(graph) if m.startswith(package) and (c := cycle_through(graph, m))]
    assert not cycles, cycles[0]
