"""``multimode``: modal superposition on natural modes (the paper's M-S method)."""
from __future__ import annotations

from dataclasses import dataclass

from ..base import choice, number
from ..energy import energy_shares
from ..reduced_frequency import Reduced, ReducedFrequencySolver
from ..registry import register
from .modal import ModalBasis
from .iteration import FrequencyIteration
from .tracking import IterationOptions

ALGORITHMS = ("k-search", "iteration")


@dataclass
class _Context:
    basis: ModalBasis
    algorithm: str
    n_k: int
    opts: IterationOptions
    energy: object


@register
class MultimodeSolver(ReducedFrequencySolver, FrequencyIteration):
    """Modal superposition over natural modes ("M-S method").

    The basis (``modes``) defaults to every natural mode of the problem,
    which by default is the flutter band (:mod:`flutterbench.band`).
    ``algorithm='k-search'`` (default) is the single-parameter search over
    K = B w / U of :class:`~..reduced_frequency.ReducedFrequencySolver`;
    ``'iteration'`` is the full-order procedure (frequency iteration per mode
    and speed) on the modal basis (:class:`.iteration.FrequencyIteration`).
    """

    name = "multimode"
    description = ("natural modes of the flutter band; single-parameter search over "
                   "K = B w / U (default) or per-speed frequency iteration")
    basis = "modal"
    default_modes = "basis"

    def _setup(self, problem, modes, *, algorithm="k-search", n_k=300, tol=1e-8, max_iter=50,
               min_correlation=0.9):
        """Options.

        Parameters
        ----------
        algorithm : {'k-search', 'iteration'}
            ``k-search``: one eigen-solve per reduced frequency, no iteration;
            ``iteration``: the full-order procedure on the modal basis.
        n_k : int
            Points of the K grid (``k-search``); onsets are refined by root
            finding between them.
        tol, max_iter, min_correlation :
            As for ``full-order`` (``iteration``).
        """
        choice("algorithm", algorithm, ALGORITHMS)
        opts = IterationOptions(tol=number("tol", tol, 0, strict=True),
                                max_iter=number("max_iter", max_iter, 0, strict=True,
                                                integer=True),
                                min_correlation=float(min_correlation))
        basis = ModalBasis(problem, modes)
        return _Context(basis, algorithm, number("n_k", n_k, 0, strict=True, integer=True), opts,
                        energy_shares(problem.system, basis.Phi))

    # -------------------------------------------------- algorithm dispatch
    def _compute(self, ctx, job):
        if ctx.algorithm == "iteration":
            if job.critical_only:
                raise ValueError("critical_only=True needs algorithm='k-search'")
            return FrequencyIteration._compute(self, ctx, job)
        return ReducedFrequencySolver._compute(self, ctx, job)

    def _shows_progress(self, ctx):
        return ctx.algorithm == "iteration"

    def _confirm(self, ctx, job, candidate):
        if ctx.algorithm == "iteration":
            return FrequencyIteration._confirm(self, ctx, job, candidate)
        return ReducedFrequencySolver._confirm(self, ctx, job, candidate)

    # -------------------------------------------------- k-search hook
    def _reduced_model(self, ctx, job):
        b = ctx.basis
        return Reduced(b.reduced_model(), b.Phi, list(range(b.m)), ctx.n_k, ctx.energy)

    def _counters(self, ctx):
        return {"eigen_solves": ctx.basis.n_solves}
