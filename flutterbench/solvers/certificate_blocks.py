"""The certificate's kept modes in blocks that do not couple.

A symmetric bridge's symmetric and antisymmetric modes load the deck in
patterns whose modal projections vanish (``Phi_S^T P Phi_A = 0``: the
self-excited forces of a symmetric shape do no work on an antisymmetric
one); the K-search of all kept modes then spends most of its dense
``2m x 2m`` eigen-solves on a block-diagonal problem.  Searched block by
block, the same K grid costs about ``sum_X m_X^3`` instead of ``m^3`` (two
halves: a quarter), and the branches of close symmetric/antisymmetric pairs
no longer mix in the tracking.

**Blocks.**  :func:`coupling_blocks` joins two kept modes when their largest
coupling over the K grid, ``max_K |A_ij|`` with ``A = Ks + i Cs``, is above
:data:`BLOCK_COUPLING` of ``sqrt(e_i e_j)`` (``e_i`` the mode's largest
coupling entry, :func:`.certificate_basis.gershgorin_scaling`); the blocks
are the connected components, the smallest joined while one has fewer than
:data:`MIN_BLOCK` modes.  Nothing is assumed about symmetry: the
components are read off the coupling itself.

**Why a block's onsets are the kept model's.**  Split an eigenvector ``v``
of the kept polynomial ``P(w) = Kg + i w D - w^2 (Mg + A(K))`` (modal: Mg,
Kg, D diagonal) by blocks and take the block X where ``||v_X||`` is
largest.  Its rows of ``P v = 0`` give ``P_XX v_X = -P_X,rest v_rest``, so

    sigma_min(P_XX(w)) <= eps_X(w) = f(w) min(sqrt(n_b - 1) ||A_X,rest||,
                                               sum_Y ||A_XY||)

(``f = w^2``, ``w^2 (1 + beta w)`` for the modified damping; Frobenius
norms bound the spectral ones).  So a real eigenvalue of the kept model
(a flutter onset) at w needs some block whose own polynomial is within
``eps_X(w)`` of singular there: near an onset of that block, which its
search finds and :func:`.certificate.polished` moves to the whole basis's
onset by Newton's method.  :func:`block_violations` checks, as
:func:`.certificate_basis.kept_violations` checks the set-aside modes, at
every point of the K grid where a branch of a block is below the top of
the range (and not at its own crossing), with ``w = Re w_X``, that
``eps_X(w)`` is below half of ``1 / ||P_XX(w)^-1||_F`` (a lower bound of
``sigma_min``); points where ``eps_X`` is below
:data:`.certificate_basis.SCREEN` of the first-order estimate ``2 |w| |Im
w_X|`` pass without the inverse.  That is checked at the grid points only,
and not where a branch crosses the axis; so the split is also not trusted
(:func:`near_axis`) where a block's branch comes within ``MARGIN_FACTOR``
times its first-order shift (about half its relative coupling to the other
blocks, as a damping ratio) of the real axis without crossing it, at a grid
point or at the bottom of a dip between grid points, and where a block's
onset cannot be moved by Newton's method to an onset of all the kept modes
together (the other blocks' coupling moved it more than that method's 1 %).
If a block fails any of these, the kept modes are searched as one block, as
without this split.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .certificate_basis import SCREEN, gershgorin_scaling, kept_points, kept_sigma_lower
from .frequency.onsets import branch_dips
from .state import golden_dip

#: relative coupling below which two kept modes are not joined into one block
BLOCK_COUPLING = 1e-3
#: a block's branch within this many times its first-order shift by the other
#: blocks' coupling of the real axis (damping ratio) makes the split untrusted
MARGIN_FACTOR = 10.0
#: blocks smaller than this are joined (smallest first): below it a block's dense
#: solves cost less than the per-K work around them
MIN_BLOCK = 16


def coupling_blocks(A, kept, threshold=None):
    """The kept modes in blocks that do not couple (see the module docstring).

    Parameters
    ----------
    A : complex ndarray, shape (n, m, m)
        ``Ks + i Cs`` of the whole certificate basis on the K grid.
    kept : sequence of int
        0-based modes of the basis to split.
    threshold : float, optional
        Relative coupling that joins two modes (default :data:`BLOCK_COUPLING`).

    Returns
    -------
    blocks : list of tuple of int
        Partition of ``kept`` (each block ascending, blocks by their first mode).
    ratio : float
        Largest relative coupling between two blocks (0 for one block).
    """
    kept = np.asarray(kept, int)
    threshold = BLOCK_COUPLING if threshold is None else float(threshold)
    if A is None or len(kept) < 2:
        return [tuple(int(j) for j in kept)], 0.0
    a = np.abs(A[:, kept][:, :, kept]).max(axis=0)
    e = 1.0 / gershgorin_scaling(A)[kept]
    rel = a / np.sqrt(np.outer(e, e))
    link = np.maximum(rel, rel.T) > threshold
    n, label = connected_components(sp.csr_matrix(link), directed=False)
    groups = [list(np.flatnonzero(label == c)) for c in range(n)]
    # join the smallest two while one is below MIN_BLOCK (blocks that do not
    # couple may always be searched together: the block-diagonal search is exact)
    while len(groups) > 1 and min(len(g) for g in groups) < MIN_BLOCK:
        groups.sort(key=len)
        groups = [groups[0] + groups[1]] + groups[2:]
    final = np.empty(len(kept), int)
    for c, g in enumerate(groups):
        final[g] = c
    blocks = [tuple(int(j) for j in sorted(kept[g])) for g in groups]
    order = np.argsort([b[0] for b in blocks])
    blocks = [blocks[i] for i in order]
    across = final[:, None] != final[None, :]
    return blocks, float(np.max(rel[across], initial=0.0))


def block_violations(model, A, K_grid, blocks, branches_of, top):
    """Blocks whose coupling to the others could move an onset (module docstring).

    Parameters
    ----------
    model : GeneralizedModel
        The whole certificate basis (for its damping constants).
    A : complex ndarray, shape (n, m, m)
        ``Ks + i Cs`` of ``model`` on ``K_grid``.
    K_grid : ndarray, shape (n,)
    blocks : list of tuple of int
        The partition of the kept modes (0-based in the basis).
    branches_of : list of (GeneralizedModel, list of Branch)
        Each block's model and branches, in the order of ``blocks``.
    top : float, m/s

    Returns
    -------
    bad : set of int
        Positions in ``blocks`` of the blocks with a violated point.
    ratio : float
        Largest ``eps_X ||P_XX^-1||_F`` over the points checked.
    margin : ndarray, shape (n, n_b)
        Each block's damping-ratio margin on the grid (:func:`near_axis`):
        ``MARGIN_FACTOR`` times its first-order shift by the others' coupling.
    """
    nb = len(blocks)
    if nb < 2:
        return set(), 0.0, np.zeros((len(K_grid), nb))
    K_grid = np.asarray(K_grid, float)
    beta = float(model.beta)
    mod = bool(model.modified) and beta != 0.0
    # Frobenius norms of the coupling of each block to each other block on the grid
    norms = np.zeros((len(K_grid), nb, nb))
    for x, bx in enumerate(blocks):
        for y, by in enumerate(blocks):
            if x != y:
                norms[:, x, y] = np.linalg.norm(A[:, list(bx)][:, :, list(by)], axis=(1, 2))
    rest = np.linalg.norm(norms, axis=2)               # ||A_X,rest||_F
    coupling = np.minimum(np.sqrt(nb - 1) * rest, norms.sum(axis=2))        # (n, nb)
    # the first-order shift of a block's eigenvalue, as a damping ratio: about
    # coupling / (2 m_eff); MARGIN_FACTOR for the rest of P's derivative and the grid
    # (the effective modal mass |Mg_jj + Ks_jj| of the block's modes, smallest, at each K)
    mg = np.diag(np.asarray(model.Mg, float))
    m_eff = np.stack([np.abs(mg[list(b)][None, :] + A[:, list(b), list(b)].real).min(axis=1)
                      for b in blocks], axis=1)                             # (n, nb)
    margin = MARGIN_FACTOR * 0.5 * coupling / np.maximum(m_eff, 1e-3 * mg.min())
    bad, ratio = set(), 0.0
    for x, (bmodel, branches) in enumerate(branches_of):
        g, wc = kept_points(model.width, K_grid, branches, top)
        w = wc.real
        eps = w**2 * (1 + beta * w if mod else 1.0) * coupling[g, x]
        need = eps >= SCREEN * 2 * np.abs(wc) * np.abs(wc.imag)
        if not need.any():
            continue
        r = eps[need] / np.maximum(kept_sigma_lower(bmodel, K_grid, g[need], w[need]), 1e-300)
        ratio = max(ratio, float(np.max(r)))
        if np.any(r >= 0.5):
            bad.add(x)
    return bad, ratio, margin


def near_axis(model, branches, K_grid, level, below):
    """Whether a branch of a block comes within ``level`` (damping ratio
    ``Im w / |w|``, on the K grid: shape (n,)) of the real axis without
    crossing it, at a point of the branch (the last one before a crossing
    aside: there the onset is checked by Newton's method) or at the bottom
    of a dip between grid points (golden section, as
    :func:`.frequency.onsets.branch_dips`, as the K-search refines dips), at speeds up
    to ``below`` (m/s).  There the other blocks' coupling could move it
    across: the block search is not to be trusted (module docstring)."""
    K_grid = np.asarray(K_grid, float)
    lev = np.maximum(level, np.maximum(np.r_[level[1:], level[-1]], np.r_[level[0], level[:-1]]))
    order = np.argsort(K_grid)

    def level_at(K):
        return np.interp(np.log(K), np.log(K_grid[order]), lev[order])

    for br in branches:
        w = br.w
        z = w.imag / np.maximum(np.abs(w), 1e-300)
        U = model.width * w.real / br.K
        neg = np.flatnonzero(z < 0)
        end = neg[0] if len(neg) else len(z)
        last = end - 1 if len(neg) else end           # the point before the crossing
        pts = np.arange(last)
        if np.any((z[pts] < level_at(br.K[pts])) & (U[pts] <= below) & (w.real[pts] > 0)):
            return True
        for i, zeta in branch_dips(model, br, below=below):
            if golden_dip(zeta, br.K[i - 1], br.K[i + 1], float(level_at(br.K[i])),
                          1e-4) is not None:
                return True
    return False
