"""The paper's procedure done naively: a dense eigen-solve of the 2N state space.

Benchmark baseline only (never part of the package).  :class:`DenseStateSpaceBasis`
is the full-order basis with its eigen-solve replaced by *all* eigenvalues and
eigenvectors of the dense 2N x 2N state matrix at each (U, w): the same
tracking, frequency iteration (steps 4-5), Eq. (15) correlation and Brent
onset as ``full-order`` with ``eigensolver='arnoldi'``, so the two make the
same sequence of eigen-solves and only the cost of one solve differs.

With a lumped (singular) mass matrix the state matrix ``B^-1 A`` does not
exist; its inverse does (K - Kae is regular)::

    A z = lambda B z,  A = [0 I; -S -D],  B = [I 0; 0 M]
    A^-1 B = [-S^-1 D  -S^-1 M; I 0],     eigenvalues mu = 1 / lambda

a real 2N x 2N matrix (the aeroelastic matrices are real), solved by LAPACK's
``dgeev`` (``scipy.linalg.eig``); the massless DOFs give mu = 0 and are
dropped.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from flutterbench.solvers.frequency.physical import PhysicalBasis


class DenseStateSpaceBasis(PhysicalBasis):
    """Full-order basis whose every eigen-solve is a dense 2N x 2N ``eig``."""

    kind = "physical-dense"

    def eig_near(self, U, omega, sigma, k=3, v0=None):
        D, S = self.operators(U, omega)
        N = self.dim
        lu = sla.lu_factor(S.toarray())
        A = np.zeros((2 * N, 2 * N))
        A[:N, :N] = -sla.lu_solve(lu, D.toarray())
        A[:N, N:] = -sla.lu_solve(lu, self.M.toarray())
        A[N:, :N] = np.eye(N)
        mu, Z = sla.eig(A, overwrite_a=True, check_finite=False)
        self.n_solves += 1
        ok = np.abs(mu) > 1e-12 * np.abs(mu).max()
        lam, X = 1.0 / mu[ok], Z[:N, ok]
        order = np.argsort(np.abs(lam - sigma))[:k]
        X = X[:, order]
        return lam[order], X / np.linalg.norm(X, axis=0)


def dense_eig_time(problem, U, omega, sigma, repeats=3):
    """Median wall time (s) of one dense state-space eigen-solve."""
    import time
    basis = DenseStateSpaceBasis(problem)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        basis.eig_near(U, omega, sigma)
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def run_procedure(problem, basis, wind_speeds, modes=None):
    """The paper's procedure on ``basis``: every mode tracked over the speeds
    with frequency iteration, stopping at the first onset (step 6), the onset
    by Brent's method.  Returns (critical speed m/s, eigen-solves)."""
    from types import SimpleNamespace

    from flutterbench.solvers.base import Job
    from flutterbench.solvers.frequency.iteration import FrequencyIteration
    from flutterbench.solvers.frequency.tracking import IterationOptions
    from flutterbench.solvers.selection import select_modes

    class Procedure(FrequencyIteration):
        """The full-order sweep hooks on any basis, grid speeds only (the
        paper's procedure has no refinement of damping dips)."""

        name = "paper-procedure"

        def _refine_dips(self, ctx, table, tol):
            pass

    U = np.asarray(wind_speeds, float)
    sel = select_modes(problem, modes, "basis")
    ctx = SimpleNamespace(basis=basis, opts=IterationOptions(eigensolver="arnoldi"))
    job = Job(problem, U, sel.indices, sel.rule, sel.given, certify=False, critical_only=False)
    table = Procedure()._sweep(ctx, job, U, sel.indices, progress=False, stop=True)
    if not table.onsets:
        return float("nan"), basis.n_solves
    return float(min(s.U for s in table.onsets.values())), basis.n_solves
