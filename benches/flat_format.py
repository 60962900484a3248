"""Write the bundled examples as flat descriptions for the Rust benches.

The criterion benches run without Python, so they read each example's flat
description (what ``Spacecraft.flatten()`` hands the core) from a plain text
file: the first line is the translation, then one line per element, its kind
followed by its parameters. The benches' own craft (``data/*.toml``) are written
the same way. ``tests/test_bench_data.py`` fails when these files fall behind
the examples. Regenerate with ``python benches/flat_format.py``.
"""

from __future__ import annotations

import pathlib

import flexcraft

DATA = pathlib.Path(__file__).with_name("data")


def flat_text(sc: flexcraft.Spacecraft) -> str:
    """The flat description of ``sc`` in the benches' text format."""
    flat = sc.flatten()
    lines = [flat.translation]
    for j, kind in enumerate(flat.kinds):
        lines.append(" ".join([kind, *(repr(float(v)) for v in flat.block(j))]))
    return "\n".join(lines) + "\n"


def bench_craft() -> dict[str, flexcraft.Spacecraft]:
    """The bundled examples and the benches' own craft (``data/*.toml``), by name."""
    craft = {name: flexcraft.examples.load(name) for name in flexcraft.examples.names()}
    craft.update({path.stem: flexcraft.load(path) for path in sorted(DATA.glob("*.toml"))})
    return craft


def main() -> None:
    DATA.mkdir(exist_ok=True)
    for name, sc in bench_craft().items():
        (DATA / f"{name}.flat").write_text(flat_text(sc))
        print(f"wrote {DATA / f'{name}.flat'}")


if __name__ == "__main__":
    main()
