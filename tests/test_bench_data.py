"""The Rust benches read flat copies of the bundled examples: keep them current."""

from __future__ import annotations

import pathlib
import sys

import pytest

import flexcraft

BENCHES = pathlib.Path(__file__).resolve().parents[1] / "benches"
sys.path.insert(0, str(BENCHES))
from flat_format import flat_text  # noqa: E402


@pytest.mark.parametrize("name", flexcraft.examples.names())
def test_bench_data_matches_the_example(name):
    stored = (BENCHES / "data" / f"{name}.flat").read_text()
    assert stored == flat_text(flexcraft.examples.load(name)), "run python benches/flat_format.py"
