"""
Fig. 6: the double phase plane with the dominant flexure mode
=============================================================

The rigid mode and the dominant flexure mode of the yaw axis, under a
constant torque from rest (section 5.1). The rates are scaled by the dominant
frequency, β = α̇/ω_d, so the flexure trajectory is a circle of radius ρ about
(α̃_cd(u), 0) (eq. 17–18) while the rigid point runs along the parabola of
eq. 16. The red curve is the describing point (ᾱ + α̃_d, β̄ + β̃_d) of the
true attitude: the circle carried along the parabola.

The model is reduced to its dominant mode (``threshold=1`` keeps only d), the
lowest-order LFS model of section 4.
"""

import matplotlib.pyplot as plt

import flexcraft
from flexcraft import plot
from flexcraft.control import OpenLoop

full = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), axis="z")
model = flexcraft.reduce(full, threshold=1.0).model
torque = 0.02 * model.inertia  # a control acceleration f = 0.02 rad/s²
sim = flexcraft.simulate(model, OpenLoop(torque), t_end=12.0, t_eval=None)
dpp = flexcraft.double_phase_plane(sim, model)

fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.6), layout="constrained")
plot.double_phase_plane(dpp, ax=left)
left.set_title("Fig. 6: rigid parabola and the circle it carries")
right.plot(dpp.flex - dpp.centre, dpp.flex_beta, color="C3")
right.plot([0.0], [0.0], "k+", markersize=12)
right.set_aspect("equal")
right.set_xlabel("α̃_d − α̃_cd(u) (rad)")
right.set_ylabel("β̃_d = α̃̇_d/ω_d (rad)")
right.set_title(f"the flexure circle alone: ρ = {dpp.rho.mean():.4f} rad (eq. 18)")
right.grid(True, alpha=0.3)
