"""The native handle of a spacecraft (`Spacecraft.native()`, `_core.Craft`): built
once and cached, a translation override copied from it, pickled as its arrays,
and the same numbers as a handle built afresh from the flat description."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import flexcraft
from flexcraft import ModelError, _core


@pytest.fixture
def sc():
    return flexcraft.examples.load("geo_comsat")


def fresh(sc, translation):
    flat = sc.flatten()
    return _core.Craft(translation, list(flat.kinds), flat.offsets, flat.params)


def test_the_handle_is_built_once_per_translation_and_cached_on_the_spacecraft(sc):
    own = sc.native()
    assert sc.native() is own and sc.native(sc.translation) is own
    assert own.translation == sc.translation == "free"
    locked = sc.native("locked")
    assert locked is not own and sc.native("locked") is locked and locked.translation == "locked"
    assert own.with_translation("free") is own


def test_a_translation_override_gives_what_a_handle_built_with_it_gives(sc):
    for translation in ("free", "locked"):
        a = _core.modal(sc.native(translation))
        b = _core.modal(fresh(sc, translation))
        np.testing.assert_array_equal(a["omega"], b["omega"])
        np.testing.assert_array_equal(a["axis_k"], b["axis_k"])
    # The override changes the model: the locked hub has three rigid coordinates fewer.
    assert _core.lagrange_model(sc.native("locked"))["n_rigid"] == 3
    assert _core.lagrange_model(sc.native("free"))["n_rigid"] == 6


def test_a_modified_copy_has_its_own_handle(sc):
    heavier = sc.with_values({"hub.inertia[2][2]": 2 * sc.hub.inertia[2][2]})
    assert heavier.native() is not sc.native()
    assert _core.modal(heavier.native())["axis_inertia"][2] > _core.modal(sc.native())["axis_inertia"][2]


def test_the_handle_pickles_and_copies_with_its_spacecraft(sc):
    own = sc.native("locked")
    for back in (pickle.loads(pickle.dumps(own)), copy.deepcopy(own), pickle.loads(pickle.dumps(sc)).native("locked")):
        assert back.translation == "locked"
        np.testing.assert_array_equal(_core.modal(back)["omega"], _core.modal(own)["omega"])


def test_the_handle_is_immutable_and_a_bad_translation_names_the_field(sc):
    with pytest.raises(AttributeError):
        sc.native().translation = "locked"  # type: ignore[misc]
    with pytest.raises(ModelError, match="translation: must be 'free' or 'locked', got 'pinned'"):
        sc.native("pinned")
    with pytest.raises(ModelError, match="translation"):
        sc.native().with_translation("pinned")
    flat = sc.flatten()
    with pytest.raises(ModelError, match="offsets"):
        _core.Craft("free", list(flat.kinds), flat.offsets[:-1], flat.params)
