"""
Fig. 8: rigid-body and flexure-mode displacements after a step
==============================================================

After a step of control acceleration f from rest, the rigid mode moves as
ᾱ(t) = f t²/2 and a flexure mode as α̃(t) = α̃_c (1 − cos ωt) with
α̃_c = f k/ω² (eq. 22–23). At the mode's first maximum τ = π/ω,
α̃(τ) = 2 f k/ω² and ᾱ(τ) = f π²/(2ω²), so the mode overtakes the rigid motion
exactly when k ≥ π²/4 ≈ 2.47 (eq. 24–25), whatever its frequency.

The paper sketches three values of k; the first three panels are one-mode
models with k below, at and above π²/4 (same ω). The last is the dominant yaw
mode of the geostationary satellite.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

import flexcraft
from flexcraft import plot
from flexcraft.modal import ModalModel


def one_mode(k, omega=1.0):
    """A single-axis model with one flexure mode (J = 1 kg·m²)."""
    return ModalModel(axis="z", omega=np.array([omega]), k=np.array([k]), inertia=1.0,
                      participation=np.array([math.sqrt(k)]), mechanism_k=np.zeros(0),
                      mechanism_participation=np.zeros(0), clusters=(), translation="free",
                      name=f"k = {k:.3g}")


fig, axes = plt.subplots(2, 2, figsize=(10, 7.5), layout="constrained")
for ax, k in zip(axes.flat, (1.0, math.pi**2 / 4, 5.0)):
    plot.rigid_vs_flexible(flexcraft.classify(one_mode(k)), ax=ax)
    ax.set_title(f"k = {k:.3f}" + (" = π²/4" if math.isclose(k, math.pi**2 / 4) else ""))
geo = flexcraft.classify(flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), axis="z"))
plot.rigid_vs_flexible(geo, f=0.02, ax=axes.flat[3])
axes.flat[3].set_title(f"geo_comsat yaw, mode {geo.dominant + 1}: k = {geo.k[geo.dominant]:.3f}")
fig.suptitle("Fig. 8: rigid ᾱ(t) against the flexure α̃(t); τ = π/ω")
