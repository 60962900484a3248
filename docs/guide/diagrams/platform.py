"""The platform (paper Fig. 3): a rigid tip body on a massless elastic link, in
the plane of the link axis e_z and e_x, at rest and with a tip deflection q_x
and a tip rotation φ_y."""

import matplotlib.pyplot as plt
import numpy as np

L, off = 1.8, np.array([0.3, 0.4])  # link length, tip -> CoM (along e_z, e_x), m
fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
ax.add_patch(plt.Rectangle((-1.2, -1.0), 1.2, 2.0, color="0.85"))
ax.text(-0.6, 0, "hub", ha="center", va="center")
ax.plot([0, L], [0, 0], color="0.6", ls="--")
s = np.linspace(0, 1, 50)
qx, phi = 0.25, 0.2  # an exaggerated tip state
# The cantilever shape of a tip displacement and rotation (cubic Hermite).
w = qx * (3 * s**2 - 2 * s**3) + phi * L * (s**3 - s**2)
ax.plot(L * s, w, color="C0", lw=3, label="elastic link (EI, GJ)")
tip = np.array([L, qx])
rot = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
com = tip + rot @ off
ax.plot(*zip(tip, com), color="C1")
ax.scatter(*com, s=300, color="C1", zorder=3, label="tip body: mass, inertia about its CoM")
ax.plot([0], [0], "ks")
ax.annotate("attach", (0, 0), textcoords="offset points", xytext=(4, -16))
ax.annotate("tip", tip, textcoords="offset points", xytext=(6, -14))
ax.annotate("offset", (tip + com) / 2, textcoords="offset points", xytext=(6, 0))
ax.annotate("", xy=(L, qx), xytext=(L, 0), arrowprops={"arrowstyle": "->", "color": "C3"})
ax.text(L + 0.05, qx / 2, "q_x", color="C3")
ax.text(L - 0.5, qx + 0.15, "φ_y: tip rotation", color="C3")
ax.annotate("", xy=(0.9, 0), xytext=(0, 0), arrowprops={"arrowstyle": "->", "color": "C2"})
ax.text(0.9, -0.12, "e_z = axis, length L", color="C2")
ax.set_aspect("equal")
ax.set_xlim(-1.3, 3)
ax.set_ylim(-1.1, 1.3)
ax.set_xlabel("along the link axis e_z (m)")
ax.set_ylabel("along e_x (m)")
ax.legend(loc="lower right")
