"""The lumped solar panel (paper Fig. 2) as flexcraft places it: the masses of
the north wing of ``geo_comsat``, at rest (plane of span a and w = a × n) and
deflected along the normal n (plane of a and n)."""

import matplotlib.pyplot as plt
import numpy as np

import flexcraft

wing = flexcraft.examples.load("geo_comsat").solar_panels[0]
r1, r2, r3, r4 = wing.lengths
m = np.asarray(wing.masses)
tip = r1 + r2
span = np.array([r1, tip, tip, tip])  # along a, from the root
across = np.array([0.0, 0.0, r3, r4])  # along w
size = 40 + 8 * m

fig, (top, side) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
top.plot([0, tip], [0, 0], color="0.4", lw=2)
top.plot([tip, tip], [r4, r3], color="0.4", lw=2)
top.scatter(span, across, s=size, color="C0", zorder=3)
for i in range(4):
    top.annotate(f"m{i + 1} = {m[i]:g} kg", (span[i], across[i]), textcoords="offset points",
                 xytext=(-20, 10 if i != 3 else -18))
top.plot([0], [0], "ks")
top.annotate("root (on the hub)", (0, 0), textcoords="offset points", xytext=(-10, -40))
top.annotate("", xy=(3, 0), xytext=(0, 0), arrowprops={"arrowstyle": "->", "color": "C3"})
top.annotate("", xy=(0, 2), xytext=(0, 0), arrowprops={"arrowstyle": "->", "color": "C3"})
top.text(3, 0.2, "a (axis)", color="C3")
top.text(0.2, 2, "w = a × n", color="C3")
top.text(r1 / 2, -0.5, f"r1 = {r1:g} m", ha="center")
top.text(r1 + r2 / 2, -0.5, f"r2 = {r2:g} m", ha="center")
top.text(tip + 0.3, r3 / 2, f"r3 = {r3:g} m", va="center")
top.text(tip + 0.3, r4 / 2, f"r4 = {r4:g} m", va="center")
top.set_xlim(-1, tip + 4)
top.set_ylim(-3, 3)
top.set_xlabel("along a (m)")
top.set_ylabel("along w (m)")
top.set_title("at rest: the normal n points out of the page")

# Deflected: δ along n for q = (q1, q2, q3, q4, γ̃) (docs/guide/spacecraft.rst, the lumped panel).
q1, q2, q3, q4, g = 0.05, 0.08, 0.15, 0.1, 0.12
delta = np.array([r1 * q1, tip * q1 + r2 * q2, tip * q1 + r2 * q2 + r3 * (q3 + g),
                  tip * q1 + r2 * q2 + r4 * (q4 + g)])
side.plot([0, tip], [0, 0], color="0.7", ls="--", label="rest")
side.plot([0, r1, tip], [0, delta[0], delta[1]], color="0.4", lw=2)
side.scatter(span[:2], delta[:2], s=size[:2], color="C0", zorder=3)
side.scatter([tip, tip], delta[2:], s=size[2:], color="C1", zorder=3)
labels = ["δ1 = r1 q1", "δ2 = l q1 + r2 q2", "δ3 = δ2 + r3 (q3 + γ̃)", "δ4 = δ2 + r4 (q4 + γ̃)"]
for i in range(4):
    side.annotate(labels[i], (span[i], delta[i]), textcoords="offset points",
                  xytext=(-95 if i >= 2 else -40, 8 if i != 3 else -14))
side.set_xlabel("along a (m)")
side.set_ylabel("deflection along n (m)")
side.set_title("deflected (l = r1 + r2); m3, m4 sit across the span at the tip")
side.legend(loc="upper left")
