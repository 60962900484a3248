"""
Fig. 9: the rigid parabola, the flexure ellipse and their intersection
======================================================================

In the phase plane, the rigid motion from rest under constant f is the
parabola α̇² = 2fα (eq. 26), with its focus at F = f/2 on the α axis; the
lowest flexure mode runs on the ellipse α̇²/ω² + (α − α̃_c)² = α̃_c² (eq. 27)
about α̃_c = f k/ω². The two meet at α* = 2f(k − 1)/ω² (eq. 28), which exists
only for k > 1. The second LFS condition is α̃_c ≥ F, i.e. ω² ≤ 2k (eq. 29).

Left: the significant yaw mode of geo_comsat (both conditions hold). Right:
the first roll-excited mode of the same craft (k far below π²/4).
"""

import matplotlib.pyplot as plt

import flexcraft
from flexcraft import plot

sc = flexcraft.examples.load("geo_comsat")
yaw = flexcraft.modal_model(sc, axis="z")
roll = flexcraft.modal_model(sc, axis="x")
d_yaw = flexcraft.classify(yaw).dominant
d_roll = flexcraft.classify(roll).dominant

fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5), layout="constrained")
plot.lfs_phase(yaw, f=1.0, mode=d_yaw, ax=left)
plot.lfs_phase(roll, f=1.0, mode=d_roll, ax=right)
fig.suptitle("Fig. 9: rigid and flexure phase trajectories (f = 1 rad/s²)")
print(f"yaw: α* = {flexcraft.phase.alpha_star(yaw, 1.0, mode=d_yaw):.4f} rad")
