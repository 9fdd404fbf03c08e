"""Deck kinetic-energy shares of complex shapes (the ``energy_share`` variable)."""
from __future__ import annotations

import numpy as np

from ..structure.modes import deck_energy, deck_energy_matrices


def modal_energy_shares(E, Q):
    """Deck energy shares ``q^H E_c q / sum_c`` of modal vectors.

    E : (4, m, m) from :func:`~flutterbench.structure.modes.deck_energy_matrices`;
    Q : complex (..., m).  Returns (..., 4); NaN where Q is.
    """
    e = np.einsum("...i,cij,...j->...c", np.conj(Q), E, Q).real
    tot = e.sum(axis=-1, keepdims=True)
    return e / np.where(tot > 0, tot, 1.0)


def energy_shares(system, Phi=None):
    """``fn(V)``: shares (k, 4) of the deck's kinetic energy in vertical,
    lateral, torsional and longitudinal motion of shapes V (dim, k), given on
    the independent DOFs (``Phi`` None: ``deck_energy`` of ``|x|``) or as
    modal vectors x = Phi q (for a frame model, the four deck matrices
    ``Phi_c^T M_cc Phi_c`` computed once, then an m x m product per vector;
    equal to the physical form for a lumped mass matrix)."""
    if Phi is not None and hasattr(system, "structure"):     # a frame model
        E = deck_energy_matrices(system, Phi)
        return lambda V: modal_energy_shares(E, np.asarray(V).T)

    def fn(V):
        V = np.asarray(V)
        x = V if Phi is None else Phi @ V
        share, _ = deck_energy(system, np.abs(x if x.ndim == 2 else x[:, None]))
        return share
    return fn
