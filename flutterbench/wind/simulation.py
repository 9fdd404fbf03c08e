"""Synthetic turbulence by the spectral representation method.

Each component c in (u, w) is simulated independently (the field has no u-w
cross-spectrum) as a sum of cosines at the frequencies f_k = k df,
k = 1 .. N/2 - 1, df = 1 / (N dt) (Shinozuka & Deodatis 1991, Appl. Mech.
Rev. 44(4):191-204; the multivariate form of Deodatis 1996, J. Eng. Mech.
122(8):778-787), with the cross-spectral matrix factored as
``S(f) R(f) = H H^T``, ``H = sqrt(S(f)) G(f)`` and G the coherence factor of
:meth:`~.field.WindField.coherence_factor` (an eigen-decomposition instead of
Deodatis' Cholesky factor, as in the proper-orthogonal-decomposition form of
Di Paola 1998, Probab. Eng. Mech. 13(3):203-213)::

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


def simulate_turbulence(wind: WindField, wind_speed, positions, duration, dt, seed=None,
                        rtol=1e-6):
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
    rtol : float
        Accuracy of the coherence factor at each frequency.

    Returns
    -------
    t : ndarray, shape (n_t,), s
    u, w : ndarray, shape (n_t, n_stations), m/s
        Along the wind and upward, zero mean.
    """
    if not isinstance(wind, WindField):
        raise TypeError(f"wind must be a WindField, got {type(wind).__name__}")
    for name, v in (("duration", duration), ("dt", dt)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (
                math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive number (s), got {v!r}")
    n_t = int(round(duration / dt))
    if n_t < 4:
        raise ValueError(f"duration / dt must be at least 4 steps, got {duration!r} / {dt!r}")
    x = np.asarray(positions, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise ValueError(f"positions must be a non-empty 1-D array (m), got shape {x.shape}")
    rng = np.random.default_rng(seed)
    df = 1.0 / (n_t * dt)
    freqs = df * np.arange(1, (n_t + 1) // 2)
    t = dt * np.arange(n_t)
    out = []
    for c in COMPONENTS:
        S = wind.psd(c, wind_speed, freqs)
        coef = np.zeros((n_t, x.size), dtype=complex)
        for k, fk in enumerate(freqs):
            G = wind.coherence_factor(c, wind_speed, fk, x, rtol)
            phases = np.exp(1j * rng.uniform(0.0, 2 * np.pi, G.shape[1]))
            coef[k + 1] = math.sqrt(2 * df * S[k]) * (G @ phases)
        out.append(n_t * np.fft.ifft(coef, axis=0).real)
    return t, out[0], out[1]
