"""The frequency grid of a buffeting response: dense where the spectra are sharp.

The response spectra peak at the in-wind eigenvalues of the aeroelastic
system (:func:`in_wind_modes`: per mode of a modal basis, the p-k fixed
point ``w = Im(lambda(U, w))`` with the derivatives read at the response
frequency), with half-power half-widths ``b_j = zeta_j f_j``: at low damping
a few hundredths of a per cent of the frequency.  :class:`FrequencyGrid`
integrates in the variable of a monotone map ``s(f)`` whose density holds one
Lorentzian per peak and a logarithmic background::

    s(f) = sum_j arctan((f - f_j) / b_j) / pi + ln(f / f_lo) / ln(f_hi / f_lo)

A single-mode resonance ``S ~ b / ((f - f_j)^2 + b^2)`` is then flat in s,
so the trapezoidal rule on points uniform in s, applied to
``S / (ds/df)``, converges fast.  Level L has ``16 * 2^L`` points per unit
of s (``p + 1`` units for p peaks) and contains every point of level L - 1:
a refinement computes only the new points, and the integral on level
L - 1 is the check of level L.  Below ``f_lo`` the variance is taken as
``S(f_lo) f_lo`` (a flat, quasi-static spectrum); above ``f_hi`` as the tail
of the power law through the last two points.
"""
from __future__ import annotations

import numpy as np

#: smallest relative half-width of a peak cluster (a damping ratio)
MIN_WIDTH = 1e-5
#: points per unit of the map s at level 0 (one unit per peak, one for the background)
BACKGROUND_INTERVALS = 16


def in_wind_modes(basis, U, tol=1e-7, max_iter=60):
    """In-wind eigenvalues of every mode of a modal basis at wind speed U (p-k).

    For mode j, from its natural frequency, ``w <- Im(lambda)`` with lambda
    the eigenvalue of the basis at (U, w), among the few nearest the previous
    one, whose shape correlates best (Eq. 15) with the previous shape (at the
    start the natural mode itself), until the relative change of w is below
    ``tol``.

    Returns
    -------
    frequency : ndarray, shape (m,), Hz
    damping_ratio : ndarray, shape (m,)
        ``-Re(lambda) / |lambda|``.
    converged : ndarray of bool, shape (m,)
    """
    m = basis.m
    f = np.full(m, np.nan)
    z = np.full(m, np.nan)
    ok = np.zeros(m, bool)
    k = min(m, 4)
    for j in range(m):
        lam, vec = basis.initial(basis.indices[j])
        for _ in range(max_iter):
            w = abs(lam.imag)
            if not w > 0:
                break
            vals, X = basis.eig_near(U, w, lam, k=k)
            c = int(np.argmax([basis.correlation(vec, X[:, i]) for i in range(len(vals))]))
            new, vec = vals[c], X[:, c]
            done = abs(abs(new.imag) - w) <= tol * w
            lam = new
            if done:
                ok[j] = True
                break
        if abs(lam.imag) > 0:
            f[j] = abs(lam.imag) / (2 * np.pi)
            z[j] = -lam.real / abs(lam)
    return f, z, ok


class FrequencyGrid:
    """Nested frequency grids around peaks (see the module docstring).

    Parameters
    ----------
    peaks : array_like, shape (p,), Hz
    widths : array_like, shape (p,)
        Relative half-widths (damping ratios) of the peaks.
    f_lo, f_hi : float, Hz
    """

    def __init__(self, peaks, widths, f_lo, f_hi):
        p = np.asarray(peaks, float)
        w = np.asarray(widths, float)
        keep = np.isfinite(p) & (p > f_lo) & (p < f_hi)
        self.peaks = p[keep]
        self.b = self.peaks * np.maximum(np.where(np.isfinite(w[keep]), np.abs(w[keep]), 1.0),
                                         MIN_WIDTH)
        self.f_lo, self.f_hi = float(f_lo), float(f_hi)
        self._log = np.log(self.f_hi / self.f_lo)
        # a table of the map for its inverse: dense near every peak
        t = np.tan(np.linspace(-np.pi / 2, np.pi / 2, 1001)[1:-1])
        f = np.concatenate([np.geomspace(self.f_lo, self.f_hi, 4001),
                            (self.peaks[:, None] + self.b[:, None] * t[None, :]).ravel()])
        f = np.unique(f[(f >= self.f_lo) & (f <= self.f_hi)])
        self._f_tab, self._s_tab = f, self.map(f)[0]

    def map(self, f):
        """``(s(f), ds/df)`` at frequencies f (Hz)."""
        f = np.asarray(f, float)
        x = (f[..., None] - self.peaks) / self.b
        s = np.arctan(x).sum(-1) / np.pi + np.log(f / self.f_lo) / self._log
        ds = (1.0 / (np.pi * self.b * (1 + x**2))).sum(-1) + 1.0 / (f * self._log)
        return s, ds

    def points(self, level):
        """Frequencies of a level (Hz), increasing, uniform in s."""
        s0, s1 = self._s_tab[0], self._s_tab[-1]
        n = BACKGROUND_INTERVALS * 2**level * (len(self.peaks) + 1)
        s = s0 + (s1 - s0) * (np.arange(n + 1) / n)
        return np.unique(np.interp(s, self._s_tab, self._f_tab))

    def integrate(self, f, S):
        """Variance ``int_0^inf S df`` from samples on grid points.

        Parameters
        ----------
        f : ndarray, shape (n_f,), Hz, increasing (points of this grid)
        S : ndarray, shape (..., n_f)

        Returns
        -------
        ndarray, shape (...)
        """
        s, ds = self.map(f)
        core = np.trapezoid(S / ds, s, axis=-1)
        return core + S[..., 0] * f[0] + power_tail(f, S)


def power_tail(f, S):
    """``int_{f_n}^inf S df`` for the power law ``S ~ f^-a`` through the last two
    points (a > 1; else the last interval's area, a warning sign of a short grid)."""
    f1, f2 = f[-2], f[-1]
    S1, S2 = S[..., -2], S[..., -1]
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.log(S1 / S2) / np.log(f2 / f1)
    tail = np.where(np.isfinite(a) & (a > 1.5), S2 * f2 / np.where(a > 1.5, a - 1, 1),
                    S2 * (f2 - f1))
    return np.where(S2 > 0, tail, 0.0)


def davenport_peak_factor(nu, duration):
    """Davenport's peak factor ``sqrt(2 ln(nu T)) + 0.5772 / sqrt(2 ln(nu T))``.

    Parameters
    ----------
    nu : array_like, Hz
        Zero up-crossing rate ``sqrt(m2 / m0)``.
    duration : float, s

    ``nu T`` below e (fewer than three crossings) is taken as e (the formula
    is an asymptote for many crossings; there it gives about 1.6).
    """
    x = np.sqrt(2 * np.log(np.maximum(np.asarray(nu, float) * duration, np.e)))
    return x + 0.5772 / x
