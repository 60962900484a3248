"""The package's import structure, read from the source with ``ast``: for the
whole package, no private name imported from a public module and no
import cycle (imports inside functions count; those under ``if TYPE_CHECKING:``,
which never run, do not)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "python" / "flexcraft"
PACKAGE = "flexcraft"


def _modules() -> dict[str, Path]:
    """Dotted name → file of every module of the package (a package by its ``__init__``,
    the native extension by its stub)."""
    out = {}
    for path in sorted(ROOT.rglob("*.py")) + sorted(ROOT.rglob("*.pyi")):
        parts = (PACKAGE, *path.relative_to(ROOT).with_suffix("").parts)
        out.setdefault(".".join(parts[:-1] if parts[-1] == "__init__" else parts), path)
    return out


MODULES = _modules()


def _executed(tree: ast.AST) -> list[ast.AST]:
    """Every node of ``tree`` but those under ``if TYPE_CHECKING:`` (imports for annotations, never run)."""
    out: list[ast.AST] = []
    todo = [tree]
    while todo:
        node = todo.pop()
        out.append(node)
        for child in ast.iter_child_nodes(node):
            test = child.test if isinstance(child, ast.If) else None
            if isinstance(test, ast.Name) and test.id == "TYPE_CHECKING" or \
                    isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING":
                todo.extend(child.orelse)
            else:
                todo.append(child)
    return out


def _imports(name: str) -> list[tuple[str, str | None]]:
    """(module imported, name taken from it or None) of every import in module ``name``,
    at any depth, resolved to the package's modules (others left out)."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: list[tuple[str, str | None]] = []
    for node in _executed(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(a.name, None) for a in node.names if a.name in MODULES]
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")
            base = base[: len(base) - node.level + 1] if node.level else []
            origin = ".".join(base + ([node.module] if node.module else []))
            for a in node.names:
                sub = f"{origin}.{a.name}"
                if sub in MODULES:  # a submodule: importing it runs that module, not its package's body
                    found.append((sub, None))
                elif origin in MODULES:
                    found.append((origin, a.name))
    return found


def _public(module: str) -> bool:
    return not any(part.startswith("_") for part in module.split("."))


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), or of one importing itself."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1 or v in graph[v]:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


GRAPH = {m: {target for target, _ in _imports(m)} for m in MODULES}


def test_the_walk_finds_the_imports_it_checks():
    # A check that reads no imports would pass vacuously.
    assert ("flexcraft._sweep", "sweep_spec") in _imports("flexcraft.portrait")
    assert "flexcraft._core" in GRAPH["flexcraft.portrait"]
    assert "flexcraft.portrait" in GRAPH["flexcraft"]
    assert _cycles({"a": {"b"}, "b": {"a"}, "c": {"a"}}) == [["a", "b"]]
    assert _cycles({"a": {"a"}, "b": set()}) == [["a"]]
    hidden = ast.parse("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import a\nelse:\n    import b\n")
    assert [n.names[0].name for n in _executed(hidden) if isinstance(n, ast.Import)] == ["b"]
    assert not _public("flexcraft._plots.base") and _public("flexcraft.portrait") and not _private("__version__")


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")  # a dunder (``__version__``) is public


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_private_name_is_imported_from_a_public_module(module):
    taken = [f"{origin}.{name}" for origin, name in _imports(module)
             if name is not None and _private(name) and _public(origin)]
    assert not taken, f"{module} imports private names {taken}: move them to a private module both import"


def test_no_import_cycle_in_the_package():
    cycles = _cycles(GRAPH)
    assert not cycles, f"import cycles (imports inside functions count): {cycles}"
