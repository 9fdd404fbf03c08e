"""The turbulent wind field of a ``[wind]`` table: spectra, coherence, admittance.

The field is homogeneous along the deck (the same mean speed, intensities
and length scales at every station), u and w are uncorrelated, and each
component's cross-spectrum between stations i, j is
``S_ij(f) = S(f) R_ij(f)`` with the one-sided spectrum S of
:func:`~.spectra.spectrum` and Davenport's coherence R
(:func:`~.spectra.coherence_factor` gives R in factored form).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .admittance import get_admittance
from .spectra import SPECTRA, coherence_factor, coherence_product, spectrum

__all__ = ["WindField", "COMPONENTS"]

#: Turbulence components of the field: along the wind (u) and upward (w).
COMPONENTS = ("u", "w")


def _per_component(value, name, allow_none=False) -> dict:
    """``{"u": ., "w": .}`` from a mapping with exactly the keys u and w."""
    if not isinstance(value, dict):
        raise ValueError(f"{name} must be a table {{u = ..., w = ...}}, got {value!r}")
    keys = set(value)
    if keys != set(COMPONENTS):
        extra, missing = sorted(keys - set(COMPONENTS)), sorted(set(COMPONENTS) - keys)
        what = (f"unknown component(s) {', '.join(map(repr, extra))}" if extra
                else f"missing component(s) {', '.join(map(repr, missing))}")
        raise ValueError(f"{name}: {what} (valid: u, w)")
    out = {}
    for c in COMPONENTS:
        v = value[c]
        if allow_none and (v is None or v == "full"):
            out[c] = None
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
                or not math.isfinite(float(v)):
            extra = ' or "full"' if allow_none else ""
            raise ValueError(f"{name}.{c} must be a finite number{extra}, got {v!r}")
        out[c] = float(v)
    return out


@dataclass(frozen=True, eq=False)
class WindField:
    """Turbulence of the mean wind (the ``[wind]`` table).

    Parameters
    ----------
    spectrum : {'von-karman', 'kaimal'}
    intensity : dict
        ``{"u": I_u, "w": I_w}``, turbulence intensities sigma / U, in [0, 1).
    length_scale : dict
        ``{"u": L_u, "w": L_w}``, length scales along the wind, m, > 0.
    coherence : dict
        ``{"u": C_u, "w": C_w}``: Davenport decay coefficients (>= 0) along
        the deck, or None (or ``"full"``) for full coherence.
    admittance : Admittance or str or Path
        ``'unity'``, ``'sears'``, ``'davenport'``, a CSV table path, or an
        :class:`~.admittance.Admittance`; stored as an Admittance.

    Every value is validated (ValueError naming it and the valid choices).

    Examples
    --------
    >>> w = WindField("von-karman", {"u": 0.1, "w": 0.05}, {"u": 200.0, "w": 20.0},
    ...               {"u": 10.0, "w": 6.5}, "davenport")
    >>> round(float(w.psd("u", 45.0, 0.278)), 2)  # IABSE TG3.1 step 11c: 7.2139
    7.21
    >>> w.coherence_factor("w", 45.0, 0.1, [0.0, 10.0, 20.0]).shape[0]
    3
    """

    spectrum: str
    intensity: dict
    length_scale: dict
    coherence: dict
    admittance: object

    def __post_init__(self):
        if self.spectrum not in SPECTRA:
            raise ValueError(f"spectrum must be one of {', '.join(SPECTRA)}, "
                             f"got {self.spectrum!r}")
        intensity = _per_component(self.intensity, "intensity")
        for c, v in intensity.items():
            if not 0 <= v < 1:
                raise ValueError(f"intensity.{c} must be in [0, 1) (sigma / U), got {v:g}")
        lengths = _per_component(self.length_scale, "length_scale")
        for c, v in lengths.items():
            if not v > 0:
                raise ValueError(f"length_scale.{c} must be positive (m), got {v:g}")
        coherence = _per_component(self.coherence, "coherence", allow_none=True)
        for c, v in coherence.items():
            if v is not None and v < 0:
                raise ValueError(f"coherence.{c} must be non-negative (Davenport decay "
                                 f"coefficient) or \"full\", got {v:g}")
        object.__setattr__(self, "intensity", intensity)
        object.__setattr__(self, "length_scale", lengths)
        object.__setattr__(self, "coherence", coherence)
        object.__setattr__(self, "admittance", get_admittance(self.admittance))

    def __eq__(self, other):
        if not isinstance(other, WindField):
            return NotImplemented
        return (self.spectrum, self.intensity, self.length_scale, self.coherence,
                self.admittance) == (other.spectrum, other.intensity, other.length_scale,
                                     other.coherence, other.admittance)

    __hash__ = None

    @staticmethod
    def _component(component) -> str:
        if component not in COMPONENTS:
            raise ValueError(f"component must be one of {', '.join(COMPONENTS)}, "
                             f"got {component!r}")
        return component

    @staticmethod
    def _speed(wind_speed) -> float:
        if isinstance(wind_speed, bool) or not isinstance(
                wind_speed, (int, float, np.integer, np.floating)):
            raise ValueError(f"wind_speed must be a number (m/s), got {wind_speed!r}")
        U = float(wind_speed)
        if not (math.isfinite(U) and U > 0):
            raise ValueError(f"wind_speed must be positive and finite (m/s), got {wind_speed!r}")
        return U

    def sigma(self, component, wind_speed) -> float:
        """Standard deviation I U of a component, m/s."""
        return self.intensity[self._component(component)] * self._speed(wind_speed)

    def psd(self, component, wind_speed, f) -> np.ndarray:
        """One-sided spectrum of u or w, (m/s)^2/Hz, same shape as ``f`` (Hz, >= 0)."""
        c = self._component(component)
        U = self._speed(wind_speed)
        return spectrum(self.spectrum, c, self.intensity[c] * U, self.length_scale[c], U, f)

    def coherence_factor(self, component, wind_speed, f, positions, rtol=1e-8) -> np.ndarray:
        """Factor G, shape (n_stations, r), with ``G @ G.T = R`` to ``rtol`` (spectral norm).

        ``R_ij = exp(-C f |x_i - x_j| / U)`` (Davenport); full coherence:
        r = 1, G = ones.  One n x n matrix is formed; r is chosen by rtol
        (see :func:`~.spectra.coherence_factor`).

        Parameters
        ----------
        component : {'u', 'w'}
        wind_speed : float, m/s
        f : float, Hz (>= 0)
        positions : array_like, shape (n_stations,), m, along the deck
        rtol : float in (0, 1)
        """
        c = self._component(component)
        U = self._speed(wind_speed)
        f = np.asarray(f, dtype=float)
        if f.ndim != 0 or not math.isfinite(float(f)) or float(f) < 0:
            raise ValueError(f"f must be one finite frequency >= 0 (Hz), got {f!r}")
        x = np.asarray(positions, dtype=float)
        if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x)):
            raise ValueError(f"positions must be a non-empty 1-D array of finite positions (m), "
                             f"got shape {x.shape}")
        if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not 0 < rtol < 1:
            raise ValueError(f"rtol must be a number in (0, 1), got {rtol!r}")
        return coherence_factor(self.coherence[c], float(f), U, x, rtol)

    def coherence_product(self, component, wind_speed, f, positions, X) -> np.ndarray:
        """``R @ X`` exactly, in O(n k), without forming R (n x n).

        For fine meshes, where :meth:`coherence_factor` (one n x n matrix and
        an eigen-solve per frequency) is too costly; see
        :func:`~.spectra.coherence_product`.

        Parameters
        ----------
        component : {'u', 'w'}
        wind_speed : float, m/s
        f : float, Hz (>= 0)
        positions : array_like, shape (n_stations,), m
        X : array_like, shape (n_stations,) or (n_stations, k)
        """
        c = self._component(component)
        U = self._speed(wind_speed)
        f = np.asarray(f, dtype=float)
        if f.ndim != 0 or not math.isfinite(float(f)) or float(f) < 0:
            raise ValueError(f"f must be one finite frequency >= 0 (Hz), got {f!r}")
        return coherence_product(self.coherence[c], float(f), U, positions, X)

    def admittance_squared(self, reduced_frequency) -> np.ndarray:
        """|chi(K)|^2 at K = f B / U (f in Hz), same shape as K."""
        return self.admittance(reduced_frequency)

    def describe(self) -> dict:
        """Flat description for a result's attributes (strings and numbers only)."""
        out = {"wind_spectrum": self.spectrum}
        for c in COMPONENTS:
            out[f"intensity_{c}"] = self.intensity[c]
            out[f"length_scale_{c}"] = self.length_scale[c]
            out[f"coherence_{c}"] = ("full" if self.coherence[c] in (None, 0.0)
                                     else self.coherence[c])
        out.update(self.admittance.describe())
        return out
