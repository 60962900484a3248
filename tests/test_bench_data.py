"""The Rust benches read flat copies of the bundled examples and of their own craft: keep them current."""

from __future__ import annotations

import pathlib
import sys

import pytest


BENCHES = pathlib.Path(__file__).resolve().parents[1] / "benches"
sys.path.insert(0, str(BENCHES))
from flat_format import bench_craft, flat_text  # noqa: E402

CRAFT = bench_craft()


@pytest.mark.parametrize("name", sorted(CRAFT))
def test_bench_data_matches_the_example(name):
    stored = (BENCHES / "data" / f"{name}.flat").read_text()
    assert stored == flat_text(CRAFT[name]), "run python benches/flat_format.py"
