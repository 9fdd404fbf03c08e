"""``multimode``: modal superposition on the first m natural modes (M-S method)."""
from __future__ import annotations

import numpy as np

from ..base import Solver, register
from .modal import ModalBasis
from ..common import (critical_from_onsets, energy_function, ksearch_dataset, prepare_speeds,
                      select_modes, sweep_dataset)
from ..progress import progress_bar
from .tracking import IterationOptions, sweep

ALGORITHMS = ("k-search", "iteration")


@register
class MultimodeSolver(Solver):
    """Modal superposition over the first m natural modes ("M-S method")."""

    name = "multimode"
    description = ("first m natural modes; single-parameter search over K = B w / U "
                   "(default) or per-speed frequency iteration")
    basis = "modal"
    max_modes = None

    def solve(self, problem, *, wind_speeds=None, modes=10, algorithm="k-search",
              n_k=300, tol=1e-8, max_iter=50, min_correlation=0.9, progress=False,
              critical_only=False):
        """Multimode flutter analysis.

        Parameters
        ----------
        problem : FlutterProblem
        wind_speeds : array_like, shape (n,), m s-1, optional
        modes : int
            Number m of natural modes in the basis (at most the problem's).
        algorithm : {'k-search', 'iteration'}
            ``k-search``: one eigen-solve per reduced frequency, no iteration;
            ``iteration``: the full-order procedure (frequency iteration per
            mode and speed) on the modal basis.
        n_k : int
            Points of the K grid (``k-search``); onsets are refined by root
            finding between them.
        tol, max_iter, min_correlation :
            As for ``full-order`` (``iteration``).
        critical_only : bool
            ``k-search`` only: skip the per-speed table; the Dataset holds
            the critical branch at ``U_cr (1 -+ 0.02)`` and at the critical
            point (all branches at the ends of the range if nothing flutters).
        """
        if algorithm not in ALGORITHMS:
            raise ValueError(f"algorithm must be one of {', '.join(ALGORITHMS)}, "
                             f"got {algorithm!r}")
        if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)):
            raise ValueError(f"modes must be an integer, got {modes!r}")
        if modes > problem.modes.n_modes:
            raise ValueError(f"modes={modes} exceeds the {problem.modes.n_modes} natural "
                             f"modes of the problem (raise n_modes when building it)")
        U = prepare_speeds(problem, wind_speeds)
        basis = ModalBasis(problem, modes)
        idx = select_modes(problem, modes)
        options = dict(modes=int(modes), algorithm=algorithm)
        if critical_only and algorithm != "k-search":
            raise ValueError("critical_only=True needs algorithm='k-search'")
        if algorithm == "k-search":
            options.update(n_k=n_k, critical_only=bool(critical_only))
            model = basis.reduced_model()
            return ksearch_dataset(problem, self.name, model, basis.Phi,
                                   [i + 1 for i in idx],
                                   [problem.modes.labels[i] for i in idx],
                                   problem.modes.frequencies[idx], U, options, n_k,
                                   critical_only=bool(critical_only))
        opts = IterationOptions(tol=float(tol), max_iter=int(max_iter),
                                min_correlation=float(min_correlation))
        options.update(tol=tol, max_iter=max_iter, min_correlation=min_correlation)
        with progress_bar(len(U), f"{self.name} sweep", progress) as bar:
            sw = sweep(basis, U, idx, opts, energy_function(problem, basis), progress=bar)
        crit = critical_from_onsets(sw.onsets, idx, U)
        return sweep_dataset(problem, self.name, sw, idx, crit, options)
