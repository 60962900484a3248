"""
Fig. 5: the dynamic portrait over the solar-array drive angle
=============================================================

The paper's Fig. 5 is a family of characteristics ω_i(λ), k_i(λ) and
α̃_ci(λ) over a structural parameter λ (section 4). Here λ is the drive angle
γ̄ of both wings of the geostationary satellite, turned together about +y as a
sun-tracking drive does (the two wings have span axes ±y, so the south wing's
own drive angle is the negated one: the linked path ``a|-b``). The control
axis is yaw (z).

At γ̄ = 0 the panel normals point along roll (x), so the wings' out-of-plane
bending swings their masses about the yaw axis: the bending modes are strongly
yaw-excited (k of order 1). As the wings turn the normals tilt towards z, and
at γ̄ = 90° they point along the yaw axis itself: bending then deflects the
panels along z, which no yaw rotation produces, and the yaw excitability of
the bending modes falls to zero (at 90.4°: the hub's products of inertia
and the reflector's offset couple yaw slightly with roll), an *uncontrollable* mode in the paper's
sense (α̃_c = 0). :meth:`flexcraft.Portrait.minima` locates the minima beyond
the grid by Brent's method on the exact model.
"""

import matplotlib.pyplot as plt
import numpy as np

import flexcraft
from flexcraft import plot

sc = flexcraft.examples.load("geo_comsat")
drive = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
p = flexcraft.portrait(sc, {drive: np.linspace(0.0, 180.0, 61)}, axis="z", order="tracked",
                       progress=False)
excited = [i for i in range(p.n_modes) if p.k[:, i].max() > 0.1]
minima = p.minima("alpha_c", mode=excited)

fig, axes = plt.subplots(3, 1, sharex=True, figsize=(9.5, 8.5), layout="constrained")
plot.dynamic_portrait(p, ax=axes, modes=excited, minima=minima, label={drive: "drive angle γ̄ of both wings (deg)"})
fig.suptitle("Fig. 5: dynamic portrait of geo_comsat over the drive angle, yaw axis")

# %%
# The minima found, refined beyond the grid (tracked modes, numbered from 1 as
# in the figure; ``m.mode`` is the 0-based index into the portrait's arrays):
for m in minima:
    angle = next(iter(m.coords.values()))
    print(f"mode {m.mode + 1}: α_c = {m.value:.2e} rad at γ̄ = {angle:.4f}°, uncontrollable: {m.uncontrollable}")
