"""
The attitude loop at two drive angles: a mode lost, and the notch that fixes it
===============================================================================

``geo_comsat`` about yaw with a PD (0.05 rad/s bandwidth) and a second-order
roll-off at 0.5 rad/s, sampled at 10 Hz. With the wings at 90° the second
flexible family barely couples to yaw and every mode is gain-stabilised; at 0°
the mode at 1.1 rad/s reaches 0 dB past −180° and its loop is unstable. A notch
at 1.1 rad/s gain-stabilises it. Nichols (with the ±6 dB, ±30° region), Bode
and Nyquist near −1, modes coloured by class.
"""

import matplotlib.pyplot as plt

import flexcraft
from flexcraft import plot
from flexcraft.control import LinearController
from flexcraft.spacecraft import Spacecraft

sc = flexcraft.examples.load("geo_comsat")


def at(angle):
    d = sc.to_dict()
    d["solar_panel"][0]["drive_angle_deg"] = angle
    d["solar_panel"][1]["drive_angle_deg"] = -angle
    return flexcraft.modal_model(Spacecraft.from_dict(d), axis="z")


m0, m90 = at(0.0), at(90.0)
pd = LinearController.from_bandwidth(m0.inertia, 0.05, 0.7, rolloff=(2, 0.5))
notched = LinearController.from_bandwidth(m0.inertia, 0.05, 0.7, rolloff=(2, 0.5), notches=[(1.1, 0.1, 0.3)])
cases = [("PD, wings at 90°", m90, pd), ("PD, wings at 0°", m0, pd), ("PD + notch, wings at 0°", m0, notched)]

fig, axes = plt.subplots(3, 3, figsize=(15, 12), layout="constrained")
for row, (title, model, ctl) in zip(axes, cases):
    a = flexcraft.loop_analysis(model, ctl, sample_time=0.1)
    print(title)
    print(a)
    plot.nichols(a, ax=row[0])
    plot.loop_bode(a, ax=row[1])
    plot.nyquist(a, ax=row[2])
    row[0].set_title(f"{title}: {'stable' if a.stable else 'UNSTABLE'}")
plt.show()
