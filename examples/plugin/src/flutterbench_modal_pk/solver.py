"""The ``modal-pk`` solver: p-k iteration on natural modes (an example plugin).

In mass-normalised modal coordinates q (x = Phi q) the equations of motion
with self-excited forces at a trial frequency w are
``q'' + D(U, w) q' + S(U, w) q = 0`` (``flutterbench.solvers.ModalBasis``
projects them once).  The p-k iteration solves the 2m x 2m state matrix,
keeps the eigenvalue that continues the mode (Eq. 15 with its previous
vector) and replaces w by its imaginary part until w changes by less than
``tol``.  The sweep, the onset, the certificate and the result come from
flutterbench's :class:`~flutterbench.solvers.SweepSolver` template.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from flutterbench.solvers import ModalBasis, State, SweepSolver, number


class ModalPKSolver(SweepSolver):
    """p-k iteration on natural modes (example plugin)."""

    name = "modal-pk"
    description = "p-k frequency iteration on natural modes (example plugin)"
    basis = "modal"
    default_modes = "basis"        # modes=None: every natural mode of the problem
    rtol_frequency = 1e-8          # what the parametrised harness holds it to
    rtol_critical = 2e-3

    def _setup(self, problem, modes, *, tol=1e-9, max_iter=100):
        """Options.

        Parameters
        ----------
        tol : float
            Relative tolerance on the frequency of the p-k iteration.
        max_iter : int
            Iterations per (speed, mode) before the point is flagged as not
            converged.
        """
        return (ModalBasis(problem, modes), number("tol", tol, 0, strict=True),
                number("max_iter", max_iter, 1, integer=True))

    def _start(self, ctx, j):
        lam, q = ctx[0].initial(j)
        return State(0.0, lam, q, correlation=1.0)

    def _advance(self, ctx, state, U):
        basis, tol, max_iter = ctx
        m = basis.m
        w = state.lam.imag if state.lam.imag > 0 else abs(state.lam)
        for it in range(1, max_iter + 1):
            D, S = basis.operators(U, w)
            lam, Z = sla.eig(np.block([[np.zeros((m, m)), np.eye(m)], [-S, -D]]))
            mac = np.array([basis.correlation(state.vec, Z[:m, k]) for k in range(2 * m)])
            score = np.where(lam.imag > 0, mac, -1.0) - 1e-3 * np.abs(lam - state.lam) / abs(
                state.lam)
            k = int(np.argmax(score))
            new = State(U, complex(lam[k]), Z[:m, k], False, it, float(mac[k]))
            if lam[k].imag <= 0:
                return new
            if abs(lam[k].imag - w) <= tol * lam[k].imag:
                return State(U, new.lam, new.vec, True, it, new.correlation)
            w = lam[k].imag
        return new
