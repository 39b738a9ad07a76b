"""The package's layering (docs/architecture.md): no import cycles, imports point down, modules stay small.

The import graph is read from the source with ``ast`` (module-level and function-level imports alike, since a
deferred import is still a dependency), so the test needs nothing imported.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

SRC = Path(__file__).resolve().parents[1] / "src"
PKG = "cagekit"

# Low to high.  A module may import its own sub-package and any lower layer, never a higher one or a sibling.
LAYERS = [
    {"constants", "errors"},
    {"paths", "progress", "_compile_notice", "report_html"},
    {"geometry", "kinematics"},
    {"energy"},
    {"caging"},
    {"metrics"},
    {"underactuated", "spatial"},
    {"design", "planning", "sim"},
    {"plotting"},
    {"cli"},
]
LAYER = {name: i for i, names in enumerate(LAYERS) for name in names}
MAX_LINES = 400


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted((SRC / PKG).rglob("*.py")):
        name = ".".join(path.relative_to(SRC).with_suffix("").parts)
        out[name.removesuffix(".__init__")] = path
    return out


def _edges(mods: dict[str, Path]) -> dict[str, set[str]]:
    def resolve(name: str) -> str | None:
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name or None

    edges: dict[str, set[str]] = {m: set() for m in mods}
    for m, path in mods.items():
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = m.split(".") if is_pkg else m.split(".")[:-1]
                    parts = parts[: len(parts) - (node.level - 1)]
                    base = ".".join(parts + ([base] if base else []))
                targets = [base] + [f"{base}.{a.name}" for a in node.names]
            else:
                continue
            for t in targets:
                r = resolve(t) if t.split(".")[0] == PKG else None
                # a package importing its own sub-modules (re-exports) is not a dependency on itself
                if r and r != m and not r.startswith(m + "."):
                    edges[m].add(r)
    return edges


MODS = _modules()
EDGES = _edges(MODS)


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    names = sorted(edges)
    idx = {n: i for i, n in enumerate(names)}
    rows = [idx[a] for a in names for b in edges[a]]
    cols = [idx[b] for a in names for b in edges[a]]
    graph = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(names), len(names)))
    _, labels = connected_components(graph, directed=True, connection="strong")
    groups: dict[int, list[str]] = {}
    for n, lab in zip(names, labels):
        groups.setdefault(int(lab), []).append(n)
    return [g for g in groups.values() if len(g) > 1]


def _package(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def test_cycle_detector_finds_a_cycle():
    # the detector itself: a -> b -> c -> a is one strongly connected component, d hangs off it
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles():
    assert _cycles(EDGES) == []


def test_every_package_has_a_layer():
    packages = {_package(m) for m in MODS} - {None, "__main__"}
    assert packages <= set(LAYER), sorted(packages - set(LAYER))


def test_imports_point_down():
    wrong = []
    for m, targets in EDGES.items():
        a = _package(m)
        if a is None or a == "__main__":
            continue
        for t in targets:
            b = _package(t)
            if b is not None and b != a and LAYER[b] >= LAYER[a]:
                wrong.append(f"{m} -> {t}")
    assert wrong == []


@pytest.mark.parametrize("module", sorted(MODS))
def test_module_is_small_or_says_why(module):
    path = MODS[module]
    lines = path.read_text().count("\n")
    if lines <= MAX_LINES:
        return
    doc = ast.get_docstring(ast.parse(path.read_text())) or ""
    assert "Long module:" in doc, f"{path.relative_to(SRC)}: {lines} lines and no 'Long module:' reason"
