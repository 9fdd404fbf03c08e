"""Unconditionally stable integration of ``M x'' + D x' + S x = 0``.

Newmark's average-acceleration method (gamma = 1/2, beta = 1/4) is, for a
linear system, the trapezoidal rule on ``x' = v``, ``M v' = -D v - S x``.
Eliminating the velocity average ``(v_n + v_{n+1}) / 2 = (x_{n+1} - x_n) / dt``
gives one sparse solve per step with the effective stiffness::

    (4/dt^2 M + 2/dt D + S) x_{n+1} = (4/dt^2 M + 2/dt D - S) x_n + 4/dt M v_n
    v_{n+1} = 2/dt (x_{n+1} - x_n) - v_n

No acceleration is ever formed, so a singular (lumped) mass matrix is fine
as long as the effective stiffness is nonsingular: the DOFs without mass
follow their static condensation (their velocities appear only through
``M v``, i.e. not at all).

Properties used by the time-domain solver and tested:

- an eigenvalue lambda of the continuous system becomes the per-step
  multiplier ``mu = (1 + lambda dt/2) / (1 - lambda dt/2)`` (the Cayley
  map): ``|mu| = 1`` exactly when ``Re(lambda) = 0``, so the sign of the
  growth rate is never changed by the time step, only its size (by a factor
  ``1 - (w dt)^2 / 4``) and the frequency (period elongation ``(w dt)^2 / 12``);
  :func:`continuous_eigenvalue` undoes both;
- without damping and with symmetric S, the energy
  ``1/2 v^T M v + 1/2 x^T S x`` is conserved to round-off.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla


@dataclass(frozen=True)
class Trajectory:
    """Observations of an integrated free response.

    Attributes
    ----------
    time : ndarray, shape (n + 1,), s
    outputs : ndarray, shape (n + 1, n_obs)
        ``observe @ x`` at every step.
    stopped_early : bool
        The run stopped when the first output exceeded ``stop_at``.
    """

    time: np.ndarray
    outputs: np.ndarray
    stopped_early: bool = False


class AverageAcceleration:
    """Newmark average-acceleration integrator for one (M, D, S) and step.

    Parameters
    ----------
    M, D, S : sparse or dense array, shape (N, N)
        Mass (may be singular), total damping and total stiffness.
    dt : float, s
        Time step.

    Raises
    ------
    ValueError
        Non-positive ``dt``, mismatched shapes, or a singular effective
        stiffness ``4/dt^2 M + 2/dt D + S``.

    Examples
    --------
    A unit oscillator (w = 1 rad/s) over one period keeps its amplitude:

    >>> import numpy as np
    >>> one = np.eye(1)
    >>> ig = AverageAcceleration(one, 0 * one, one, dt=2 * np.pi / 400)
    >>> tr = ig.run(np.ones(1), np.zeros(1), 400, observe=one)
    >>> bool(abs(tr.outputs[-1, 0] - 1.0) < 1e-3)
    True
    """

    def __init__(self, M, D, S, dt):
        dt = float(dt)
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"time step dt must be positive and finite, got {dt!r}")
        if not (M.shape == D.shape == S.shape) or M.shape[0] != M.shape[1]:
            raise ValueError(f"M, D and S must be square and of the same shape, got "
                             f"{M.shape}, {D.shape}, {S.shape}")
        self.dt = dt
        self.sparse = sp.issparse(M) or sp.issparse(S)
        c0, c1 = 4.0 / dt**2, 2.0 / dt
        if self.sparse:
            M, D, S = (sp.csc_matrix(A) for A in (M, D, S))
            Keff = (c0 * M + c1 * D + S).tocsc()
            try:
                lu = sparse_lu(Keff)
            except RuntimeError as exc:
                raise ValueError(f"the effective stiffness 4/dt^2 M + 2/dt D + S is "
                                 f"singular ({exc})") from None
            self._solve = lu.solve
            # one product per step: [A_x A_v] @ [x; v]
            self._rhs = sp.hstack([c0 * M + c1 * D - S, 2 * c1 * M]).tocsr()
        else:
            M, D, S = (np.asarray(A, float) for A in (M, D, S))
            Keff = c0 * M + c1 * D + S
            lu = sla.lu_factor(Keff, check_finite=True)
            if np.any(np.abs(np.diag(lu[0])) <= 1e-14 * np.abs(Keff).max()):
                raise ValueError("the effective stiffness 4/dt^2 M + 2/dt D + S is singular")
            self._solve = lambda b: sla.lu_solve(lu, b)
            self._rhs = np.hstack([c0 * M + c1 * D - S, 2 * c1 * M])
        self.n = M.shape[0]

    def step(self, x, v):
        """One step: ``(x_n, v_n) -> (x_{n+1}, v_{n+1})``."""
        x1 = self._solve(self._rhs @ np.concatenate([x, v]))
        v1 = (2.0 / self.dt) * (x1 - x) - v
        return x1, v1

    def run(self, x0, v0, n_steps, observe, stop_at=None) -> Trajectory:
        """Integrate ``n_steps`` steps from ``(x0, v0)``, recording ``observe @ x``.

        Parameters
        ----------
        x0, v0 : ndarray, shape (N,)
            Initial displacement and velocity.
        n_steps : int
        observe : sparse or dense array, shape (n_obs, N)
            Output rows; only these ``n_obs`` numbers per step are kept.
        stop_at : float, optional
            Stop after the first step where ``|output 0|`` exceeds this.

        Returns
        -------
        Trajectory
        """
        n_steps = int(n_steps)
        if n_steps < 1:
            raise ValueError(f"n_steps must be a positive integer, got {n_steps!r}")
        x = np.asarray(x0, float).copy()
        v = np.asarray(v0, float).copy()
        if x.shape != (self.n,) or v.shape != (self.n,):
            raise ValueError(f"x0 and v0 must have shape ({self.n},)")
        obs = sp.csr_matrix(observe) if sp.issparse(observe) else np.atleast_2d(observe)
        out = np.empty((n_steps + 1, obs.shape[0]))
        out[0] = obs @ x
        last = n_steps
        stopped = False
        for k in range(1, n_steps + 1):
            x, v = self.step(x, v)
            out[k] = obs @ x
            if stop_at is not None and abs(out[k, 0]) > stop_at:
                last, stopped = k, True
                break
        t = self.dt * np.arange(last + 1)
        return Trajectory(t, out[:last + 1], stopped)


def sparse_lu(A):
    """Sparse LU of A (CSC), in the natural order when that fills in little.

    FE models numbered along the structure (a deck, node by node) are banded;
    the natural order then fills in hardly more than COLAMD and its
    triangular solves are several times faster (no permutations, better
    locality), which matters for thousands of time steps.
    """
    natural = spla.splu(A, permc_spec="NATURAL")
    if natural.L.nnz + natural.U.nnz <= 4 * A.nnz + A.shape[0]:
        return natural
    other = spla.splu(A)
    return natural if natural.L.nnz + natural.U.nnz <= 1.2 * (other.L.nnz + other.U.nnz) \
        else other


def continuous_eigenvalue(growth_rate, omega, dt):
    """Continuous eigenvalue behind a sampled response of the scheme.

    A response ``exp((s + i w) t)`` measured on the samples of an
    average-acceleration run is the multiplier ``mu = exp((s + i w) dt)`` per
    step; the continuous eigenvalue is ``(2/dt) (mu - 1) / (mu + 1)``.

    Parameters
    ----------
    growth_rate, omega : float
        Measured (discrete) growth rate, s-1, and circular frequency, rad/s.
    dt : float, s

    Returns
    -------
    complex, s-1
    """
    mu = np.exp(complex(growth_rate, omega) * dt)
    return complex((2.0 / dt) * (mu - 1.0) / (mu + 1.0))


def energy(M, K, x, v) -> float:
    """``1/2 v^T M v + 1/2 x^T K x`` (J for physical M, K)."""
    return float(0.5 * v @ (M @ v) + 0.5 * x @ (K @ x))
