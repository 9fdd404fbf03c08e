"""Branches of the K-search: each natural mode's eigenvalue followed over K.

Owns :class:`Branch` (a mode's complex frequency and shape on a descending K
grid), :func:`k_grid` (the grid that covers the wanted speeds;
:func:`stable_start` extends it upwards until every branch starts stable),
:func:`track_branches` (the continuation with the Eq. 15 shape correlation and
an assignment between branches), and the two tools every later step uses to
find a branch again at another K: :func:`solve_near` (Newton from a
reference, else the dense solve and the best match) and
:func:`root_on_branch` (Brent's method along a branch).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, linear_sum_assignment

from .generalized_model import GeneralizedModel, refine_eig
from .tracking import correlation

#: decades of K by which :func:`stable_start` may extend a grid upwards
MAX_START_DECADES = 8


def match(w, Q, ref_vec, ref_w):
    """Candidate that best continues a branch: Eq. (15) correlation, then
    closeness of w as tie-breaker."""
    if len(w) == 0:
        return None
    # Eq. (15) against every candidate at once (as tracking.correlation)
    num = np.abs(np.conj(ref_vec) @ Q) ** 2
    den = np.vdot(ref_vec, ref_vec).real * np.einsum("ij,ij->j", np.conj(Q), Q).real
    c = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    dist = np.abs(w - ref_w) / max(abs(ref_w), 1e-300)
    return int(np.argmax(c - 1e-3 * dist))


def match_many(w, Q, refs, ref_w):
    """:func:`match` for several branches at once: indices (b,) and the
    Eq. (15) correlations of the picks (b,); refs has shape (b, m).

    The picks are an assignment (``scipy.optimize.linear_sum_assignment`` on
    the scores): two branches never continue onto the same eigenvalue, which
    near a cluster of close modes would make them jump together onto one
    branch (and report its crossing several times)."""
    num = np.abs(np.conj(refs) @ Q) ** 2                          # (b, r)
    den = (np.einsum("bi,bi->b", np.conj(refs), refs).real[:, None]
           * np.einsum("ij,ij->j", np.conj(Q), Q).real[None, :])
    c = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    dist = np.abs(w[None, :] - ref_w[:, None]) / np.maximum(np.abs(ref_w), 1e-300)[:, None]
    score = c - 1e-3 * dist
    if score.shape[0] <= score.shape[1]:
        rows, cols = linear_sum_assignment(-score)
        pick = np.empty(score.shape[0], int)
        pick[rows] = cols
    else:
        pick = np.argmax(score, axis=1)
    return pick, c[np.arange(len(pick)), pick]


@dataclass
class Branch:
    K: np.ndarray        # descending reduced frequencies
    w: np.ndarray        # complex frequencies
    Q: list              # vectors
    mode: int            # 0-based starting natural mode

    def speeds(self, width):
        return width * self.w.real / self.K


def k_grid(model: GeneralizedModel, wind_speeds, n=300, stable=True):
    """Descending K grid covering the speeds for every branch, extended
    upwards where a branch would start growing (:func:`stable_start`; not
    with ``stable=False``, for a caller that checks the start on fewer
    branches itself)."""
    U = np.asarray(wind_speeds, float)
    Upos = U[U > 0]
    w_nat = np.sqrt(np.diag(model.Kg) / np.diag(model.Mg))
    U_lo = Upos.min() if len(Upos) else 1.0
    U_hi = U.max()
    K_hi = 1.5 * model.width * w_nat.max() / min(U_lo, 0.02 * U_hi)
    K_lo = 0.2 * model.width * w_nat.min() / U_hi
    K = np.geomspace(K_hi, K_lo, n)
    return stable_start(model, K, range(model.Mg.shape[0])) if stable else K


def _start_picks(model, w0, Q0, start_modes):
    """Candidates at the grid's first K that start the natural modes' branches."""
    picks = []
    for j in start_modes:
        e = np.zeros(model.Mg.shape[0], complex)
        e[j] = 1.0
        picks.append(match(w0, Q0, e, np.sqrt(model.Kg[j, j] / model.Mg[j, j])))
    return picks


def stable_start(model: GeneralizedModel, K_grid, start_modes, tol=1e-9):
    """The K grid (descending), extended upwards (lower speeds) until the
    branch of every natural mode of ``start_modes`` starts stable.

    :func:`k_grid` starts at speeds of order ``min(U_lo, 0.02 U_hi)``; a
    model whose flutter speed is below that (natural frequencies so low that
    the reduced velocity ``U / (f B)`` of the wanted speeds is in the
    thousands, e.g. a deck given in mm as m) has branches that are already
    growing (``Im w < -tol |w|``) at the first K, whose onsets the search
    would never see.  The grid is then extended by decades of K at its own
    spacing (at most :data:`MAX_START_DECADES`; as K grows the self-excited
    forces fade to the added mass and the branches to their still-air
    values).  A grid whose branches start stable is returned unchanged.
    """
    K = np.asarray(K_grid, float)
    w0, Q0 = model.solve(K[0])
    picks = _start_picks(model, w0, Q0, start_modes)
    if len(K) < 2 or not K[0] > K[1] > 0:
        return K
    per_decade = max(1, int(np.ceil(np.log(10.0) / np.log(K[0] / K[1]))))
    for _ in range(MAX_START_DECADES):
        wp = w0[picks] if picks else np.zeros(0, complex)
        if not np.any(wp.imag < -tol * np.abs(wp)):
            return K
        K = np.concatenate([K[0] * np.geomspace(10.0, 1.0, per_decade + 1)[:-1], K])
        w0, Q0 = model.solve(K[0])
        picks = _start_picks(model, w0, Q0, start_modes)
    warnings.warn(f"K-search: a branch is still growing at K = {K[0]:.3g}, "
                  f"{MAX_START_DECADES} decades above the reduced frequencies of the "
                  f"wanted speeds; its onset (if any) is below the speeds searched",
                  RuntimeWarning, stacklevel=4)
    return K


def track_branches(model: GeneralizedModel, K_grid, start_modes, min_correlation=0.8,
                   max_refine=5):
    """Follow each natural mode's branch over a descending K grid.

    A step over which a branch's shape correlates below ``min_correlation``
    is refined with two intermediate reduced frequencies: Newton's method
    from the branch's last eigenpair where it keeps the shape, else a dense
    solve (shared by every branch that needs it)."""
    K_grid = np.asarray(K_grid, float)
    cache = {}

    def solve(K):
        K = float(K)
        if K not in cache:
            cache[K] = model.solve(K)
        return cache[K]

    many = getattr(model, "solve_many", None)
    sols = many(K_grid) if many is not None else [model.solve(K) for K in K_grid]
    w0, Q0 = sols[0]
    branches = []
    for j in start_modes:
        e = np.zeros(model.Mg.shape[0], complex)
        e[j] = 1.0
        i = match(w0, Q0, e, np.sqrt(model.Kg[j, j] / model.Mg[j, j]))
        branches.append(Branch([K_grid[0]], [w0[i]], [Q0[:, i]], j))
    for K, (w, Q) in zip(K_grid[1:], sols[1:]):
        if len(w) == 0 or not branches:
            continue
        picks, corr = match_many(w, Q, np.array([br.Q[-1] for br in branches]),
                                  np.array([br.w[-1] for br in branches]))
        for br, i, ci in zip(branches, picks, corr):
            if ci < min_correlation and max_refine > 0:
                # refine between the last K and this one
                sub = np.geomspace(br.K[-1], K, 4)[1:-1]
                for Ks in sub:
                    hit = refine_eig(model, Ks, br.w[-1], br.Q[-1])
                    if hit is not None and hit[0].real > 0 and \
                            correlation(br.Q[-1], hit[1]) >= min_correlation:
                        wk, qk = hit           # the continuation keeps the shape
                    else:
                        ws, Qs = solve(Ks)
                        k = match(ws, Qs, br.Q[-1], br.w[-1])
                        if k is None:
                            continue
                        wk, qk = ws[k], Qs[:, k]
                    br.K.append(Ks); br.w.append(wk); br.Q.append(qk)
                i = match(w, Q, br.Q[-1], br.w[-1])
            br.K.append(K); br.w.append(w[i]); br.Q.append(Q[:, i])
    for br in branches:
        br.K, br.w = np.asarray(br.K), np.asarray(br.w)
    return branches


def solve_near(model, K, ref_vec, ref_w, min_correlation=0.8, exact=False):
    """The eigenpair at K that continues (ref_w, ref_vec): Newton from the
    reference when it converges onto the same shape, else (and always with
    ``exact``) the dense solve and the best Eq. (15) match."""
    if not exact:
        hit = refine_eig(model, K, ref_w, ref_vec)
        if hit is not None and hit[0].real > 0 and \
                correlation(ref_vec, hit[1]) >= min_correlation:
            return hit
    w, Q = model.solve(K)
    i = match(w, Q, ref_vec, ref_w)
    return w[i], Q[:, i]


def root_on_branch(model, K_lo, K_hi, ref_v, ref_w, value, xtol):
    """K in [K_lo, K_hi] where ``value(w)`` of the branch through (ref_w,
    ref_v) vanishes, and the eigenpair there: Brent's method on the Newton
    continuation (each evaluation starts from the nearest one already
    solved, and must keep the reference's shape), or on the dense solves if
    that does not bracket the root (a continuation that landed on a
    neighbouring branch); None if neither brackets it."""
    for exact in (False, True):
        done = {}

        def near(K):
            if K in done:
                return done[K]
            if exact or not done:
                hit = solve_near(model, K, ref_v, ref_w, exact=exact)
            else:
                k0 = min(done, key=lambda k: abs(k - K))
                w0, q0 = done[k0]
                hit = refine_eig(model, K, w0, q0)
                if not (hit is not None and hit[0].real > 0
                        and correlation(ref_v, hit[1]) >= 0.8):
                    hit = solve_near(model, K, ref_v, ref_w)
            done[K] = hit
            return hit

        def f(K):
            return value(near(K)[0], K)

        fa, fb = f(K_lo), f(K_hi)
        if np.sign(fa) == np.sign(fb):
            continue
        try:
            Kc = brentq(f, K_lo, K_hi, xtol=xtol, rtol=1e-14, maxiter=60)
        except RuntimeError:          # no convergence: a jump, not a root
            continue
        wc, qc = near(Kc)
        # a sign change across a jump between branches is not a root
        if abs(f(Kc)) > 1e-6 * max(abs(fa), abs(fb)):
            continue
        return Kc, wc, qc
    return None
