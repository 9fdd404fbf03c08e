"""Growth rate and frequency of a sampled free oscillation.

Two measurements of one damped (or growing) oscillation in a record:

- :func:`fit_envelope` -- the envelope.  For ``s(t) = A exp(sigma t)
  cos(w t + phi)`` the extrema are equally spaced by half a period and
  ``log |s|`` at the extrema lies exactly on a line of slope sigma.  Every
  extremum of the samples is located (refined by a parabola through the
  three samples around it), those in an initial transient are dropped, and
  ``log |s(t_k)| = c + sigma t_k`` is fitted by least squares; the spacing
  of the extrema gives the frequency and the residual says how well a
  single exponential oscillation describes the record.
- :func:`fit_pencil` -- a least-squares fit of several exponents at once
  (the matrix-pencil method of Hua & Sarkar 1990): the record is modelled
  as ``sum_k a_k z_k^n``, and the component whose frequency is nearest a
  target frequency is returned.  Unlike the envelope, it separates the
  oscillation being checked from other components of the record (a partner
  mode decaying at another frequency, or a non-oscillating divergence of
  the fixed-frequency aerodynamic system).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

METHODS = ("envelope", "pencil")


@dataclass(frozen=True)
class GrowthFit:
    """A measured growth rate and frequency.

    Attributes
    ----------
    growth_rate : float, s-1
        sigma (> 0: growing); NaN when the record could not be fitted.
    omega : float, rad/s
        Circular frequency.
    n_points : int
        Extrema (envelope) or samples (pencil) used.
    residual : float
        Envelope: RMS residual of ``log |s|`` about the line; pencil: RMS
        residual of the exponential model relative to the RMS signal.
    t_start, t_end : float, s
        Time span fitted.
    method : str
    """

    growth_rate: float
    omega: float
    n_points: int
    residual: float
    t_start: float
    t_end: float
    method: str = "envelope"

    @property
    def ok(self) -> bool:
        return bool(np.isfinite(self.growth_rate) and np.isfinite(self.omega)
                    and self.omega > 0)


def _failed(n, method):
    return GrowthFit(np.nan, np.nan, n, np.nan, np.nan, np.nan, method)


def extrema(t, s):
    """Refined extrema of a uniformly sampled signal.

    Returns
    -------
    times, values : ndarray
        Times (s) and signed values of the local extrema, in time order.
    """
    t = np.asarray(t, float)
    s = np.asarray(s, float)
    if len(s) < 3:
        return np.empty(0), np.empty(0)
    a, b, c = s[:-2], s[1:-1], s[2:]
    i = np.flatnonzero(((b > a) & (b >= c)) | ((b < a) & (b <= c))) + 1
    a, b, c = s[i - 1], s[i], s[i + 1]
    den = a - 2 * b + c
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where(den != 0, 0.5 * (a - c) / den, 0.0)
    p = np.clip(p, -0.5, 0.5)
    return t[i] + p * (t[1] - t[0]), b - 0.25 * (a - c) * p


def fit_envelope(t, s, skip=0.0) -> GrowthFit:
    """Growth rate and frequency from the extrema of a sampled oscillation.

    Parameters
    ----------
    t : array_like, shape (n,), s
        Uniform sample times.
    s : array_like, shape (n,)
        Signal.
    skip : float, s
        Extrema before ``t[0] + skip`` are ignored (initial transient);
        if fewer than four extrema remain, all are used.

    Returns
    -------
    GrowthFit
        NaN growth rate and frequency when the record has fewer than three
        extrema.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 60.0, 2401)
    >>> fit = fit_envelope(t, np.exp(-0.02 * t) * np.cos(2.0 * t + 0.3))
    >>> f"{fit.growth_rate:.6f} {fit.omega:.6f}"
    '-0.020000 2.000000'
    """
    t = np.asarray(t, float)
    tk, sk = extrema(t, s)
    keep = np.abs(sk) > 0
    tk, sk = tk[keep], sk[keep]
    late = tk >= t[0] + skip
    if late.sum() >= 4:
        tk, sk = tk[late], sk[late]
    n = len(tk)
    if n < 3:
        return _failed(n, "envelope")
    y = np.log(np.abs(sk))
    A = np.column_stack([np.ones(n), tk])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = float(np.sqrt(np.mean((y - A @ coef) ** 2)))
    half = np.polyfit(np.arange(n), tk, 1)[0]
    return GrowthFit(float(coef[1]), float(np.pi / half), n, res, float(tk[0]),
                     float(tk[-1]), "envelope")


def fit_pencil(t, s, omega, skip=0.0, samples_per_period=16, max_order=12,
               rcond=1e-8, max_points=1200) -> GrowthFit:
    """Growth rate of the component of a record nearest a target frequency.

    Parameters
    ----------
    t : array_like, shape (n,), s
        Uniform sample times.
    s : array_like, shape (n,)
        Signal.
    omega : float, rad/s
        Target frequency: the component with the nearest positive
        frequency is returned.
    skip : float, s
        Samples before ``t[0] + skip`` are ignored.
    samples_per_period : int
        The record is decimated to about this many samples per period of
        ``omega`` (components above the new Nyquist frequency alias, which is
        harmless unless they are strong).
    max_order : int
        Largest number of exponentials in the model.
    rcond : float
        Singular values below ``rcond`` times the largest are noise.
    max_points : int
        Largest number of samples fitted (bounds the SVD): a longer record is
        decimated further, down to 6 samples per period, then only its end
        is used.

    Returns
    -------
    GrowthFit
        NaN when the record is too short or has no oscillating component.

    Examples
    --------
    Two decaying oscillations; the one near 2 rad/s is picked out:

    >>> import numpy as np
    >>> t = np.linspace(0.0, 60.0, 2401)
    >>> s = np.exp(-0.02 * t) * np.cos(2.0 * t) + 3 * np.exp(-0.3 * t) * np.cos(0.7 * t)
    >>> fit = fit_pencil(t, s, omega=1.9)
    >>> f"{fit.growth_rate:.6f} {fit.omega:.6f}"
    '-0.020000 2.000000'
    """
    t = np.asarray(t, float)
    s = np.asarray(s, float)
    dt = t[1] - t[0]
    per_period = 2 * np.pi / (omega * dt)
    stride = max(1, int(np.floor(per_period / samples_per_period)))
    first = int(np.ceil(skip / dt)) if skip > 0 else 0
    avail = len(s) - first
    if avail > max_points * stride:
        stride = max(stride, min(int(np.ceil(avail / max_points)),
                                 int(np.floor(per_period / 6)) or 1))
        first = max(first, len(s) - max_points * stride)
    y = s[first::stride]
    n = len(y)
    if n < 12:
        return _failed(n, "pencil")
    h = dt * stride
    L = n // 3
    H = sla.hankel(y[:n - L], y[n - L - 1:])
    _, sv, Vh = np.linalg.svd(H, full_matrices=False)
    if sv[0] == 0:
        return _failed(n, "pencil")
    p = int(min(max_order, np.sum(sv > rcond * sv[0])))
    V = Vh[:p].conj().T
    z = np.linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:])
    lam = np.log(z.astype(complex)) / h
    osc = lam.imag > 1e-9 * abs(omega)
    if not osc.any():
        return _failed(n, "pencil")
    cand = np.flatnonzero(osc)
    k = cand[np.argmin(np.abs(lam[cand].imag - omega))]
    # relative residual of the fitted exponential model
    with np.errstate(over="ignore", invalid="ignore"):
        Z = z[None, :] ** np.arange(n)[:, None]
        res = np.nan
        if np.all(np.isfinite(Z)):
            a, *_ = np.linalg.lstsq(Z, y.astype(complex), rcond=None)
            res = float(np.sqrt(np.mean(np.abs(Z @ a - y) ** 2) / np.mean(y**2)))
    return GrowthFit(float(lam[k].real), float(lam[k].imag), n, res,
                     float(t[first]), float(t[first] + (n - 1) * h), "pencil")
