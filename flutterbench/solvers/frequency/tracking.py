"""Mode-by-mode tracking with frequency iteration (the paper's section 3).

For each tracked mode and wind speed: start from the mode's previous
eigenvalue, evaluate the aeroelastic matrices at the current response
frequency w0, solve for the eigenvalues near the previous one, pick the one
whose shape correlates best with the previous shape (Eq. 15), and repeat
with w0 = Im(lambda) until ``|Im(lambda) - w0| / Im(lambda) <= tol``
(steps 4-5).  A step whose correlation drops below ``min_correlation`` is
split in two (recursively), so that closely spaced modes are not swapped.
The onset of flutter is located by Brent's method on Re(lambda) of the mode
that crosses zero, between the two sweep speeds that bracket it.

A basis with a Newton path (``basis.track``, ``basis.flutter_point``: the
full-order :class:`~.bases.PhysicalBasis`) with ``eigensolver='newton'``
solves the converged frequency iteration directly (Newton's method on
``T(lambda; U, Im lambda) x = 0``, continued from the previous speed) and
the onset as the flutter point ``T(i w; U, w) x = 0``; both fall back to the
Arnoldi iteration and Brent's method when Newton's method fails.  A branch
whose frequency goes to zero (an overdamped branch, typically the vertical
bending mode at high speed) is flagged ``overdamped`` at once and not
tracked further.
"""
from __future__ import annotations

import logging
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TrackState:
    """A tracked mode at one wind speed."""

    U: float
    lam: complex
    vec: np.ndarray
    converged: bool = True
    n_iter: int = 0
    correlation: float = 1.0
    #: secant estimate of d lambda / dU (NaN if unknown)
    dlam: complex = complex(np.nan, np.nan)
    #: the branch has no oscillating solution here (w -> 0)
    overdamped: bool = False
    #: last LU used for this state (reused by the next nearby solve)
    factor: object = field(default=None, repr=False, compare=False)

    @property
    def damping_ratio(self) -> float:
        a = abs(self.lam)
        return -self.lam.real / a if a > 0 else 0.0


def correlation(a, b) -> float:
    """Eq. (15) for complex shapes: ``|a^H b|^2 / ((a^H a)(b^H b))``."""
    num = abs(np.vdot(a, b)) ** 2
    den = np.vdot(a, a).real * np.vdot(b, b).real
    return float(num / den) if den > 0 else 0.0


@dataclass(frozen=True)
class IterationOptions:
    tol: float = 1e-8
    max_iter: int = 50
    n_eig: int = 3
    min_correlation: float = 0.9
    max_refine: int = 6
    eigensolver: str = "arnoldi"


def iterate_frequency(basis, U, prev: TrackState, opts: IterationOptions) -> TrackState:
    """Converge the response frequency of one mode at wind speed U."""
    if opts.eigensolver == "newton" and hasattr(basis, "track"):
        new = basis.track(U, prev, opts)
        if new is not None:
            return new
        log.debug("Newton failed at U=%.6g; Arnoldi frequency iteration", U)
    if U == 0.0:
        # no flow: the structural eigenvalue problem alone (frequency-independent)
        lam, X = basis.eig_near(0.0, max(prev.lam.imag, 1e-12), prev.lam, opts.n_eig, prev.vec)
        i = _pick(lam, X, prev.vec)
        return TrackState(U, complex(lam[i]), X[:, i], True, 1, correlation(prev.vec, X[:, i]))
    w0 = prev.lam.imag if prev.lam.imag > 0 else abs(prev.lam)
    sigma = prev.lam
    best = None
    for it in range(1, opts.max_iter + 1):
        lam, X = basis.eig_near(U, w0, sigma, opts.n_eig, prev.vec)
        i = _pick(lam, X, prev.vec)
        w = lam[i].imag
        best = (complex(lam[i]), X[:, i])
        if w <= 0:
            break
        if abs(w - w0) <= opts.tol * abs(w):
            return TrackState(U, best[0], best[1], True, it, correlation(prev.vec, best[1]))
        w0, sigma = w, lam[i]
    return TrackState(U, best[0], best[1], False, it, correlation(prev.vec, best[1]))


def _pick(lam, X, ref):
    """Index of the candidate with Im > 0 that best matches ``ref`` (Eq. 15)."""
    c = np.array([correlation(ref, X[:, k]) for k in range(X.shape[1])])
    c = np.where(lam.imag > 0, c, -1.0 + c * 1e-3)
    return int(np.argmax(c))


def advance(basis, state: TrackState, U: float, opts: IterationOptions, depth=0) -> TrackState:
    """Track a mode from ``state`` to wind speed U, refining the step if the
    Eq. (15) correlation drops below ``opts.min_correlation``."""
    new = iterate_frequency(basis, U, state, opts)
    if new.overdamped:
        return new
    if new.correlation >= opts.min_correlation or depth >= opts.max_refine:
        if new.correlation < opts.min_correlation:
            log.info("correlation %.3f below %.3f at U=%.4g after %d refinements",
                     new.correlation, opts.min_correlation, U, depth)
        return new
    mid = advance(basis, state, 0.5 * (state.U + U), opts, depth + 1)
    if mid.overdamped:
        return TrackState(U, mid.lam, mid.vec, False, mid.n_iter, mid.correlation,
                          overdamped=True)
    out = advance(basis, mid, U, opts, depth + 1)
    return TrackState(out.U, out.lam, out.vec, out.converged and mid.converged,
                      out.n_iter + mid.n_iter, min(out.correlation, mid.correlation),
                      dlam=out.dlam, overdamped=out.overdamped, factor=out.factor)


def crossed(a: TrackState, b: TrackState, tol: float = 1e-9) -> bool:
    """True if an oscillating mode goes from stable (or neutral) at a to
    unstable at b.  Points whose frequency iteration failed, or whose
    eigenvalue became real (an overdamped branch, w -> 0, where the
    frequency-dependent aerodynamics are undefined) never count as onsets."""
    ok = a.converged and b.converged and a.lam.imag > 0 and b.lam.imag > 0
    return ok and a.damping_ratio >= -tol and b.damping_ratio < -tol


def locate_onset(basis, a: TrackState, b: TrackState, opts: IterationOptions,
                 xtol: float = 1e-6) -> TrackState:
    """Critical state between bracketing states a (stable) and b (unstable):
    the flutter point by Newton's method (``eigensolver='newton'``), else
    Brent's method on Re(lambda) of the tracked mode."""
    if opts.eigensolver == "newton" and hasattr(basis, "flutter_point"):
        s = basis.flutter_point(a, b, opts)
        if s is not None:
            return s
        log.info("Newton flutter point failed between U=%.6g and %.6g; Brent's method",
                 a.U, b.U)
    cache = {}

    def g(U):
        if U == a.U:
            return a.lam.real
        if U == b.U:
            return b.lam.real
        s = advance(basis, a, U, opts)
        cache[U] = s
        return s.lam.real

    ga = a.lam.real
    lo = a.U
    if ga >= 0:  # neutral at a (e.g. U = 0 undamped): move inside the bracket
        lo = a.U + 1e-6 * (b.U - a.U)
        if g(lo) >= 0:
            return cache.get(lo, a)
    U = brentq(g, lo, b.U, xtol=xtol * max(1.0, b.U), rtol=1e-12, maxiter=100)
    s = cache.get(U) or advance(basis, a, U, opts)
    return s


@dataclass
class SweepResult:
    wind_speed: np.ndarray
    lam: np.ndarray            # (n, m)
    converged: np.ndarray
    n_iter: np.ndarray
    corr: np.ndarray
    energy: np.ndarray         # (n, m, 4)
    onsets: dict               # mode index -> TrackState at the onset
    overdamped: np.ndarray = None   # (n, m) bool
    brackets: dict = None           # mode index -> (stable, unstable) TrackStates


def sweep(basis, wind_speeds, mode_indices, opts: IterationOptions, energy_fn,
          stop_at_flutter=False, progress=None) -> SweepResult:
    """Track modes over increasing wind speeds; locate every mode's first onset."""
    U = np.asarray(wind_speeds, float)
    n, m = len(U), len(mode_indices)
    lam = np.full((n, m), np.nan + 0j)
    conv = np.zeros((n, m), bool)
    nit = np.zeros((n, m), int)
    corr = np.full((n, m), np.nan)
    energy = np.full((n, m, 4), np.nan)
    over = np.zeros((n, m), bool)
    states = []
    for j in mode_indices:
        l0, v0 = basis.initial(j)
        states.append(TrackState(0.0, l0, v0))
    onsets, brackets = {}, {}
    last = n
    for i, u in enumerate(U):
        done = []
        for c, j in enumerate(mode_indices):
            prev = states[c]
            if prev.overdamped:
                over[i, c] = True          # not tracked beyond its overdamped speed
                continue
            new = (iterate_frequency(basis, 0.0, prev, opts) if u == 0.0
                   else advance(basis, prev, u, opts))
            if new.overdamped:
                log.info("mode %d overdamped (no oscillating solution) at U=%.6g; not "
                         "tracked further", j + 1, u)
                over[i, c] = True
                states[c] = new
                continue
            if c not in onsets and i > 0 and crossed(prev, new):
                onsets[c] = locate_onset(basis, prev, new, opts)
                brackets[c] = (prev, new)
            states[c] = new
            lam[i, c], conv[i, c], nit[i, c], corr[i, c] = new.lam, new.converged, \
                new.n_iter, new.correlation
            done.append(c)
        if done:   # one energy evaluation per speed
            energy[i, done] = energy_fn(np.column_stack([states[c].vec for c in done]))
        if progress is not None:
            progress(1)
        if stop_at_flutter and onsets:
            last = i + 1
            break
    if not (conv[:last] | over[:last]).all():
        bad = int((~(conv[:last] | over[:last])).sum())
        warnings.warn(f"frequency iteration did not converge at {bad} (speed, mode) points "
                      f"(tol={opts.tol}, max_iter={opts.max_iter}); they are flagged in "
                      f"the result's 'converged' variable", RuntimeWarning, stacklevel=3)
    return SweepResult(U[:last], lam[:last], conv[:last], nit[:last], corr[:last],
                       energy[:last], onsets, over[:last], brackets)
