"""Sparse assembly, rigid links and supports.

The unconstrained model has ``6 n`` DOFs.  Rigid links and supports are
applied by a sparse transformation ``u_full = T q`` whose columns are the
independent DOFs ``q``: master and ordinary DOFs that are neither supported
nor slaved.  DOFs that carry neither stiffness nor mass after that (the
rotations of a node joined only by trusses) are dropped as well.  The reduced
matrices are ``T^T K T`` and ``T^T M T``.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .._memory import format_bytes, physical_memory
from ..errors import ModelSizeError
from . import elements as el
from .model import COMPONENTS, Beam, Truss, Structure, component_index


#: Peak memory of assembly and natural modes per element, bytes: 144 entries
#: of K and of M, each a float and two int64 indices, held twice (element
#: lists and concatenated COO), plus the element objects.  Measured: 13.5 KB
#: per element on a 100 000-element deck (1.34 GB peak).
BYTES_PER_ELEMENT = 14_000
#: Per node (six DOFs): vectors, the constraint map, a few Lanczos vectors.
BYTES_PER_NODE = 2_000


def model_memory(n_nodes: int, n_elements: int) -> int:
    """Estimated peak bytes to assemble a model and compute its natural modes."""
    return int(BYTES_PER_ELEMENT * n_elements + BYTES_PER_NODE * n_nodes)


def check_model_size(n_nodes: int, n_elements: int, what: str = "the model") -> None:
    """Refuse a model that cannot be assembled in this machine's memory.

    Called before anything is allocated (by :func:`assemble`, and earlier
    by the deck and case-file builders, which know the counts first).

    Raises
    ------
    ModelSizeError
        The estimate (:func:`model_memory`) exceeds :func:`physical_memory`;
        the message gives the counts, the estimate and the memory.
    """
    need, have = model_memory(n_nodes, n_elements), physical_memory()
    if need > have:
        raise ModelSizeError(
            f"{what} has {n_elements} elements and {6 * n_nodes} DOFs: assembling it would need "
            f"about {format_bytes(need)} of memory, more than this machine's "
            f"{format_bytes(have)}; use fewer elements")


class MechanismError(ValueError):
    """The constrained structure can move without straining (singular K)."""


class UnstableStructureError(ValueError):
    """The stiffness (elastic plus geometric) is indefinite: the structure is
    unstable (buckled) under its prestress."""


def compressed_elements(structure: Structure) -> str:
    """Which elements are in compression, by group: ``"group 'stay' (2 elements,
    down to -5e+09 N)"``, or '' if none."""
    groups: dict = {}
    for k, e in enumerate(structure.elements):
        force = e.tension if isinstance(e, Truss) else e.axial_force
        if force < 0:
            g = groups.setdefault((type(e).__name__, e.group), [0, 0.0, k])
            g[0] += 1
            g[1] = min(g[1], force)
    return "; ".join(f"{kind.lower()} group {group!r} ({n} element{'s' * (n > 1)} from "
                     f"element {first}, {'tension' if kind == 'Truss' else 'axial force'} "
                     f"down to {low:.3g} N)"
                     for (kind, group), (n, low, first) in groups.items())


def unstable_message(structure: Structure | None, n_negative, lost: str = "") -> str:
    """The message of :class:`UnstableStructureError` (``structure`` None for
    an imported model; ``lost``: the element group whose stiffness the
    buckling mode loses, :func:`lost_stiffness`, where known)."""
    count = f"{n_negative} negative eigenvalue{'s' * (n_negative != 1)}" \
        if n_negative else "negative eigenvalues"
    if structure is None:
        return (f"the model is unstable: its stiffness matrix has {count} (a buckled state, "
                f"or an indefinite stiffness written by the exporting program)")
    which = compressed_elements(structure)
    cause = (f"compressed: {which}" if which else
             "no element is in compression (check for negative stiffness values)")
    where = f"; the buckling mode loses its stiffness in {lost}" if lost else ""
    return (f"the structure {structure.name!r} is unstable under its prestress: its stiffness "
            f"(elastic + geometric) has {count}, a buckled state{where}; {cause}")


def lost_stiffness(structure: Structure, K, T) -> str:
    """The element group whose elements hold the most negative strain energy
    in the lowest (buckling) eigenvector of the reduced stiffness ``K``
    (``T`` maps it to the model's DOFs), e.g. ``"truss group 'stay'"``; ''
    when it cannot be told (the eigen-solve fails, no group is negative)."""
    d = np.abs(K.diagonal())
    if not np.all(d > 0):
        return ""
    s = sp.diags(1 / np.sqrt(d))
    try:
        _, v = spla.eigsh((s @ K @ s).tocsc(), k=1, which="SA", tol=1e-6, maxiter=2000)
    except (spla.ArpackError, spla.ArpackNoConvergence, ValueError):
        return ""
    u = T @ (s @ v[:, 0])
    groups: dict = {}
    for e in structure.elements:
        groups.setdefault((type(e).__name__.lower(), e.group), []).append(e)
    energy = {}
    for key, elems in groups.items():
        Kg, _ = assemble_full(replace(structure, elements=tuple(elems), springs=(),
                                      point_masses=(), rigid_links=()), "lumped")
        energy[key] = float(u @ (Kg @ u))
    (kind, group), low = min(energy.items(), key=lambda kv: kv[1])
    return f"{kind} group {group!r}" if low < 0 else ""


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
    check_model_size(structure.n_nodes, len(structure.elements),
                     f"the structure {structure.name!r}")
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


#: lowest eigenvalue of the diagonally scaled stiffness, relative to its
#: norm (largest absolute row sum), below which the structure is a mechanism:
#: a few times the round-off of double precision.  The diagonal scaling and
#: the norm make the test independent of the units and of the size of the
#: stiffnesses (N or kN, m or mm, 1 or 1e9).  A mechanism computes at about
#: 1e-17; a sound cantilever of 3000 beam elements at 2e-15 (the lowest
#: eigenvalue falls like (h/L)^4).
MECHANISM_RELATIVE = 1e-15


def check_mechanism(K, structure: Structure, dofs, tol=1e-10, T=None):
    """Raise :class:`MechanismError` if the reduced stiffness is singular,
    :class:`UnstableStructureError` if it is indefinite (a buckled prestress).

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
    T : sparse matrix, shape (6 n, nq), optional
        Maps the reduced DOFs to the model's: with it, a buckled structure's
        message names the element group its buckling mode loses stiffness in.

    The message names the dominant component of the free motion and the node
    that moves most, e.g. "free to move in uy (largest at node 15)".
    """
    d = np.abs(K.diagonal())
    if d.size == 0:
        raise MechanismError(f"the structure {structure.name!r} has no free DOF with stiffness "
                             f"or mass (no elements, springs or point masses on unsupported "
                             f"nodes)")
    if np.any(d == 0):
        bad = int(np.flatnonzero(d == 0)[0])
        node, comp = divmod(int(dofs[bad]), 6)
        raise MechanismError(
            f"the structure {structure.name!r} is a mechanism after supports are applied: "
            f"DOF {COMPONENTS[comp]} of node {node} has no stiffness")
    s = sp.diags(1 / np.sqrt(d))
    Ks = (s @ K @ s).tocsc()
    try:
        # symmetric ordering and diagonal pivots: U's diagonal is D of
        # Ks = L D L^T, whose signs are the signs of the eigenvalues (Sylvester)
        lu = spla.splu(Ks, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})
        u = lu.U.diagonal()
        big = np.abs(u).max()
        singular = np.abs(u).min() < tol * big
        negative = int(np.count_nonzero(u < -tol * big))
        if negative and np.array_equal(lu.perm_r, lu.perm_c):
            lost = lost_stiffness(structure, K, T) if T is not None else ""
            raise UnstableStructureError(unstable_message(structure, negative, lost))
    except RuntimeError:  # "Factor is exactly singular"
        singular = True
    if not singular:
        return
    # a small pivot is also what a finely meshed beam gives (the conditioning
    # of K grows like (L/h)^4): a mechanism's lowest eigenvalue of the scaled
    # stiffness is at round-off, a fine beam's about pi^4 (h/L)^4
    near = _near_null(Ks)
    if near[0][0] > MECHANISM_RELATIVE * _norm(Ks):
        return
    raise MechanismError(
        f"the structure {structure.name!r} is a mechanism after supports are applied: "
        f"{_free_motion(Ks, dofs, near=near)}; add supports or stiffness")


def _norm(Ks) -> float:
    """Largest absolute row sum of a matrix (an upper bound of its eigenvalues)."""
    return float(np.asarray(abs(Ks).sum(axis=1)).max())


#: shift of the inverse iteration of :func:`_near_null`, relative to the norm
#: of the scaled stiffness: above round-off (the shifted matrix factors
#: stably), below the lowest eigenvalue of any sound model it must tell from a
#: mechanism (a fine mesh has many eigenvalues below a larger shift, and the
#: null vector does not separate from them)
NEAR_NULL_SHIFT = 1e-14


def _near_null(Ks, k=6, max_iter=60, rtol=1e-3):
    """Lowest eigenvalues (k,) and vectors (n, k) of a diagonally scaled
    stiffness, by block inverse iteration on ``Ks + mu I`` (mu =
    :data:`NEAR_NULL_SHIFT` x its norm), iterated until the lowest Ritz value
    settles (relative ``rtol``, or to round-off)."""
    n = Ks.shape[0]
    k = min(k, n)
    mu = NEAR_NULL_SHIFT * _norm(Ks)
    lu = spla.splu((Ks + mu * sp.identity(n, format="csc")).tocsc(), permc_spec="COLAMD")
    X = np.random.default_rng(0).standard_normal((n, k))
    last = np.inf
    for _ in range(max_iter):
        X, _r = np.linalg.qr(lu.solve(X))
        lam, W = np.linalg.eigh(X.T @ (Ks @ X))
        if abs(lam[0] - last) <= rtol * abs(lam[0]) + 1e-2 * np.finfo(float).eps * mu / \
                NEAR_NULL_SHIFT:
            break
        last = lam[0]
    return lam, X @ W


def _free_motion(Ks, dofs, k=6, near=None):
    """Describe the null space of a singular, diagonally scaled stiffness.

    Block inverse iteration on ``Ks + 1e-8 I`` finds the near-null vectors;
    the message names their number, dominant components and the node that
    moves most.
    """
    lam, V = _near_null(Ks, k) if near is None else near
    zero = lam < 10 * MECHANISM_RELATIVE * _norm(Ks)
    null = V[:, zero] if np.any(zero) else V[:, :1]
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
        check_mechanism(Kr, structure, dofs, T=T)
    return AssembledSystem(structure, Kr, Mr, T, mass_kind, dofs)
