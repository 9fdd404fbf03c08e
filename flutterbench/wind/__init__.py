"""Wind layer: static coefficients, turbulence spectra, coherence, admittance,
synthetic turbulence and the quasi-steady flutter derivatives.

It imports only numpy, scipy and :mod:`flutterbench.aero`; the response layer
(:mod:`flutterbench.response`) builds the buffeting loads from it.  Axes and
signs: station motion (h downward, p downwind, alpha nose-up) as in
:mod:`flutterbench.aero.stations`; turbulence u along the wind and w upward;
lift upward and moment nose-up in the static coefficients (see
:mod:`.static`).  docs/buffeting.md states the formulas and their sources.
"""
from .admittance import ADMITTANCES, Admittance, TabulatedAdmittance, get_admittance
from .field import COMPONENTS, WindField
from .simulation import simulate_turbulence
from .spectra import KAIMAL_A, SPECTRA, davenport_coherence
from .static import (STATIC_KEYS, QuasiSteadyDerivatives, StaticCoefficients,
                     quasi_steady_derivatives)

__all__ = ["ADMITTANCES", "Admittance", "TabulatedAdmittance", "get_admittance", "COMPONENTS",
           "WindField", "simulate_turbulence", "KAIMAL_A", "SPECTRA", "davenport_coherence",
           "STATIC_KEYS", "QuasiSteadyDerivatives", "StaticCoefficients",
           "quasi_steady_derivatives"]
