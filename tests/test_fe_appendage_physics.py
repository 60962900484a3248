"""The imported outboard model against independent routes to the same physics.

- A hub carrying the Craig–Bampton model assembled in physical coordinates
  (each boundary grid tied to the hub through its own coordinate system, built
  here from the grid table, not by the importer) and solved densely.
- The same appendage three ways: the Craig–Bampton files, the f06 tables and a
  hand-written participation table at printed precision.
"""

import warnings

import numpy as np
import pytest
import scipy.linalg

import flexcraft
from flexcraft.errors import ModelWarning

pyyeti = pytest.importorskip("pyyeti")
from pyyeti.nastran import n2p, op2  # noqa: E402

from nastran_f06 import write_f06  # noqa: E402
from outboard import KEY, RUN  # noqa: E402
from outboard import CENTER as _CENTER  # noqa: E402

CENTER = np.array(_CENTER)
ATTACH = np.array([0.4, -0.1, 0.25])  # m, body frame
C = np.array([[0.0, 0.6, 0.8], [0.0, -0.8, 0.6], [1.0, 0.0, 0.0]])  # appendage axes in the body frame
HUB_MASS, HUB_INERTIA = 12.0, np.array([[1.5, 0.1, 0.0], [0.1, 2.0, -0.05], [0.0, -0.05, 1.2]])


def skew(c):
    return np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])


def hub_toml(body):
    return f"""
[hub]
mass = {HUB_MASS}
inertia = {HUB_INERTIA.tolist()}
[[modal_appendage]]
name = "outboard"
attach = {ATTACH.tolist()}
orientation = {C.tolist()}
{body}
"""


def quiet_load(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        return flexcraft.load(path)


def physical_model():
    """M, K over (θ, x, q), SI: hub + boundary grids tied rigidly to it, mm–kg–s matrices rescaled."""
    nas = op2.rdnas2cam(RUN[:-4])
    uset, maa, kaa = nas["uset"][101], nas["maa"][101], nas["kaa"][101]
    b = np.asarray(n2p.mksetpv(uset, "a", "b"), dtype=bool)
    usetb = uset.iloc[np.asarray(n2p.mksetpv(uset, "p", "b"), dtype=bool)]
    n_q = int((~b).sum())
    w = np.zeros((b.size, 6 + n_q))  # file DOF (mm, rad, kg^½·mm) per (θ, x in m, rad; q in kg^½·m)
    rows = np.nonzero(b)[0]
    for g, grid in enumerate(usetb.index.get_level_values(0).unique()):
        info = usetb.loc[grid].to_numpy()[:, 1:]  # rows: position, (cid, type, 0), origin, T (3 rows)
        local_to_basic = info[3:6]
        r = ATTACH + C.T @ (info[0] - CENTER) * 1e-3  # the grid in the body frame, m
        translation = local_to_basic.T @ C @ np.hstack([-skew(r), np.eye(3)])  # v = ẋ + θ̇ × r
        rotation = local_to_basic.T @ C @ np.hstack([np.eye(3), np.zeros((3, 3))])
        w[rows[6 * g : 6 * g + 3], :6] = 1e3 * translation
        w[rows[6 * g + 3 : 6 * g + 6], :6] = rotation
    w[~b, 6:] = 1e3 * np.eye(n_q)
    m = 1e-6 * w.T @ maa @ w  # kg·mm²/s² → J
    k = 1e-6 * w.T @ kaa @ w
    m[:3, :3] += HUB_INERTIA
    m[3:6, 3:6] += HUB_MASS * np.eye(3)
    return m, k


def test_the_imported_appendage_matches_the_physical_assembly(tmp_path):
    (tmp_path / "c.toml").write_text(hub_toml(KEY))
    model = flexcraft.modal_model(quiet_load(tmp_path / "c.toml"), axis=None)
    m, k = physical_model()
    lam, phi = scipy.linalg.eigh(k, m)
    rigid = lam < 1e-6 * lam[6]
    assert rigid.sum() == 6  # the boundary's rigid motion strains nothing
    omega = np.sqrt(lam[~rigid])
    j_inv = np.linalg.inv(m[:6, :6])[:3, :3]  # the attitude block of M_rr⁻¹
    k_dense = phi[:3, ~rigid].T ** 2 / np.diag(j_inv)  # k_iα = J_α L_iα², J_α = 1/[J⁻¹]_αα
    np.testing.assert_allclose(model.omega, omega, rtol=1e-9)
    np.testing.assert_allclose(model.k, k_dense, rtol=1e-7, atol=1e-9 * k_dense.max())
    np.testing.assert_allclose(model.inertia, np.linalg.inv(j_inv), rtol=0, atol=1e-10 * 2.4)
    assert k_dense.max() > 1e-2  # the appendage matters to the hub: the comparison is not of zeros


def test_craig_bampton_f06_and_a_hand_written_table_give_one_modal_model(tmp_path):
    from flexcraft._nastran_files import load_nas2cam

    cb = load_nas2cam(RUN, superelement=101, reference=CENTER)
    freqs = np.sqrt(np.diag(cb.stiffness_matrix)[6:]) / (2 * np.pi)
    write_f06(tmp_path / "outboard.f06", freqs, cb.mass_matrix[:6, 6:], cb.mass_matrix[:6, :6])
    # By hand: the factors to seven digits in SI, the mass properties as cbcheck prints them.
    gamma = cb.mass_matrix[:6, 6:] * np.array([1, 1, 1, 1e-3, 1e-3, 1e-3])[:, None]
    rows = ["mode,frequency_hz,Tx,Ty,Tz,Rx,Ry,Rz"]
    rows += [",".join([str(i + 1), f"{f:.6e}", *(f"{g:.6e}" for g in gamma[:, i])]) for i, f in enumerate(freqs)]
    (tmp_path / "hand.csv").write_text("\n".join(rows) + "\n")
    hand = ('modes_file = "hand.csv"\nmass = 1.5345\ncenter_of_mass = [-0.430498389, 0, 0]\n'
            "inertia = [[0.3554741081, 0, 0], [0, 0.0344296388, 0], [0, 0, 0.3655988195]]")
    sources = {
        "cb": KEY,
        "f06": 'meffmass = { file = "outboard.f06", units = "mm-kg-s" }',
        "hand": hand,
    }
    models = {}
    for name, body in sources.items():
        (tmp_path / f"{name}.toml").write_text(hub_toml(body))
        models[name] = flexcraft.modal_model(quiet_load(tmp_path / f"{name}.toml"), axis=None)
    ref = models["cb"]
    # Modes of the craft within 1 % of each other mix under the inputs' rounding δ (by
    # about δ over their spacing): their k is compared as a group's sum.
    starts = np.r_[0, 1 + np.nonzero(np.diff(ref.omega) > 1e-2 * ref.omega[1:])[0]]
    assert len(starts) < ref.n_modes  # there are such groups
    # Seven printed digits in the f06; the hand table's mass has five (1.5345 for 1.534459).
    for name, rtol in (("f06", 2e-6), ("hand", 1e-4)):
        np.testing.assert_allclose(models[name].omega, ref.omega, rtol=rtol)
        k, k_ref = np.add.reduceat(models[name].k, starts), np.add.reduceat(ref.k, starts)
        np.testing.assert_allclose(k, k_ref, rtol=10 * rtol, atol=rtol * ref.k.max())
        np.testing.assert_allclose(models[name].inertia, ref.inertia, rtol=rtol, atol=rtol * 2.4)
