"""Closed-form flutter-speed estimates and the default wind-speed range.

Both estimates use the fundamental vertical (h) and torsional (alpha)
natural frequencies, the deck width B = 2b, mass m and mass moment I_m per
length and the air density rho:

- Selberg (1961), as given by Dyrbye & Hansen (1997)::

      U = 0.44 B w_a sqrt((1 - (w_h/w_a)^2) sqrt(nu) / mu),
      nu = 8 (r/B)^2,  mu = pi rho B^2 / (2 m),  r = sqrt(I_m / m)

- Van der Put (1976), the paper's Eq. (13)::

      U = (1 + (eps - 0.5) sqrt(0.72 mu' r/b)) w_h b,
      eps = w_a / w_h,  mu' = m / (pi rho b^2)

  The paper prints ``(eps - 0.05)``; Van der Put's formula has 0.5 (the
  paper's own case-1 start value is consistent with neither exactly), so
  both are reported.
"""
from __future__ import annotations

import numpy as np

from .speeds import round_grid


def selberg(omega_h, omega_a, width, mass, mass_moment, air_density):
    """Selberg's flutter speed estimate, m/s."""
    r = np.sqrt(mass_moment / mass)
    nu = 8 * (r / width) ** 2
    mu = np.pi * air_density * width**2 / (2 * mass)
    x = (1 - (omega_h / omega_a) ** 2) * np.sqrt(nu) / mu
    return float(0.44 * width * omega_a * np.sqrt(x)) if x > 0 else float("nan")


def van_der_put(omega_h, omega_a, width, mass, mass_moment, air_density, offset=0.5):
    """Van der Put's estimate (Eq. 13), m/s; ``offset=0.05`` as printed in the paper."""
    b = width / 2
    r = np.sqrt(mass_moment / mass)
    mu = mass / (np.pi * air_density * b**2)
    eps = omega_a / omega_h
    return float((1 + (eps - offset) * np.sqrt(0.72 * mu * r / b)) * omega_h * b)


def section_properties(problem):
    """Deck mass and mass moment per length (``system.section_properties()``:
    the deck nodes' lumped mass of a frame, the sections' rigid mass of an
    imported or modal model)."""
    return problem.system.section_properties()


def fundamental_pair(modes):
    """0-based indices of the first vertical and the first torsional deck
    mode (the vertical one with the same symmetry as the torsional one when
    there is one), or None.

    A mode is a vertical (torsional) deck mode when vertical (torsional)
    motion has the largest share of the deck's kinetic energy and at least
    :data:`~flutterbench.band.TORSION_DECK_SHARE` of the mode's whole kinetic
    energy is that deck motion (:func:`flutterbench.band.first_torsion_mode`).
    """
    from ..band import TORSION_DECK_SHARE, first_torsion_mode
    t = first_torsion_mode(modes)
    if t is None:
        return None
    share = np.asarray(modes.energy_share)
    vertical = (np.argmax(share, axis=1) == 0) & (
        np.asarray(modes.deck_fraction) * share[:, 0] >= TORSION_DECK_SHARE)
    cands = np.flatnonzero(vertical)
    if not len(cands):
        return None
    sym = np.asarray(modes.symmetry)
    same = [int(v) for v in cands if np.isfinite(sym[t]) and np.sign(sym[v]) == np.sign(sym[t])]
    return (same[0] if same else int(cands[0])), t


def estimates(problem) -> dict:
    """Selberg and Van der Put estimates for a problem (NaN if no V/T pair)."""
    pair = fundamental_pair(problem.modes)
    if pair is None:
        return {"selberg": float("nan"), "van_der_put": float("nan"),
                "van_der_put_as_printed": float("nan")}
    wh, wa = problem.modes.omega[list(pair)]
    m, Im = section_properties(problem)
    args = (wh, wa, problem.width, m, Im, problem.air_density)
    return {"selberg": selberg(*args), "van_der_put": van_der_put(*args),
            "van_der_put_as_printed": van_der_put(*args, offset=0.05)}


def default_wind_speeds(problem, n=61):
    """Default sweep: from 0 to 1.5 times the larger of the Selberg and Van
    der Put estimates (at least 50 m/s; 200 m/s when the model has no
    vertical-torsional pair), in round steps (1, 2, 2.5 or 5 x 10^k m/s,
    :func:`~flutterbench.solvers.speeds.round_grid`), at most ``n`` speeds;
    the top is the first multiple of the step at or above that speed."""
    return round_grid(_default_top(problem), n)


def _default_top(problem):
    e = estimates(problem)
    vals = [v for v in (e["selberg"], e["van_der_put"]) if np.isfinite(v)]
    return max(1.5 * max(vals) if vals else 200.0, 50.0)


def default_speeds_rule(problem, U) -> str:
    """The rule of :func:`default_wind_speeds` in words, for a result (``U``
    the speeds it gave)."""
    e = estimates(problem)
    why = (f"1.5 x the larger of the Selberg ({e['selberg']:.4g} m/s) and Van der Put "
           f"({e['van_der_put']:.4g} m/s) estimates" if np.isfinite(e["selberg"])
           or np.isfinite(e["van_der_put"]) else "no vertical-torsional pair: 200 m/s")
    return (f"default: 0 to {U[-1]:g} m/s in steps of {U[1] - U[0]:g} m/s ({why}, at least "
            f"50 m/s, rounded up to the step)")
