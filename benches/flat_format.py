"""Write the bundled examples as flat descriptions for the Rust benches.

The criterion benches run without Python, so they read each example's flat
description (what ``Spacecraft.flatten()`` hands the core) from a plain text
file: the first line is the translation, then one line per element, its kind
followed by its parameters. ``tests/test_bench_data.py`` fails when these files
fall behind the examples. Regenerate with ``python benches/flat_format.py``.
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


def main() -> None:
    DATA.mkdir(exist_ok=True)
    for name in flexcraft.examples.names():
        (DATA / f"{name}.flat").write_text(flat_text(flexcraft.examples.load(name)))
        print(f"wrote {DATA / f'{name}.flat'}")


if __name__ == "__main__":
    main()
