"""Whether the certificate could see every natural mode it needs.

The certificate (:mod:`.certificate`) checks an enlarged modal basis: every
natural mode up to :data:`~flutterbench.band.CERTIFICATE_FACTOR` x f_T1, the
frequency of the first torsional deck mode, and at least
:data:`~.certificate.ENLARGE` times the modes the solver used
(:func:`~.certificate.certificate_need`).  A frame or an imported
finite-element model computes as many modes as that takes.  A modal model
(:class:`~flutterbench.structure.ModalSystem`) holds only the modes it was
given, and its basis is silently the modes it has when they stop short:

- below the frequency limit (its highest mode under ``4 f_T1``; only a mode
  at or above the limit shows that none below it is missing, the modes of
  a modal model being its lowest ones);
- below the count (fewer modes than the check needs);
- before the first torsional deck mode (none of its modes is one: the limit
  itself is unknown).

A frame or imported model can fall short too, when the modes computed stop
at :data:`~flutterbench.band.MAX_MODES` below the limit.  In each case the
check did not see what it certifies: the result says "not certified" with
the reason, never "passed" (:func:`apply`, called by the solver template
where the certificate is run).  A lower flutter found on the modes the model
does have is still reported as found.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..band import CERTIFICATE_FACTOR, MAX_MODES, available_modes
from .certificate import certificate_need

NOT_CERTIFIED = "not certified"


@dataclass(frozen=True)
class Shortfall:
    """What the certificate's basis lacked.

    Attributes
    ----------
    n_modes : int
        Natural modes the model holds (modal model) or the basis held.
    top : float, Hz
        Frequency of the highest of them.
    need : str
        What the check needs, in words (e.g. ``"modes up to 1.445 Hz"``).
    rule : str
        The certificate's rule for its basis.
    held : str
        Which modes the basis held instead.
    """

    n_modes: int
    top: float
    need: str
    rule: str = ""
    held: str = "every mode the model holds"

    def outcome(self) -> str:
        return (f"{NOT_CERTIFIED}: the model holds {self.n_modes} modes up to "
                f"{self.top:.6g} Hz, the check needs {self.need}")


def shortfall(problem, n_used) -> Shortfall | None:
    """What the certificate of a solver using ``n_used`` modes cannot see
    on ``problem``'s model (None: nothing; see the module docstring)."""
    f_cut, at_least, rule = certificate_need(problem, n_used)
    system = problem.system
    if problem.physical:
        modes = problem.extended_modes(f_cut, at_least)   # (cached: the certificate's basis)
        if modes.n_modes >= available_modes(system):
            return None                 # every mode of the model
        if modes.n_modes < MAX_MODES or modes.frequencies[-1] >= f_cut:
            return None                 # the computed modes went past the limit
        return Shortfall(modes.n_modes, float(modes.frequencies[-1]),
                         f"modes up to {f_cut:.6g} Hz ({rule}); the modes computed stop at "
                         f"the limit of {MAX_MODES}", rule,
                         f"the modes computed, up to the limit of {MAX_MODES}")
    n = int(system.n_dofs)
    top = float(np.max(system.omega)) / (2 * np.pi)
    if not f_cut > 0:
        return Shortfall(n, top, f"modes up to {CERTIFICATE_FACTOR:g} x the frequency of the "
                                 f"first torsional deck mode, and none of the model's modes is "
                                 f"one", rule)
    if top < f_cut * (1 - 1e-12):
        return Shortfall(n, top, f"modes up to {f_cut:.6g} Hz ({rule})", rule)
    if n < at_least:
        return Shortfall(n, top, f"at least {at_least} modes ({rule})", rule)
    return None


def apply(cert, problem, n_used, solver: str):
    """Mark a :class:`~.certificate.Certificate` "not certified" (with a
    RuntimeWarning) when its basis fell short of what it needs; returns
    the shortfall or None."""
    gap = shortfall(problem, n_used)
    if gap is None:
        return None
    cert.basis = f"{cert.n_modes} natural modes, {gap.held} (the check needs: {gap.rule})"
    if cert.status == "passed":
        cert.status = NOT_CERTIFIED
        found = cert.outcome.split(": ", 1)[-1]           # what it saw, without "passed"
        cert.outcome = f"{gap.outcome()}; on the {cert.n_modes} modes it could use, {found}"
    else:                               # a lower flutter found on the modes there are
        cert.outcome = f"{cert.outcome}; the check is incomplete: {gap.outcome()}"
    warnings.warn(f"{solver}: certificate {gap.outcome()}", RuntimeWarning, stacklevel=4)
    return gap
