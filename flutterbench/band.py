"""Which natural modes a flutter analysis needs: the flutter band.

Bridge flutter couples torsional deck modes with vertical (and lateral)
deck modes of similar shape; the torsional frequency of the fluttering mode
bounds the flutter frequency from above.  The lowest-frequency modes of a
long-span bridge are not necessarily those: the first ten modes of a
suspension bridge can hold cable and tower modes and miss the first torsion
mode.  So the default basis is chosen by frequency, not by count:

- **the band**: every natural mode up to :data:`BAND_FACTOR` times the
  frequency of the first torsion-dominated deck mode ``T1`` (at least
  :data:`MIN_MODES` modes).  2.5 covers the second torsional harmonic of a
  uniform deck (about 2 f_T1), whose pair with a close vertical mode can
  flutter first when f_T1 / f_V1 is near 2;
- **the certificate basis** (:mod:`flutterbench.solvers.certificate`): every
  natural mode up to :data:`CERTIFICATE_FACTOR` f_T1, used to check that no
  branch flutters below a solver's answer.

A torsion-dominated deck mode has its largest share of the deck's kinetic
energy in rotation about the deck axis, and at least
:data:`TORSION_DECK_SHARE` of its whole kinetic energy is the deck's
torsion.  (Not its label: on a suspension bridge the torsional deck mode
moves the cables too, and a refined model can put less than half of its
kinetic energy in the deck, which labels it by the cables.)  A model
without one (a cable, a frame without torsion) gets its lowest
:data:`MIN_MODES` modes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .structure import AssembledSystem, ModalSystem, Modes, natural_modes
from .structure.modes import require_mass

BAND_FACTOR = 2.5
CERTIFICATE_FACTOR = 4.0
MIN_MODES = 10
#: largest number of natural modes computed to find the band
MAX_MODES = 400
#: least share of a mode's kinetic energy in deck torsion for a torsional deck mode
TORSION_DECK_SHARE = 0.25


@dataclass(frozen=True)
class Band:
    """The natural modes chosen for a problem, and why.

    Attributes
    ----------
    n_modes : int
        Number of natural modes (the lowest ones).
    cutoff : float, Hz
        Highest frequency included (NaN when chosen by count).
    torsion_mode : int
        1-based number of the first torsion-dominated deck mode (0: none).
    torsion_frequency : float, Hz
    rule : str
        The rule in words, for a result's attributes.
    """

    n_modes: int
    cutoff: float
    torsion_mode: int
    torsion_frequency: float
    rule: str

    def describe(self) -> dict:
        return {"band_rule": self.rule, "band_n_modes": self.n_modes,
                "band_cutoff_hz": self.cutoff, "band_torsion_mode": self.torsion_mode,
                "band_torsion_frequency_hz": self.torsion_frequency}


def first_torsion_mode(modes: Modes):
    """0-based index of the lowest torsion-dominated deck mode, or None
    (see the module docstring)."""
    share = np.asarray(modes.energy_share)
    torsion = (np.argmax(share, axis=1) == 2) & (
        np.asarray(modes.deck_fraction) * share[:, 2] >= TORSION_DECK_SHARE)
    hits = np.flatnonzero(torsion)
    return int(hits[0]) if len(hits) else None


def available_modes(system: AssembledSystem) -> int:
    """Upper bound of the natural modes of a system (DOFs that carry mass);
    :class:`~flutterbench.errors.NoMassError` for a system without mass."""
    if not isinstance(system, ModalSystem):
        require_mass(system)
    return int(min(system.n_dofs, np.count_nonzero(system.M.diagonal() > 0)))


def modes_up_to(system: AssembledSystem, f_max: float, at_least: int = 1,
                start: int = 20, limit: int = MAX_MODES) -> Modes:
    """The natural modes with frequencies up to ``f_max`` (Hz), at least
    ``at_least`` of them, computed in growing batches (at most ``limit``)."""
    avail = min(available_modes(system), limit)
    n = min(max(start, at_least + 1), avail)
    while True:
        modes = natural_modes(system, n)
        if modes.frequencies[-1] > f_max or n >= avail:
            break
        n = min(2 * n, avail)
    keep = max(int(np.count_nonzero(modes.frequencies <= f_max * (1 + 1e-12))),
               min(at_least, modes.n_modes))
    return modes if keep == modes.n_modes else truncate(modes, keep)


def truncate(modes: Modes, n: int) -> Modes:
    """The first ``n`` of a set of natural modes."""
    return Modes(modes.system, modes.omega[:n], modes.shapes[:, :n], modes.labels[:n],
                 modes.energy_share[:n], modes.deck_fraction[:n], modes.symmetry[:n])


def flutter_band(system: AssembledSystem, factor: float | None = None,
                 min_modes: int | None = None, limit: int = MAX_MODES):
    """The natural modes of the flutter band (see the module docstring).

    Parameters
    ----------
    system : AssembledSystem
    factor : float, optional
        Cut-off as a multiple of the first torsional frequency (default
        :data:`BAND_FACTOR`).
    min_modes : int, optional
        Least number of modes (default :data:`MIN_MODES`).
    limit : int
        Most modes computed.

    Returns
    -------
    (Modes, Band)
    """
    factor = BAND_FACTOR if factor is None else float(factor)
    min_modes = MIN_MODES if min_modes is None else int(min_modes)
    avail = min(available_modes(system), limit)
    n = min(max(2 * min_modes, 20), avail)
    while True:
        modes = natural_modes(system, n)
        t = first_torsion_mode(modes)
        if t is not None and modes.frequencies[-1] > factor * modes.frequencies[t]:
            break
        if n >= avail:
            break
        n = min(2 * n, avail)
    low = min(min_modes, modes.n_modes)
    if t is None:
        rule = (f"no torsion-dominated deck mode among the lowest {modes.n_modes} natural "
                f"modes: the lowest {low}")
        return truncate(modes, low), Band(low, float("nan"), 0, float("nan"), rule)
    ft = float(modes.frequencies[t])
    cut = factor * ft
    keep = max(int(np.count_nonzero(modes.frequencies <= cut * (1 + 1e-12))), low)
    rule = (f"natural modes up to {factor:g} x the first torsional deck mode (mode {t + 1}, "
            f"{modes.labels[t]}, {ft:.4g} Hz) = {cut:.4g} Hz, at least {min_modes}")
    if keep == modes.n_modes and (modes.frequencies[-1] <= cut or keep < min_modes):
        rule += (f" (only {keep} modes: the model has no more)" if keep < limit
                 else f" (limited to {limit} modes)")
    return truncate(modes, keep), Band(keep, cut, t + 1, ft, rule)
