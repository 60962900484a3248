"""The hand-written stub _core.pyi must describe the native module exactly:
every public function and class of flexcraft._core is stubbed with its
parameter names, and nothing is stubbed that does not exist."""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import pathlib
import re

import flexcraft._core as core

STUB = pathlib.Path(core.__file__).with_name("_core.pyi")
if not STUB.exists():  # installed non-editable: the stub ships beside the package
    import flexcraft

    STUB = pathlib.Path(flexcraft.__file__).with_name("_core.pyi")


def stub_functions() -> dict[str, list[str]]:
    """Every stubbed function's parameters, and every class's constructor's (without self)."""
    tree = ast.parse(STUB.read_text())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            out[node.name] = [a.arg for a in node.args.args + node.args.kwonlyargs]
        elif isinstance(node, ast.ClassDef):
            init = [f for f in node.body if isinstance(f, ast.FunctionDef) and f.name == "__init__"]
            out[node.name] = [a.arg for a in init[0].args.args[1:] + init[0].args.kwonlyargs] if init else []
    return out


def test_every_native_function_is_stubbed_with_its_parameters():
    native = {n: getattr(core, n) for n in dir(core) if not n.startswith("_") and callable(getattr(core, n))}
    stubs = stub_functions()
    assert set(stubs) == set(native)
    for name, fn in native.items():
        params = list(inspect.signature(fn).parameters)
        assert stubs[name] == params, name


def stub_classes() -> dict[str, dict[str, list[str]]]:
    tree = ast.parse(STUB.read_text())
    return {
        node.name: {f.name: [a.arg for a in f.args.args] for f in node.body if isinstance(f, ast.FunctionDef)}
        for node in tree.body
        if isinstance(node, ast.ClassDef)
    }


def test_every_native_class_is_stubbed_with_its_methods_and_properties():
    native = {n: getattr(core, n) for n in dir(core) if not n.startswith("_") and isinstance(getattr(core, n), type)}
    stubs = stub_classes()
    assert set(stubs) == set(native)
    for name, cls in native.items():
        members = {m for m in vars(cls) if not m.startswith("_")}
        assert set(stubs[name]) - {"__init__"} == members, name
        for m in members:
            if callable(getattr(cls, m)):
                assert stubs[name][m] == list(inspect.signature(getattr(cls, m)).parameters), f"{name}.{m}"


# A `#[derive(FromPyObject)]` struct of the binding, its doc comment naming the
# Python class first: (class, struct body).
_READER = re.compile(r"((?:///[^\n]*\n)+)#\[derive\(FromPyObject\)\]\npub struct \w+(?:<'py>)? \{\n(.*?)\n\}", re.S)


def test_every_object_the_binding_reads_has_exactly_the_attributes_it_reads():
    src = pathlib.Path(__file__).resolve().parents[1] / "rust" / "py" / "src"
    readers = [m for f in sorted(src.glob("*.rs")) for m in _READER.finditer(f.read_text())]
    assert len(readers) >= 8
    for doc, body in (m.groups() for m in readers):
        where = re.match(r"/// `(flexcraft\.[\w.]+)`", doc)
        assert where, f"a FromPyObject struct must name the class it reads first: {doc!r}"
        module, _, name = where.group(1).rpartition(".")
        cls = getattr(importlib.import_module(module), name)
        read = re.findall(r"#\[pyo3\(attribute\)\]\n\s*(?:pub )?(\w+):", body)
        assert read and len(read) == body.count("#[pyo3(attribute)]"), name
        assert set(read) == {f.name for f in dataclasses.fields(cls)}, name
