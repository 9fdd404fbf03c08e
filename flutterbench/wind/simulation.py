"""Synthetic turbulence by the spectral representation method.

Each component c in (u, w) is simulated independently (the field has no u-w
cross-spectrum) as a sum of cosines at the frequencies f_k = k df,
k = 1 .. N/2 - 1, df = 1 / (N dt) (Shinozuka & Deodatis 1991, Appl. Mech.
Rev. 44(4):191-204; the multivariate form of Deodatis 1996, J. Eng. Mech.
122(8):778-787), with the cross-spectral matrix factored as
``S(f) R(f) = H H^T``, ``H = sqrt(S(f)) G(f)`` and G the full eigen-factor
of Davenport's coherence matrix R (all n eigenpairs: the factor of
:meth:`~.field.WindField.coherence_factor` without truncation; an
eigen-decomposition instead of Deodatis' Cholesky factor, as in the
proper-orthogonal-decomposition form of Di Paola 1998, Probab. Eng. Mech.
13(3):203-213)::

    c_j(t) = sum_k sum_m H_jm(f_k) sqrt(2 df) cos(2 pi f_k t + phi_mk)

with independent phases phi_mk uniform in [0, 2 pi).  The sum is one inverse
FFT per component.  The record is periodic with period N dt, its mean is
zero, and it holds the spectrum up to the Nyquist frequency 1 / (2 dt) only:
its variance is the integral of S over (df, 1 / (2 dt)), slightly below
sigma^2.
"""
from __future__ import annotations

import math

import numpy as np

from .field import COMPONENTS, WindField

__all__ = ["simulate_turbulence"]


def _factors(decay, freqs, wind_speed, x):
    """Full eigen-factors G (n_f, n, n) of R(f) = exp(-C f |dx| / U), or None (full coherence)."""
    if not decay or x.size == 1:
        return None
    dx = np.abs(x[:, None] - x[None, :])
    R = np.exp(-(decay / wind_speed) * freqs[:, None, None] * dx)
    lam, V = np.linalg.eigh(R)
    return V * np.sqrt(np.clip(lam, 0.0, None))[:, None, :]


def simulate_turbulence(wind: WindField, wind_speed, positions, duration, dt, seed=None):
    """Time series of u and w at the stations.

    Parameters
    ----------
    wind : WindField
    wind_speed : float, m/s
    positions : array_like, shape (n_stations,), m
        Station positions along the deck.
    duration : float, s
        Record length; the number of steps is N = round(duration / dt) (>= 4).
    dt : float, s
        Time step.
    seed : int or numpy.random.Generator, optional
        Seed of the random phases (the same seed gives the same record).

    Returns
    -------
    t : ndarray, shape (n_t,), s
    u, w : ndarray, shape (n_t, n_stations), m/s
        Along the wind and upward, zero mean.

    Notes
    -----
    The coherence matrix is factored exactly (all n eigenpairs, batched over
    frequencies in blocks of about 2e6 matrix entries), so the cost grows as
    n_t n^3; meant for the few stations of a verification, not a full deck.
    """
    if not isinstance(wind, WindField):
        raise TypeError(f"wind must be a WindField, got {type(wind).__name__}")
    U = wind._speed(wind_speed)
    for name, v in (("duration", duration), ("dt", dt)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (
                math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive number (s), got {v!r}")
    n_t = int(round(duration / dt))
    if n_t < 4:
        raise ValueError(f"duration / dt must be at least 4 steps, got {duration!r} / {dt!r}")
    x = np.asarray(positions, dtype=float)
    if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x)):
        raise ValueError(f"positions must be a non-empty 1-D array of finite positions (m), "
                         f"got shape {x.shape}")
    rng = np.random.default_rng(seed)
    df = 1.0 / (n_t * dt)
    freqs = df * np.arange(1, (n_t + 1) // 2)
    t = dt * np.arange(n_t)
    block = max(1, int(2e6 // x.size**2))
    out = []
    for c in COMPONENTS:
        amp = np.sqrt(2 * df * wind.psd(c, U, freqs))
        coef = np.zeros((n_t, x.size), dtype=complex)
        for lo in range(0, freqs.size, block):
            fk = freqs[lo:lo + block]
            G = _factors(wind.coherence[c], fk, U, x)
            if G is None:  # full coherence: one phase per frequency
                phase = np.exp(1j * rng.uniform(0.0, 2 * np.pi, fk.size))
                coef[lo + 1:lo + 1 + fk.size] = (amp[lo:lo + fk.size] * phase)[:, None]
            else:
                phase = np.exp(1j * rng.uniform(0.0, 2 * np.pi, (fk.size, x.size)))
                coef[lo + 1:lo + 1 + fk.size] = amp[lo:lo + fk.size, None] * np.einsum(
                    "kjm,km->kj", G, phase)
        out.append(n_t * np.fft.ifft(coef, axis=0).real)
    return t, out[0], out[1]
