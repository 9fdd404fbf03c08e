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
from .kinematics import MECHANISM_SINGULAR_VALUE, deformation_operator, strain_free_motions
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


#: pivot of the diagonally scaled stiffness's LDL^T factors, relative to the
#: DOF's diagonal entry, below which :func:`check_mechanism` runs the
#: kinematic test (:mod:`.kinematics`).  A cheap screen, not the criterion: a
#: mechanism's pivot is round-off (measured 1e-16 to 9e-13 for 20 to 12 000
#: beam elements, growing about like the number of DOFs), but a sound beam's
#: pivots fall like (h/L)^3 (7e-11 at 3000 elements, 1.1e-12 at 12 000), so
#: that below this ratio the two overlap and only the kinematics tell them
#: apart.  Coarse models, whose smallest pivot is well above it, cost one
#: factorization.
PIVOT_SCREEN = 1e-8


def check_mechanism(K, structure: Structure, dofs, tol=1e-10, T=None):
    """Raise :class:`MechanismError` if the constrained structure can move
    without straining (singular K), :class:`UnstableStructureError` if its
    stiffness is indefinite (a buckled prestress).

    Parameters
    ----------
    K : sparse matrix, shape (nq, nq)
        Reduced stiffness.
    structure : Structure
        Named in the message; its elements define the kinematic test.
    dofs : ndarray of int, shape (nq,)
        Full-model index of each reduced DOF (names the DOF that moves).
    tol : float
        A pivot of the diagonally scaled factors below ``-tol`` times the
        largest one counts as negative (an unstable structure).
    T : sparse matrix, shape (6 n, nq), optional
        Maps the reduced DOFs to the model's (rigid links included); without
        it, the reduced DOFs are taken as the model's DOFs ``dofs`` (no rigid
        links).  With it, a buckled structure's message also names the element
        group its buckling mode loses stiffness in.

    Notes
    -----
    The scaled stiffness is factored without numerical pivoting (symmetric
    ordering, diagonal pivots: ``Ks = L D L^T``, the signs of ``D`` are the
    signs of the eigenvalues).  If a pivot is below :data:`PIVOT_SCREEN` times
    its diagonal entry (or the factor is exactly singular), the structure is
    judged on its kinematics: it is a mechanism if its deformation operator
    has a singular value below
    :data:`~.kinematics.MECHANISM_SINGULAR_VALUE` (:mod:`.kinematics`), a
    test independent of units, stiffness scale and mesh fineness.  The
    message names the number of free motions, their dominant components and
    the node that moves most, e.g. "free to move in uy (largest at node 15)".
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
        lu = spla.splu(Ks, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})
        u = lu.U.diagonal()
        big = np.abs(u).max()
        negative = int(np.count_nonzero(u < -tol * big))
        if negative and np.array_equal(lu.perm_r, lu.perm_c):
            lost = lost_stiffness(structure, K, T) if T is not None else ""
            raise UnstableStructureError(unstable_message(structure, negative, lost))
        # Ks has a unit diagonal: a pivot is its ratio to the DOF's diagonal entry
        small = np.abs(u).min() < PIVOT_SCREEN
    except RuntimeError:  # "Factor is exactly singular"
        small = True
    if not small:
        return
    if T is None:
        T = sp.csr_matrix((np.ones(len(dofs)), (np.asarray(dofs), np.arange(len(dofs)))),
                          shape=(structure.n_dofs, len(dofs)))
    B = deformation_operator(structure) @ T
    # two vectors decide (a null vector dominates after one step of the
    # inverse iteration); six, for the message, only for a mechanism
    if strain_free_motions(B, k=2)[0][0] >= MECHANISM_SINGULAR_VALUE:
        return
    sigma, V = strain_free_motions(B)
    null = sigma < MECHANISM_SINGULAR_VALUE
    null[0] = True            # the two-vector run found a strain-free motion
    raise MechanismError(
        f"the structure {structure.name!r} is a mechanism after supports are applied: "
        f"{_free_motion(V[:, null], dofs, d)}; add supports or stiffness")


def _free_motion(V, dofs, d):
    """Describe strain-free motions ``V`` (nq, k) of the reduced DOFs: their
    number, dominant components (shares of the motion in the diagonally
    scaled coordinates ``sqrt(d) V``) and the node that moves most."""
    null, _r = np.linalg.qr(V * np.sqrt(d)[:, None])   # an orthonormal basis
    moves = (null**2).sum(axis=1)                        # independent of the basis
    comp = np.asarray(dofs) % 6
    share = np.bincount(comp, weights=moves, minlength=6)
    share /= share.sum()
    main = [COMPONENTS[c] for c in np.argsort(share)[::-1] if share[c] > 0.05]
    node = int(dofs[int(np.argmax(moves))]) // 6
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
