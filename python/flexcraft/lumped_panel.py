"""The lumped solar panel held at its root: inertia, modes and what each mode is.

The paper's four-mass panel (Fig. 2, ``[[solar_panel]]``) deflects only along
its normal n: m1 at r1 and m2 at the tip l = r1 + r2 on the span axis a, m3 and
m4 at the tip, r3 and r4 across the span (along w = a x n, signed). Its four
mass displacements δ = T q (q = (q1, q2, q3, q4, γ̃)) are independent, so the
cantilevered panel has four modes, and they are of three kinds:

- **bending** (out of plane, along the span): m1, m2 and the tip pair's centre
  of mass move together along n;
- **torsion**: the tip section turns about the span axis. m1 and m2 lie on that
  axis, so the tip pair carries all of the panel's torsional inertia,
  J_a = m3 r3² + m4 r4²: a torsion frequency from a real chord needs
  |r3|, |r4| near sqrt(J_a / (m3 + m4)), beyond the half-chord when the tip
  pair is light;
- **chordwise** bending: the tip pair against m2, the tip section curling
  across the chord.

There is no in-plane (chordwise-translation) or extensional motion: a data
sheet's in-plane modes have no counterpart in this element.

A mode's kind is read from its eigenvector, not its rank: its kinetic energy
splits exactly (the split is orthogonal in the mass metric) into m1's motion
plus the tip section's translation (bending), the tip section's rotation about
its centre of mass (torsion) and what remains of the tip (chordwise); the
largest share names the mode.

The stiffness is the Rust core's own (:func:`flexcraft.lagrange_model`, hub
held), condensed onto δ, so these are the frequencies the panel has in
:func:`flexcraft.modal_model` on an immovable hub.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from flexcraft import _core, _validate
from flexcraft.errors import ModelError
from flexcraft.spacecraft import Hub, SolarPanel, Spacecraft

__all__ = ["MODE_TYPES", "PanelModes", "panel_inertia", "panel_modes"]

#: The kinds of mode the lumped panel has, in the column order of
#: :attr:`PanelModes.energy`.
MODE_TYPES = ("bending", "torsion", "chordwise")

_HUB = Hub(mass=1.0, inertia=((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))
# A held panel on a unit hub, flattened once: the fit's inner loop writes its 13
# values into a copy of ``params`` and hands that to the core (which checks them).
_TEMPLATE = SolarPanel(root=(0.0, 0.0, 0.0), axis=(1.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0),
                       masses=(1.0,) * 4, lengths=(1.0, 1.0, 1.0, -1.0), bending=(1.0,) * 4, torsion=1.0)
_FLAT = Spacecraft(hub=_HUB, solar_panels=(_TEMPLATE,)).flatten()
_AT = int(_FLAT.offsets[1]) + _TEMPLATE.field_offsets()["masses"]  # masses, lengths, bending, torsion follow


@dataclass(frozen=True, eq=False)
class PanelModes:
    """The cantilevered modes of a lumped panel, ascending in frequency.

    Attributes
    ----------
    omega : (4,) ndarray, rad/s
        As :attr:`flexcraft.ModalModel.omega`.
    frequencies_hz : (4,) ndarray, Hz
        ``omega / 2π``.
    types : tuple of 4 str
        Each mode's kind, one of :data:`MODE_TYPES`.
    energy : (4, 3) ndarray
        Shares of each mode's kinetic energy in bending, torsion and chordwise
        motion (columns in :data:`MODE_TYPES` order); rows sum to 1.
    shapes : (4, 4) ndarray, kg^-½
        Column i: the displacements along n of m1..m4 in mode i, mass-normalised
        (``shapes.T @ diag(masses) @ shapes = I``).
    """

    omega: np.ndarray
    frequencies_hz: np.ndarray
    types: tuple[str, ...]
    energy: np.ndarray
    shapes: np.ndarray

    def labels(self) -> tuple[str, ...]:
        """``"bending 1"``, ``"torsion 1"``, ...: each kind counted up in frequency."""
        seen = dict.fromkeys(MODE_TYPES, 0)
        out = []
        for t in self.types:
            seen[t] += 1
            out.append(f"{t} {seen[t]}")
        return tuple(out)


def panel_inertia(masses: Any, lengths: Any) -> np.ndarray:
    """Moments of inertia (J_a, J_w, J_n) of the lumped panel about its root, kg·m².

    Parameters
    ----------
    masses : (4,) array_like, kg
    lengths : (4,) array_like, m

    Returns
    -------
    (3,) ndarray
        About the span axis a (``m3 r3² + m4 r4²``: the tip pair alone), the
        chord axis w = a x n (``m1 r1² + (m2 + m3 + m4) l²``) and the normal n
        (their sum: the masses lie in the panel's plane).

    Examples
    --------
    >>> panel_inertia([20, 20, 10, 10], [2.5, 2.5, 1.0, -1.0]).tolist()
    [20.0, 1125.0, 1145.0]
    """
    m1, m2, m3, m4 = np.asarray(masses, dtype=float)
    r1, r2, r3, r4 = np.asarray(lengths, dtype=float)
    l = r1 + r2
    j_a = m3 * r3**2 + m4 * r4**2
    j_w = m1 * r1**2 + (m2 + m3 + m4) * l**2
    return np.array([j_a, j_w, j_a + j_w])


def _stiffness_on_displacements(x: np.ndarray) -> np.ndarray:
    """The core's K (coordinates q1, q2, q3, q4, γ̃) condensed onto the displacements δ = T q.

    q = P δ + t n covers every q with T q = δ (P: T's first four columns
    inverted, γ̃ = 0; n = (0, 0, −1, −1, 1) the massless combination, T n = 0);
    minimising the potential over t condenses n away.
    """
    params = _FLAT.params.copy()
    params[_AT:_AT + 13] = x
    craft = _core.Craft("locked", list(_FLAT.kinds), _FLAT.offsets, params)
    k = _core.lagrange_model(craft, False)["stiffness"][3:, 3:]
    r1, r2, r3, r4 = x[4:8]
    l = r1 + r2
    t4 = np.array([[r1, 0, 0, 0], [l, r2, 0, 0], [l, r2, r3, 0], [l, r2, 0, r4]])
    p = np.vstack([np.linalg.inv(t4), np.zeros((1, 4))])
    null = np.array([0.0, 0.0, -1.0, -1.0, 1.0])
    k_pp = p.T @ k @ p
    k_pn = p.T @ (k @ null)
    k_nn = float(null @ k @ null)
    if k_nn > 0:
        k_pp = k_pp - np.outer(k_pn, k_pn) / k_nn
    return 0.5 * (k_pp + k_pp.T)


def _energy_shares(masses: np.ndarray, lengths: np.ndarray, shapes: np.ndarray) -> np.ndarray:
    """(n, 3) shares of bending, torsion and chordwise kinetic energy per mode (column)."""
    m1, m2, m3, m4 = masses
    w = np.array([0.0, lengths[2], lengths[3]])  # m2, m3, m4 across the span
    mt = np.array([m2, m3, m4])
    total_t = mt.sum()
    wc = mt @ w / total_t
    jc = mt @ (w - wc) ** 2  # > 0: m3 and m4 never sit on the axis (r3, r4 nonzero)
    tip = shapes[1:, :]
    translation = (mt @ tip) ** 2 / total_t
    rotation = (((mt * (w - wc)) @ tip) ** 2) / jc
    kinetic_tip = mt @ tip**2
    bending = m1 * shapes[0, :] ** 2 + translation
    chordwise = np.clip(kinetic_tip - translation - rotation, 0.0, None)
    e = np.column_stack([bending, rotation, chordwise])
    return e / e.sum(axis=1, keepdims=True)


def panel_modes(masses: Any, lengths: Any, bending: Any, torsion: float) -> PanelModes:
    """The lumped panel's cantilevered modes (root held) and the kind of each.

    Parameters
    ----------
    masses : (4,) array_like
        m1..m4, kg, > 0.
    lengths : (4,) array_like
        r1, r2 (m, > 0), r3, r4 (m, nonzero, signed across the span).
    bending : (4,) array_like
        B1..B4, N·m², >= 0.
    torsion : float
        C_γ, N·m/rad, >= 0.

    Returns
    -------
    PanelModes

    Raises
    ------
    ModelError
        For parameters a ``[[solar_panel]]`` rejects.

    Examples
    --------
    A symmetric tip (m3 = m4, r3 = −r4, B3 = B4) keeps torsion apart from the
    rest: C_γ in series with 3 b3 + 3 b4 (b_i = B_i / |r_i|) turns J_a = 20 kg·m².

    >>> modes = panel_modes([20, 20, 10, 10], [2.5, 2.5, 1.0, -1.0], [2000, 2000, 500, 500], 300)
    >>> modes.labels()
    ('bending 1', 'torsion 1', 'bending 2', 'chordwise 1')
    >>> k_t = 300 * 3000 / (300 + 3000)
    >>> bool(abs(modes.omega[1] - (k_t / 20) ** 0.5) < 1e-9)
    True
    """
    panel = SolarPanel(root=(0.0, 0.0, 0.0), axis=(1.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), masses=masses,
                       lengths=lengths, bending=bending, torsion=torsion)
    try:  # the element's own checks, without a craft around it to judge
        f = _validate.solar_panel(panel, "panel")
    except ModelError as err:
        raise ModelError((err.path or "").removeprefix("panel."), err.reason) from None
    return modes_of(np.concatenate([f["masses"], f["lengths"], f["bending"], [f["torsion"]]]))


def modes_of(x: np.ndarray) -> PanelModes:
    """:func:`panel_modes` of the 13 values (masses, lengths, bending, torsion), unvalidated
    here (the core checks them): the fit's inner loop."""
    m = x[:4]
    k = _stiffness_on_displacements(x)
    # K φ = ω² diag(m) φ as a standard problem in m^½ δ.
    root = np.sqrt(m)
    lam, v = np.linalg.eigh(k / np.outer(root, root))
    shapes = v / root[:, None]
    omega = np.sqrt(np.clip(lam, 0.0, None))
    energy = _energy_shares(m, x[4:8], shapes)
    types = tuple(MODE_TYPES[int(i)] for i in np.argmax(energy, axis=1))
    return PanelModes(omega=omega, frequencies_hz=omega / (2 * np.pi), types=types, energy=energy, shapes=shapes)
