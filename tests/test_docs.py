"""The documentation's contract: every public name is in the API reference and
has a numpydoc docstring whose Parameters and Returns (or Attributes) sections
are complete and state units; the gallery and guide produce their figures by
running code.

The Sphinx build itself (``sphinx-build -W``) runs in ``.ci/run``; these tests
are the fast part that needs no build.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import pathlib
import re
import types

import pytest

import flexcraft
import flexcraft.plot

numpydoc = pytest.importorskip("numpydoc.docscrape")

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"

# A unit, or a word saying the quantity has none. Units are written as in the
# docstrings: SI symbols with · and ², or "per" forms.
_UNIT = re.compile(
    r"(?<![\w/])("
    r"rad(/s²?)?|s²?|kg(·m²?)?|m|N·m(·s)?(/rad)?(²)?|N·m·s/rad|J|Hz|deg|"
    r"1/√\(kg·m²\)|rad/\(N·m\)|\(rad/s\)\^\w+"
    r")(?![\w/])"
    r"|dimensionless|relative|ratio|fraction|count|number of|index|indices|"
    r"\bseed\b|\bbool\b|\bint\b|\bstr\b|\bdtype\b"
)
# Types that carry a physical or numeric quantity, hence a unit to state.
_QUANTITY = re.compile(r"\b(float|complex|ndarray|array_like|array)\b")
# Not a quantity: matplotlib objects.
_NOT_QUANTITY = re.compile(r"\bAxes\b|\bFigure\b")
# Quantities that are dimensionless by definition, by their documented name:
# excitability coefficients (k = J L², docs/theory.rst section 4) and what is built from
# them, ratios, tolerances, filter gains and trigger levels of normalised
# signals, the 0/1 input matrix C of the Lagrange model.
DIMENSIONLESS = {
    "k", "mechanism_k", "k_error", "k_min", "rigid_gain", "chi", "chi_reduced",
    "threshold", "cluster_tol", "mac", "mac_min", "precision", "rtol", "gain",
    "on", "off", "input",
}


def _public() -> list[tuple[str, object]]:
    """(name, object) of flexcraft.__all__, flexcraft.plot.__all__, and the
    __all__ of the public modules listed there (flexcraft.control, ...)."""
    out = []
    for prefix, mod in (("flexcraft", flexcraft), ("flexcraft.plot", flexcraft.plot)):
        for name in mod.__all__:
            obj = getattr(mod, name)
            out.append((f"{prefix}.{name}", obj))
            if isinstance(obj, types.ModuleType):
                out += [(f"{obj.__name__}.{m}", getattr(obj, m)) for m in obj.__all__]
    return out


PUBLIC = _public()
CALLABLES = [(n, o) for n, o in PUBLIC if not isinstance(o, types.ModuleType)]


def _directives() -> dict[str, list[tuple[str, str]]]:
    """Targets of the autodoc directives of docs/api/*.rst, by directive, with
    the options text that follows each."""
    found: dict[str, list[tuple[str, str]]] = {}
    pattern = re.compile(r"^\.\. auto(\w+):: (\S+)\n((?:   :.*\n)*)", re.M)
    for page in sorted((DOCS / "api").glob("*.rst")):
        for kind, target, options in pattern.findall(page.read_text(encoding="utf-8")):
            found.setdefault(kind, []).append((target, options))
    return found


def _documented_objects() -> list[object]:
    """Objects the API reference documents: auto{function,class,exception}
    targets, and the __all__ members of automodule targets with :members:
    (less :exclude-members:)."""
    objs = []
    for kind, entries in _directives().items():
        for target, options in entries:
            modname, _, attr = target.rpartition(".")
            if kind == "module":
                mod = __import__(target, fromlist=["_"])
                objs.append(mod)
                if ":members:" in options:
                    excluded = re.search(r":exclude-members: (.*)", options)
                    skip = {s.strip() for s in excluded.group(1).split(",")} if excluded else set()
                    objs += [getattr(mod, m) for m in mod.__all__ if m not in skip]
            else:
                objs.append(getattr(__import__(modname, fromlist=["_"]), attr))
    return objs


@pytest.mark.parametrize("name,obj", PUBLIC, ids=[n for n, _ in PUBLIC])
def test_public_name_is_in_the_api_reference(name, obj):
    documented = _documented_objects()
    assert any(obj is d for d in documented), f"{name} is not documented in docs/api/*.rst"


def test_api_reference_documents_only_existing_names():
    # Every directive target imports (autodoc would warn, and -W fail, otherwise)
    # and the pages reference no object twice (a duplicate-description warning).
    objs = _documented_objects()
    ids = [id(o) for o in objs if not isinstance(o, types.ModuleType)]
    assert len(ids) == len(set(ids)), "an object is documented twice in docs/api"


def _signature_params(obj) -> list[str]:
    target = obj.__init__ if inspect.isclass(obj) else obj
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):
        return []
    names = []
    for p in sig.parameters.values():
        if p.name in ("self", "cls"):
            continue
        prefix = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "")
        names.append(prefix + p.name)
    return names


def _entries(section) -> dict[str, tuple[str, str]]:
    """name -> (type, description) of a numpydoc section; 'a, b : t' gives two."""
    out = {}
    for p in section:
        for n in p.name.split(","):
            out[n.strip()] = (p.type, " ".join(p.desc))
    return out


def _doc(obj):
    if inspect.isclass(obj):
        return numpydoc.ClassDoc(obj, config={"show_class_members": False})
    return numpydoc.FunctionDoc(obj)


def _returns_value(obj) -> bool:
    """Whether a function returns something: its annotation is not None."""
    ann = inspect.signature(obj).return_annotation
    return ann not in (None, "None")


def _missing_units(where: str, entries: dict[str, tuple[str, str]]) -> list[str]:
    bad = []
    for name, (typ, desc) in entries.items():
        if name in DIMENSIONLESS or _NOT_QUANTITY.search(typ):
            continue
        if _QUANTITY.search(typ) and not (_UNIT.search(typ) or _UNIT.search(desc)):
            bad.append(f"{where} {name!r} ({typ}): no unit, and not said to be dimensionless")
    return bad


def docstring_problems(obj) -> list[str]:
    """What a public name's docstring lacks against the numpydoc contract."""
    if not inspect.getdoc(obj):
        return ["no docstring"]
    doc = _doc(obj)
    problems = []
    if inspect.isclass(obj) and issubclass(obj, BaseException):
        # Only an exception with its own constructor has parameters to document.
        owner = next(c for c in obj.__mro__ if "__init__" in vars(c))
        if owner.__module__ != "builtins" and owner.__module__.startswith("flexcraft"):
            params = _entries(doc["Parameters"])
            problems += [f"parameter {p!r} not documented" for p in _signature_params(obj) if p not in params]
        return problems
    if inspect.isclass(obj) and dataclasses.is_dataclass(obj) and not _has_init_parameters(doc):
        # A result class: its fields are its Attributes (inherited ones may be
        # documented by the base class).
        attrs = {}
        for cls in reversed(obj.__mro__):
            if dataclasses.is_dataclass(cls) and cls.__doc__:
                attrs.update(_entries(_doc(cls)["Attributes"]))
        if not attrs:
            problems.append("no Attributes section (a result class lists its fields)")
        fields = [f.name for f in dataclasses.fields(obj) if not f.name.startswith("_")]
        problems += [f"field {f!r} not in Attributes" for f in fields if f not in attrs]
        problems += _missing_units("attribute", _entries(doc["Attributes"]))
        return problems
    params = _entries(doc["Parameters"])
    wanted = _signature_params(obj)
    if wanted and not params:
        problems.append("no Parameters section")
    problems += [f"parameter {p!r} not documented" for p in wanted if p not in params]
    problems += [f"documented parameter {p!r} is not in the signature" for p in params if p not in wanted
                 and "*" + p not in wanted and "**" + p not in wanted]
    problems += _missing_units("parameter", params)
    if not inspect.isclass(obj) and _returns_value(obj):
        returns = doc["Returns"] or doc["Yields"]
        if not returns:
            problems.append("no Returns section")
        problems += _missing_units("return", {r.name or r.type: (r.type, " ".join(r.desc)) for r in returns})
    return problems


def _has_init_parameters(doc) -> bool:
    """A class documented by its constructor's Parameters (the control laws)."""
    return bool(doc["Parameters"])


# Docstrings of other modules that do not meet the contract yet, reported to
# their owners. Strict: when one is fixed its test passes, and the XPASS fails
# until the name is removed here, so the list cannot go stale.
KNOWN_GAPS: dict[str, str] = {}


def _cases():
    for name, obj in CALLABLES:
        marks = [pytest.mark.xfail(strict=True, reason=KNOWN_GAPS[name])] if name in KNOWN_GAPS else []
        yield pytest.param(name, obj, id=name, marks=marks)


def test_known_gaps_are_public_names():
    assert set(KNOWN_GAPS) <= {n for n, _ in CALLABLES}


@pytest.mark.parametrize("name,obj", list(_cases()))
def test_public_docstring_follows_numpydoc(name, obj):
    problems = docstring_problems(obj)
    assert not problems, f"{name}:\n  " + "\n  ".join(problems)


def test_checker_catches_a_bad_docstring():
    # The checker itself: a function missing a parameter, a unit and Returns.
    def bad(omega, f):
        """Something.

        Parameters
        ----------
        omega : (n,) ndarray
            Frequencies.
        """
        return omega * f

    problems = docstring_problems(bad)
    assert "parameter 'f' not documented" in problems
    assert "no Returns section" in problems
    assert any("'omega'" in p and "no unit" in p for p in problems)

    def good(omega: float, f: float = 1.0) -> float:
        """Something.

        Parameters
        ----------
        omega : float, rad/s
        f : float
            Control acceleration, rad/s².

        Returns
        -------
        float, rad
        """
        return omega * f

    assert docstring_problems(good) == []


GALLERY = sorted((DOCS / "gallery").glob("plot_*.py"))


@pytest.mark.parametrize("script", GALLERY, ids=[p.name for p in GALLERY])
def test_gallery_script_draws_with_code(script):
    # A gallery figure is produced by running the script: it calls a figure
    # function and reads no stored image.
    source = script.read_text(encoding="utf-8")
    tree = ast.parse(source)
    assert ast.get_docstring(tree), f"{script.name} needs a title docstring for sphinx-gallery"
    assert re.search(r"\bplot\.\w+\(|\.plot\(|\.subplots\(", source)
    assert not re.search(r"imread|\.png['\"]|\.jpg['\"]|\.svg['\"]", source)


def test_gallery_regenerates_the_papers_figures():
    # Figures 5-9, the classification chart and a reduction study.
    text = " ".join(p.read_text(encoding="utf-8") for p in GALLERY)
    for fig in ("Fig. 5", "Fig. 6", "Fig. 7", "Fig. 8", "Fig. 9"):
        assert fig in text, f"no gallery script regenerates the paper's {fig}"
    assert "classification_chart" in text
    assert "reduce(" in text


def test_docs_store_no_images():
    images = [p for p in DOCS.rglob("*") if p.suffix.lower() in (".png", ".jpg", ".jpeg", ".gif", ".svg")
              and "_build" not in p.parts and "auto_gallery" not in p.parts]
    assert images == []


# -- docs/architecture.md names only what exists ------------------------------------

ARCHITECTURE = DOCS / "architecture.md"
_SPAN = re.compile(r"`([^`\n]+)`")
# A MyST role ({doc}`theory`): its target is not code.
_ROLE = re.compile(r"\{[\w:-]+\}`[^`\n]*`")
# A repository path: a slash, no spaces or call syntax; `<kind>` stands for any name.
_REPO_PATH = re.compile(r"^[\w.<>-]+(/[\w.<>-]*)+$")
_NAME = re.compile(r"^[A-Za-z_]\w*((::|\.)[A-Za-z_]\w*)?$")


def _defines(source: str, name: str) -> bool:
    """Whether Rust or Python ``source`` defines ``name`` (``Type::method`` and
    ``Class.method``: the type and the method)."""
    *owner, last = re.split(r"::|\.", name)
    patterns = [
        rf"\b(fn|struct|enum|trait|const|static|type|mod)\s+{last}\b",
        rf"(?m)^\s*(async\s+)?(def|class)\s+{last}\b",
        rf"(?m)^{last}\s*[:=]",
    ]
    if owner:
        patterns = [p for p in patterns if "fn" in p or "def" in p]
        if not re.search(rf"\b(struct|enum|impl(<[^>]*>)?|class)\s+{owner[0]}\b", source):
            return False
    return any(re.search(p, source) for p in patterns)


def architecture_problems(text: str) -> list[str]:
    """Paths in backticks that do not exist; in a table row, names in backticks
    after a file's path that the file does not define."""
    problems = []
    for number, line in enumerate(text.splitlines(), 1):
        current = None
        for span in _SPAN.findall(_ROLE.sub("", line)):
            if _REPO_PATH.match(span):
                exists = (ROOT / span.split("<")[0]).exists()
                if not exists:
                    problems.append(f"line {number}: `{span}` does not exist")
                current = ROOT / span if exists and "<" not in span and (ROOT / span).is_file() else None
            elif current is not None and line.startswith("|") and _NAME.match(span):
                if not _defines(current.read_text(encoding="utf-8"), span):
                    problems.append(f"line {number}: `{span}` is not defined in {current.relative_to(ROOT)}")
    return problems


def test_architecture_names_only_existing_paths_and_functions():
    text = ARCHITECTURE.read_text(encoding="utf-8")
    assert len({s for s in _SPAN.findall(_ROLE.sub("", text)) if _REPO_PATH.match(s)}) > 50
    problems = architecture_problems(text)
    assert not problems, "docs/architecture.md:\n  " + "\n  ".join(problems)


def test_contributing_names_only_existing_paths():
    problems = architecture_problems((ROOT / "CONTRIBUTING.md").read_text(encoding="utf-8"))
    assert not problems, "CONTRIBUTING.md:\n  " + "\n  ".join(problems)


def test_architecture_checker_catches_a_moved_file_and_a_renamed_function():
    bad = ("See `rust/core/src/no_such.rs`.\n"
           "| x | `rust/core/src/modal.rs` `ModalSolution::compute` `no_such_fn` `Nowhere::axis` |\n"
           "| y | `python/flexcraft/lfs.py` `classify` `K_THRESHOLD` `missing` |\n")
    assert architecture_problems(bad) == [
        "line 1: `rust/core/src/no_such.rs` does not exist",
        "line 2: `no_such_fn` is not defined in rust/core/src/modal.rs",
        "line 2: `Nowhere::axis` is not defined in rust/core/src/modal.rs",
        "line 3: `missing` is not defined in python/flexcraft/lfs.py",
    ]


def test_architecture_is_in_the_toctree():
    assert re.search(r"(?m)^   architecture$", (DOCS / "index.rst").read_text(encoding="utf-8"))
