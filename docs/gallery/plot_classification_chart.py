"""
The LFS classification chart
============================

Every flexure mode of an axis as a point in the (k, ω²) plane, with the two
boundaries of the LFS definition: k = π²/4 (eq. 25) and ω² t_ref² = 2k
(eq. 29, t_ref = 1 s in the paper). A mode in the shaded corner is
*significant*; a spacecraft with one such mode on any axis is a Large Flexible
Spacecraft. Top: the three axes of the geostationary satellite (an LFS about
yaw only). Bottom: the small Earth-observation satellite (rigid-like) and the
station, and the geostationary yaw axis judged on a 3 s time scale instead of
the paper's 1 s.
"""

import matplotlib.pyplot as plt

import flexcraft
from flexcraft import plot

geo = flexcraft.classify_spacecraft(flexcraft.examples.load("geo_comsat"))
fig, axes = plt.subplots(2, 3, figsize=(14, 8.5), layout="constrained")
for ax, c in zip(axes[0], geo):
    plot.classification_chart(c, ax=ax)
    ax.set_title(f"geo_comsat, axis {c.axis}: {'LFS' if c.is_lfs else 'not LFS'}")

eo = flexcraft.classify(flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), axis="x"))
station = flexcraft.classify(flexcraft.modal_model(flexcraft.examples.load("station"), axis="z"))
slow = flexcraft.classify(flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), axis="z"),
                          reference_time=3.0)
for ax, c, title in zip(axes[1], (eo, station, slow),
                        ("eo_smallsat, axis x", "station, axis z", "geo_comsat, axis z, t_ref = 3 s")):
    plot.classification_chart(c, ax=ax)
    ax.set_title(f"{title}: {'LFS' if c.is_lfs else 'not LFS'}")

# %%
# The per-mode report behind the yaw chart:
c = geo.z
for i in c.significant_modes:
    print(f"mode {i + 1}: ω = {c.omega[i]:.4f} rad/s, k = {c.k[i]:.4f} "
          f"(margin {c.k_margin[i]:+.3f}), 2k − ω² = {c.frequency_margin[i]:+.3f}")
