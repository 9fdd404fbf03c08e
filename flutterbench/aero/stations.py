"""Aerodynamic stations: where the self-excited forces act on a deck.

A station has a position along the deck (m), a tributary length (m) and the
section motion ``(h, p, alpha)`` there, read from the model's independent
DOFs q by a sparse map::

    [h_s, p_s, alpha_s] = T[3 s : 3 s + 3] q,     T : (3 n_stations, nq)

with the sign convention of :mod:`.conventions` (h = -uz, p = +uy,
alpha = -rx) applied to the rigid motion of the deck section
(:mod:`flutterbench.structure.sections`): a signed selection of one node's
DOFs for a beam model, or the rigid-section least-squares fit of several
cross-section nodes for a shell or solid deck.  Forces go back through the
transpose of the same map, so the lumped aeroelastic matrices are
``Kae = T^T Kae_station T`` with the 3 x 3 station blocks of Eq. (4)
(:class:`~.matrices.AeroelasticModel`).

A frame model built of our elements (:class:`~flutterbench.structure.AssembledSystem`)
has one station per deck node (:attr:`Structure.deck_nodes`), whose rows of
T are the signed rows of the constraint transform: the paper's model is the
special case T = selection.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..structure import AssembledSystem
from ..structure.sections import DeckSections, frame_sections, tributary_lengths
from .conventions import AERO_DOFS

AXES = ("h", "p", "alpha")


@dataclass(frozen=True, eq=False)
class Stations:
    """Aerodynamic stations of a model.

    Attributes
    ----------
    positions : ndarray, shape (n,), m
        Position along the deck (x of the section's reference point).
    tributary : ndarray, shape (n,), m
    T : scipy.sparse.csr_matrix, shape (3 n, nq)
        ``(h, p, alpha)`` of station s in rows ``3 s .. 3 s + 2``.
    sections : DeckSections
        The deck sections the stations read.
    """

    positions: np.ndarray
    tributary: np.ndarray
    T: sp.csr_matrix
    sections: DeckSections

    @property
    def n_stations(self) -> int:
        return len(self.positions)

    def motion(self, q):
        """``(h, p, alpha)`` at every station: shape (n, 3) for q (nq,), (n, 3, k) for (nq, k)."""
        x = self.T @ np.asarray(q)
        return x.reshape((self.n_stations, 3) + x.shape[1:])

    def row(self, station: int, axis: str):
        """Dense row of T giving motion ``axis`` ('h', 'p', 'alpha') of a station."""
        return self.T.getrow(3 * int(station) + AXES.index(axis)).toarray().ravel()

    def midspan(self) -> int:
        """Index of the station nearest the middle of the deck (by position)."""
        s = self.positions - self.positions[0]
        return int(np.argmin(np.abs(s - s[-1] / 2)))

    @classmethod
    def from_sections(cls, sections: DeckSections) -> "Stations":
        """Signed rows ``h = -uz, p = +uy, alpha = -rx`` of the sections' motion map."""
        n = sections.n_sections
        rows = np.array([6 * s + AERO_DOFS[a][0] for s in range(n) for a in AXES])
        signs = np.tile([AERO_DOFS[a][1] for a in AXES], n)
        sel = sp.csr_matrix((signs, (np.arange(3 * n), rows)), shape=(3 * n, 6 * n))
        return cls(sections.positions, sections.tributary, (sel @ sections.G).tocsr(),
                   sections)


def deck_geometry(structure):
    """Deck nodes of a frame and the lengths of its deck segments (m).

    Raises ValueError unless there are two or more deck nodes ordered along
    +x on a straight deck.
    """
    deck = np.asarray(structure.deck_nodes, int)
    if len(deck) < 2:
        raise ValueError("the structure needs at least two deck nodes for aerodynamic forces")
    X = structure.nodes[deck]
    d = np.diff(X, axis=0)
    seg = np.linalg.norm(d, axis=1)
    if np.any(seg <= 0):
        raise ValueError("consecutive deck nodes coincide")
    if np.any(np.abs(d[:, 1:]).max(axis=1) > 1e-6 * seg) or np.any(d[:, 0] <= 0):
        raise ValueError("deck nodes must be ordered along +x on a straight deck (y, z constant)")
    return deck, seg


def stations_of(system) -> Stations:
    """The aerodynamic stations of an assembled frame, imported or modal model.

    Raises
    ------
    ValueError
        The model has no deck stations (an imported model without a
        ``[deck]`` station definition) or a frame's deck is not straight.
    """
    if isinstance(system, AssembledSystem):
        st = system.structure
        deck, seg = deck_geometry(st)
        sections = frame_sections(system, deck, tributary_lengths(seg), st.symmetry_x)
        return Stations.from_sections(sections)
    sections = getattr(system, "deck", None)
    if sections is None:
        raise ValueError(f"the model {getattr(system, 'name', '')!r} has no deck stations "
                         f"for the aerodynamic forces: define them (for a case file, the "
                         f"[deck] table's stations)")
    return Stations.from_sections(sections)
