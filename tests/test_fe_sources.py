"""``craig_bampton`` and ``meffmass`` keys of ``[[modal_appendage]]``, and the
unit and rigid-mass helpers under the Nastran readers."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexcraft import _fe_checks, _fe_units
from flexcraft.effective_mass import effective_mass
from flexcraft.errors import ModelError
from flexcraft.spacecraft import loads

HEAD = """
[hub]
mass = 10.0
inertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
[[modal_appendage]]
attach = [0.5, 0, 0]
"""


@pytest.mark.parametrize("body, path, message", [
    ('craig_bampton = { file = "a.op2", reference = [0, 0, 0] }\nmass = 1.0', "modal_appendage[0].mass",
     "given both inline and by craig_bampton"),
    ('craig_bampton = { file = "a.op2", reference = [0, 0, 0] }\nmeffmass = { file = "a.f06" }',
     "modal_appendage[0].meffmass", "given with craig_bampton"),
    ('craig_bampton = { file = "a.op2", reference = [0, 0, 0] }\nmodes_file = "m.csv"',
     "modal_appendage[0].modes_file", "given both inline and by craig_bampton"),
    ('craig_bampton = { file = "a.op2" }', "modal_appendage[0].craig_bampton.reference", "required"),
    ('craig_bampton = { file = "a.op2", reference = [0, 0, 0], unit = "mm-kg-s" }',
     "modal_appendage[0].craig_bampton.unit", "did you mean 'units'"),
    ('meffmass = "a.f06"', "modal_appendage[0].meffmass", "inline table"),
    ('meffmass = { file = "" }', "modal_appendage[0].meffmass.file", "must be a file name"),
    ('meffmass = { file = "missing.f06" }', "modal_appendage[0].meffmass.file", "no such f06 file"),
])
def test_bad_source_tables_name_their_key(body, path, message):
    with pytest.raises(ModelError, match=message) as err:
        loads(HEAD + body)
    assert err.value.path == path


inertias = st.tuples(*(st.floats(0.01, 10.0) for _ in range(3)), st.floats(-np.pi, np.pi), st.floats(0, np.pi))


@settings(max_examples=50, deadline=None)
@given(mass=st.floats(0.1, 1e3), com=st.tuples(*(st.floats(-5.0, 5.0) for _ in range(3))), shape=inertias)
def test_mass_properties_come_back_from_the_rigid_mass_matrix(mass, com, shape):
    a, b, c, yaw, pitch = shape
    moments = np.sort([a, b, c])
    moments[2] = min(moments[2], moments[0] + moments[1])  # a realizable body
    cz, sz, cy, sy = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    rot = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    inertia = rot @ np.diag(moments) @ rot.T
    cx = _fe_checks.skew(np.array(com))
    m_bb = np.block([[mass * np.eye(3), -mass * cx], [mass * cx, inertia - mass * cx @ cx]])
    m, c_back, i_back = _fe_checks.mass_properties(m_bb, "test")
    assert m == pytest.approx(mass, rel=1e-14)
    np.testing.assert_allclose(c_back, com, atol=1e-12 * (1 + np.abs(com).max()))
    np.testing.assert_allclose(i_back, inertia, atol=1e-11 * (moments[2] + mass * np.dot(com, com)))


@settings(max_examples=50, deadline=None)
@given(units=st.sampled_from(sorted(_fe_units.UNIT_SYSTEMS)), share=st.floats(0.05, 0.95))
def test_effective_mass_percentages_do_not_depend_on_the_unit_system(units, share):
    """A tip mass on a cantilever, in file units, converted: the shares are dimensionless."""
    length, mass_unit = _fe_units.UNIT_SYSTEMS[units]
    m, arm = 3.0 / mass_unit, 2.0 / length  # 3 kg at 2 m, in the file's units
    rigid = np.zeros((6, 6))
    rigid[:3, :3] = m * np.eye(3)
    rigid[1, 5] = rigid[5, 1] = m * arm
    rigid[2, 4] = rigid[4, 2] = -m * arm
    rigid[4, 4] = rigid[5, 5] = m * arm**2
    gamma = np.sqrt(share * m) * np.array([[0], [1.0], [0], [0], [0], [arm]])
    si = _fe_units.rigid_mass_to_si(rigid, length, mass_unit)
    mass, com, inertia = _fe_checks.mass_properties(si, "test")
    table = {"mass": mass, "center_of_mass": com, "inertia": inertia, "frequencies_hz": [1.0],
             "participation": _fe_units.participation_to_si(gamma, length, mass_unit)}
    em = effective_mass(table)
    assert mass == pytest.approx(3.0, rel=1e-12) and com[0] == pytest.approx(2.0, rel=1e-12)
    np.testing.assert_allclose(em.percent[0], [0, 100 * share, 0, 0, 0, 100 * share], rtol=1e-12, atol=1e-12)


def test_a_rigid_mass_that_is_no_rigid_body_names_the_fault():
    m_bb = np.diag([1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    m_bb[0, 4] = m_bb[4, 0] = 0.3  # Tx–Ry coupling: no centre of mass gives it
    with pytest.raises(ModelError, match="coupling must be skew"):
        _fe_checks.mass_properties(m_bb, "test")
