"""The frequency response H(w, U) of the aeroelastic system, modal or physical.

With the self-excited forces ``F_se = Kae x + Cae x'`` of the flutter
solvers (:class:`flutterbench.aero.AeroelasticModel`, read at the response
frequency: ``Kae = w^2 Ks(K)``, ``Cae = w Cs(K)``, ``K = B w / U``) the
equations of motion under a buffeting load F(t) are
``M x'' + D x' + S x = F`` with ``S = K - Kae`` and the damping ``D`` of
:func:`flutterbench.problem.damping_operator` (``C - Cae``, or the paper's
modified form).  For harmonic motion ``x = X e^{i w t}``::

    X = H(w, U) F,   H(w, U) = [-w^2 M + i w D(U, w) + S(U, w)]^-1

- :class:`ModalOperator` on a :class:`~flutterbench.solvers.frequency.modal.ModalBasis`
  (mass-normalised modes: ``M = I``, ``K = diag(w_j^2)``, the basis'
  projected patterns): every frequency at once, one batched dense solve of
  (n_f, m, m) systems;
- :class:`PhysicalOperator` on every DOF of the FE model: the sparse
  operators of :class:`~flutterbench.solvers.frequency.physical.PhysicalBasis`,
  one sparse LU of the N x N dynamic stiffness per frequency and speed
  (solved for all load columns at once).

Neither writes its own self-excited matrices: the modal one takes
:meth:`ModalBasis.unit_many`, the physical one
:meth:`PhysicalBasis.operators` (both from the same aeroelastic patterns).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla

from ..problem import damping_operator


class ModalOperator:
    """``H(w, U)`` on a modal basis.

    Parameters
    ----------
    basis : ModalBasis
    """

    kind = "modal"

    def __init__(self, basis):
        self.basis = basis
        self.m = basis.m
        self.n_solves = 0

    def dynamic_stiffness(self, U, omega):
        """``-w^2 I + i w D + S`` at every w, complex, shape (n_f, m, m).

        Parameters
        ----------
        U : float, m s-1 (> 0)
        omega : array_like, shape (n_f,), rad s-1 (> 0)
        """
        b = self.basis
        w = np.asarray(omega, float)
        Ks, Cs = b.unit_many(b.problem.width * w / float(U))
        Kae = w[:, None, None] ** 2 * Ks
        Cae = w[:, None, None] * Cs
        C = None if b.C is None else np.broadcast_to(b.C, Kae.shape)
        D = np.asarray(damping_operator(b.problem, C, Kae, Cae))
        return (-(w**2)[:, None, None] * b.M + 1j * w[:, None, None] * D + (b.K - Kae))

    def solve(self, U, omega, Q):
        """Modal response amplitudes ``Y = H Q``.

        Parameters
        ----------
        Q : complex or real ndarray, shape (n_f, m, r)
            Modal load columns (``Phi^T F``) at each frequency.

        Returns
        -------
        ndarray, complex, shape (n_f, m, r)
        """
        A = self.dynamic_stiffness(U, omega)
        self.n_solves += len(A)
        return np.linalg.solve(A, np.asarray(Q, complex))


class PhysicalOperator:
    """``H(w, U)`` on every DOF of the FE model (sparse LU per frequency).

    Parameters
    ----------
    basis : PhysicalBasis
    """

    kind = "physical"

    def __init__(self, basis):
        self.basis = basis
        self.M = basis.M.tocsc()
        self.n_factorizations = 0

    def solve_one(self, U, omega, F):
        """``X = H(w, U) F`` at one frequency.

        Parameters
        ----------
        U : float, m s-1
        omega : float, rad s-1
        F : ndarray, shape (N, r)
            Load columns on the independent DOFs.

        Returns
        -------
        ndarray, complex, shape (N, r)
        """
        D, S = self.basis.operators(float(U), float(omega))
        A = (-(omega**2) * self.M + 1j * omega * D + S).tocsc().astype(complex)
        lu = spla.splu(A, permc_spec="COLAMD")
        self.n_factorizations += 1
        return lu.solve(np.asarray(F, complex))
