"""The frequency grid of a buffeting response: dense where the spectra are sharp.

The response spectra peak at the in-wind eigenvalues of the aeroelastic
system (:func:`in_wind_modes`: per mode of a modal basis, the p-k fixed
point ``w = Im(lambda(U, w))`` with the derivatives read at the response
frequency), with half-power half-widths ``zeta_j f_j``: at low damping a
few hundredths of a per cent of the frequency.  :class:`FrequencyGrid`
places, at refinement level L,

- around each peak ``f_j``, ``n_c = 8 * 2^L`` intervals uniform in the
  phase angle of a single-mode resonance: ``f = f_j + zeta_j f_j tan(theta)``,
  ``theta = -pi/2 + k pi / n_c`` (a Lorentzian's area is then sampled
  evenly);
- on ``[f_lo, f_hi]`` a geometric background of ``32 * 2^L`` intervals.

Level L contains every point of level L - 1, so a refinement computes only
the new points, and the integral on level L - 1 is the check of level L
(:func:`trapezoid_variance`).  The variance below ``f_lo`` is taken as
``S(f_lo) f_lo`` (a spectrum flat there: the quasi-static response).
"""
from __future__ import annotations

import numpy as np

#: smallest relative half-width of a peak cluster (a damping ratio)
MIN_WIDTH = 1e-5
#: intervals per peak and of the background at level 0
CLUSTER_INTERVALS, BACKGROUND_INTERVALS = 8, 32


def in_wind_modes(basis, U, tol=1e-10, max_iter=60):
    """In-wind eigenvalues of every mode of a modal basis at wind speed U (p-k).

    For mode j, from its natural frequency, ``w <- Im(lambda)`` with lambda
    the eigenvalue of the basis at (U, w) nearest the previous one, until the
    relative change is below ``tol``.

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
    for j in range(m):
        lam = 1j * basis.omega0[j]
        for _ in range(max_iter):
            w = abs(lam.imag)
            if not w > 0:
                break
            vals, _ = basis.eig_near(U, w, lam, k=1)
            new = vals[0]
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
        self.widths = np.maximum(np.where(np.isfinite(w[keep]), np.abs(w[keep]), 1.0),
                                 MIN_WIDTH)
        self.f_lo, self.f_hi = float(f_lo), float(f_hi)

    def points(self, level):
        """Sorted unique frequencies of a level, Hz."""
        n_c = CLUSTER_INTERVALS * 2**level
        theta = -np.pi / 2 + np.arange(1, n_c) * np.pi / n_c
        cl = (self.peaks[:, None] * (1 + self.widths[:, None] * np.tan(theta)[None, :])).ravel()
        n_b = BACKGROUND_INTERVALS * 2**level
        bg = np.geomspace(self.f_lo, self.f_hi, n_b + 1)
        f = np.concatenate([bg, cl[(cl > self.f_lo) & (cl < self.f_hi)]])
        return np.unique(f)


def trapezoid_variance(f, S):
    """``int_0^f_hi S df`` by the trapezoidal rule plus ``S(f_0) f_0`` below the grid.

    Parameters
    ----------
    f : ndarray, shape (n_f,), Hz, increasing
    S : ndarray, shape (..., n_f)

    Returns
    -------
    ndarray, shape (...)
    """
    return np.trapezoid(S, f, axis=-1) + S[..., 0] * f[0]


def spectral_moment(f, S, k):
    """``int f^k S df`` (trapezoid plus the flat part below the grid), shape (...)."""
    fk = f**k
    return np.trapezoid(S * fk, f, axis=-1) + S[..., 0] * fk[0] * f[0] / (k + 1)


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
