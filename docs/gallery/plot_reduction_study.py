"""
A model-reduction study: excitability against frequency truncation
==================================================================

The paper ranks modes by their static deflection α̃_ci = f k_i/ω_i² and drops
those below 0.1 α̃_cd (eq. 15), because the lowest modes are not always the
most excited. On the station (104 flexure modes, many of them invisible from
one axis), this compares the worst hub-attitude error of a reduced model's
step response with the full one, for reduced models of every order, ranked
by excitability (thresholds from 1 down to 1e-4) and truncated by frequency.
"""

import matplotlib.pyplot as plt
import numpy as np

import flexcraft
from flexcraft import plot

model = flexcraft.modal_model(flexcraft.examples.load("station"), axis="z")
f = 1e-4  # rad/s², a typical station thruster acceleration
r = flexcraft.reduce(model, f=f)

fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), layout="constrained")
plot.mode_ranking(r, ax=axes[0])
plot.reduction_response(r, ax=axes[1])

orders, excite, freq = [], [], []
for threshold in np.logspace(0, -4, 17):
    by_k = flexcraft.reduce(model, threshold=threshold, f=f)
    n = by_k.kept.size
    if orders and n == orders[-1]:
        continue
    by_w = flexcraft.reduce(model, method="frequency", n_modes=n, f=f)
    orders.append(n)
    excite.append(by_k.worst_error)
    freq.append(by_w.worst_error)
ax = axes[2]
ax.semilogy(orders, excite, "o-", label="excitability ranking (eq. 15)")
ax.semilogy(orders, freq, "s--", label="lowest frequencies")
ax.set_xlabel("flexure modes kept")
ax.set_ylabel("worst step-response error (rad)")
ax.set_title(f"station, axis z, f = {f:g} rad/s²")
ax.grid(True, which="both", alpha=0.3)
ax.legend()

# %%
# With the default threshold 0.1:
print(f"kept modes {(r.kept + 1).tolist()} of {model.n_modes}; static error {r.static_error:.3e} rad, "
      f"worst {r.worst_error:.3e} rad at t = {r.worst_time:.1f} s (bound {r.error_bound:.3e} rad)")
