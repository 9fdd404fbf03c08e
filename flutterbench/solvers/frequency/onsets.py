"""Flutter onsets of K-search branches: where a branch's Im(w) changes sign.

A branch flutters where Im(w) changes sign from positive (decaying) to
negative (growing): there w is real and is the flutter frequency, and
``U = B w / K`` the critical speed.  Owns the crossing between grid points
(:func:`branch_onset_state`, Newton on ``P(w; K) q = 0`` with w real, Brent's
method as the fallback), the onset hidden in a dip of the damping between grid
points (:func:`branch_dip_onset`), and every branch's first onset within a
speed range (:func:`ksearch_onsets`).  A sign change of round-off on a
neutral branch is not an onset (:func:`neutral_within_roundoff`).
"""
from __future__ import annotations

import numpy as np

from ..state import golden_dip, is_dip
from .branches import Branch, root_on_branch, solve_near
from .generalized_model import AERO_STEP, GeneralizedModel
from .tracking import correlation


#: a grid step whose shapes correlate below this is a jump between branches
JUMP_CORRELATION = 0.5
#: backward error (in machine epsilons) below which a branch's real frequency is
#: an eigenvalue to within round-off (:func:`neutral_within_roundoff`)
ROUNDOFF_FACTOR = 100.0


def branch_onset_state(model: GeneralizedModel, br: Branch, xtol=1e-12, tol=1e-9, below=np.inf):
    """First K where Im(w) of a branch goes from > 0 to < -tol |w|, and the
    eigenpair there: (K, w, q) or None.  Neutral branches (Im w = 0 to
    round-off, e.g. lateral modes without lateral aerodynamics) never count.
    A crossing whose grid speeds ``B Re(w) / K`` are both above ``below``
    (m/s, with 10 % for the change of ``Re w`` across the step) is not solved
    (None).

    The crossing between the two grid points that bracket it is solved by
    Newton's method on ``P(w; K) q = 0`` with w real (:func:`_onset_newton`,
    started from the linear interpolation of Im w); Brent's method on
    ``Im w(K)`` (a dense eigen-solve per evaluation) where that fails."""
    im = br.w.imag
    for i in range(len(im) - 1):
        if im[i] > 0 and im[i + 1] < -tol * abs(br.w[i + 1]):
            if correlation(br.Q[i], br.Q[i + 1]) < JUMP_CORRELATION:
                continue       # the branch jumped onto another one here: not an onset
            if np.isfinite(below) and \
                    0.9 * model.width * min(br.w[i].real, br.w[i + 1].real) / br.K[i] > below:
                return None
            if neutral_within_roundoff(model, br, i) and neutral_within_roundoff(model, br, i + 1):
                continue       # a sign change of round-off, not an onset
            hit = _onset_newton(model, br, i)
            if hit is None:
                hit = root_on_branch(model, br.K[i + 1], br.K[i], br.Q[i], br.w[i],
                            lambda w, K: w.imag, xtol * br.K[i])
            if hit is not None:
                return hit
    return None


def neutral_within_roundoff(model: GeneralizedModel, br: Branch, i, factor=ROUNDOFF_FACTOR):
    """The branch's real frequency ``Re w`` at grid point i is an eigenvalue
    of ``P(w; K)`` to within round-off: its backward error
    ``sigma_min(P(Re w)) / sum_p |Re w|^p ||C_p||`` is at most ``factor``
    times the machine epsilon.  There the sign of ``Im w`` is that of the
    solve's rounding errors, not of the aerodynamic damping: a neutral branch
    (a lateral mode without lateral aerodynamics) of a badly scaled model,
    whose self-excited terms are many orders of magnitude above its
    stiffness (a deck given in mm as m), flips sign from one K to the next."""
    C = model.coefficients(br.K[i])
    w = br.w[i].real
    P = sum(w**p * Cp for p, Cp in enumerate(C))
    scale = sum(abs(w)**p * np.linalg.norm(Cp, 2) for p, Cp in enumerate(C))
    if not scale > 0:
        return False
    smin = np.linalg.svd(P, compute_uv=False)[-1]
    return bool(smin <= factor * np.finfo(float).eps * scale)


def newton_onset(model: GeneralizedModel, K, w, q0, tol=1e-14, max_iter=12, h=AERO_STEP):
    """The onset ``(K, w, q)`` (w real, q of unit norm) of ``P(w; K) q = 0`` near
    ``(K, w, q0)`` by Newton's method on the unknowns K, real w and q with
    ``c^H q = 1`` (c from q0; the slope of the aerodynamics in K by central
    differences of relative step ``h``), or None if it does not converge
    within ``max_iter`` steps.  The callers check that the onset is the one
    they started from (:func:`_onset_newton`: within the grid interval;
    the certificate: within 1 % of its start)."""
    q0 = np.asarray(q0, complex)
    c = q0 / np.vdot(q0, q0).real
    q = q0 / np.vdot(c, q0)
    for _ in range(max_iter):
        if not K > 0:
            return None
        C = model.coefficients(K)
        Cp, Cm = model.coefficients(K * (1 + h)), model.coefficients(K * (1 - h))
        P = sum(w**p * Cq for p, Cq in enumerate(C))
        dPw = sum(p * w**(p - 1) * Cq for p, Cq in enumerate(C) if p > 0)
        dPK = sum(w**p * (a_ - b_) for p, (a_, b_) in enumerate(zip(Cp, Cm))) / (2 * h * K)
        try:
            u = np.linalg.solve(P, np.column_stack([dPK @ q, dPw @ q, P @ q]))
        except np.linalg.LinAlgError:
            return None
        a1, a2, g = np.conj(c) @ u
        A = np.array([[a1.real, a2.real], [a1.imag, a2.imag]])
        try:
            dK, dw = np.linalg.solve(A, [-g.real, -g.imag])
        except np.linalg.LinAlgError:
            return None
        q = q - u[:, 2] - u[:, 0] * dK - u[:, 1] * dw
        q = q / np.vdot(c, q)
        K, w = K + dK, w + dw
        if max(abs(dK) / K, abs(dw) / abs(w)) <= tol:
            return K, w, q / np.linalg.norm(q)
    return None


def _onset_newton(model: GeneralizedModel, br: Branch, i, tol=1e-14, max_iter=12):
    """Onset (K, w real, q) of a branch between its grid points i and i + 1 by
    :func:`newton_onset` from the linear interpolation of Im w, or None if it
    fails or leaves the bracket."""
    wa, wb = br.w[i], br.w[i + 1]
    t = wa.imag / (wa.imag - wb.imag)
    Ka, Kb = br.K[i], br.K[i + 1]
    K = Ka + t * (Kb - Ka)
    w = (wa + t * (wb - wa)).real
    qa, qb = br.Q[i], br.Q[i + 1]
    ph = np.vdot(qb, qa)
    qb = qb * (ph / abs(ph)) if abs(ph) > 0 else qb
    q0 = (1 - t) * qa + t * qb
    hit = newton_onset(model, K, w, q0, tol, max_iter)
    if hit is None:
        return None
    K, w, qn = hit
    lo, hi = min(Ka, Kb), max(Ka, Kb)
    if not (lo * (1 - 1e-9) <= K <= hi * (1 + 1e-9)) or correlation(q0, qn) < 0.9:
        return None
    return float(K), complex(w, 0.0), qn


def branch_dips(model: GeneralizedModel, br: Branch, tol=1e-9, below=np.inf):
    """The dips of a branch's damping ratio ``Im(w) / |w|`` towards zero
    between K grid points, before its first crossing: yields ``(i, zeta)``,
    the grid point of the dip and ``zeta(K) -> (damping ratio, None)`` of the
    branch continued from grid point ``i - 1`` (for :func:`.state.golden_dip`
    between ``br.K[i - 1]``, the stable end, and ``br.K[i + 1]``).  Dips
    whose speeds ``B Re(w) / K`` are all above ``below`` (m/s; with 10 % for
    the change of ``Re w`` across the dip) and dips of round-off are left out."""
    w = br.w
    z = w.imag / np.maximum(np.abs(w), 1e-300)
    neg = np.flatnonzero(z < -tol)
    end = neg[0] if len(neg) else len(z)        # dips after the first crossing do not matter
    for i in range(1, min(end, len(z) - 1)):
        if not (0 < z[i] and is_dip(z, i)):
            continue
        if np.isfinite(below) and \
                0.9 * model.width * np.min(w[i - 1:i + 2].real) / br.K[i - 1] > below:
            continue
        if neutral_within_roundoff(model, br, i):
            continue           # a dip of round-off

        def zeta(K, ref_v=br.Q[i - 1], ref_w=br.w[i - 1]):
            wk, _ = solve_near(model, K, ref_v, ref_w)
            return wk.imag / abs(wk), None

        yield i, zeta


def branch_dip_onset(model: GeneralizedModel, br: Branch, tol=1e-9, xtol=1e-4, below=np.inf):
    """Onset hidden between K grid points: where the branch's damping ratio
    ``Im(w) / |w|`` has a dip towards zero (:func:`branch_dips`), minimise it
    by golden section in K and, if it goes negative, return the onset
    (K, w, q) as :func:`branch_onset_state` does; None otherwise.  Dips whose
    speeds are all above ``below`` (m/s) are not searched."""
    for i, zeta in branch_dips(model, br, tol, below):
        hi, lo = br.K[i - 1], br.K[i + 1]          # descending K: hi is the stable end
        found = golden_dip(zeta, hi, lo, -tol, xtol)
        if found is None:
            continue
        hit = root_on_branch(model, found[0], hi, br.Q[i - 1], br.w[i - 1],
                             lambda w, K: w.imag, 1e-12 * hi)
        if hit is not None:
            return hit
    return None


def ksearch_onsets(model: GeneralizedModel, branches, wind_speeds, dips=True):
    """The first onset of each branch within the speeds (refining dips of its
    damping between grid points when ``dips``), at a positive frequency.
    Crossings and dips whose grid speeds are above the top speed (10 % margin,
    ``below`` of :func:`branch_onset_state`) are not solved.

    Returns
    -------
    dict branch position -> (U_cr, w_cr, q_cr)
    """
    U = np.asarray(wind_speeds, float)
    onsets = {}
    for c, br in enumerate(branches):
        # crossings and dips wholly above the top speed are not solved (they would be
        # dropped below): the lowest onset of a speed range costs no root finding beyond it
        hits = [branch_onset_state(model, br, below=U[-1])]
        if dips:
            hits.append(branch_dip_onset(model, br, below=U[-1]))
        best = None
        for hit in hits:
            if hit is None:
                continue
            Kc, wc, q = hit
            Uc = model.width * wc.real / Kc
            if U[0] <= Uc <= U[-1] and wc.real > 0 and (best is None or Uc < best[0]):
                best = (Uc, wc.real, q)
        if best is not None:
            onsets[c] = best
    return onsets
