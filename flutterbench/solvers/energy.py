"""Deck kinetic-energy shares of complex shapes (the ``energy_share`` variable)."""
from __future__ import annotations

import numpy as np

from ..structure.modes import deck_energy


def energy_shares(system, Phi=None):
    """``fn(V)``: shares (k, 4) of the deck's kinetic energy in vertical,
    lateral, torsional and longitudinal motion of shapes V (dim, k), given on
    the independent DOFs (``Phi`` None) or as modal vectors (x = Phi q)."""
    def fn(V):
        V = np.asarray(V)
        x = V if Phi is None else Phi @ V
        share, _ = deck_energy(system, np.abs(x if x.ndim == 2 else x[:, None]))
        return share
    return fn
