"""Models that are not built of our elements: imported matrices and modal data.

:class:`MatrixSystem` holds the stiffness and mass matrices of a model
exported from another finite-element program (ANSYS, Abaqus, Code_Aster,
SAP2000, Midas, ...) on its independent DOFs, the node and component of each
DOF, node coordinates and the deck sections (:mod:`.sections`).
:class:`ModalSystem` is a model known only by its natural modes: the
generalised coordinates are its DOFs (``M = diag(m_g)``,
``K = diag(w^2 m_g)``) and the deck sections read their motion straight
from the mode shapes at the stations.  Both offer what the solvers use of an
:class:`~.assembly.AssembledSystem` (``K``, ``M``, ``n_dofs``,
``deck_width``, ``mass_kind``, ``expand``) plus the deck's kinetic-energy
shares and mirror symmetry for the mode labels.

:func:`check_matrices` validates imported matrices (square, matching,
symmetric, finite, a DOF map of the right size, no mass-less decoupled DOF)
and drops the DOFs that carry neither stiffness nor mass (constrained DOFs
written as zero rows, as in an ANSYS ``.full`` file).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .sections import DeckSections

#: relative asymmetry ``max|A - A^T| / max|A|`` above which a matrix is refused
SYMMETRY_TOL = 1e-8


@dataclass(frozen=True, eq=False)
class MatrixSystem:
    """Stiffness and mass matrices of an imported model.

    Attributes
    ----------
    K, M : scipy.sparse.csr_matrix, shape (nq, nq)
        Stiffness (N/m, N m/rad) and mass (kg, kg m^2) on the independent DOFs.
    dof_nodes : ndarray of int, shape (nq,)
        Node identifier (the other program's node number) of each DOF.
    dof_components : ndarray of int, shape (nq,)
        Component 0-5 (ux, uy, uz, rx, ry, rz in the bridge axes) of each DOF.
    node_ids : ndarray of int, shape (n,)
    coordinates : ndarray, shape (n, 3), m, or None
        Node coordinates in the bridge axes (x along the deck, y lateral, z up).
    deck : DeckSections or None
        The deck's sections (None: the mode labels use the whole model).
    deck_width : float or None, m
        None: not given (no flutter analysis possible).
    name, description : str
    mass_kind : str
        ``'imported'`` (the other program's mass matrix).
    """

    K: sp.csr_matrix
    M: sp.csr_matrix
    dof_nodes: np.ndarray
    dof_components: np.ndarray
    node_ids: np.ndarray
    coordinates: np.ndarray | None = None
    deck: DeckSections | None = None
    deck_width: float | None = None
    name: str = "model"
    description: str = ""
    mass_kind: str = "imported"
    #: K and M are physical matrices (full-order and time-domain can run)
    physical = True

    @property
    def n_dofs(self) -> int:
        return self.K.shape[0]

    def expand(self, q):
        """The DOF vectors themselves (every DOF of the matrices is independent)."""
        return q

    def dof_index(self) -> dict:
        """``(node, component) -> DOF index``."""
        return {(int(n), int(c)): k for k, (n, c) in
                enumerate(zip(self.dof_nodes, self.dof_components))}

    def deck_energy(self, shapes):
        """Deck kinetic-energy shares (k, 4) and deck fraction (k,) of shapes (nq, k)."""
        shapes = np.atleast_2d(np.asarray(shapes).T).T
        total = np.einsum("ik,ik->k", shapes, self.M @ shapes)
        if self.deck is None:  # the whole model is the deck: energy per DOF component
            e = np.column_stack([_subset_energy(self.M, shapes, self.dof_components == c)
                                 for c in (2, 1, 3, 0)])
            frac = np.ones(shapes.shape[1])
        else:
            e = self.deck.energy(shapes)
            d = self.deck.dofs
            Md = self.M[d][:, d]
            frac = np.einsum("ik,ik->k", shapes[d], Md @ shapes[d]) / np.where(
                total > 0, total, 1.0)
        tot = e.sum(axis=1)
        return e / np.where(tot > 0, tot, 1.0)[:, None], np.clip(frac, 0.0, 1.0)

    def mirror_symmetry(self, shapes):
        if self.deck is None:
            return np.full(np.atleast_2d(np.asarray(shapes).T).shape[0], np.nan)
        return self.deck.mirror_correlation(shapes)

    def section_properties(self):
        """Deck mass (kg/m) and mass moment (kg m^2/m) per length from the sections."""
        return _section_properties(self.deck)


def _subset_energy(M, shapes, mask):
    idx = np.flatnonzero(mask)
    phi = shapes[idx]
    return np.einsum("ik,ik->k", phi, M[idx][:, idx] @ phi)


def _section_properties(deck):
    if deck is None or deck.length <= 0:
        return float("nan"), float("nan")
    return (float(deck.mass[:, 2].sum() / deck.length),
            float(deck.mass[:, 3].sum() / deck.length))


@dataclass(frozen=True, eq=False)
class ModalSystem:
    """A model given by its natural modes (frequencies, generalised masses and
    mode shapes at the deck stations).

    Attributes
    ----------
    omega : ndarray, shape (m,), rad/s
        Natural circular frequencies, increasing.
    generalized_mass : ndarray, shape (m,), kg (or kg m^2)
        ``phi^T M phi`` of each given shape.
    deck : DeckSections
        Stations; ``deck.G`` (6 n x m) holds the mode shapes at them.
    deck_width : float or None, m
    """

    omega: np.ndarray
    generalized_mass: np.ndarray
    deck: DeckSections
    deck_width: float | None = None
    name: str = "model"
    description: str = ""
    mass_kind: str = "modal"
    #: K and M are modal (diagonal), not physical: full-order cannot run
    physical = False

    @property
    def K(self):
        return sp.diags(self.omega ** 2 * self.generalized_mass).tocsr()

    @property
    def M(self):
        return sp.diags(self.generalized_mass).tocsr()

    @property
    def n_dofs(self) -> int:
        return len(self.omega)

    def expand(self, q):
        return q

    def deck_energy(self, shapes):
        shapes = np.atleast_2d(np.asarray(shapes).T).T
        total = (self.generalized_mass[:, None] * np.abs(shapes) ** 2).sum(axis=0)
        r = self.deck.motion(shapes)
        deck_all = np.einsum("sc,sck->k", self.deck.mass, np.abs(r) ** 2)
        e = self.deck.energy(shapes)
        tot = e.sum(axis=1)
        frac = deck_all / np.where(total > 0, total, 1.0)
        return e / np.where(tot > 0, tot, 1.0)[:, None], np.clip(frac, 0.0, 1.0)

    def mirror_symmetry(self, shapes):
        return self.deck.mirror_correlation(shapes)

    def section_properties(self):
        return _section_properties(self.deck)

    def exact_modes(self, n_modes):
        """The lowest ``n_modes`` modes: eigenvalues and mass-normalised unit vectors."""
        order = np.argsort(self.omega, kind="stable")[:n_modes]
        V = np.zeros((self.n_dofs, len(order)))
        V[order, np.arange(len(order))] = 1.0 / np.sqrt(self.generalized_mass[order])
        return self.omega[order] ** 2, V


def check_matrices(K, M, source="matrices", dof_names=None):
    """Validate imported stiffness and mass matrices.

    Parameters
    ----------
    K, M : sparse matrix or ndarray
    source : str
        Named in the messages (e.g. the files).
    dof_names : sequence of str, optional
        Name of each DOF (e.g. ``'node 12 uz'``), for the messages.

    Returns
    -------
    K, M : scipy.sparse.csr_matrix, shape (keep.sum(), keep.sum())
        Symmetrised exactly (``(A + A^T) / 2``), on the kept DOFs only.
    keep : ndarray of bool, shape (n,)
        DOFs kept: those with stiffness or mass (all-zero rows are
        constrained DOFs and dropped).

    Raises
    ------
    ValueError
        Not square, different sizes, not finite, not symmetric, a negative
        mass on the diagonal, no mass at all, or a DOF with neither mass
        nor stiffness coupling to the rest of the model.
    """
    out = []
    for what, A in (("stiffness", K), ("mass", M)):
        A = sp.csr_matrix(A, dtype=float)
        if A.shape[0] != A.shape[1]:
            raise ValueError(f"{source}: the {what} matrix is not square ({A.shape[0]} x "
                             f"{A.shape[1]})")
        if not np.all(np.isfinite(A.data)):
            raise ValueError(f"{source}: the {what} matrix has non-finite entries")
        out.append(A)
    K, M = out
    if K.shape != M.shape:
        raise ValueError(f"{source}: the stiffness matrix is {K.shape[0]} x {K.shape[1]} but "
                         f"the mass matrix {M.shape[0]} x {M.shape[1]}")
    name = (lambda i: dof_names[i]) if dof_names is not None else (lambda i: f"DOF {i + 1}")
    for what, A in (("stiffness", K), ("mass", M)):
        big = abs(A).max() if A.nnz else 0.0
        asym = abs(A - A.T).max() if A.nnz else 0.0
        if asym > SYMMETRY_TOL * big:
            D = abs(A - A.T).tocoo()
            k = int(np.argmax(D.data))
            raise ValueError(f"{source}: the {what} matrix is not symmetric (|A - A^T| = "
                             f"{asym:.3g} at {name(D.row[k])} / {name(D.col[k])}, "
                             f"max |A| = {big:.3g}); flutterbench needs symmetric K and M")
    md = M.diagonal()
    if np.any(md < 0):
        i = int(np.flatnonzero(md < 0)[0])
        raise ValueError(f"{source}: negative mass {md[i]:.3g} on the diagonal at {name(i)}")
    if M.nnz == 0 or not np.any(md > 0):
        raise ValueError(f"{source}: the mass matrix is zero (a mass-less model has no modes)")
    kr = np.asarray(abs(K).sum(axis=1)).ravel()
    mr = np.asarray(abs(M).sum(axis=1)).ravel()
    keep = (kr > 0) | (mr > 0)
    off = np.asarray(abs(K - sp.diags(K.diagonal())).sum(axis=1)).ravel()
    loose = keep & (mr == 0) & (off == 0)
    if np.any(loose):
        idx = np.flatnonzero(loose)
        listed = ", ".join(name(i) for i in idx[:5]) + (", ..." if len(idx) > 5 else "")
        raise ValueError(f"{source}: {len(idx)} mass-less DOF(s) with no stiffness coupling "
                         f"to the rest of the model ({listed}); such a DOF has no natural "
                         f"mode (a constrained DOF written as a diagonal entry?): remove it "
                         f"from the matrices or its row in the DOF map")
    K = ((K + K.T) * 0.5).tocsr()
    M = ((M + M.T) * 0.5).tocsr()
    idx = np.flatnonzero(keep)
    return K[idx][:, idx].tocsr(), M[idx][:, idx].tocsr(), keep
