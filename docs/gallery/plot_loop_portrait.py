"""
Margins across the drive angle: the margin portrait
===================================================

The same PD with roll-off on ``geo_comsat`` about yaw, sampled at 10 Hz, over
the wings' drive angle (linked so that both turn alike): the phase margin and
the gain margin at every angle, and the closed-loop damping of the flexible
modes the loop moves, without and with the notch at 1.1 rad/s. Unstable
angles are crosses; points are coloured by the mode's class; the diamonds are
the gain margin's minima between grid points, refined by new loop solves
(:meth:`flexcraft.MarginPortrait.minima`).
"""

import matplotlib.pyplot as plt
import numpy as np

import flexcraft
from flexcraft import plot
from flexcraft.control import LinearController

sc = flexcraft.examples.load("geo_comsat")
m = flexcraft.modal_model(sc, axis="z")
wings = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
angles = {wings: np.linspace(0.0, 180.0, 91)}
pd = LinearController.from_bandwidth(m.inertia, 0.05, 0.7, rolloff=(2, 0.5))
notched = LinearController.from_bandwidth(m.inertia, 0.05, 0.7, rolloff=(2, 0.5), notches=[(1.1, 0.1, 0.3)])

fig, axes = plt.subplots(2, 3, figsize=(16, 8.5), layout="constrained")
for row, (name, ctl) in zip(axes, [("PD", pd), ("PD + notch", notched)]):
    mp = flexcraft.margin_portrait(sc, angles, ctl, axis="z", sample_time=0.1, progress=False)
    print(name)
    print(mp)
    plot.margin_map(mp, "phase_margin_deg", ax=row[0])
    minima = mp.minima("gain_margin_db")
    for found in minima:
        print(f"  gain margin {found.value:.4f} dB at {found.coords[wings]:.3f}° (grid {found.grid_value:.4f} dB)")
    plot.margin_map(mp, "gain_margin_db", minima=minima, ax=row[1])
    plot.mode_damping(mp, modes=[1, 5, 6], ax=row[2])
    for ax in row:
        ax.set_title(f"{name}: {ax.get_title()}", fontsize="small")
plt.show()
