"""The package's import graph: no circles, and the I/O layer imports nothing above it.

Every ``import`` of a cedex module counts, the ones inside functions too (a lazy import
hides a circle, it does not remove it).
"""

from __future__ import annotations

import ast
from pathlib import Path

import cedex

ROOT = Path(cedex.__file__).parent
#: what cedex.io may import besides itself: modules that import no other cedex module
GROUND_FLOOR = {"cedex", "cedex.errors", "cedex.human_parts", "cedex.digest"}


def _module_name(path: Path, root: Path) -> str:
    rel = path.relative_to(root.parent).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """module -> the cedex modules it imports (``from .x import name`` of a submodule counts as that submodule)."""
    files = {_module_name(p, root): p for p in root.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for mod, path in files.items():
        package = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
        deps: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:  # relative: up level - 1 packages from the module's own
                    base = ".".join(package[: len(package) - node.level + 1] + ([node.module] if node.module else []))
                else:
                    base = node.module or ""
                for a in node.names:
                    deps.add(f"{base}.{a.name}" if f"{base}.{a.name}" in files else base)
            elif isinstance(node, ast.Import):
                deps.update(a.name for a in node.names)
        graph[mod] = {d for d in deps if d in files and d != mod}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_cycle_finder_finds_a_constructed_circle():
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert cycles(g) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_relative_imports_resolve(tmp_path):
    pkg = tmp_path / "cedex"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "top.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("from . import leaf\n")
    (pkg / "sub" / "leaf.py").write_text("def f():\n    from ..top import x\n    from .other import y\n")
    (pkg / "sub" / "other.py").write_text("from cedex.sub.leaf import f\n")
    g = import_graph(pkg)
    assert g["cedex.sub"] == {"cedex.sub.leaf"}
    assert g["cedex.sub.leaf"] == {"cedex.top", "cedex.sub.other"}
    assert cycles(g) == [["cedex.sub.leaf", "cedex.sub.other"]]


def test_no_import_circles():
    assert cycles(import_graph()) == []


def test_io_imports_nothing_above_it():
    """Stage files are read and written by cedex.io; it must not reach up into the stages that use it."""
    bad = {m: sorted(d for d in deps if not d.startswith("cedex.io") and d not in GROUND_FLOOR)
           for m, deps in import_graph().items() if m.startswith("cedex.io")}
    assert {m: d for m, d in bad.items() if d} == {}
