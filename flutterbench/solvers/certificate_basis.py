"""The certificate's enlarged basis, built once, and the modes it sets aside.

**One sparse eigen-solve.**  The number of natural modes up to the
certificate's cut-off ``f_cut`` is counted first (Sylvester's law of
inertia: the negative pivots of an LDL^T factorization of ``K - w_cut^2 M``,
one sparse factorization without pivoting, :func:`count_modes_below`), so
the modes are computed in one shift-invert solve, not in growing batches.
When the problem's own modes are the lowest ``n`` of the model (checked by
the same count), only the modes between them and the cut-off are computed
(shift at the middle of that interval: the ``k`` nearest eigenvalues of an
interval that holds exactly ``k`` are the interval's).  A lumped mass matrix
is solved on its DOFs with mass and the shapes recovered by one block solve
(:func:`~flutterbench.structure.modes.shift_invert_modes`: humen x4's 91
modes 1.3x to 1.4x faster than :func:`~flutterbench.structure.natural_modes`,
residuals 400 times smaller).

**Modes set aside.**  The self-excited forces act on the deck only, so a
mode that barely moves the deck (a cable or hanger mode) is barely coupled.
In the K-search's polynomial ``P(w; K) = Kg + i w D - w^2 (Mg + Ks(K) +
i Cs(K))`` (modal: ``Mg = I``, ``Kg``, ``D`` diagonal) split the modes into
the kept set A and the set-aside set B.  If ``P(w) v = 0``, take the block
(A, or one mode j of B) where ``v`` is largest (``||v_A||`` or ``|v_j|``);
its row of ``P v = 0`` gives (block Gershgorin, as in Bindel & Hood 2013,
"Localization theorems for nonlinear eigenvalue problems")

- (i)  ``|p_jj(w)| <= r_j(w) = w^2 sum_{i != j} |Ks_ji + i Cs_ji|`` for a
  mode j of B, or
- (ii) ``sigma_min(P_AA(w)) <= eps_A(w) = w^2 sum_{j in B} ||(Ks + i Cs)_Aj||``.

(i) is applied to the scaled polynomial ``S^-1 P(w) S`` (``S = diag(s)``,
positive, :func:`gershgorin_scaling`; the same eigenvalues, vector ``S^-1
v``): ``r_j(w) = w^2 sum_{i != j} |Ks_ji + i Cs_ji| s_i / s_j``.  With ``s_i
= 1 / e_i``, ``e_i`` mode i's largest coupling entry (its deck amplitude up
to a common factor), a mode the deck moves by ``e_j`` gets a radius of
order ``e_j^2`` instead of ``e_j`` times the sum over the deck modes.

A flutter onset is a real ``w > 0`` at a K with ``U = B w / K`` up to the top
of the certificate's range.  :func:`set_aside` excludes (i) for every real w
and K of that range: where ``|Re p_jj(w)| = |Kg_jj - w^2 (1 + Ks_jj)|`` does
not exceed ``r_j(w)``, w lies in a window ``[w_1, w_2]`` around ``w_j``, and
there ``|Im p_jj(w)| = w |d_j - w Cs_jj|`` must exceed ``r_j(w)``; it does if
``d_j > w_2 (|Cs_jj| + R_j)`` (``d_j = alpha + beta w_j^2``, the structural
damping).  So no branch of a set-aside mode can reach the real axis below
the top of the range: such a mode cannot change the sign of its damping
through the coupling.  The coefficients are taken on the certificate's K
grid, each the largest of a grid point and its neighbours with an
:data:`ALLOWANCE` for their variation between grid points.

The set-aside modes act on the kept branches through (ii) only, and at
second order: eliminating B (its block is diagonally dominant where (i) is
excluded), a real eigenvalue needs ``sigma_min(P_AA(w)) <= eps_2(w)``, the
norm bound of the Schur complement ``P_AB P_BB^-1 P_BA``
(:func:`kept_violations`).  A set-aside mode near resonance with a kept
branch (``|p_jj(w)|`` small) makes ``eps_2`` large.  The certificate checks
it first on stand-ins (the kept modes' still-air eigenvalues at every K of
the grid: :func:`..certificate.prescreen`), then on the kept branches the
K-search found, at every grid point below the top of the range; the modes
that carry a violation are searched too (at most ``ROUNDS`` times, then
every mode).  What was set aside, and the largest ratio ``eps_2 /
sigma_min``, are recorded in the result (``certificate_set_aside``,
``certificate_searched_modes``, ``certificate_coupling_ratio``).  Without
structural damping nothing is set aside: no bound holds.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..band import available_modes, truncate
from ..structure import AssembledSystem, Modes
from ..structure.modes import shift_invert_modes
from ..structure.imported import MatrixSystem

log = logging.getLogger(__name__)

#: allowance on the coupling coefficients for their variation between K grid points
ALLOWANCE = 0.25
#: a kept-branch point whose eps_2 is below this fraction of the first-order
#: estimate 2 |w| |Im w| of sigma_min(P_AA) passes without computing it
SCREEN = 0.05
#: relative gap to a known frequency within which a count is not trusted
COUNT_GAP = 1e-9
#: smallest weight e_i of the scaled Gershgorin bound, relative to the largest
#: (:func:`gershgorin_scaling`): a mode coupled less is coupled by round-off only
SCALING_FLOOR = 1e-8


# ------------------------------------------------------------- modes, once
def count_modes_below(system, f_hz: float):
    """Number of natural modes with frequency below ``f_hz`` (Hz), or None.

    The negative pivots of ``K - (2 pi f)^2 M = P^T L D L^T P`` (Sylvester's
    law of inertia; a sparse LU with a symmetric ordering and no pivoting,
    whose U has the pivots D on its diagonal).  None when the system has no
    sparse K and M or the factorization is not usable (a pivot zero or not
    finite: the shift is an eigenvalue, or the pencil needs pivoting).
    """
    if not isinstance(system, (AssembledSystem, MatrixSystem)):
        return None
    sigma = (2 * np.pi * float(f_hz)) ** 2
    A = sp.csc_matrix(system.K - sigma * system.M)
    try:
        lu = spla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})
    except RuntimeError:
        return None
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return None
    d = lu.U.diagonal()
    # a pivot lost to round-off against its own diagonal entry: not a usable count
    scale = np.abs(A.diagonal()[np.argsort(lu.perm_c)])     # (Pr A Pc)_ii
    if not np.all(np.isfinite(d)) or np.any(np.abs(d) <= 1e-12 * np.maximum(scale, 1e-300)):
        return None
    return int(np.count_nonzero(d < 0))


def pick_modes(m: Modes, idx) -> Modes:
    """Some of a set of natural modes (0-based ``idx``, in order)."""
    idx = np.asarray(idx, int)
    return Modes(m.system, m.omega[idx], m.shapes[:, idx], tuple(m.labels[i] for i in idx),
                 np.asarray(m.energy_share)[idx], np.asarray(m.deck_fraction)[idx],
                 np.asarray(m.symmetry)[idx])


def join_modes(a: Modes, b: Modes) -> Modes:
    """Two sets of natural modes of one system as one (a first)."""
    return Modes(a.system, np.concatenate([a.omega, b.omega]),
                 np.hstack([a.shapes, b.shapes]), tuple(a.labels) + tuple(b.labels),
                 np.vstack([a.energy_share, b.energy_share]),
                 np.concatenate([a.deck_fraction, b.deck_fraction]),
                 np.concatenate([a.symmetry, b.symmetry]))


def enlarged_modes(problem, f_cut: float, at_least: int):
    """Every natural mode up to ``f_cut`` (Hz), at least ``at_least`` of them,
    in one sparse eigen-solve (see the module docstring).

    Returns
    -------
    (Modes, str)
        The modes and how they were computed (for the log).  Falls back to
        :meth:`~flutterbench.problem.FlutterProblem.extended_modes` (growing
        batches) where the count is not available or the solve is incomplete.
    """
    key = ("modes", float(f_cut), int(at_least))
    if key in problem._cache:
        return problem._cache[key], "cached"
    own = problem.modes
    if own.n_modes >= at_least and own.frequencies[-1] >= f_cut:
        return own, "the problem's own modes"
    system = problem.system
    total = count_modes_below(system, f_cut * (1 + 1e-12)) if f_cut > 0 else 0
    modes, how = None, ""
    if total is not None:
        n = max(total, int(at_least))
        have = own.n_modes
        below = count_modes_below(system, own.frequencies[-1] * (1 + COUNT_GAP))
        room = available_modes(system) - 2       # the solves below ask for up to 2 more
        if below == have and total > have and n == total and n <= room:
            # the problem's modes are the lowest `have`: only the interval beyond them
            # two more than the count: a count too low shows as more modes inside
            lo, hi = own.omega[-1] ** 2 * (1 + COUNT_GAP) ** 2, (2 * np.pi * f_cut) ** 2
            k = n - have
            extra = shift_invert_modes(system, k + 2, sigma=0.5 * (lo + hi))
            w2 = extra.omega ** 2
            inside = (w2 > lo) & (w2 <= hi * (1 + 1e-12))
            if np.count_nonzero(inside) == k:
                modes = join_modes(own, pick_modes(extra, np.flatnonzero(inside)))
                how = f"one solve of {k} modes"
        if modes is None and n == total and n <= room:
            # one more than the count: the next mode must be beyond the cut-off
            modes = shift_invert_modes(system, n + 1)
            how = f"one solve of {n} modes"
            f = modes.frequencies
            if f[n - 1] > f_cut * (1 + 1e-9) or f[n] <= f_cut * (1 - 1e-9):
                modes = None             # the count and the solve disagree
            else:
                modes = truncate(modes, n)
        elif modes is None and n <= room + 2:
            modes, how = shift_invert_modes(system, n), f"one solve of {n} modes"
    if modes is None:
        modes, how = problem.extended_modes(f_cut, at_least), "growing batches"
    problem._cache[key] = modes
    return modes, how


# ------------------------------------------------------------- set aside
@dataclass(frozen=True)
class SetAside:
    """The partition of the certificate's basis (0-based natural modes)."""

    kept: tuple
    aside: tuple
    #: largest ratio eps_2 / sigma_min(P_AA) on the kept branches (below 1:
    #: the set-aside modes move none of them onto the real axis)
    ratio: float
    #: set-aside modes' largest deck kinetic-energy fraction (1)
    deck_fraction: float

    def describe(self, labels) -> str:
        if not self.aside:
            return "none"
        kinds = {}
        for j in self.aside:
            kinds[labels[j]] = kinds.get(labels[j], 0) + 1
        what = ", ".join(f"{v} {k}" for k, v in sorted(kinds.items(), key=lambda t: -t[1]))
        return (f"{len(self.aside)} modes ({what}; deck kinetic-energy fraction at most "
                f"{self.deck_fraction:.2g}): no branch of them can become unstable below the "
                f"top of the range (Gershgorin bound on the K grid: structural damping above "
                f"their aeroelastic coupling), and their coupling cannot move a kept branch "
                f"onto the real axis at the kept branches' frequencies on the K grid "
                f"(Schur-complement bound at most {self.ratio:.2g} of the kept block's "
                f"smallest singular value)")


def _neighbour_max(x):
    """Largest of each grid point and its neighbours along axis 0, with the allowance."""
    y = x.copy()
    y[1:] = np.maximum(y[1:], x[:-1])
    y[:-1] = np.maximum(y[:-1], x[1:])
    return (1 + ALLOWANCE) * y


def gershgorin_scaling(A):
    """Positive weights ``s`` (shape (m,)) of the scaled Gershgorin bound:
    ``s_i = 1 / e_i`` with ``e_i`` the largest ``|A_ik|`` or ``|A_ki|`` of mode
    i over the K grid (its deck amplitude, up to a common factor).

    ``P(w) v = 0`` if and only if ``(S^-1 P(w) S) u = 0`` with ``u = S^-1 v``,
    ``S = diag(s)``: the bound (i) of the module docstring holds with the
    scaled row sums ``sum_{i != j} |P_ji| s_i / s_j`` (the largest ``|u_j|``
    instead of the largest ``|v_j|``).  For modes whose coupling is
    ``A_ji ~ e_j e_i a_ji``, every term of row j scales with ``e_j^2``: a mode
    the deck barely moves gets a radius of the order of its own aerodynamic
    term rather than ``e_j`` times the sum over the deck modes.  Any positive
    ``s`` gives a valid bound; this one only makes it sharp.

    ``e_i`` is at least :data:`SCALING_FLOOR` times the largest: a mode the
    deck does not move (a lateral mode under derivatives without lateral
    terms, a cable mode) is coupled by round-off, which does not scale like
    ``e_j e_i``; with ``s_i = 1 / e_i`` at round-off level its terms
    ``|A_ji| s_i / s_j`` in the other rows would be of order ``e_j`` and
    would change with every eigen-solve (multispan 2k: a deck mode set aside
    or not by the round-off of two lateral modes)."""
    return _weights(np.abs(A))


def _weights(a):
    """:func:`gershgorin_scaling` of ``a = |A|``."""
    e = np.maximum(a.max(axis=(0, 2)), a.max(axis=(0, 1)))
    e = np.maximum(e, SCALING_FLOOR * max(float(e.max(initial=0.0)), 1e-300))
    return 1.0 / e


def scaled_row_sums(a, s):
    """``sum_{i != j} a_ji s_i / s_j`` for every row j; ``a`` shape (n, m, m)."""
    diag = np.arange(a.shape[1])
    return (a @ s - a[:, diag, diag] * s[None, :]) / s[None, :]


def excluded(model, K_grid, top):
    """Which modes of a modal model provably cannot flutter below ``top`` (m/s).

    Parameters
    ----------
    model : GeneralizedModel
        In mass-normalised modal coordinates (diagonal Mg, Kg).
    K_grid : ndarray, shape (n,)
        The reduced frequencies of the certificate's K-search.
    top : float, m/s

    Returns
    -------
    ok : bool ndarray, shape (m,)
        Condition (i) of the module docstring excluded for every real w.
    A : complex ndarray, shape (n, m, m)
        ``Ks + i Cs`` on the grid (for the coupling of a partition).
    """
    Mg, Kg = np.asarray(model.Mg, float), np.asarray(model.Kg, float)
    m = Mg.shape[0]
    off = ~np.eye(m, dtype=bool)
    if np.abs(Mg[off]).max(initial=0.0) > 1e-10 or \
            np.abs(Kg[off]).max(initial=0.0) > 1e-10 * np.abs(np.diag(Kg)).max():
        return np.zeros(m, bool), None          # not a modal model: nothing set aside
    K = np.asarray(K_grid, float)
    Ks, Cs = model.aero_at(K)
    A = Ks + 1j * Cs
    diag = np.arange(m)
    aA = np.abs(A)
    s = _weights(aA)
    R = _neighbour_max(scaled_row_sums(aA, s))                            # (n, m)
    del aA
    kk = _neighbour_max(np.abs(Ks[:, diag, diag]))
    aa = _neighbour_max(np.abs(Cs[:, diag, diag]))
    beta = float(model.beta) if model.modified else 0.0
    if beta:
        RK = _neighbour_max(scaled_row_sums(np.abs(Ks), s))
    mass, w2 = np.diag(Mg), np.diag(Kg) / np.diag(Mg)
    d = (model.alpha * np.diag(Mg) + model.beta * np.diag(Kg)) / mass     # damping / mass
    w_max = (top * K / model.width)[:, None]                             # (n, 1)
    Rp = R / mass + (beta * w_max * RK / mass if beta else 0.0)
    kn = kk / mass
    # window where |Re p| <= r: w^2 in [w_j^2 / (1 + kk + R), w_j^2 / (1 - kk - R)]
    w1 = np.sqrt(w2 / (1 + kn + Rp))
    den = 1 - kn - Rp
    w2c = np.where(den > 0, np.sqrt(w2 / np.where(den > 0, den, 1.0)), np.inf)
    w2c = np.minimum(w2c, w_max)
    need = w2c * (aa / mass + beta * w2c * kn + Rp)
    ok_k = (w1 > w_max) | (d > need)
    ok = np.all(ok_k, axis=0) & (d > 0)
    return ok, A


def set_aside(model, natural, K_grid, top):
    """The modes of the certificate basis that may be set aside: those that
    provably cannot flutter below ``top`` (:func:`excluded`).  Whether they
    may stay aside is checked on the kept branches (:func:`kept_violations`).

    Parameters
    ----------
    model : GeneralizedModel
        The whole certificate basis (mass-normalised natural modes).
    natural : Modes
        Its natural modes (deck fractions, for the record).
    K_grid : ndarray, shape (n,)
    top : float, m/s
        Top of the certificate's speed range.

    Returns
    -------
    SetAside, and ``Ks + i Cs`` on the grid (complex, shape (n, m, m); None
    when nothing can be set aside)
    """
    m = model.Mg.shape[0]
    ok, A = excluded(model, K_grid, top)
    if not ok.any():
        return SetAside(tuple(range(m)), (), 0.0, 0.0), A
    return partition(natural, range(m), np.flatnonzero(ok)), A


def partition(natural, modes, aside, ratio=0.0) -> SetAside:
    """A :class:`SetAside` of ``modes`` (0-based) with ``aside`` set aside."""
    aside = tuple(sorted(int(j) for j in aside))
    kept = tuple(int(j) for j in modes if int(j) not in set(aside))
    frac = float(np.max(np.asarray(natural.deck_fraction)[list(aside)])) if aside else 0.0
    return SetAside(kept, aside, float(ratio), frac)


def kept_violations(model, A, K_grid, part, kept_model, branches, top):
    """Where the set-aside modes could move a kept branch onto the real axis.

    At every point of the K grid where a kept branch is below ``top`` (and
    not at its own crossing), with ``w = Re w_A`` (real), the Schur
    complement of the set-aside block bounds what it adds to the kept block
    (module docstring, (ii) at second order)::

        eps_2 = sum_{j in B} ||P_Aj|| (||P_jA|| + r_j^B rho) / |p_jj|,
        rho = max_j ||P_jA|| / (|p_jj| - r_j^B)

    (``r_j^B``: row sum of ``|P_ji|`` over the other set-aside modes), and a
    real eigenvalue there needs ``sigma_min(P_AA(w)) <= eps_2``; a point with
    ``eps_2`` above half of ``1 / ||P_AA(w)^-1||_F`` (a lower bound of
    ``sigma_min``) counts as violated (a margin for the variation between
    grid points).  Points where ``eps_2`` is below :data:`SCREEN` times the
    first-order estimate ``2 |w| |Im w_A|`` of ``sigma_min`` pass without
    the inverse (a screen, not a bound).

    Parameters
    ----------
    model : GeneralizedModel
        The whole certificate basis.
    A : complex ndarray, shape (n, m, m)
        ``Ks + i Cs`` of ``model`` on ``K_grid``.
    part : SetAside
    kept_model : GeneralizedModel
        The kept modes' model (``part.kept``).
    branches : list of Branch
        The kept model's branches.
    top : float, m/s

    Returns
    -------
    blame : list of (int, float)
        Set-aside modes (0-based in the basis) with their largest share of
        ``eps_2`` at a violated point, largest first (empty: no violation).
    ratio : float
        Largest ``eps_2 ||P_AA^-1||_F`` over the points checked (below 1/2:
        none violated).
    """
    kept, aside = np.asarray(part.kept, int), np.asarray(part.aside, int)
    if len(aside) == 0:
        return [], 0.0
    K_grid = np.asarray(K_grid, float)
    g, wc = kept_points(model.width, K_grid, branches, top)
    if len(g) == 0:
        return [], 0.0
    beta = float(model.beta)
    mod = bool(model.modified) and beta != 0.0
    # the set-aside block's coupling at the grid points that hold a kept point, (k, b) each
    grid, at = np.unique(g, return_inverse=True)
    ABB = A[np.ix_(grid, aside, aside)]                              # (k, b, b)
    ajj = ABB.diagonal(axis1=1, axis2=2)                             # complex diagonal
    aBB = np.abs(ABB)
    rB_g = aBB.sum(axis=2) - aBB.diagonal(axis1=1, axis2=2)
    nrm_jA_g = np.linalg.norm(A[np.ix_(grid, aside, kept)], axis=2)
    nrm_Aj_g = np.linalg.norm(A[np.ix_(grid, kept, aside)], axis=1)
    # every kept point at once, (p, b)
    w = wc.real[:, None]                                             # (p, 1)
    f = w**2 * (1 + beta * w if mod else 1.0)                        # coupling scale (p, 1)
    rB, nrm_jA, nrm_Aj, ajj = f * rB_g[at], f * nrm_jA_g[at], f * nrm_Aj_g[at], ajj[at]
    mB, kB = np.diag(model.Mg)[aside], np.diag(model.Kg)[aside]
    pjj = (kB + 1j * w * (model.alpha * mB + beta * kB)
           - w**2 * (mB + ajj) - (1j * beta * w**3 * ajj.real if mod else 0.0))
    apjj = np.abs(pjj)
    mu = apjj - rB
    bad_mu = np.any(mu <= 0, axis=1)
    rho = np.max(nrm_jA / np.where(mu > 0, mu, np.inf), axis=1, keepdims=True)
    terms = nrm_Aj * (nrm_jA + rB * rho) / apjj                      # (p, b)
    eps2 = terms.sum(axis=1)
    # sigma_min of P_AA(w) is about 2 |w| |Im w_A| (first order): where eps_2 is
    # below SCREEN of that, the point passes without the inverse below
    smin = np.full(len(w), np.inf)
    need = bad_mu | (eps2 >= SCREEN * 2 * np.abs(wc) * np.abs(wc.imag))
    if need.any():
        smin[need] = kept_sigma_lower(kept_model, K_grid, g[need], w[need, 0])
    viol = bad_mu | (eps2 >= 0.5 * smin)
    ok = ~bad_mu & need
    ratio = float(np.max(eps2[ok] / np.maximum(smin[ok], 1e-300))) if ok.any() else 0.0
    blame = {}
    for r in np.flatnonzero(viol):
        # the largest shares, until what is left is below half the margin
        order = np.argsort(-terms[r])
        left = eps2[r] - np.cumsum(terms[r][order])
        n = int(np.searchsorted(-left, -0.25 * smin[r])) + 1
        for j in set(aside[order[:n]]) | set(aside[mu[r] <= 0]):
            blame[int(j)] = max(blame.get(int(j), 0.0),
                                float(terms[r][aside == j][0] / max(eps2[r], 1e-300)))
    if bad_mu.any():
        ratio = np.inf
    return sorted(blame.items(), key=lambda t: -t[1]), ratio


def kept_points(width, K_grid, branches, top):
    """The kept branches' points that :func:`kept_violations` checks: on the
    grid, ``Re w > 0``, speed ``width Re w / K`` up to ``top`` (m/s), not at
    either end of a grid interval where the branch's ``Im w`` changes sign.

    Returns
    -------
    g : int ndarray, shape (p,)
        Their grid points (0-based in ``K_grid``).
    w : complex ndarray, shape (p,)
        Their eigenvalues, rad/s.
    """
    order = np.argsort(K_grid, kind="stable")
    Ks = K_grid[order]
    gs, ws = [], []
    for br in branches:
        K, wb = np.asarray(br.K, float), np.asarray(br.w, complex)
        at = np.clip(np.searchsorted(Ks, K), 0, len(Ks) - 1)
        on = Ks[at] == K
        im = wb.imag
        near_cross = np.zeros(len(im), bool)
        s = np.flatnonzero(np.sign(im[:-1]) != np.sign(im[1:]))
        near_cross[s] = near_cross[s + 1] = True
        with np.errstate(divide="ignore", invalid="ignore"):
            keep = on & ~near_cross & (wb.real > 0) & ~(width * wb.real / K > top)
        gs.append(order[at[keep]])
        ws.append(wb[keep])
    return (np.concatenate(gs) if gs else np.zeros(0, int),
            np.concatenate(ws) if ws else np.zeros(0, complex))


def kept_sigma_lower(kept_model, K_grid, g, w):
    """``1 / ||P_AA(w)^-1||_F``, a lower bound of ``sigma_min(P_AA(w))``, at
    points ``(K_grid[g], w)`` (w real, shape (p,)): one batched inverse, no SVD."""
    grid, at = np.unique(g, return_inverse=True)
    C = kept_model.coefficients(K_grid[grid])
    P = sum((w ** p)[:, None, None] * (np.asarray(Cp)[at] if np.ndim(Cp) == 3 else
                                       np.asarray(Cp)[None])
            for p, Cp in enumerate(C))
    try:
        return 1.0 / np.linalg.norm(np.linalg.inv(P), axis=(1, 2))
    except np.linalg.LinAlgError:
        return np.array([1.0 / np.linalg.norm(np.linalg.pinv(Pk)) for Pk in P])


def submodel(model, indices):
    """The :class:`~.frequency.ksearch.GeneralizedModel` of some modes of a modal
    model (its matrices and aerodynamics restricted to ``indices``, 0-based).
    A model of a :class:`~.frequency.modal.ModalBasis` keeps its projected
    load patterns, restricted (no new projection)."""
    idx = np.asarray(indices, int)
    ix = np.ix_(idx, idx)
    basis = getattr(model.aero, "__self__", None)
    if basis is not None and hasattr(basis, "patterns") and hasattr(basis, "stiff_mask"):
        P = basis.patterns[:, idx][:, :, idx]
        mask = np.asarray(basis.stiff_mask, bool)
        derivatives = basis.problem.aero.derivatives

        def aero(K):
            d = derivatives(float(K))
            return (np.tensordot(np.where(mask, d, 0.0), P, axes=1),
                    np.tensordot(np.where(mask, 0.0, d), P, axes=1))

        def aero_many(K):
            d = np.asarray(derivatives(np.asarray(K, float)))
            s = mask[:, None]
            return (np.tensordot(np.where(s, d, 0.0).T, P, axes=1),
                    np.tensordot(np.where(s, 0.0, d).T, P, axes=1))
    else:
        def aero(K):
            Ks, Cs = model.aero(K)
            return Ks[ix], Cs[ix]

        def aero_many(K):
            Ks, Cs = model.aero_at(K)
            return Ks[:, idx][:, :, idx], Cs[:, idx][:, :, idx]

    return replace(model, Mg=np.asarray(model.Mg)[ix], Kg=np.asarray(model.Kg)[ix],
                   aero=aero, aero_many=aero_many)
