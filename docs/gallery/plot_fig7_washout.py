"""
Fig. 7: the wash-out double phase plane with many modes
=======================================================

With every flexure mode of the yaw axis, the composite flexure trajectory
(Σ α̃_i, Σ α̃̇_i/ω_d) about the rigid point is no longer a circle but a noisy
ring (section 5.2). Its width is w = χ α̃_cd with χ = Σ_{i≠d} α̃_ci/α̃_cd
(eq. 20): the modes other than the dominant one smear the circle by their
combined static deflections.
"""

import matplotlib.pyplot as plt

import flexcraft
from flexcraft import plot
from flexcraft.control import OpenLoop

model = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), axis="z")
sim = flexcraft.simulate(model, OpenLoop(0.02 * model.inertia), t_end=60.0, t_eval=None)
dpp = flexcraft.double_phase_plane(sim, model)

fig, ax = plt.subplots(figsize=(6.5, 6), layout="constrained")
plot.washout_plane(dpp, ax=ax)
ax.set_title(f"Fig. 7: wash-out plane, χ = {dpp.chi:.3f}, w = {dpp.width:.2e} rad")

# %%
# The ring's numbers, from :func:`flexcraft.phase.washout` (eq. 20):
ring = flexcraft.phase.washout(model, f=0.02)
print(f"dominant mode {ring['dominant'] + 1}, χ = {ring['chi']:.4f}, w = {ring['width']:.3e} rad, "
      f"mean radius {dpp.mean_radius:.3e} rad")
