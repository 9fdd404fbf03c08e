"""Deck cross-sections of any model and their rigid-section motion.

The aerodynamic forces and the mode labels need the motion of the deck as a
rigid cross-section at a number of *sections* (stations) along it: the six
components ``r = (ux, uy, uz, rx, ry, rz)`` of a reference point of the
section, in the bridge axes (x along the deck, y lateral, z up).

A section is one node with rotational DOFs (a beam model: ``r`` is that
node's six DOFs, a signed selection), or several nodes of a cross-section
(a shell or solid deck), from whose translations the rigid motion is fitted
by least squares, as a Nastran RBE3 element does with its default
translational components: for node i at ``d_i = x_i - c`` from the
reference point c::

    u_i = U + Theta x d_i = [I, -skew(d_i)] r          (3 rows per node)

and ``r = A^+ u`` with the pseudo-inverse of the stacked ``A`` (rows of
constrained DOFs are observations of zero).  :attr:`DeckSections.G` is the
sparse map ``r = G q`` from the model's independent DOFs q, and
:attr:`DeckSections.R` maps a unit rigid motion of each section back onto
the DOFs of its nodes (``A`` itself), so that the rigid-section mass of a
section is ``R_s^T M R_s`` (what :attr:`DeckSections.mass` holds, its
diagonal).

The tributary length of a section is given, or half the distance to each
neighbour (:func:`tributary_lengths`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .model import COMPONENTS

#: components a deck section must determine: uy (p), uz (h) and rx (alpha)
REQUIRED_COMPONENTS = (1, 2, 3)
_MIRROR_SIGN = np.array([-1.0, 1.0, 1.0, 1.0, -1.0, -1.0])


def tributary_lengths(seg):
    """Half of each adjacent deck segment, per deck node (m); shape (n_deck,)."""
    trib = np.zeros(len(seg) + 1)
    trib[:-1] += seg / 2
    trib[1:] += seg / 2
    return trib


def _skew(d):
    x, y, z = d
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]], float)


@dataclass(frozen=True, eq=False)
class DeckSections:
    """Deck sections of a model (see the module docstring).

    Attributes
    ----------
    positions : ndarray, shape (n,), m
        x of each section's reference point (along the deck), increasing.
    tributary : ndarray, shape (n,), m
        Deck length that each section represents.
    G : scipy.sparse.csr_matrix, shape (6 n, nq)
        Rigid motion ``(ux, uy, uz, rx, ry, rz)`` of section s in rows
        ``6 s .. 6 s + 5`` from the independent DOFs.
    R : scipy.sparse.csc_matrix, shape (nq, 6 n)
        DOF field of a unit rigid motion of each section (its own nodes only).
    mass : ndarray, shape (n, 6), kg and kg m^2
        Rigid-section mass of each section per component (diagonal of
        ``R_s^T M R_s``): translational mass and mass moments about the
        reference point's axes.
    nodes : tuple of tuple of int
        Node identifiers of each section.
    dofs : ndarray of int
        Independent DOFs of all section nodes (the deck's DOFs).
    reference : ndarray, shape (n, 3), m
        Reference point of each section.
    symmetry : float or None, m
        x of the symmetry plane for S/A labels.
    """

    positions: np.ndarray
    tributary: np.ndarray
    G: sp.csr_matrix
    R: sp.csc_matrix | None
    mass: np.ndarray
    nodes: tuple
    dofs: np.ndarray
    reference: np.ndarray
    symmetry: float | None = None

    @property
    def n_sections(self) -> int:
        return len(self.positions)

    @property
    def length(self) -> float:
        """Deck length from the first to the last section, m."""
        return float(self.positions[-1] - self.positions[0])

    def motion(self, q):
        """Rigid motion of every section, shape (n, 6) or (n, 6, k) for q (nq,) or (nq, k)."""
        r = self.G @ np.asarray(q)
        return r.reshape((self.n_sections, 6) + r.shape[1:])

    def energy(self, shapes):
        """Kinetic-energy measure of (vertical, lateral, torsional, longitudinal)
        rigid-section motion, shape (k, 4): ``sum_s mass[s, c] r_sc^2``."""
        r = self.motion(np.atleast_2d(np.asarray(shapes).T).T)          # (n, 6, k)
        e = np.einsum("sc,sck->kc", self.mass, np.abs(r) ** 2)
        return e[:, [2, 1, 3, 0]]

    def mirror_correlation(self, shapes, tol=1e-6):
        """Correlation of each shape's section motion with its mirror image
        about :attr:`symmetry` (+1 symmetric, -1 antisymmetric, NaN without
        a symmetry plane or mirrored sections)."""
        shapes = np.atleast_2d(np.asarray(shapes).T).T
        k = shapes.shape[1]
        if self.symmetry is None:
            return np.full(k, np.nan)
        x = self.positions
        scale = max(float(np.ptp(x)), 1.0)
        target = 2 * self.symmetry - x
        j = np.searchsorted(x, target).clip(0, len(x) - 1)
        jm = (j - 1).clip(0)
        best = np.where(np.abs(x[jm] - target) < np.abs(x[j] - target), jm, j)
        ok = np.abs(x[best] - target) <= tol * scale
        if not np.any(ok):
            return np.full(k, np.nan)
        r = self.motion(shapes)
        # typical mass per component over the sections that move in it (a held
        # component has no mass), as a frame weighs its free deck DOFs
        moving = self.mass > 0
        w = (self.mass.sum(axis=0) / np.maximum(moving.sum(axis=0), 1))[None, :, None]
        a, b = r[ok], r[best[ok]] * _MIRROR_SIGN[None, :, None]
        num = (w * a * b).sum(axis=(0, 1))
        den = (w * a ** 2).sum(axis=(0, 1))
        return num / np.where(den > 0, den, 1.0)


def section_fit(node_xyz, ref, observed):
    """Rigid-section fit of one section.

    Parameters
    ----------
    node_xyz : ndarray, shape (p, 3), m
        Coordinates of the section's nodes.
    ref : ndarray, shape (3,), m
        Reference point.
    observed : ndarray of bool, shape (p, 6)
        Components observed at each node (translations of a fitted section,
        all six of a single node with rotations).

    Returns
    -------
    A : ndarray, shape (n_obs, 6)
        Rigid-field rows of the observations (node-major, component order).
    Ainv : ndarray, shape (6, n_obs)
        Least-squares (pseudo-inverse) fit.
    determined : ndarray of bool, shape (6,)
        Components of the rigid motion that the observations determine.
    """
    rows = []
    for xi, obs in zip(np.asarray(node_xyz, float), observed):
        full = np.zeros((6, 6))
        full[:3, :3] = np.eye(3)
        full[:3, 3:] = -_skew(xi - ref)
        full[3:, 3:] = np.eye(3)
        rows.append(full[obs])
    A = np.vstack(rows)
    Ainv = np.linalg.pinv(A, rcond=1e-10)
    P = Ainv @ A
    determined = np.abs(np.diag(P) - 1.0) < 1e-8
    return A, Ainv, determined


def build_sections(M, dof_index, groups, coordinates, *, rotations, tributary=None,
                   reference=None, symmetry=None, names=None):
    """Deck sections of a model given by its DOF map.

    Parameters
    ----------
    M : sparse matrix, shape (nq, nq)
        Mass matrix (for the rigid-section masses).
    dof_index : dict
        ``(node, component 0-5) -> independent DOF index``; absent DOFs
        are constrained (zero).
    groups : sequence of sequence of int
        Node identifiers of each section, in order along the deck.
    coordinates : dict
        ``node -> (x, y, z)`` in the bridge axes, m.
    rotations : bool
        The model has rotational DOFs: a one-node section takes all six
        components of its node (missing ones are constrained); otherwise,
        and for several nodes, the translations are fitted.
    tributary : array_like, shape (n,), m, optional
        Default: half the distance to each neighbour.
    reference : array_like, shape (n, 3) or (3,), m, optional
        Reference point of each section (default: the node of a one-node
        section, the centroid of the nodes otherwise).
    symmetry : float, m, optional
    names : sequence of str, optional
        How to name each section in errors (default ``station k``).

    Raises
    ------
    ValueError
        A section whose nodes do not determine uy, uz and rx (a single node
        without rotations, nodes in a line along the deck), positions not
        increasing, bad tributary lengths.
    """
    nq = M.shape[0]
    n = len(groups)
    if n < 2:
        raise ValueError("the deck needs at least two stations for aerodynamic forces")
    names = names or [f"station {k + 1}" for k in range(n)]
    ref = None if reference is None else np.asarray(reference, float)
    if ref is not None and ref.shape == (3,):
        ref = np.tile(ref, (n, 1))
    g, r = [], []                        # (row, column, value) triplets of G and R^T
    refs = np.zeros((n, 3))
    deck_dofs = []
    for s, nodes in enumerate(groups):
        X = np.array([coordinates[nd] for nd in nodes], float)
        refs[s] = (X[0] if len(nodes) == 1 else X.mean(axis=0)) if ref is None else ref[s]
        A, Ainv, determined, observed = _fit_section(X, refs[s], nodes, rotations, names[s])
        q = np.array([dof_index.get((nd, int(c)), -1)
                      for nd, o in zip(nodes, observed) for c in np.flatnonzero(o)])
        Ainv = Ainv * determined[:, None]     # undetermined components (e.g. ry) stay 0
        g.append(_triplets(Ainv, q, 6 * s))
        r.append(_triplets(A.T, q, 6 * s))
        deck_dofs.append(q[q >= 0])
    G = _assemble(g, (6 * n, nq)).tocsr()
    R = _assemble(r, (6 * n, nq)).T.tocsc()
    mass = np.asarray((R.T @ (M @ R)).diagonal()).reshape(n, 6)
    positions = refs[:, 0]
    return DeckSections(positions, _tributary(positions, tributary, names), G, R, mass,
                        tuple(tuple(int(v) for v in g) for g in groups),
                        np.unique(np.concatenate(deck_dofs)).astype(int), refs,
                        None if symmetry is None else float(symmetry))


def _fit_section(X, ref, nodes, rotations, name):
    """:func:`section_fit` of one station's nodes, and the observed components;
    ValueError if uy, uz or rx is not determined."""
    single = len(nodes) == 1 and rotations
    observed = np.zeros((len(nodes), 6), bool)
    observed[:, :3] = True
    observed[:, 3:] = single
    A, Ainv, determined = section_fit(X, ref, observed)
    missing = [COMPONENTS[c] for c in REQUIRED_COMPONENTS if not determined[c]]
    if missing:
        why = ("a single node without rotational DOFs" if len(nodes) == 1 else
               "its nodes lie on a line along the deck")
        raise ValueError(f"{name} (nodes {', '.join(str(v) for v in nodes[:6])}"
                         f"{', ...' if len(nodes) > 6 else ''}) cannot give the section's "
                         f"{', '.join(missing)}: {why}; give several nodes of the "
                         f"cross-section")
    if single and np.array_equal(X[0], ref):
        Ainv = np.eye(6)  # the node's own DOFs, exactly (no pseudo-inverse round-off)
    return A, Ainv, determined, observed


def _triplets(B, q, row0):
    """Nonzero entries of B (6 x n_obs) on the observations' DOFs q (-1: constrained)."""
    k, j = np.nonzero(B * (q >= 0)[None, :])
    return row0 + k, q[j], B[k, j]


def _assemble(parts, shape):
    rows, cols, vals = (np.concatenate(v) for v in zip(*parts))
    return sp.coo_matrix((vals, (rows, cols)), shape=shape)


def _tributary(positions, tributary, names):
    d = np.diff(positions)
    if np.any(d <= 0):
        k = int(np.flatnonzero(d <= 0)[0])
        raise ValueError(f"deck stations must be in increasing order along the deck: "
                         f"{names[k + 1]} at x = {positions[k + 1]:g} m does not follow "
                         f"{names[k]} at x = {positions[k]:g} m")
    if tributary is None:
        return tributary_lengths(d)
    t = np.asarray(tributary, float)
    if t.shape != positions.shape or not np.all(np.isfinite(t)) or np.any(t < 0):
        raise ValueError(f"tributary lengths must be {len(positions)} non-negative numbers "
                         f"(one per station), got {np.asarray(tributary).tolist()!r}")
    return t


def modal_sections(shapes, positions, mass, tributary=None, symmetry=None):
    """Deck sections of a modal model: the section motions are the mode shapes.

    Parameters
    ----------
    shapes : ndarray, shape (n, 6, m)
        Rigid motion (ux..rz) of each station in each mode.
    positions : ndarray, shape (n,), m
    mass : ndarray, shape (n, 6), kg and kg m^2
        Rigid-section mass of each station per component.
    """
    n, _, m = shapes.shape
    G = sp.csr_matrix(np.asarray(shapes, float).reshape(6 * n, m))
    positions = np.asarray(positions, float)
    names = [f"station {k + 1}" for k in range(n)]
    refs = np.column_stack([positions, np.zeros(n), np.zeros(n)])
    return DeckSections(positions, _tributary(positions, tributary, names), G, None,
                        np.asarray(mass, float), tuple((k,) for k in range(n)),
                        np.arange(0), refs, None if symmetry is None else float(symmetry))


def frame_sections(system, deck, tributary, symmetry=None):
    """Deck sections of an assembled frame: one node per section, its six DOFs.

    Parameters
    ----------
    system : AssembledSystem
    deck : ndarray of int, shape (n,)
        Deck nodes in order along +x.
    tributary : ndarray, shape (n,), m

    ``G`` holds the rows of the constraint transform ``T`` of the deck
    nodes' DOFs (supported DOFs are zero, rigid-link slaves follow their
    master), ``R = G^T``.
    """
    n = len(deck)
    rows = (6 * np.asarray(deck, int)[:, None] + np.arange(6)).ravel()
    sel = sp.csr_matrix((np.ones(6 * n), (np.arange(6 * n), rows)),
                        shape=(6 * n, system.T.shape[0]))
    G = (sel @ system.T).tocsr()
    R = G.T.tocsc()
    mass = np.asarray((G @ (system.M @ R)).diagonal()).reshape(n, 6)
    X = system.structure.nodes[np.asarray(deck, int)]
    dofs = np.unique(G.indices).astype(int)
    return DeckSections(X[:, 0].copy(), np.asarray(tributary, float), G, R, mass,
                        tuple((int(d),) for d in deck), dofs, X.copy(), symmetry)
