"""
A hub carrying two Craig–Bampton appendages from Nastran
========================================================

pyyeti ships a real Craig–Bampton model among its test data: superelement 101
("outboard") of an ``nas2cam`` run, 1.53 kg, four boundary grids (one of them
in a rotated local frame), 22 fixed-interface modes, in mm–kg–s.
:func:`flexcraft.read_craig_bampton` rigidizes its boundary to the centre of
the four grids, converts to SI and checks the model; two copies, mirror
images across the hub's xz plane, make a small spacecraft. Below: the
outboard's modal effective mass table (what pyyeti's ``cbcheck`` prints), the
craft's yaw modes, their LFS classification, and the dynamic portrait over
the hub's yaw inertia: a lighter hub makes the same appendages matter more.
"""

import os
import warnings

import matplotlib.pyplot as plt
import numpy as np
import pyyeti

import flexcraft
from flexcraft import plot

run = os.path.join(os.path.dirname(pyyeti.__file__), "tests", "nas2cam_csuper", "nas2cam.op2")
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    outboard = flexcraft.read_craig_bampton(run, superelement=101, reference=[600, 150, 150], units="mm-kg-s")
for w in caught:
    print("warning:", w.message)
print(flexcraft.effective_mass(outboard, name="outboard"))

# %%
# The appendage extends along −x of its own (the FE model's basic) frame: the
# rows of ``orientation`` put that axis along +y for one wing, −y for the other.
wings = [
    dict(name="outboard+y", attach=[0.0, 0.25, 0.0], orientation=[[0, -1, 0], [1, 0, 0], [0, 0, 1]], **outboard),
    dict(name="outboard-y", attach=[0.0, -0.25, 0.0], orientation=[[0, 1, 0], [-1, 0, 0], [0, 0, 1]], **outboard),
]
sc = flexcraft.Spacecraft.from_dict({
    "spacecraft": {"name": "hub with two outboards"},
    "hub": {"mass": 8.0, "inertia": [[1.0, 0, 0], [0, 0.8, 0], [0, 0, 0.5]]},
    "modal_appendage": wings,
})
model = flexcraft.modal_model(sc, axis="z")
yaw = np.nonzero(model.k > 1e-6 * model.k.max())[0]
print(f"{model.n_modes} flexure modes, J_z = {model.inertia:.4f} kg·m²; {yaw.size} of them excited in yaw:")
for i in yaw:
    print(f"  mode {i + 1:2d}: f = {model.omega[i] / (2 * np.pi):8.3f} Hz, k = {model.k[i]:.4g}")

# %%
# Yaw classification at the paper's t_ref = 1 s and over the hub's yaw inertia.
c = flexcraft.classify(model)
p = flexcraft.portrait(sc, {"hub.inertia[2][2]": np.geomspace(0.25, 1.8, 41)}, axis="z", order="tracked",
                       progress=False)
excited = [i for i in range(p.n_modes) if p.k[:, i].max() > 1e-3 * p.k.max()]

fig = plt.figure(figsize=(13, 8), layout="constrained")
grid = fig.add_gridspec(3, 2)
plot.classification_chart(c, ax=fig.add_subplot(grid[:, 0]))
fig.axes[0].set_title(f"{sc.name}, yaw: {'LFS' if c.is_lfs else 'not LFS'} (t_ref = 1 s)")
panels = [fig.add_subplot(grid[i, 1]) for i in range(3)]
plot.dynamic_portrait(p, ax=panels, modes=excited)
for ax in panels:
    ax.set_xscale("log")
panels[0].set_title("dynamic portrait over the hub's yaw inertia")

# %%
# The yaw-excited modes at the nominal hub, with their LFS margins:
for i in yaw:
    print(f"mode {i + 1}: f = {model.omega[i] / (2 * np.pi):.3f} Hz, k = {model.k[i]:.4f}, "
          f"k − π²/4 = {c.k_margin[i]:+.3f}, 2k − ω² = {c.frequency_margin[i]:+.1f} rad²/s²")
