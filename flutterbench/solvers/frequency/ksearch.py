"""Single-parameter search over the reduced frequency K = B w / U.

At fixed K the flutter derivatives are fixed and every self-excited term
scales with w^2 (``Kae = w^2 Ks(K)``, ``Cae = w Cs(K)``), so harmonic motion
``q e^{i w t}`` of a reduced model (mass Mg, stiffness Kg, Rayleigh damping
alpha Mg + beta Kg) satisfies a polynomial eigenproblem in the complex w::

    [Kg + i w (alpha Mg + beta Kg) - w^2 (Mg + Ks + i Cs) - i beta w^3 Ks] q = 0

(the cubic term only for the modified damping of Eq. 12).  One dense
eigen-solve per K, no iteration.  A branch flutters where Im(w) changes
sign from positive (decaying) to negative (growing): there w is real and
is the flutter frequency, and ``U = B w / K`` the critical speed.  Off the
critical point, the branch's complex w at ``U = B Re(w) / K`` gives the
k-method's damping estimate ``lambda = i w``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq

from .tracking import correlation


def polyeig(coeffs):
    """Finite eigenpairs of ``sum_p w^p P_p q = 0`` (dense companion form).

    Returns
    -------
    w : complex ndarray, shape (r,)
    Q : complex ndarray, shape (m, r)
    """
    d = len(coeffs) - 1
    m = coeffs[0].shape[0]
    n = d * m
    A = np.zeros((n, n), complex)
    for p in range(d - 1):
        A[p * m:(p + 1) * m, (p + 1) * m:(p + 2) * m] = np.eye(m)
    for p in range(d):
        A[(d - 1) * m:, p * m:(p + 1) * m] = -coeffs[p]
    lead = np.asarray(coeffs[d])
    if np.linalg.cond(lead) < 1e8:
        # well-conditioned leading coefficient: standard eigenproblem (faster than QZ)
        A[(d - 1) * m:] = np.linalg.solve(lead, A[(d - 1) * m:])
        w, Z = sla.eig(A)
    else:
        B = np.eye(n, dtype=complex)
        B[(d - 1) * m:, (d - 1) * m:] = lead
        w, Z = sla.eig(A, B)
    ok = np.isfinite(w)
    Q = Z[:m, ok]
    nrm = np.linalg.norm(Q, axis=0)
    return w[ok], Q / np.where(nrm > 0, nrm, 1)


@dataclass
class ReducedModel:
    """A small model for the K-search.

    ``aero(K) -> (Ks, Cs)``: real (m, m) matrices with ``Kae = w^2 Ks``,
    ``Cae = w Cs``; ``alpha``, ``beta``: Rayleigh coefficients;
    ``modified``: Eq. (12) form.
    """

    Mg: np.ndarray
    Kg: np.ndarray
    aero: callable
    width: float
    alpha: float = 0.0
    beta: float = 0.0
    modified: bool = False

    def coefficients(self, K):
        Ks, Cs = self.aero(K)
        C = [self.Kg.astype(complex), 1j * (self.alpha * self.Mg + self.beta * self.Kg),
             -(self.Mg + Ks + 1j * Cs)]
        if self.modified and self.beta != 0.0:
            C.append(-1j * self.beta * Ks)
        return C

    def still_air(self):
        """Eigenpairs without wind (``U = 0``: no self-excited forces)."""
        C = [self.Kg.astype(complex), 1j * (self.alpha * self.Mg + self.beta * self.Kg),
             -self.Mg.astype(complex)]
        w, Q = polyeig(C)
        keep = w.real > 0
        return w[keep], Q[:, keep]

    def solve(self, K):
        """Eigenpairs at K with Re(w) > 0.

        The cubic of the modified damping (Eq. 12) has a small leading
        coefficient ``-i beta Ks``: its finite eigenvalues of interest are
        those of the quadratic without it, moved slightly, and the others are
        of order 1 / beta.  They are found as the quadratic's eigenpairs
        refined by Newton's method on the cubic (:func:`refine_eig`; the
        dense QZ solve of the 3m x 3m pencil only if a refinement fails)."""
        C = self.coefficients(K)
        if len(C) == 4:
            w2, Q2 = polyeig(C[:3])
            keep = w2.real > 0
            hit = refine_eigs(C, w2[keep], Q2[:, keep])
            if hit is not None and np.all(hit[0].real > 0):
                return hit
        w, Q = polyeig(C)
        keep = w.real > 0
        return w[keep], Q[:, keep]


def _match(w, Q, ref_vec, ref_w):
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


@dataclass
class Branch:
    K: np.ndarray        # descending reduced frequencies
    w: np.ndarray        # complex frequencies
    Q: list              # vectors
    mode: int            # 0-based starting natural mode

    def speeds(self, width):
        return width * self.w.real / self.K


def track_branches(model: ReducedModel, K_grid, start_modes, min_correlation=0.8,
                   max_refine=5):
    """Follow each natural mode's branch over a descending K grid.

    A step over which a branch's shape correlates below ``min_correlation``
    is refined with two intermediate reduced frequencies; the eigen-solutions
    there are shared by every branch that needs them."""
    K_grid = np.asarray(K_grid, float)
    cache = {}

    def solve(K):
        K = float(K)
        if K not in cache:
            cache[K] = model.solve(K)
        return cache[K]

    w0, Q0 = model.solve(K_grid[0])
    branches = []
    for j in start_modes:
        e = np.zeros(model.Mg.shape[0], complex)
        e[j] = 1.0
        i = _match(w0, Q0, e, np.sqrt(model.Kg[j, j] / model.Mg[j, j]))
        branches.append(Branch([K_grid[0]], [w0[i]], [Q0[:, i]], j))
    for K in K_grid[1:]:
        w, Q = model.solve(K)
        for br in branches:
            i = _match(w, Q, br.Q[-1], br.w[-1])
            if i is None:
                continue
            if correlation(br.Q[-1], Q[:, i]) < min_correlation and max_refine > 0:
                # refine between the last K and this one
                sub = np.geomspace(br.K[-1], K, 4)[1:-1]
                for Ks in sub:
                    ws, Qs = solve(Ks)
                    k = _match(ws, Qs, br.Q[-1], br.w[-1])
                    if k is not None:
                        br.K.append(Ks); br.w.append(ws[k]); br.Q.append(Qs[:, k])
                i = _match(w, Q, br.Q[-1], br.w[-1])
            br.K.append(K); br.w.append(w[i]); br.Q.append(Q[:, i])
    for br in branches:
        br.K, br.w = np.asarray(br.K), np.asarray(br.w)
    return branches


def refine_eig(model: ReducedModel, K, w0, q0, tol=1e-12, max_iter=12, coefficients=None):
    """The eigenpair of ``sum_p w^p P_p(K) q = 0`` near ``(w0, q0)`` by Newton's
    method on the bordered system ``[P(w), P'(w) q; c^H, 0]`` (c = q0): one
    small linear solve per step instead of a dense eigen-solve of all 2m (or
    3m) eigenvalues.  Returns (w, q) or None when it does not converge."""
    C = model.coefficients(K) if coefficients is None else coefficients
    q = np.asarray(q0, complex)
    c = q / np.vdot(q, q)
    q = q / np.vdot(c, q)
    w = complex(w0)
    m = len(q)
    J = np.zeros((m + 1, m + 1), complex)
    J[m, :m] = np.conj(c)
    for _ in range(max_iter):
        P = sum(w**p * Cp for p, Cp in enumerate(C))
        dP = sum(p * w**(p - 1) * Cp for p, Cp in enumerate(C) if p)
        J[:m, :m], J[:m, m] = P, dP @ q
        try:
            step = np.linalg.solve(J, -np.concatenate([P @ q, [np.vdot(c, q) - 1]]))
        except np.linalg.LinAlgError:
            return None
        q, w = q + step[:m], w + step[m]
        if not np.isfinite(w):
            return None
        if abs(step[m]) <= tol * max(abs(w), 1e-300):
            nrm = np.linalg.norm(q)
            return w, q / nrm
    return None


def refine_eigs(C, w0, Q0, tol=1e-12, max_iter=8):
    """:func:`refine_eig` for several eigenpairs at once (columns of Q0), with
    batched bordered solves; None unless every pair converges."""
    C = np.asarray(C, complex)                     # (d + 1, m, m)
    d = len(C) - 1
    m = C.shape[1]
    Cf = C.reshape(d + 1, m * m)
    Q = np.asarray(Q0, complex).T.copy()           # (k, m)
    k = Q.shape[0]
    if k == 0:
        return np.asarray(w0, complex), np.asarray(Q0, complex)
    c = Q / np.einsum("ij,ij->i", Q.conj(), Q)[:, None]
    Q = Q / np.einsum("ij,ij->i", c.conj(), Q)[:, None]
    w = np.asarray(w0, complex).copy()
    pw = np.arange(d + 1)
    todo = np.arange(k)
    for _ in range(max_iter):
        wt, Qt, ct = w[todo], Q[todo], c[todo]
        powers = wt[:, None] ** pw
        dpowers = pw * wt[:, None] ** np.maximum(pw - 1, 0)
        P = (powers @ Cf).reshape(-1, m, m)
        dP = (dpowers @ Cf).reshape(-1, m, m)
        J = np.zeros((len(todo), m + 1, m + 1), complex)
        J[:, :m, :m] = P
        J[:, :m, m] = np.matmul(dP, Qt[..., None])[..., 0]
        J[:, m, :m] = ct.conj()
        rhs = np.empty((len(todo), m + 1), complex)
        rhs[:, :m] = -np.matmul(P, Qt[..., None])[..., 0]
        rhs[:, m] = 1 - np.einsum("ij,ij->i", ct.conj(), Qt)
        try:
            step = np.linalg.solve(J, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            return None
        Q[todo] = Qt + step[:, :m]
        w[todo] = wt + step[:, m]
        if not np.all(np.isfinite(w[todo])):
            return None
        done = np.abs(step[:, m]) <= tol * np.maximum(np.abs(w[todo]), 1e-300)
        todo = todo[~done]
        if len(todo) == 0:
            return w, (Q / np.linalg.norm(Q, axis=1)[:, None]).T
    return None


def _solve_near(model, K, ref_vec, ref_w, min_correlation=0.8, exact=False):
    """The eigenpair at K that continues (ref_w, ref_vec): Newton from the
    reference when it converges onto the same shape, else (and always with
    ``exact``) the dense solve and the best Eq. (15) match."""
    if not exact:
        hit = refine_eig(model, K, ref_w, ref_vec)
        if hit is not None and hit[0].real > 0 and \
                correlation(ref_vec, hit[1]) >= min_correlation:
            return hit
    w, Q = model.solve(K)
    i = _match(w, Q, ref_vec, ref_w)
    return w[i], Q[:, i]


def branch_onset(model: ReducedModel, br: Branch, xtol=1e-12, tol=1e-9):
    """First K where Im(w) of a branch goes from > 0 to < -tol |w|, refined by
    Brent's method; returns (K, w) or None.  Neutral branches (Im w = 0 to
    round-off, e.g. lateral modes without lateral aerodynamics) never count."""
    hit = branch_onset_state(model, br, xtol, tol)
    return None if hit is None else hit[:2]


def _root(model, K_lo, K_hi, ref_v, ref_w, value, xtol):
    """K in [K_lo, K_hi] where ``value(w)`` of the branch through (ref_w,
    ref_v) vanishes, and the eigenpair there: Brent's method on the Newton
    continuation, or on the dense solves if that does not bracket the root
    (a continuation that landed on a neighbouring branch); None if neither
    brackets it."""
    for exact in (False, True):
        def f(K):
            return value(_solve_near(model, K, ref_v, ref_w, exact=exact)[0], K)
        fa, fb = f(K_lo), f(K_hi)
        if np.sign(fa) == np.sign(fb):
            continue
        Kc = brentq(f, K_lo, K_hi, xtol=xtol, rtol=1e-14)
        wc, qc = _solve_near(model, Kc, ref_v, ref_w, exact=exact)
        return Kc, wc, qc
    return None


def branch_onset_state(model: ReducedModel, br: Branch, xtol=1e-12, tol=1e-9):
    """As :func:`branch_onset`, with the branch's vector: (K, w, q) or None."""
    im = br.w.imag
    for i in range(len(im) - 1):
        if im[i] > 0 and im[i + 1] < -tol * abs(br.w[i + 1]):
            hit = _root(model, br.K[i + 1], br.K[i], br.Q[i], br.w[i],
                        lambda w, K: w.imag, xtol * br.K[i])
            if hit is not None:
                return hit
    return None


def branch_at_speed(model: ReducedModel, br: Branch, U):
    """Complex w of a branch at wind speed U (``U = B Re w / K``), or NaN."""
    Us = br.speeds(model.width)
    for i in range(len(Us) - 1):
        if (Us[i] - U) * (Us[i + 1] - U) <= 0:
            hit = _root(model, br.K[i + 1], br.K[i], br.Q[i], br.w[i],
                        lambda w, K: model.width * w.real / K - U, 1e-12 * br.K[i])
            if hit is not None:
                return hit[1], hit[2]
    return np.nan + 0j, None


def k_grid(model: ReducedModel, wind_speeds, n=300):
    """Descending K grid covering the speeds for every branch."""
    U = np.asarray(wind_speeds, float)
    Upos = U[U > 0]
    w_nat = np.sqrt(np.diag(model.Kg) / np.diag(model.Mg))
    U_lo = Upos.min() if len(Upos) else 1.0
    U_hi = U.max()
    K_hi = 1.5 * model.width * w_nat.max() / min(U_lo, 0.02 * U_hi)
    K_lo = 0.2 * model.width * w_nat.min() / U_hi
    return np.geomspace(K_hi, K_lo, n)


def ksearch_table(model: ReducedModel, branches, wind_speeds):
    """Eigenvalues ``lambda = i w`` of tracked branches at the given speeds.

    Returns
    -------
    lam : complex ndarray, shape (n, m)
    vecs : list of lists of vectors (None where a branch does not reach U)
    """
    U = np.asarray(wind_speeds, float)
    m = len(branches)
    w_nat = np.sqrt(np.diag(model.Kg) / np.diag(model.Mg))
    lam = np.full((len(U), m), np.nan + 0j)
    vecs = [[None] * m for _ in U]
    w0, Q0 = model.still_air()
    for c, br in enumerate(branches):
        j = br.mode
        e = np.zeros(model.Mg.shape[0], complex)
        e[j] = 1
        k0 = _match(w0, Q0, e, w_nat[j])
        for i, u in enumerate(U):
            if u == 0:
                lam[i, c] = 1j * w0[k0]
                vecs[i][c] = Q0[:, k0]
            else:
                w, q = branch_at_speed(model, br, u)
                lam[i, c] = 1j * w
                vecs[i][c] = q
    return lam, vecs


def ksearch_onsets(model: ReducedModel, branches, wind_speeds, dips=True):
    """The first onset of each branch within the speeds (refining dips of its
    damping between grid points when ``dips``).

    Returns
    -------
    dict branch position -> (U_cr, w_cr, q_cr)
    """
    U = np.asarray(wind_speeds, float)
    onsets = {}
    for c, br in enumerate(branches):
        hits = [branch_onset_state(model, br)]
        if dips:
            hits.append(branch_dip_onset(model, br))
        best = None
        for hit in hits:
            if hit is None:
                continue
            Kc, wc, q = hit
            Uc = model.width * wc.real / Kc
            if U[0] <= Uc <= U[-1] and (best is None or Uc < best[0]):
                best = (Uc, wc.real, q)
        if best is not None:
            onsets[c] = best
    return onsets


def ksearch_sweep(model: ReducedModel, wind_speeds, n_k=300):
    """Branches, eigenvalues ``lambda = i w`` at the speeds, and onsets.

    Returns
    -------
    lam : complex ndarray, shape (n, m)
    vecs : list of lists of vectors (None where a branch does not reach U)
    onsets : dict branch index -> (U_cr, w_cr)
    """
    U = np.asarray(wind_speeds, float)
    m = model.Mg.shape[0]
    branches = track_branches(model, k_grid(model, U, n_k), range(m))
    lam, vecs = ksearch_table(model, branches, U)
    onsets = {c: o[:2] for c, o in ksearch_onsets(model, branches, U, dips=False).items()}
    return lam, vecs, onsets


#: a branch whose damping Im(w)/|w| dips below this between grid points is refined
DIP_ZETA = 0.02
_GOLDEN = (np.sqrt(5.0) - 1) / 2


def branch_dip_onset(model: ReducedModel, br: Branch, tol=1e-9, xtol=1e-4):
    """Onset hidden between K grid points: where the branch's damping ratio
    ``Im(w) / |w|`` has a dip towards zero, minimise it by golden section in K
    and, if it goes negative, return the onset (K, w, q) as
    :func:`branch_onset_state` does; None otherwise."""
    w = br.w
    z = w.imag / np.maximum(np.abs(w), 1e-300)
    neg = np.flatnonzero(z < -tol)
    end = neg[0] if len(neg) else len(z)        # dips after the first crossing do not matter
    for i in range(1, min(end, len(z) - 1)):
        eps = 1e-9 + 1e-6 * abs(z[i])
        if not (0 < z[i] < DIP_ZETA and z[i] < z[i - 1] - eps and z[i] <= z[i + 1] + eps):
            continue
        ref_v, ref_w = br.Q[i - 1], br.w[i - 1]
        hi, lo = br.K[i - 1], br.K[i + 1]          # descending K

        def zeta(K):
            wk, _ = _solve_near(model, K, ref_v, ref_w)
            return wk.imag / abs(wk)

        a, b = lo, hi
        x1, x2 = b - _GOLDEN * (b - a), a + _GOLDEN * (b - a)
        f1, f2 = zeta(x1), zeta(x2)
        while b - a > xtol * b and min(f1, f2) >= -tol:
            if f1 < f2:
                b, x2, f2 = x2, x1, f1
                x1 = b - _GOLDEN * (b - a)
                f1 = zeta(x1)
            else:
                a, x1, f1 = x1, x2, f2
                x2 = a + _GOLDEN * (b - a)
                f2 = zeta(x2)
        if min(f1, f2) >= -tol:
            continue
        Kneg = x1 if f1 < f2 else x2
        hit = _root(model, Kneg, hi, ref_v, ref_w, lambda w, K: w.imag, 1e-12 * hi)
        if hit is not None:
            return hit
    return None
