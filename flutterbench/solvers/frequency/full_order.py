"""``full-order``: the paper's Matrix27 method in physical coordinates."""
from __future__ import annotations

from ..base import Solver, register
from .physical import PhysicalBasis
from ..common import (critical_from_onsets, energy_function, prepare_speeds, select_modes,
                     sweep_dataset)
from .critical import critical_dataset, critical_point
from ..progress import progress_bar
from .tracking import IterationOptions, sweep

EIGENSOLVERS = ("newton", "arnoldi")


@register
class FullOrderSolver(Solver):
    """Damped complex eigenvalues of the full FE model with aeroelastic
    stiffness and damping matrices (Eq. 7/11), swept over wind speed with
    frequency iteration per mode (section 3, steps 1-6), tracked by Eq. (15)
    and the onset located by root finding.

    Cost.  Every solve works on the sparse N x N pencil ``T(lambda; U, w)``
    (:mod:`.pencil`); no dense N x N (or 2N x 2N) array is ever formed.  By
    default (``eigensolver='newton'``) the converged frequency iteration of
    each (speed, mode) is one Newton/chord solve on ``T x = 0`` continued
    from the previous speed, usually one or two sparse LUs, and the onset is
    the flutter point ``T(i w; U, w) x = 0`` solved directly (:mod:`.newton`).
    ``critical_only=True`` skips the sweep (:mod:`.critical`): a modal
    K-search estimate, one Newton flutter solve and a two-speed bracket, a
    handful of LUs whatever the model size; ``benchmarks/`` measures it at
    about the cost of a multimode analysis including its modal analysis.

    Threads.  Solvers run with one BLAS thread (:attr:`Solver.blas_threads`):
    SuperLU's factorisations do not use BLAS threads, and on the 2-core
    machine measured in ``benchmarks/README.md`` two OpenBLAS threads only
    slowed the BLAS-2 work of ARPACK and the small dense eigen-solves.
    """

    name = "full-order"
    description = ("physical coordinates, sparse pencil, frequency iteration per mode "
                   "by Newton's method or shift-invert Arnoldi (the paper's Matrix27 method)")
    basis = "physical"
    max_modes = None

    def solve(self, problem, *, wind_speeds=None, modes=None, tol=1e-8, max_iter=50,
              min_correlation=0.9, n_eig=3, stop_at_flutter=False, progress=False,
              eigensolver="newton", critical_only=False):
        """Sweep the wind speed and locate the flutter onset.

        Parameters
        ----------
        problem : FlutterProblem
        wind_speeds : array_like, shape (n,), m s-1, optional
            Increasing sweep (default: see :func:`default_wind_speeds`).
        modes : int or sequence of int, optional
            Track the first ``modes`` natural modes, or the 1-based modes
            listed (default: all of the problem's natural modes).
        tol : float
            Relative tolerance epsilon of the frequency iteration (step 5).
        max_iter : int
            Iterations per (speed, mode) before the point is flagged as not
            converged.
        min_correlation : float
            Eq. (15) threshold below which a speed step is refined.
        n_eig : int
            Eigenvalues computed near the tracked one per solve.
        stop_at_flutter : bool
            End the sweep at the first speed past an onset (step 6).
        progress : bool
            Show a progress bar.
        eigensolver : {'newton', 'arnoldi'}
            ``newton``: Newton's method on ``T(lambda; U, Im lambda) x = 0``
            continued from the previous speed, and the onset as the flutter
            point ``T(i w; U, w) x = 0`` (see :mod:`.newton`), falling back
            to ``arnoldi`` where it fails.  ``arnoldi``: the paper's
            procedure as written, shift-invert Arnoldi per frequency
            iteration and Brent's method for the onset.
        critical_only : bool
            Compute only the critical point (see :mod:`.critical`): no
            sweep; the Dataset holds the critical mode at the two bracketing
            speeds and at the critical point.
        """
        problem.require_physical(self.name)  # a modal model has no K, M to solve on
        U = prepare_speeds(problem, wind_speeds)
        idx = select_modes(problem, modes)
        if eigensolver not in EIGENSOLVERS:
            raise ValueError(f"eigensolver must be one of {', '.join(EIGENSOLVERS)}, "
                             f"got {eigensolver!r}")
        opts = IterationOptions(tol=float(tol), max_iter=int(max_iter),
                                n_eig=int(n_eig), min_correlation=float(min_correlation),
                                eigensolver=eigensolver)
        basis = PhysicalBasis(problem)
        if critical_only:
            return self._critical_only(problem, basis, U, idx, opts, dict(
                tol=tol, max_iter=max_iter, min_correlation=min_correlation, n_eig=n_eig,
                eigensolver=eigensolver, critical_only=True))
        with progress_bar(len(U), f"{self.name} sweep", progress) as bar:
            sw = sweep(basis, U, idx, opts, energy_function(problem, basis),
                       stop_at_flutter=stop_at_flutter, progress=bar)
        crit = critical_from_onsets(sw.onsets, idx, U)
        options = dict(tol=tol, max_iter=max_iter, min_correlation=min_correlation,
                       n_eig=n_eig, stop_at_flutter=stop_at_flutter, eigen_solves=basis.n_solves,
                       eigensolver=eigensolver, critical_only=False,
                       factorizations=basis.n_factorizations)
        return sweep_dataset(problem, self.name, sw, idx, crit, options)

    def _critical_only(self, problem, basis, U, idx, opts, options):
        if opts.eigensolver != "newton":
            raise ValueError("critical_only=True needs eigensolver='newton'")
        efn = energy_function(problem, basis)
        states, c, info = critical_point(problem, basis, idx, U, opts, efn)
        options.update(eigen_solves=basis.n_solves, factorizations=basis.n_factorizations)
        if states is None:
            sw = c
            crit = critical_from_onsets(sw.onsets, idx, U)
            ds = sweep_dataset(problem, self.name, sw, idx, crit, options)
            ds.attrs.update(info)
            return ds
        return critical_dataset(problem, self.name, states, c, idx, options, efn, info)
