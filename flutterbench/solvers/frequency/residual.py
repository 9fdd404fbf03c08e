"""Residual (static) correction of a modal basis: modal truncation augmentation.

A basis of m natural modes Phi misses the quasi-static response of the
left-out modes to the self-excited forces.  With the aeroelastic load of a
retained mode at frequency w, ``f = w^2 (d_K + i d_C) P_rc phi_j`` (one
constant pattern ``P_rc`` per pair of force row r = L, D, M and motion
column c = h, p, alpha; :mod:`flutterbench.aero.matrices`), the left-out
modes respond statically with the residual flexibility::

    y = G_r f,      G_r = K^-1 - Phi Omega^-2 Phi^T

``G_r f`` is ``K^-1 f`` with its natural-mode content removed in the mass
inner product (``x - Phi Phi^T M x``; M-orthogonal to the natural modes is
K-orthogonal to them too).  :func:`residual_vectors` computes these
responses for every active pattern, its transpose (the loads of the left
eigenvectors) and every retained mode with one sparse factorization of K,
then works on them densely:

- the columns are weighted by ``w_r |d_K + i d_C|`` at ``K_r = B w_r / U``
  (w_r the first torsional frequency, near which bridge decks flutter; U the
  top of the searched speeds, where the loads are largest), so that the
  K-norm Gram matrix ``W = F^T G_r F`` is the dimensionless quasi-static
  change of ``w^2`` each unit combination of loads makes
  (``delta = w^2 q^T Phi^T A^T G_r A Phi q``, q mass-normalised; a bound,
  since the loads of every pattern and mode are combined freely);
- its eigenvalues s_1 >= s_2 >= ... give the directions that carry the
  load; the estimate of the natural modes' truncation is s_1 (the largest
  relative change of ``w^2`` the static residual can make), and directions
  are kept until the dropped ones carry less than :data:`RESIDUAL_RTOL` of
  it (an error estimate, not a fixed count: a few directions alone can make
  the result worse);
- the kept directions are made M-orthonormal and K-orthogonal among
  themselves (Rayleigh-Ritz in their span), so that the enlarged basis still
  has M = I and a diagonal K: the residual vectors behave as extra modes of
  "Ritz frequencies" above the band, which no result column starts from.

Only the physical K and M (a frame or imported FE model) allow it; a modal
model has no left-out modes to correct for.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from ...aero.conventions import DERIVATIVE_NAMES
from ...aero.matrices import derivative_layout

#: the residual options of multimode
RESIDUAL_CHOICES = ("none", "static")
#: the dropped directions of the residual loads together carry at most this
#: share of the largest one (sum_{i>r} s_i <= RESIDUAL_RTOL s_1).  Measured
#: (critical speed against full-order): 1e-2 kept too few on clamped random
#: decks of 3-6 modes (1.8x better only), 3e-3 and below 1e3x there; humen
#: 12 vectors (3e-8), 1e-3 15 (1e-7), each vector costing (m + r)^3 per K
RESIDUAL_RTOL = 3e-3
#: relative round-off floor of the Gram eigenvalues (s_i / s_1)
_ROUND_OFF = 1e-13


@dataclass(frozen=True)
class ResidualVectors:
    """Static residual vectors of a modal basis.

    Attributes
    ----------
    shapes : ndarray, shape (nq, r)
        M-orthonormal, M- and K-orthogonal to the natural modes.
    omega : ndarray, shape (r,), rad/s
        Ritz frequencies ``sqrt(x^T K x)`` of the vectors (above the band).
    estimate : float
        s_1: the largest dimensionless quasi-static change of w^2 that the
        left-out modes make (the truncation estimate of the natural modes).
    dropped : float
        What the dropped directions carry together (same units): the
        estimate of what is left after the correction.
    n_candidates : int
        Load columns (patterns and their transposes x retained modes).
    """

    shapes: np.ndarray
    omega: np.ndarray
    estimate: float
    dropped: float
    n_candidates: int

    @property
    def n_vectors(self) -> int:
        return self.shapes.shape[1]


def check_residual(residual, problem) -> str:
    """The ``residual`` option, validated against the problem.

    Raises
    ------
    ValueError
        Not one of :data:`RESIDUAL_CHOICES`, or ``'static'`` on a modal model.
    """
    if not (isinstance(residual, str) and residual in RESIDUAL_CHOICES):
        raise ValueError(f"residual must be one of {', '.join(RESIDUAL_CHOICES)}, "
                         f"got {residual!r}")
    if residual == "static" and not problem.physical:
        raise ValueError(f"residual='static' needs the physical stiffness and mass matrices "
                         f"(it solves K x = F for the aeroelastic loads), but the problem "
                         f"{problem.name!r} is a modal model (natural modes only); use "
                         f"residual='none', or import the matrices (format matrix-market, "
                         f"harwell-boeing or ansys-full)")
    return residual


def _pattern_pairs(aero):
    """Active (row, column) pattern pairs: ``(P, K-name index, C-name index)``.

    A pair is active when one of its two derivatives is nonzero (by the
    set's ``nonzero()`` when it has one, else sampled in K)."""
    d = aero.derivatives
    nz = getattr(d, "nonzero", None)
    if callable(nz):
        active = set(nz())
    else:
        vals = np.asarray(d(np.geomspace(0.05, 20.0, 25)))
        active = {n for n, v in zip(DERIVATIVE_NAMES, vals) if np.any(v != 0)}
    pairs = {}
    for j, name in enumerate(DERIVATIVE_NAMES):
        r, c, kind, _ = derivative_layout(name)
        entry = pairs.setdefault((r, c), {"P": aero.patterns[name], "on": False})
        entry[kind] = j
        entry["on"] |= name in active
    return [(e["P"], e["K"], e["C"]) for e in pairs.values() if e["on"]]


def reference_frequency(problem, omega) -> float:
    """Frequency at which the loads are weighed, rad/s: the first torsional
    deck mode's (flutter sets in between the fundamental vertical and
    torsional frequencies, nearer the torsional one), else the basis's highest."""
    fT = problem.torsion_frequency
    return float(2 * np.pi * fT) if np.isfinite(fT) and fT > 0 else float(np.max(omega))


def residual_loads(problem, Phi, omega, top_speed):
    """Weighted aeroelastic loads of the retained modes, shape (nq, n).

    For every active pattern P (and its transpose, the loads of the left
    eigenvectors) and retained mode j: ``w_r |d_K + i d_C|(K_r) P phi_j`` at
    the reference frequency w_r (:func:`reference_frequency`) and
    ``K_r = B w_r / top_speed`` (see the module docstring).
    """
    aero = problem.aero
    w_ref = reference_frequency(problem, omega)
    d = np.asarray(aero.derivatives(problem.width * w_ref / float(top_speed)))   # (18,)
    cols = []
    for P, jk, jc in _pattern_pairs(aero):
        wgt = w_ref * abs(d[jk] + 1j * d[jc])
        PT = P.T.tocsr()
        cols.append((P @ Phi) * wgt)
        if (abs(P - PT) > 0).nnz:          # not symmetric: the transpose loads too
            cols.append((PT @ Phi) * wgt)
    return np.hstack(cols)


def residual_vectors(problem, Phi, omega, top_speed, rtol=RESIDUAL_RTOL) -> ResidualVectors:
    """Static residual vectors of the basis ``Phi`` (see the module docstring).

    Parameters
    ----------
    problem : FlutterProblem
        With physical K and M (``problem.physical``).
    Phi : ndarray, shape (nq, m)
        Mass-normalised natural modes of the basis.
    omega : ndarray, shape (m,), rad/s
        Their natural frequencies.
    top_speed : float, m s-1
        The top of the searched wind speeds (where the loads are largest).
    rtol : float
        Share of the estimate the dropped directions may carry.

    Returns
    -------
    ResidualVectors
    """
    system = problem.system
    K, M = system.K.tocsc(), system.M.tocsr()
    F = residual_loads(problem, Phi, omega, top_speed)
    keep = np.linalg.norm(F, axis=0) > 0
    F = F[:, keep]
    empty = ResidualVectors(np.zeros((K.shape[0], 0)), np.zeros(0), 0.0, 0.0, int(F.shape[1]))
    if F.shape[1] == 0:
        return empty
    X = spla.splu(K).solve(np.asarray(F, float))            # K^-1 F: one factorization
    for _ in range(2):                                      # G_r F (twice: round-off)
        X -= Phi @ (Phi.T @ (M @ X))
    W = X.T @ (K @ X)                                       # = F^T G_r F, (n, n)
    s, V = sla.eigh((W + W.T) / 2)
    s, V = s[::-1], V[:, ::-1]
    if not s[0] > 0:
        return empty
    # smallest r whose dropped tail carries at most rtol of the largest direction
    tail = np.concatenate([np.cumsum(s[::-1])[::-1], [0.0]])
    r = int(np.argmax(tail <= rtol * s[0]))
    r = max(1, min(r, int(np.count_nonzero(s > _ROUND_OFF * s[0]))))
    R = X @ (V[:, :r] / np.sqrt(s[:r]))                     # K-orthonormal
    # Rayleigh-Ritz in span R: M-orthonormal, K-diagonal; again orthogonal to Phi
    lam, Y = sla.eigh(R.T @ (K @ R), R.T @ (M @ R))
    R = R @ Y
    R -= Phi @ (Phi.T @ (M @ R))
    lam = np.einsum("ij,ij->j", R, K @ R)
    nrm = np.sqrt(np.einsum("ij,ij->j", R, M @ R))
    R, lam = R / nrm, lam / nrm**2
    return ResidualVectors(R, np.sqrt(np.maximum(lam, 0.0)), float(s[0]),
                           float(max(tail[r], 0.0)), int(F.shape[1]))
