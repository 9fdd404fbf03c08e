"""The state of a tracked mode at one wind speed, and the onset test."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq


@dataclass(frozen=True)
class State:
    """A mode at one wind speed.

    ``lam`` is the complex eigenvalue sigma + i w (s-1); ``vec`` its shape
    (any basis) or None; ``correlation`` Eq. (15) with the previous state.
    """

    U: float
    lam: complex
    vec: np.ndarray | None = None
    converged: bool = True
    n_iter: int = 0
    correlation: float = float("nan")
    overdamped: bool = False

    @property
    def damping_ratio(self) -> float:
        a = abs(self.lam)
        return -self.lam.real / a if a > 0 else 0.0


#: a damping ratio that dips below this between grid points (speeds, or
#: reduced frequencies) is refined there by golden section
DIP_ZETA = 0.02
_GOLDEN = (np.sqrt(5.0) - 1) / 2


def is_dip(z, i) -> bool:
    """``z[i]`` is a local minimum of the damping ratios ``z`` below
    :data:`DIP_ZETA` (strictly below its left neighbour: not a flat stretch)."""
    eps = 1e-9 + 1e-6 * abs(z[i])
    return bool(z[i] < DIP_ZETA and z[i] < z[i - 1] - eps and z[i] <= z[i + 1] + eps)


def golden_dip(f, lo, hi, below, xtol):
    """Golden-section minimisation of ``f(x) -> (value, payload)`` between
    ``lo`` (the stable end) and ``hi`` (either order), stopped as soon as a
    value is below ``below``.

    Returns ``(x, value, payload)`` of the first point found below ``below``
    (of the two current points, the one nearer ``lo`` first), or None once
    the interval is shorter than ``xtol`` times its larger end.
    """
    x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    (f1, p1), (f2, p2) = f(x1), f(x2)
    while True:
        for x, v, p in ((x1, f1, p1), (x2, f2, p2)):
            if v < below:
                return x, v, p
        if abs(hi - lo) <= xtol * max(abs(hi), abs(lo), 1e-12):
            return None
        if f1 < f2:
            hi, x2, f2, p2 = x2, x1, f1, p1
            x1 = hi - _GOLDEN * (hi - lo)
            f1, p1 = f(x1)
        else:
            lo, x1, f1, p1 = x1, x2, f2, p2
            x2 = lo + _GOLDEN * (hi - lo)
            f2, p2 = f(x2)


def crossed(a, b, tol: float = 1e-9) -> bool:
    """True if an oscillating mode goes from stable (or neutral) at a to
    unstable at b.  Points that failed, or whose eigenvalue became real (an
    overdamped branch, where the frequency-dependent aerodynamics are
    undefined), never count as onsets."""
    ok = (a.converged and b.converged and not a.overdamped and not b.overdamped
          and a.lam.imag > 0 and b.lam.imag > 0)
    return bool(ok and a.damping_ratio >= -tol and b.damping_ratio < -tol)


def brent_onset(advance, a, b, xtol, maxiter=200):
    """The onset between a stable state a and an unstable state b of one
    mode, by Brent's method on Re(lambda)(U), each evaluation ``advance(a, U)``
    (the mode continued from a to U).  A neutral a (e.g. U = 0 undamped)
    moves the bracket's lower end just inside it.

    Parameters
    ----------
    advance : callable ``(state, U) -> state``
    a, b : states with ``U`` and ``lam``
    xtol : float, m/s

    Returns
    -------
    state at the onset
    """
    cache = {}

    def g(U):
        if U == a.U:
            return a.lam.real
        if U == b.U:
            return b.lam.real
        s = advance(a, U)
        cache[U] = s
        return s.lam.real

    lo = a.U
    if a.lam.real >= 0:
        lo = a.U + 1e-6 * (b.U - a.U)
        if g(lo) >= 0:
            return cache.get(lo, a)
    U = brentq(g, lo, b.U, xtol=xtol, rtol=1e-12, maxiter=maxiter)
    return cache.get(U) or advance(a, U)
