"""The Rust crates' modules form layers: no two modules reach each other through
``crate::`` or ``super::`` paths (``use`` lines, qualified calls and doc links
alike), so each can be read, tested and changed with only the modules below it
in mind. A module and its own submodules may name each other (a parent
re-exports, a child uses its parent's types)."""

from __future__ import annotations

import graphlib
import re
from pathlib import Path

import pytest

RUST = Path(__file__).resolve().parents[1] / "rust"
_PATH = re.compile(r"\b(crate|super)::(?:\{([^}]*)\}|(\w+(?:::\w+)*))")

Module = tuple[str, ...]


def _modules(src: Path) -> dict[Module, Path]:
    """Every module of the crate at ``src`` (as its path, ``("phase", "kernel")``) → its file."""
    found = {}
    for file in src.rglob("*.rs"):
        parts = file.relative_to(src).with_suffix("").parts
        parts = parts[:-1] if parts[-1] == "mod" else parts
        if parts != ("lib",):
            found[parts] = file
    return found


def module_graph(src: Path) -> dict[str, set[str]]:
    """Each module of the crate at ``src`` → the modules its file names, each path
    resolved to the deepest module it reaches (``crate::{a, b::c}`` names a and
    b::c; ``super::x`` in ``m/y.rs`` names m::x), leaving out the module's own
    ancestors and descendants."""
    modules = _modules(src)
    graph: dict[str, set[str]] = {}
    for module, file in sorted(modules.items()):
        named = graph.setdefault("::".join(module), set())
        for head, group, single in _PATH.findall(file.read_text(encoding="utf-8")):
            base = [] if head == "crate" else list(module[:-1])
            for path in [single] if single else [p.strip() for p in group.split(",")]:
                full = base + path.split("::")
                target = next((tuple(full[:k]) for k in range(len(full), 0, -1) if tuple(full[:k]) in modules), None)
                if target and target[: len(module)] != module and module[: len(target)] != target:
                    named.add("::".join(target))
    return graph


@pytest.mark.parametrize("crate", ["core", "py"])
def test_crate_modules_are_acyclic(crate: str) -> None:
    graph = module_graph(RUST / crate / "src")
    assert len(graph) > 8
    try:
        tuple(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as err:
        pytest.fail(f"modules of rust/{crate} reach each other: {' -> '.join(err.args[1])}")


def test_the_scan_sees_a_cycle(tmp_path: Path) -> None:
    """The scan finds ties in every form it claims to read, and leaves out a
    module's own submodules."""
    (tmp_path / "a.rs").write_text("use crate::{b::x::Y, error};\n")
    (tmp_path / "error.rs").write_text("")
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "mod.rs").write_text("//! See [`crate::b::x`].\n")
    (tmp_path / "b" / "x.rs").write_text("use super::w::f;\n")
    (tmp_path / "b" / "w.rs").write_text("fn f() { crate::a::g() }\n")
    graph = module_graph(tmp_path)
    assert graph == {"a": {"b::x", "error"}, "error": set(), "b": set(), "b::x": {"b::w"}, "b::w": {"a"}}
    with pytest.raises(graphlib.CycleError):
        tuple(graphlib.TopologicalSorter(graph).static_order())
