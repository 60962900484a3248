"""The corpus of bad spacecraft files: each is rejected with the message it announces.

Every file in ``tests/bad_files/`` starts with ``# expect: <ErrorClass>: <fragment>``;
loading it must raise that class of :mod:`flexcraft.errors` with the fragment in
the message.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from flexcraft import errors
from flexcraft.spacecraft import load

BAD_FILES = sorted((Path(__file__).parent / "bad_files").glob("*.toml"))
EXPECT = re.compile(r"# expect: (?P<error>\w+): (?P<fragment>.+)")


def expectation(path: Path) -> tuple[type[Exception], str]:
    first_line = path.read_bytes().split(b"\n", 1)[0].decode("ascii")
    match = EXPECT.fullmatch(first_line.rstrip())
    assert match, f"{path.name}: first line must be '# expect: ErrorClass: message fragment'"
    return getattr(errors, match["error"]), match["fragment"]


def test_the_corpus_is_large_enough():
    assert len(BAD_FILES) >= 20


@pytest.mark.parametrize("path", BAD_FILES, ids=[p.stem for p in BAD_FILES])
def test_bad_file_is_rejected_with_its_message(path):
    error, fragment = expectation(path)
    with pytest.raises(error) as info:
        load(path)
    assert fragment in str(info.value)


def test_syntax_and_encoding_errors_name_the_file():
    for stem in ("toml_syntax", "not_utf8"):
        path = next(p for p in BAD_FILES if p.stem == stem)
        with pytest.raises(errors.ModelError) as info:
            load(path)
        assert info.value.path == str(path)
