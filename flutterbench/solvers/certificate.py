"""The certificate of "no lower flutter".

Whatever a solver answers, the template (:meth:`.base.Solver.run`) checks
cheaply that no branch of an enlarged modal basis becomes unstable at a lower
speed:

- **basis**: every natural mode up to
  :data:`~flutterbench.band.CERTIFICATE_FACTOR` times the first torsional
  deck mode's frequency, and at least :data:`ENLARGE` times as many modes as
  the solver used (cable, tower and lateral modes included);
- **method**: the multimode K-search (:mod:`.frequency.ksearch`: one dense
  eigen-solve per reduced frequency, no iteration) over every branch, with
  the dips of a branch's damping between grid points refined (an
  instability confined to a narrow speed window is not stepped over);
- **speeds**: from 0 to the solver's critical speed (or to the top of the
  range when it found no flutter).

A branch predicted to flutter more than :data:`MARGIN` below the answer is a
lower flutter candidate.  With the default modes the solver confirms it with
its own method (full-order: the flutter point from the estimate) and the
result reports the lower speed; with modes the user chose, the candidate is
reported and warned about but not adopted.  The result's ``certificate_*``
attributes say what was checked (basis, speeds) and the outcome.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from ..band import CERTIFICATE_FACTOR, flutter_band
from .frequency.ksearch import k_grid, ksearch_onsets, track_branches
from .frequency.modal import ModalBasis

log = logging.getLogger(__name__)

#: relative margin: a candidate more than this below the answer is a lower flutter
MARGIN = 0.01
#: the certificate uses at least this many times the modes the solver used
ENLARGE = 1.5
#: K grid of the certificate's K-search
N_K = 100


@dataclass(frozen=True)
class Candidate:
    """A branch's onset predicted by a modal K-search."""

    U: float              # m/s
    omega: float          # rad/s
    mode: int             # 1-based natural mode the branch starts from
    label: str
    x: np.ndarray = field(repr=False)   # physical shape (independent DOFs), complex
    q: np.ndarray = field(repr=False)   # modal vector

    @property
    def lam(self) -> complex:
        return complex(0.0, self.omega)

    def describe(self) -> str:
        return (f"mode {self.mode} ({self.label}) at {self.U:.6g} m/s, "
                f"{self.omega / (2 * np.pi):.4g} Hz")


@dataclass
class Certificate:
    """What the certificate checked and found."""

    basis: str
    n_modes: int
    speed_range: tuple
    answer: float                   # the solver's critical speed (NaN: none)
    candidates: list
    status: str = "passed"
    outcome: str = ""

    @property
    def lowest(self):
        return self.candidates[0] if self.candidates else None

    @property
    def lowest_below(self):
        """The lowest candidate more than :data:`MARGIN` below the answer, or None."""
        c = self.lowest
        if c is None:
            return None
        if np.isfinite(self.answer) and c.U >= (1 - MARGIN) * self.answer:
            return None
        return c

    def confirm(self, solver, U):
        self.status = "lower flutter confirmed"
        self.outcome = (f"lower flutter found: {self.lowest_below.describe()} (modal estimate); "
                        f"confirmed by {solver} at {U:.6g} m/s and reported as the critical "
                        f"speed")

    def reject(self, why):
        self.status = "lower flutter found"
        self.outcome = (f"lower flutter found: {self.lowest_below.describe()} (modal "
                        f"estimate), below this result; not adopted: {why}")


def modal_candidates(problem, wind_speeds, natural, starts=None, n_k=N_K):
    """Predicted onsets of the branches of a modal basis within the speeds.

    Parameters
    ----------
    problem : FlutterProblem
    wind_speeds : array_like, m s-1
        Only onsets between its first and last value count.
    natural : Modes
        The natural modes of the basis.
    starts : sequence of int, optional
        0-based modes whose branches are followed (default: all).

    Returns
    -------
    list of Candidate, lowest speed first
    """
    U = np.asarray(wind_speeds, float)
    basis = ModalBasis(problem, natural=natural)
    model = basis.reduced_model()
    starts = list(range(natural.n_modes)) if starts is None else list(starts)
    branches = track_branches(model, k_grid(model, U, n_k), starts)
    # one candidate per branch: its lowest onset (dips refined)
    out = [Candidate(float(Uc), float(wc), starts[c] + 1, natural.labels[starts[c]],
                     basis.physical(q), q)
           for c, (Uc, wc, q) in ksearch_onsets(model, branches, U).items()]
    out.sort(key=lambda c: c.U)
    return out


def certificate_modes(problem, n_used):
    """The certificate's natural modes and their description."""
    f_cut, at_least, rule = certificate_need(problem, n_used)
    modes = problem.extended_modes(f_cut, at_least)
    return modes, f"{modes.n_modes} {rule}"


def certificate_need(problem, n_used):
    """What the certificate's basis must hold: ``(f_cut, at_least, rule)``,
    every natural mode up to ``f_cut`` (Hz; 0 without a torsional deck mode)
    and at least ``at_least`` modes, and that rule in words."""
    ft = problem.torsion_frequency
    if not np.isfinite(ft) and problem.band is None:
        # modes given by count, none torsional: the band's search finds T1 beyond
        # them (a problem with a band has had that search: nothing to repeat)
        key = ("band",)
        if key not in problem._cache:
            problem._cache[key] = flutter_band(problem.system)[1]
        ft = problem._cache[key].torsion_frequency
    at_least = max(int(np.ceil(ENLARGE * n_used)), n_used + 2, problem.modes.n_modes)
    if np.isfinite(ft):
        f_cut = CERTIFICATE_FACTOR * ft
        rule = (f"natural modes up to {CERTIFICATE_FACTOR:g} x f_T1 = {f_cut:.4g} Hz, at least "
                f"{at_least}")
    else:
        f_cut = 0.0
        rule = f"the lowest {at_least} natural modes (no torsional deck mode found)"
    return f_cut, at_least, rule


def certify(problem, wind_speeds, critical, n_used) -> Certificate:
    """Check that no branch of the enlarged basis flutters below ``critical``.

    The branches' onsets are computed once per problem, basis and speed
    range (cached on the problem: solvers run on one problem share them)."""
    U = np.asarray(wind_speeds, float)
    answer = critical.wind_speed if critical.status == "flutter" else float("nan")
    top = float(U[-1])
    if np.isfinite(answer):
        top = max(top, (1 + MARGIN) * answer)
    modes, rule = certificate_modes(problem, n_used)
    key = ("certificate", modes.n_modes, float(modes.frequencies[-1]), top)
    if key not in problem._cache:
        problem._cache[key] = modal_candidates(problem, [0.0, top], modes)
    hi = (1 + MARGIN) * answer if np.isfinite(answer) else top
    cands = [c for c in problem._cache[key] if c.U <= hi]
    cert = Certificate(rule, modes.n_modes, (0.0, hi), answer, cands)
    low = cert.lowest
    if cert.lowest_below is not None:
        cert.status = "lower flutter found"
        cert.outcome = f"lower flutter found: {low.describe()} (modal estimate)"
    elif low is not None:
        cert.outcome = (f"passed: the lowest modal onset ({low.describe()}) is within "
                        f"{MARGIN:.0%} of the answer")
    else:
        cert.outcome = ("passed: no branch of the basis becomes unstable between 0 and "
                        f"{hi:.6g} m/s")
    log.info("certificate (%s): %s", rule, cert.outcome)
    return cert


def attributes(cert) -> dict:
    """The result attributes of a certificate (``certificate_*``)."""
    if cert is None:
        return {"certificate_status": "not run", "certificate_outcome": "certify=False"}
    low = cert.lowest
    return {"certificate_status": cert.status, "certificate_outcome": cert.outcome,
            "certificate_basis": cert.basis, "certificate_method": "multimode K-search "
            "over every branch, dips of the damping refined",
            "certificate_speed_range": f"{cert.speed_range[0]:g} to {cert.speed_range[1]:.6g} m/s",
            "certificate_lowest_wind_speed": low.U if low else float("nan"),
            "certificate_lowest_mode": low.mode if low else 0}
