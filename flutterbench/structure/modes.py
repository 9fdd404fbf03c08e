"""Natural modes by sparse shift-invert, mass-normalised and labelled.

Labels follow the paper: ``S``/``A`` for symmetric/antisymmetric about the
model's symmetry plane, and the dominant component of the deck's modal
kinetic energy: ``V`` vertical (uz), ``L`` lateral (uy), ``T`` torsional (rx),
``LS`` longitudinal sway (ux).  A mode with less than half of its kinetic
energy in the deck is labelled by the element group off the deck that carries
most of it (``"tower"``, ``"cable"``, ...).  With a lumped mass matrix the bending
rotations carry no mass; the shift-invert Lanczos iteration works with the
singular mass matrix directly (the infinite eigenvalues of the massless DOFs
map to zero and are never selected).  Small models (<= 60 DOFs) use the dense
analogue, a Cholesky-based shift-invert with ``eigh``, so repeated
frequencies get M-orthogonal shapes.  ARPACK starts from a fixed vector, so
results are reproducible to the last bit.

:func:`shift_invert_modes` (the certificate's enlarged basis) solves a
lumped model on its DOFs with mass instead, as a standard symmetric problem,
and recovers the shapes by one block solve: faster for many modes, and the
massless DOFs exact rather than left with the generalized iteration's
round-off.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from ..errors import NoMassError, TooManyModesError
from .assembly import AssembledSystem, UnstableStructureError, assemble, unstable_message
from .imported import MatrixSystem, ModalSystem
from .model import Beam, Structure

LABEL_COMPONENTS = {"LS": 0, "L": 1, "V": 2, "T": 3}
# a mode with less of its kinetic energy in the deck is labelled by the element
# group that carries most of the rest (e.g. "tower"), not as a deck mode
MIN_DECK_FRACTION = 0.5
#: a mode with less of its kinetic energy in the deck does not move the deck: what
#: the eigen-solve leaves there is round-off (humen's cable modes: 1e-27), whose split
#: into vertical, lateral, torsional and longitudinal shares changes from one solve to
#: the next, so the shares are 0
DECK_MOTION_FLOOR = 1e-12
#: largest model solved densely when ARPACK fails
DENSE_FALLBACK = 3000
# mirror sign of each component under the reflection x -> 2 x0 - x
_MIRROR_SIGN = np.array([-1.0, 1.0, 1.0, 1.0, -1.0, -1.0])


@dataclass(frozen=True, eq=False)
class Modes:
    """Natural modes of an assembled structure.

    Attributes
    ----------
    system : AssembledSystem
    omega : ndarray, shape (n,), rad/s
    shapes : ndarray, shape (nq, n)
        Mass-normalised mode shapes on the independent DOFs.
    labels : tuple of str
        E.g. ``"S-V"``.
    energy_share : ndarray, shape (n, 4)
        Share of the deck's kinetic energy in (vertical, lateral, torsional,
        longitudinal) motion (0 for a mode that does not move the deck:
        less than :data:`DECK_MOTION_FLOOR` of its kinetic energy there).
    deck_fraction : ndarray, shape (n,)
        Share of the whole kinetic energy that is in the deck.
    symmetry : ndarray, shape (n,)
        Mirror correlation in [-1, 1] (+1 symmetric, -1 antisymmetric; NaN
        without a symmetry plane).
    """

    system: AssembledSystem
    omega: np.ndarray
    shapes: np.ndarray
    labels: tuple
    energy_share: np.ndarray
    deck_fraction: np.ndarray
    symmetry: np.ndarray

    ENERGY_COMPONENTS = ("vertical", "lateral", "torsional", "longitudinal")

    @property
    def frequencies(self) -> np.ndarray:
        """Natural frequencies, Hz."""
        return self.omega / (2 * np.pi)

    @property
    def n_modes(self) -> int:
        return len(self.omega)

    def full_shapes(self) -> np.ndarray:
        """Mode shapes on all 6 n DOFs, shape (6n, n)."""
        return np.asarray(self.system.expand(self.shapes))

    def table(self):
        """Rows ``(mode, frequency_hz, label)``, modes numbered from 1."""
        return [(k + 1, float(f), lab) for k, (f, lab) in
                enumerate(zip(self.frequencies, self.labels))]


def _solve_dense(K, M, n, sigma=0.0):
    """The ``n`` eigenpairs nearest ``sigma`` of a small model, M-orthonormal.

    The dense analogue of shift-invert: with ``K - sigma M = L L^T`` the
    symmetric matrix ``L^-1 M L^-T`` has eigenvalues ``1 / (lambda - sigma)``,
    the wanted ones largest (accurate to round-off relative to them) and the
    massless DOFs of a singular (lumped) mass matrix at zero.  Repeated
    frequencies get M-orthogonal shapes.  If ``K - sigma M`` is indefinite
    (a shift inside the spectrum), the massless DOFs are condensed out of
    ``K`` statically (exact) and ``eigh`` solves the rest.
    """
    K, M = K.toarray(), M.toarray()
    mu_m = np.linalg.eigvalsh(M)
    rank = int(np.count_nonzero(mu_m > 1e-12 * max(mu_m.max(), 0.0)))
    if n > rank:
        raise TooManyModesError(n, rank, f"the {rank} modes of the model (DOFs with mass)")
    try:
        L = np.linalg.cholesky(K - sigma * M)
    except np.linalg.LinAlgError:
        return _solve_dense_condensed(K, M, n, sigma)
    Li = sla.solve_triangular(L, np.eye(len(K)), lower=True)
    mu, Y = np.linalg.eigh(Li @ M @ Li.T)
    pick = np.argsort(mu)[::-1][:n]
    lam = sigma + 1.0 / mu[pick]
    V = Li.T @ Y[:, pick]
    V /= np.sqrt(np.einsum("ik,ik->k", V, M @ V))
    order = np.argsort(lam)
    return lam[order], V[:, order]


def _solve_dense_condensed(K, M, n, sigma):
    mu, Q = np.linalg.eigh(M)
    has = mu > 1e-12 * mu.max()
    Qr, Q0 = Q[:, has] / np.sqrt(mu[has]), Q[:, ~has]
    Krr, Kr0, K00 = Qr.T @ K @ Qr, Qr.T @ K @ Q0, Q0.T @ K @ Q0
    G = -np.linalg.solve(K00, Kr0.T) if Q0.shape[1] else np.zeros((0, Qr.shape[1]))
    lam, Y = np.linalg.eigh(Krr + Kr0 @ G)
    pick = np.sort(np.argsort(np.abs(lam - sigma))[:n])
    return lam[pick], Qr @ Y[:, pick] + Q0 @ (G @ Y[:, pick])


def require_mass(system):
    """Raise :class:`~flutterbench.errors.NoMassError` if no DOF of an
    assembled or imported system carries mass, saying how to give it some."""
    if np.count_nonzero(system.M.diagonal() > 0):
        return
    st = getattr(system, "structure", None)
    if st is None:
        raise NoMassError("the model has no mass (its mass matrix is zero), so it has no "
                          "natural modes: export the mass matrix with the stiffness matrix")
    raise NoMassError(
        f"the model {st.name!r} has no mass, so it has no natural modes: give its sections "
        f"and trusses a mass per length (mass, kg/m, and for beams mass_moment, kg m^2/m: "
        f"[deck.section] or [frame.sections.NAME], [[frame.trusses]] mass) or add lumped "
        f"masses ([[frame.point_masses]]: node, mass in kg, inertia [Ix, Iy, Iz] in kg m^2)")


def _solve(K, M, n, sigma):
    N = K.shape[0]
    if n >= N - 1 or N <= 60:
        return _solve_dense(K, M, n, sigma)
    n_mass = int(np.count_nonzero(M.diagonal() > 0))
    if n > n_mass:
        raise TooManyModesError(n, n_mass, f"the {n_mass} modes of the model (DOFs with mass)")
    if n >= n_mass - 1:
        return _solve_dense(K, M, n, sigma)
    v0 = np.random.default_rng(12345).standard_normal(N)  # reproducible to the last bit
    try:
        w, V = spla.eigsh(K.tocsc(), k=n, M=M.tocsc(), sigma=sigma, which="LM", v0=v0)
    except spla.ArpackError:
        # an extreme scaling of the model (e.g. a span of hundreds of km) can
        # keep ARPACK from building its Lanczos basis: a larger one, then the
        # dense solution for a model small enough to hold densely
        try:
            w, V = spla.eigsh(K.tocsc(), k=n, M=M.tocsc(), sigma=sigma, which="LM", v0=v0,
                              ncv=min(N - 1, max(4 * n + 1, 60)))
        except spla.ArpackError:
            if N > DENSE_FALLBACK:
                raise
            return _solve_dense(K, M, n, sigma)
    order = np.argsort(w)
    return w[order], V[:, order]


def mirror_map(structure: Structure, nodes, tol=1e-6):
    """For each node in ``nodes``, its mirror image about ``symmetry_x`` (or -1)."""
    if structure.symmetry_x is None:
        return -np.ones(len(nodes), int)
    X = structure.nodes
    nodes = np.asarray(nodes, int)
    pts = X[nodes]
    mirrored = pts.copy()
    mirrored[:, 0] = 2 * structure.symmetry_x - pts[:, 0]
    scale = max(np.ptp(X[:, 0]), 1.0)
    out = -np.ones(len(nodes), int)
    if len(nodes) == 0:
        return out
    # nearest node to each mirror point (a k-d tree: O(n log n), not O(n^2))
    # (of coincident candidates the first one, as a linear search would give)
    k = min(2, len(nodes))
    d, b = cKDTree(pts).query(mirrored, k=k)
    d, b = d.reshape(len(nodes), k), b.reshape(len(nodes), k)
    tie = (d[:, -1] == d[:, 0]) & (b[:, -1] < b[:, 0])
    d, b = d[:, 0], np.where(tie, b[:, -1], b[:, 0])
    hit = d <= tol * scale
    out[hit] = nodes[b[hit]]
    return out


def deck_energy(system: AssembledSystem, shapes):
    """Deck kinetic-energy shares and deck fraction of mode shapes.

    The kinetic energy of a set of DOFs is ``phi_D^T M_DD phi_D`` with the
    principal sub-matrix ``M_DD`` of the reduced mass matrix, so masses carried
    on rigid arms count towards the deck's inertia (an arm-end mass adds to the
    spine's torsional inertia) and consistent-mass coupling between deck nodes
    is included.

    An imported or modal model (:mod:`.imported`) splits the kinetic energy
    of the deck sections' rigid motion instead
    (:meth:`~.sections.DeckSections.energy`).

    Parameters
    ----------
    system : AssembledSystem, MatrixSystem or ModalSystem
    shapes : ndarray, shape (nq,) or (nq, k)

    Returns
    -------
    share : ndarray, shape (k, 4)
        Shares of (vertical uz, lateral uy, torsional rx, longitudinal ux)
        among those four.
    fraction : ndarray, shape (k,)
        Share of the whole kinetic energy in the deck nodes' DOFs (all six
        components).
    """
    if not isinstance(system, AssembledSystem):  # an imported or modal model
        return system.deck_energy(shapes)
    st = system.structure
    full_to_q = -np.ones(st.n_dofs, int)
    full_to_q[system.dofs] = np.arange(len(system.dofs))
    M = system.M.tocsr()
    shapes = np.atleast_2d(shapes.T).T
    deck = np.asarray(st.deck_nodes, int)

    def energy(components):
        q = full_to_q[(6 * deck[:, None] + np.asarray(components)).ravel()]
        q = q[q >= 0]
        phi = shapes[q]
        return np.einsum("ik,ik->k", phi, M[q][:, q] @ phi)

    e = np.column_stack([energy([c]) for c in (2, 1, 3, 0)])  # V, L, T, LS
    total_deck = e.sum(axis=1)
    deck_all = energy(np.arange(6))
    total = np.einsum("ik,ik->k", shapes, M @ shapes)
    share = e / np.where(total_deck > 0, total_deck, 1.0)[:, None]
    frac = deck_all / np.where(total > 0, total, 1.0)
    return share, np.clip(frac, 0.0, 1.0)


def deck_energy_matrices(system: AssembledSystem, basis):
    """Deck kinetic-energy matrices of a basis, for shares of vectors in it.

    ``E_c = Phi_c^T M_cc Phi_c`` for the deck's vertical, lateral,
    torsional and longitudinal DOFs c (the components of
    :func:`deck_energy`), so that the energy of a (complex) combination
    ``x = Phi q`` is ``q^H E_c q``: per vector an m x m product instead of
    an N-vector.  With a lumped (diagonal) M_cc that equals
    ``deck_energy(system, abs(Phi q))``.

    Parameters
    ----------
    system : AssembledSystem
    basis : ndarray, shape (nq, m)

    Returns
    -------
    ndarray, shape (4, m, m)
    """
    st = system.structure
    full_to_q = -np.ones(st.n_dofs, int)
    full_to_q[system.dofs] = np.arange(len(system.dofs))
    M = system.M.tocsr()
    deck = np.asarray(st.deck_nodes, int)
    Phi = np.atleast_2d(np.asarray(basis).T).T
    out = []
    for comp in (2, 1, 3, 0):  # V, L, T, LS
        q = full_to_q[6 * deck + comp]
        q = q[q >= 0]
        P = Phi[q]
        out.append(P.T @ (M[q][:, q] @ P))
    return np.array(out)


def mirror_symmetry(system: AssembledSystem, full_shapes):
    """Correlation of each deck mode shape with its mirror image.

    +1 for a symmetric, -1 for an antisymmetric shape; NaN for every mode if
    the structure has no symmetry plane or no deck node has a mirror image.
    An imported or modal model compares the rigid motion of mirrored deck
    sections (:meth:`~.sections.DeckSections.mirror_correlation`).
    """
    if not isinstance(system, AssembledSystem):
        return system.mirror_symmetry(full_shapes)
    st = system.structure
    deck = np.asarray(st.deck_nodes, int)
    mir = mirror_map(st, deck)
    if len(deck) == 0 or np.all(mir < 0):
        return np.full(full_shapes.shape[1], np.nan)
    ok = mir >= 0
    a_idx = (6 * deck[ok][:, None] + np.arange(6)).ravel()
    b_idx = (6 * mir[ok][:, None] + np.arange(6)).ravel()
    sign = np.tile(_MIRROR_SIGN, ok.sum())
    phi_a = full_shapes[a_idx]
    phi_b = full_shapes[b_idx] * sign[:, None]
    scale = _component_scale(system)
    wt = np.tile(scale, ok.sum())[:, None]
    num = (wt * phi_a * phi_b).sum(axis=0)
    den = (wt * phi_a ** 2).sum(axis=0)
    return num / np.where(den > 0, den, 1.0)


def _component_scale(system):
    """Typical deck mass per component (translations kg, rotations kg m^2)."""
    st = system.structure
    full_to_q = -np.ones(st.n_dofs, int)
    full_to_q[system.dofs] = np.arange(len(system.dofs))
    Md = system.M.diagonal()
    out = np.zeros(6)
    for c in range(6):
        q = full_to_q[[6 * d + c for d in st.deck_nodes]]
        q = q[q >= 0]
        out[c] = Md[q].mean() if len(q) else 0.0
    return out


def mode_labels(share, symmetry, deck_fraction=None, other=None,
                min_deck_fraction=MIN_DECK_FRACTION):
    """Paper-style labels from energy shares and mirror correlations.

    ``"S-V"``, ``"A-T"``, ...; without a symmetry plane (NaN correlation) the
    label is the component alone (``"V"``).  A mode with less than
    ``min_deck_fraction`` of its kinetic energy in the deck is not a deck
    mode: it gets the label in ``other`` (the element group that carries most
    of the kinetic energy outside the deck, e.g. ``"tower"``, see
    :func:`dominant_group`) instead of a deck label.
    """
    names = ("V", "L", "T", "LS")
    labels = []
    for k, (s, sym) in enumerate(zip(share, symmetry)):
        if deck_fraction is not None and deck_fraction[k] < min_deck_fraction:
            labels.append(other[k] if other is not None else "other")
            continue
        comp = names[int(np.argmax(s))]
        if np.isnan(sym):
            labels.append(comp)
        else:
            labels.append(f"{'S' if sym > 0 else 'A'}-{comp}")
    return tuple(labels)


def dominant_group(system: AssembledSystem, shapes):
    """Element group holding most of each mode's kinetic energy off the deck.

    Every node that is not a deck node belongs to the group of its first beam
    element (else of its first truss); the kinetic energy of each independent
    DOF is taken from the diagonal of the reduced mass matrix (so masses on
    rigid arms count for their master node).  Nodes without elements count as
    ``"other"``.
    """
    st = system.structure
    group = ["other"] * st.n_nodes
    for e in sorted(st.elements, key=lambda e: not isinstance(e, Beam)):
        for n in (e.i, e.j):
            if group[n] == "other":
                group[n] = e.group
    deck = np.zeros(st.n_nodes, bool)
    deck[list(st.deck_nodes)] = True
    node = np.asarray(system.dofs) // 6
    off = ~deck[node]
    names = sorted({group[n] for n in node[off]})
    if not names:
        return ("other",) * np.atleast_2d(shapes.T).shape[0]
    gidx = {g: i for i, g in enumerate(names)}
    col = np.array([gidx[group[n]] for n in node[off]])
    ke = system.M.diagonal()[off, None] * np.atleast_2d(shapes.T).T[off] ** 2
    per = np.zeros((len(names), ke.shape[1]))
    np.add.at(per, col, ke)
    return tuple(names[i] for i in np.argmax(per, axis=0))


def natural_modes(structure, n_modes: int = 10, mass_kind: str = "lumped",
                  sigma: float = 0.0, min_deck_fraction: float = MIN_DECK_FRACTION
                  ) -> Modes:
    """Lowest natural modes of a structure.

    Parameters
    ----------
    structure : Structure, AssembledSystem, MatrixSystem or ModalSystem
        A modal model's modes are its given ones (the lowest ``n_modes``).
    n_modes : int
        Number of modes (the lowest ones).
    mass_kind : {'lumped', 'consistent'}
        Ignored if an :class:`AssembledSystem` is given.
    sigma : float, (rad/s)^2
        Shift: the ``n_modes`` modes with ``omega^2`` nearest ``sigma`` are
        returned (the lowest ones for the default 0).
    min_deck_fraction : float
        Modes with a smaller share of their kinetic energy in the deck are
        labelled by the dominant element group off the deck (``"tower"``,
        ...) rather than as deck modes; see :func:`mode_labels`.

    Returns
    -------
    Modes

    Raises
    ------
    ValueError
        ``n_modes`` not a positive integer or more than the model's modes
        (DOFs with mass); :class:`~.assembly.MechanismError` if the structure
        is a mechanism, :class:`~.assembly.UnstableStructureError` if its
        stiffness is indefinite (buckled under its prestress).

    Examples
    --------
    >>> from flutterbench.cases import get_case
    >>> m = natural_modes(get_case("case1").structure, 3)
    >>> [f"{f:.4f}" for f in m.frequencies], m.labels
    (['0.1788', '0.5028', '0.5236'], ('S-V', 'S-T', 'S-L'))
    """
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
        raise ValueError(f"n_modes must be a positive integer, got {n_modes!r}")
    system = structure if isinstance(structure, (AssembledSystem, MatrixSystem, ModalSystem)
                                     ) else assemble(structure, mass_kind)
    if not isinstance(system, ModalSystem):
        require_mass(system)
    if n_modes > system.n_dofs:
        raise TooManyModesError(n_modes, system.n_dofs, f"the {system.n_dofs} "
                                f"{'modes' if isinstance(system, ModalSystem) else 'DOFs'} "
                                f"of the model")
    if isinstance(system, ModalSystem):
        lam, V = system.exact_modes(int(n_modes))
    else:
        lam, V = _solve(system.K, system.M, int(n_modes), sigma)
    return _as_modes(system, lam, V, min_deck_fraction)


def _as_modes(system, lam, V, min_deck_fraction=MIN_DECK_FRACTION) -> Modes:
    """Eigenpairs ``(omega^2, shapes)`` of a system as :class:`Modes`:
    mass-normalised, signed (the largest component positive), labelled."""
    if not isinstance(system, ModalSystem) and np.any(lam < -1e-8 * np.abs(lam).max()):
        # (assemble(check=True) catches it first)
        raise UnstableStructureError(unstable_message(getattr(system, "structure", None), 0))
    gm = np.einsum("ik,ik->k", V, system.M @ V)
    V = V / np.sqrt(gm)
    # sign convention: the largest component (over all DOFs) positive
    full = np.asarray(system.expand(V))
    big = np.argmax(np.abs(full), axis=0)
    V = V * np.sign(full[big, np.arange(V.shape[1])])
    full = np.asarray(system.expand(V))
    omega = np.sqrt(np.clip(lam, 0.0, None))
    share, frac = deck_energy(system, V)
    share[frac < DECK_MOTION_FLOOR] = 0.0
    sym = mirror_symmetry(system, full)
    other = None
    if np.any(frac < min_deck_fraction):
        other = (dominant_group(system, V) if isinstance(system, AssembledSystem)
                 else ("other",) * V.shape[1])
    labels = mode_labels(share, sym, frac, other, min_deck_fraction)
    return Modes(system, omega, V, labels, share, frac, sym)


def shift_invert_modes(system, n_modes: int, sigma: float = 0.0) -> Modes:
    """The ``n_modes`` natural modes with ``omega^2`` nearest ``sigma`` of a
    large model with a lumped (diagonal) mass matrix, as :func:`natural_modes`
    gives them, faster and with smaller residuals.

    With ``M = diag(m)`` and ``r`` the DOFs with mass, the pencil's
    eigenvalues are those of the symmetric standard problem ``S y = theta
    y``, ``S = m_r^1/2 [(K - sigma M)^-1]_rr m_r^1/2``, ``theta = 1 /
    (omega^2 - sigma)`` (the massless DOFs condensed exactly by the inverse).
    One sparse factorization of ``K - sigma M`` (symmetric ordering,
    diagonal pivots preferred), ARPACK's Lanczos on the DOFs with mass
    (no mass-matrix products), and the shapes recovered on every DOF by one
    block solve ``x = (K - sigma M)^-1 M x / theta`` (exact where M is
    singular: the generalized-mode iteration leaves round-off in the
    massless DOFs, humen x4: relative residual 9e-6 against 2e-8 here).

    Falls back to :func:`natural_modes` (``sigma``) for a mass matrix that
    is not diagonal, a small model, a request for nearly every mode, a
    singular shift or an ARPACK failure.

    Parameters
    ----------
    system : AssembledSystem or MatrixSystem
    n_modes : int
    sigma : float, (rad/s)^2

    Returns
    -------
    Modes
        In order of frequency.
    """
    got = None
    if isinstance(system, (AssembledSystem, MatrixSystem)):
        require_mass(system)
        got = _solve_lumped(system.K, system.M, int(n_modes), float(sigma))
    if got is None:
        return natural_modes(system, int(n_modes), sigma=sigma)
    return _as_modes(system, *got)


def _solve_lumped(K, M, n, sigma):
    """:func:`shift_invert_modes`' eigenpairs ``(omega^2, shapes)``, or None."""
    N = K.shape[0]
    M = sp.csr_matrix(M)
    d = M.diagonal()
    if N <= 60 or M.nnz != np.count_nonzero(d) or np.any(d < 0):
        return None                                   # not lumped (or small: dense)
    r = np.flatnonzero(d > 0)
    if not 1 <= n < len(r) - 1:
        return None
    s = np.sqrt(d[r])
    try:
        lu = spla.splu(sp.csc_matrix(K - sigma * M), permc_spec="MMD_AT_PLUS_A",
                       diag_pivot_thresh=0.1, options={"SymmetricMode": True})
    except RuntimeError:                              # sigma is an eigenvalue
        return None

    def op(y):
        x = np.zeros(N)
        x[r] = s * y
        return s * lu.solve(x)[r]

    v0 = np.random.default_rng(12345).standard_normal(len(r))  # reproducible
    try:
        theta, Y = spla.eigsh(spla.LinearOperator((len(r), len(r)), matvec=op, dtype=float),
                              k=n, which="LM", v0=v0)
    except spla.ArpackError:
        return None
    X = np.zeros((N, n))
    X[r] = s[:, None] * Y
    X = lu.solve(X) / theta
    lam = sigma + 1.0 / theta
    if not (np.all(np.isfinite(lam)) and np.all(np.isfinite(X))):
        return None
    order = np.argsort(lam)
    return lam[order], X[:, order]
