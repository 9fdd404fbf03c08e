"""Sparse assembly, rigid links and supports.

The unconstrained model has ``6 n`` DOFs.  Rigid links and supports are
applied by a sparse transformation ``u_full = T q`` whose columns are the
independent DOFs ``q``: master and ordinary DOFs that are neither supported
nor slaved.  DOFs that carry neither stiffness nor mass after that (the
rotations of a node joined only by trusses) are dropped as well.  The reduced
matrices are ``T^T K T`` and ``T^T M T``.
"""
from __future__ import annotations

from dataclasses import dataclass
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import elements as el
from .model import COMPONENTS, Beam, Truss, Structure, component_index


class MechanismError(ValueError):
    """The constrained structure can move without straining (singular K)."""


@dataclass(frozen=True, eq=False)
class AssembledSystem:
    """Reduced stiffness and mass matrices of a constrained structure.

    Attributes
    ----------
    structure : Structure
    K, M : scipy.sparse.csr_matrix, shape (nq, nq)
        Reduced stiffness (N/m, N m/rad) and mass (kg, kg m^2).
    T : scipy.sparse.csr_matrix, shape (6 n, nq)
        Maps independent DOFs to all DOFs of the model.
    mass_kind : str
    dofs : ndarray of int, shape (nq,)
        Full-model index (``6 node + component``) of each independent DOF.
    """

    structure: Structure
    K: sp.csr_matrix
    M: sp.csr_matrix
    T: sp.csr_matrix
    mass_kind: str
    dofs: np.ndarray

    #: K and M are physical matrices (full-order and time-domain can run)
    physical = True

    @property
    def n_dofs(self) -> int:
        return self.K.shape[0]

    @property
    def deck_width(self) -> float:
        """Deck width B of the structure, m."""
        return self.structure.deck_width

    @property
    def name(self) -> str:
        return self.structure.name

    def section_properties(self):
        """Deck mass (kg/m) and mass moment (kg m^2/m) per length: the deck
        nodes' lumped uz and rx mass over the deck's length (NaN for a deck
        of zero length)."""
        st = self.structure
        full_to_q = -np.ones(st.n_dofs, int)
        full_to_q[self.dofs] = np.arange(len(self.dofs))
        Md = self.M.diagonal()
        X = st.nodes[list(st.deck_nodes)]
        length = float(np.linalg.norm(X[-1] - X[0]))
        out = []
        for comp in (2, 3):
            q = full_to_q[[6 * d + comp for d in st.deck_nodes]]
            out.append(Md[q[q >= 0]].sum() / length if length > 0 else np.nan)
        return tuple(out)

    def reduce(self, A_full):
        """``T^T A T`` for a sparse matrix on all ``6 n`` DOFs."""
        return (self.T.T @ sp.csr_matrix(A_full) @ self.T).tocsr()

    def expand(self, q):
        """Full ``6 n`` DOF vectors from reduced ones, shape (6n,) or (6n, k)."""
        return self.T @ q



def _skew(r):
    x, y, z = r
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]], float)


def assemble_full(structure: Structure, mass_kind: str = "lumped"):
    """Unconstrained sparse K and M (6 n x 6 n) of a structure."""
    if mass_kind not in ("lumped", "consistent"):
        raise ValueError(f"mass_kind must be 'lumped' or 'consistent', got {mass_kind!r}")
    X = structure.nodes
    n = structure.n_dofs
    rows, cols, kv, mv = [], [], [], []
    for e in structure.elements:
        if isinstance(e, Beam):
            Ke, Me = el.beam_matrices(X[e.i], X[e.j], e.orientation, e.section, mass_kind,
                                      e.axial_force)
        elif isinstance(e, Truss):
            Ke, Me = el.truss_matrices(X[e.i], X[e.j], e.EA, e.mass, e.tension, mass_kind)
        else:
            raise TypeError(f"unknown element type {type(e).__name__}")
        idx = np.r_[6 * e.i:6 * e.i + 6, 6 * e.j:6 * e.j + 6]
        rows.append(np.repeat(idx, 12))
        cols.append(np.tile(idx, 12))
        kv.append(Ke.ravel())
        mv.append(Me.ravel())
    for p in structure.point_masses:
        idx = np.arange(6 * p.node, 6 * p.node + 6)
        Me = el.point_mass_matrix(p.mass, p.inertia)
        rows.append(np.repeat(idx, 6)); cols.append(np.tile(idx, 6))
        kv.append(np.zeros(36)); mv.append(Me.ravel())
    for s in structure.springs:
        idx = np.arange(6 * s.node, 6 * s.node + 6)
        rows.append(idx); cols.append(idx)
        kv.append(np.asarray(s.stiffness, float)); mv.append(np.zeros(6))
    if rows:
        r, c = np.concatenate(rows), np.concatenate(cols)
        K = sp.coo_matrix((np.concatenate(kv), (r, c)), shape=(n, n)).tocsr()
        M = sp.coo_matrix((np.concatenate(mv), (r, c)), shape=(n, n)).tocsr()
    else:
        K = sp.csr_matrix((n, n)); M = sp.csr_matrix((n, n))
    K.eliminate_zeros(); M.eliminate_zeros()
    return K, M


def constraint_transform(structure: Structure):
    """Sparse T (6n x nq) applying rigid links and supports, and the full
    index of each independent DOF."""
    n = structure.n_dofs
    X = structure.nodes
    master_of = {}
    for link in structure.rigid_links:
        if link.slave in master_of:
            raise ValueError(f"node {link.slave} is the slave of two rigid links")
        if link.slave == link.master:
            raise ValueError(f"rigid link from node {link.slave} to itself")
        master_of[link.slave] = link.master

    def root(s, seen=()):
        m = master_of[s]
        if m in seen:
            raise ValueError(f"rigid links form a cycle through node {s}")
        return root(m, seen + (s,)) if m in master_of else m

    fixed = np.zeros(n, bool)
    for node, comps in structure.supports.items():
        if node in master_of:
            raise ValueError(f"node {node} is a rigid-link slave and cannot be supported")
        for c in comps:
            fixed[6 * node + component_index(c)] = True
    slave = np.zeros(n, bool)
    for s in master_of:
        slave[6 * s:6 * s + 6] = True
    indep = np.flatnonzero(~fixed & ~slave)
    col = -np.ones(n, int)
    col[indep] = np.arange(len(indep))
    rows, cols, vals = list(indep), list(col[indep]), [1.0] * len(indep)
    for s in master_of:
        m = root(s)
        C = np.eye(6)
        C[0:3, 3:6] = -_skew(X[s] - X[m])
        for a in range(6):
            for b in range(6):
                j = 6 * m + b
                if C[a, b] != 0.0 and col[j] >= 0:
                    rows.append(6 * s + a); cols.append(col[j]); vals.append(C[a, b])
    T = sp.coo_matrix((vals, (rows, cols)), shape=(n, len(indep))).tocsr()
    return T, indep


def _drop_empty(T, K, M):
    """Reduce K and M by T and drop the DOFs that carry neither stiffness nor mass.

    Returns the trimmed T, the reduced K and M, and the mask of kept columns.
    """
    Kr = (T.T @ K @ T).tocsr()
    Mr = (T.T @ M @ T).tocsr()
    kd = np.asarray(abs(Kr).sum(axis=1)).ravel()
    md = np.asarray(abs(Mr).sum(axis=1)).ravel()
    keep = (kd > 0) | (md > 0)
    idx = np.flatnonzero(keep)
    return T[:, idx].tocsr(), Kr[idx][:, idx], Mr[idx][:, idx], keep


def check_mechanism(K, structure: Structure, dofs, tol=1e-10):
    """Raise :class:`MechanismError` if the reduced stiffness is singular.

    Parameters
    ----------
    K : sparse matrix, shape (nq, nq)
        Reduced stiffness.
    structure : Structure
        Named in the message.
    dofs : ndarray of int, shape (nq,)
        Full-model index of each reduced DOF (names the DOF that moves).
    tol : float
        A pivot of the diagonally scaled LU factors below ``tol`` times the
        largest one counts as zero.

    The message names the dominant component of the free motion and the node
    that moves most, e.g. "free to move in uy (largest at node 15)".
    """
    d = np.abs(K.diagonal())
    if np.any(d == 0):
        bad = int(np.flatnonzero(d == 0)[0])
        node, comp = divmod(int(dofs[bad]), 6)
        raise MechanismError(
            f"the structure {structure.name!r} is a mechanism after supports are applied: "
            f"DOF {COMPONENTS[comp]} of node {node} has no stiffness")
    s = sp.diags(1 / np.sqrt(d))
    Ks = (s @ K @ s).tocsc()
    try:
        u = np.abs(spla.splu(Ks, permc_spec="COLAMD").U.diagonal())
        singular = u.min() < tol * u.max()
    except RuntimeError:  # "Factor is exactly singular"
        singular = True
    if singular:
        raise MechanismError(
            f"the structure {structure.name!r} is a mechanism after supports are applied: "
            f"{_free_motion(Ks, dofs)}; add supports or stiffness")


def _free_motion(Ks, dofs, k=6):
    """Describe the null space of a singular, diagonally scaled stiffness.

    Block inverse iteration on ``Ks + 1e-8 I`` finds the near-null vectors;
    the message names their number, dominant components and the node that
    moves most.
    """
    n = Ks.shape[0]
    k = min(k, n)
    lu = spla.splu((Ks + 1e-8 * sp.identity(n, format="csc")).tocsc(), permc_spec="COLAMD")
    X = np.random.default_rng(0).standard_normal((n, k))
    for _ in range(4):
        X, _r = np.linalg.qr(lu.solve(X))
    lam, W = np.linalg.eigh(X.T @ (Ks @ X))
    null = X @ W[:, lam < 1e-9] if np.any(lam < 1e-9) else X @ W[:, :1]
    comp = np.asarray(dofs) % 6
    share = np.bincount(comp, weights=(null**2).sum(axis=1), minlength=6)
    share /= share.sum()
    main = [COMPONENTS[c] for c in np.argsort(share)[::-1] if share[c] > 0.05]
    node = int(dofs[int(np.argmax(np.abs(null[:, 0])))]) // 6
    what = ("it is free to move" if null.shape[1] == 1 else
            f"it has {null.shape[1]} independent free motions,")
    return f"{what} in {', '.join(main)} (largest at node {node})"


def assemble(structure: Structure, mass_kind: str = "lumped", check: bool = True
             ) -> AssembledSystem:
    """Assemble the reduced sparse K and M of a structure.

    Parameters
    ----------
    structure : Structure
    mass_kind : {'lumped', 'consistent'}
        For beams and trusses alike; point masses are always lumped.
    check : bool
        Raise :class:`MechanismError` if the constrained structure is a
        mechanism.

    Examples
    --------
    >>> from flutterbench.cases import get_case
    >>> sysm = assemble(get_case("case1").structure)
    >>> sysm.K.shape == sysm.M.shape
    True
    """
    K, M = assemble_full(structure, mass_kind)
    T, dofs = constraint_transform(structure)
    T, Kr, Mr, keep = _drop_empty(T, K, M)
    dofs = dofs[keep]
    Kr = ((Kr + Kr.T) * 0.5).tocsr()
    Mr = ((Mr + Mr.T) * 0.5).tocsr()
    if check:
        check_mechanism(Kr, structure, dofs)
    return AssembledSystem(structure, Kr, Mr, T, mass_kind, dofs)
