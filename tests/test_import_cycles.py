"""No import cycles inside the bifurc package.

Every module's imports (module level and inside functions, as a lazy import
still makes the two modules depend on each other) are read with :mod:`ast`;
the graph of ``bifurc`` modules must be acyclic. A relative import of a
package (``from . import x``) counts as an import of ``x`` when ``x`` is a
submodule, else of the package's ``__init__``.
"""
from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx

import bifurc

ROOT = Path(bifurc.__file__).resolve().parent

#: Edges known to close a cycle outside core's files, each with the reason (see the report).
KNOWN = set()


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules():
    return {_module_name(p): p for p in ROOT.rglob("*.py")}


def _resolve(mod: str, is_pkg: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = mod.split(".") if is_pkg else mod.split(".")[:-1]
    base = base[:len(base) - (node.level - 1)] if node.level > 1 else base
    return ".".join(base + ([node.module] if node.module else []))


def import_graph() -> nx.DiGraph:
    """Directed graph: an edge a -> b when module a imports module b (both inside bifurc)."""
    mods = _modules()
    g = nx.DiGraph()
    g.add_nodes_from(mods)

    def target(name):
        # the deepest module of the dotted name that exists (``a.b.func`` -> ``a.b``)
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name or None

    for mod, path in mods.items():
        tree = ast.parse(path.read_text(), str(path))
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(mod, is_pkg, node)
                names = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names]
            for name in names:
                t = target(name)
                if t and t != mod:
                    g.add_edge(mod, t)
    return g


def test_graph_sees_known_edges():
    # the parser sees a function-level import and a package-level relative import
    g = import_graph()
    assert g.has_edge("bifurc", "bifurc.integrate")
    assert g.has_edge("bifurc.maps", "bifurc.maps.iterate")


def test_no_import_cycles():
    g = import_graph()
    g.remove_edges_from(KNOWN)
    cycles = list(nx.simple_cycles(g))
    assert not cycles, "import cycles inside bifurc:\n" + "\n".join(
        " -> ".join(c + [c[0]]) for c in sorted(cycles, key=len)[:20])
