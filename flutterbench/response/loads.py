"""Buffeting loads at the aerodynamic stations, in low-rank form.

Per unit length, station s carries the quasi-steady buffeting load of
:meth:`flutterbench.wind.StaticCoefficients.buffeting_matrix` (``f = A [u, w]``
in the station axes (h, p, alpha) of :mod:`flutterbench.aero.stations`),
times the aerodynamic admittance ``chi(K)``, ``K = f B / U``.  Its nodal
load is that times the station's tributary length ``L_s``; the loads reach
the DOFs through ``T^T`` (the transpose of the stations' motion map), as the
self-excited forces do.

With the turbulence components u and w uncorrelated (no u-w cross-spectrum)
and the cross-spectrum of component c between stations i and j
``S_c(f) R_c,ij(f)``, ``R_c = G_c G_c^T``
(:meth:`flutterbench.wind.WindField.coherence_factor`), the one-sided
cross-spectral matrix of the station loads (per Hz) is ``S_FF = Z Z^T`` with
the real factor::

    Z(f) = [ Z_u  Z_w ],   Z_c[3 s + a, k] = L_s A[a, c] G_c[s, k] sqrt(S_c(f) |chi|^2)

of shape (3 n_stations, r_u + r_w): never an n_stations x n_stations matrix
(r = 1 per component for full coherence).  The mean load is
``L_s mean_load`` (:meth:`StaticCoefficients.mean_load`).
"""
from __future__ import annotations

import numpy as np

COMPONENTS = ("u", "w")


class StationLoads:
    """Low-rank buffeting load spectra of a model's stations at one wind speed.

    Parameters
    ----------
    stations : Stations
    static : StaticCoefficients
    wind : WindField
    air_density : float, kg m-3
    width : float, m
        Deck width B.
    coherence_rtol : float
        Accuracy of the coherence factors (spectral norm, relative).
    """

    def __init__(self, stations, static, wind, air_density, width, coherence_rtol=1e-8):
        self.stations = stations
        self.static = static
        self.wind = wind
        self.air_density = float(air_density)
        self.width = float(width)
        self.rtol = float(coherence_rtol)
        self.n_factors = 0

    def factor(self, U, f):
        """``Z`` at one frequency: real, shape (3 n_stations, r) (``S_FF = Z Z^T``).

        Parameters
        ----------
        U : float, m s-1 (> 0)
        f : float, Hz (> 0)
        """
        st, U, f = self.stations, float(U), float(f)
        A = np.asarray(self.static.buffeting_matrix(self.air_density, U, self.width), float)
        chi2 = float(np.asarray(self.wind.admittance_squared(f * self.width / U)))
        blocks = []
        for c, comp in enumerate(COMPONENTS):
            S = float(np.asarray(self.wind.psd(comp, U, f)))
            if S <= 0 or not np.any(A[:, c]):
                continue
            G = np.asarray(self.wind.coherence_factor(comp, U, f, st.positions, rtol=self.rtol),
                           float)
            self.n_factors += 1
            Zc = (st.tributary[:, None, None] * A[None, :, c, None] * G[:, None, :])
            blocks.append(np.sqrt(S * chi2) * Zc.reshape(3 * st.n_stations, -1))
        if not blocks:
            return np.zeros((3 * st.n_stations, 1))
        return np.hstack(blocks)

    def mean(self, U):
        """Mean nodal loads of the stations, shape (3 n_stations,), N and N m."""
        q = np.asarray(self.static.mean_load(self.air_density, float(U), self.width), float)
        return (self.stations.tributary[:, None] * q[None, :]).ravel()
