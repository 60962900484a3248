"""The hand-written stub _core.pyi must describe the native module exactly:
every public function of flexcraft._core is stubbed with its parameter names,
and nothing is stubbed that does not exist."""

from __future__ import annotations

import ast
import inspect
import pathlib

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
