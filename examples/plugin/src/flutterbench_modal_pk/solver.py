"""The ``modal-pk`` solver: p-k iteration on the first m natural modes.

In the mass-normalised modal coordinates q of the first m natural modes
(x = Phi q) the equations of motion with self-excited forces are::

    q'' + (Cg - w Cs(K)) q' + (Kg - w^2 Ks(K)) q = 0,      K = B w / U

with ``Kg = diag(w_i^2)``, ``Cg = Phi^T C Phi`` (Rayleigh damping, zero when
undamped) and ``Ks``, ``Cs`` the modal projections of the aeroelastic unit
matrices (``Kae = w^2 Ks``, ``Cae = w Cs``).  For a trial frequency w the
2m x 2m state matrix ``[[0, I], [-(Kg - w^2 Ks), -(Cg - w Cs)]]`` has
eigenvalues lambda; the p-k iteration replaces w by Im(lambda) of the
eigenvalue that continues the mode (largest modal assurance criterion with
the mode's previous vector) until w changes by less than ``tol``.

Everything used from flutterbench is public: ``Solver``,
``check_wind_speeds``, ``default_wind_speeds``, the problem's ``modes``,
``aero`` and ``structural_damping()``, and ``make_result``.
"""
from __future__ import annotations

import logging
import warnings

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq

from flutterbench.results import make_result
from flutterbench.solvers import Solver, check_wind_speeds
from flutterbench.solvers.estimates import default_wind_speeds

log = logging.getLogger(__name__)


def mac(a, b) -> float:
    """Modal assurance criterion ``|a^H b|^2 / (|a|^2 |b|^2)`` of two vectors."""
    den = np.vdot(a, a).real * np.vdot(b, b).real
    return float(abs(np.vdot(a, b)) ** 2 / den) if den > 0 else 0.0


class ModalModel:
    """Generalised matrices of the first ``m`` natural modes of a problem."""

    def __init__(self, problem, m: int):
        self.width = problem.width
        self.derivatives = problem.aero.derivatives
        self.m = m
        Phi = problem.modes.shapes[:, :m]
        self.omega = problem.modes.omega[:m]
        self.Kg = np.diag(self.omega**2)
        C = problem.structural_damping()
        self.Cg = np.zeros((m, m)) if C is None else Phi.T @ (C @ Phi)
        patterns = problem.aero.projected_patterns(Phi)    # (18, m, m)
        self.stiff = problem.aero.kinds()                   # (18,) True: stiffness terms
        self.Ps, self.Pc = patterns[self.stiff], patterns[~self.stiff]

    def eig(self, U: float, w: float):
        """Eigenvalues (2m,) and modal vectors (m, 2m) at speed U, trial frequency w."""
        m = self.m
        if U == 0.0:            # no flow, no self-excited forces
            S, D = self.Kg, self.Cg
        else:
            d = self.derivatives(self.width * w / U)
            S = self.Kg - w**2 * np.tensordot(d[self.stiff], self.Ps, axes=1)
            D = self.Cg - w * np.tensordot(d[~self.stiff], self.Pc, axes=1)
        A = np.block([[np.zeros((m, m)), np.eye(m)], [-S, -D]])
        lam, Z = sla.eig(A)
        return lam, Z[:m]


def pk_step(model: ModalModel, U: float, lam0: complex, q0, tol: float, max_iter: int):
    """Converge the p-k frequency iteration of one mode at speed U.

    Returns
    -------
    lam : complex, q : ndarray (m,), converged : bool, iterations : int
    """
    w = lam0.imag if lam0.imag > 0 else abs(lam0)
    lam_k, q_k = lam0, q0
    for it in range(1, max_iter + 1):
        lam, Q = model.eig(U, w)
        score = np.array([mac(q0, Q[:, k]) if lam[k].imag > 0 else -1.0
                          for k in range(len(lam))])
        score -= 1e-3 * np.abs(lam - lam0) / max(abs(lam0), 1e-300)
        k = int(np.argmax(score))
        lam_k, q_k = complex(lam[k]), Q[:, k]
        if lam_k.imag <= 0:
            break
        if abs(lam_k.imag - w) <= tol * lam_k.imag:
            return lam_k, q_k, True, it
        w = lam_k.imag
    return lam_k, q_k, False, it


class ModalPKSolver(Solver):
    """p-k iteration on the first m natural modes (example plugin)."""

    name = "modal-pk"
    description = "p-k frequency iteration on the first m natural modes (example plugin)"
    basis = "modal"
    max_modes = None
    # what the parametrised harness holds this solver to (see the guide)
    rtol_frequency = 1e-8
    rtol_critical = 2e-3

    def solve(self, problem, *, wind_speeds=None, modes=None, tol=1e-9, max_iter=100):
        """Sweep the wind speed with the p-k method and locate the onset.

        Parameters
        ----------
        problem : FlutterProblem
        wind_speeds : array_like, shape (n,), m s-1, optional
            Increasing sweep (default: flutterbench's default range).
        modes : int, optional
            Number m of natural modes in the basis (default: all of the
            problem's natural modes).
        tol : float
            Relative tolerance on the frequency of the p-k iteration.
        max_iter : int
            Iterations per (speed, mode) before the point is flagged as not
            converged.

        Returns
        -------
        xarray.Dataset
            A flutterbench result (see ``flutterbench.results.make_result``).
        """
        n_nat = problem.modes.n_modes
        m = n_nat if modes is None else modes
        if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or not 1 <= m <= n_nat:
            raise ValueError(f"modes must be an integer between 1 and {n_nat}, got {modes!r}")
        if not tol > 0:
            raise ValueError(f"tol must be positive, got {tol!r}")
        if problem.damping is not None and problem.damping.form != "rayleigh":
            raise ValueError(f"modal-pk supports damping_form 'rayleigh' only, "
                             f"got {problem.damping.form!r}")
        U = default_wind_speeds(problem) if wind_speeds is None else check_wind_speeds(wind_speeds)
        model = ModalModel(problem, int(m))
        lam = np.full((len(U), m), np.nan + 0j)
        conv = np.zeros((len(U), m), bool)
        nit = np.zeros((len(U), m), int)
        onsets = {}
        for j in range(m):
            state = (1j * model.omega[j], np.eye(m)[j].astype(complex))
            states = []
            for i, u in enumerate(U):
                l, q, ok, n = pk_step(model, float(u), *state, tol, max_iter)
                lam[i, j], conv[i, j], nit[i, j] = l, ok, n
                states.append((l, q))
                if ok:
                    state = (l, q)
            onset = self._onset(model, U, lam[:, j], conv[:, j], states, tol, max_iter)
            if onset is not None:
                onsets[j] = onset
        if not conv.all():
            warnings.warn(f"modal-pk: the p-k iteration did not converge at "
                          f"{int((~conv).sum())} (speed, mode) points", RuntimeWarning,
                          stacklevel=2)
        if onsets:
            j = min(onsets, key=lambda k: onsets[k][0])
            Uc, lc = onsets[j]
            critical = {"status": "flutter", "wind_speed": Uc,
                        "frequency": lc.imag / (2 * np.pi), "mode": j + 1}
        else:
            critical = {"status": "no-flutter",
                        "reason": f"no mode became unstable between {U[0]:g} and "
                                  f"{U[-1]:g} m/s"}
        return make_result(
            solver=self.name, wind_speed=U, modes=list(range(1, m + 1)),
            labels=list(problem.modes.labels[:m]),
            natural_frequency=problem.modes.frequencies[:m], eigenvalue=lam,
            width=problem.width, converged=conv, n_iterations=nit, critical=critical,
            options={"modes": int(m), "tol": tol, "max_iter": max_iter},
            model=problem.metadata())

    @staticmethod
    def _onset(model, U, lam, conv, states, tol, max_iter):
        """(U_cr, lambda) where Re(lambda) of one mode first becomes positive."""
        for i in range(len(U) - 1):
            ok = conv[i] and conv[i + 1] and lam[i].imag > 0 and lam[i + 1].imag > 0
            if not (ok and lam[i].real <= 0 < lam[i + 1].real - 1e-12 * abs(lam[i + 1])):
                continue
            start = states[i]

            def g(u):
                return pk_step(model, u, *start, tol, max_iter)[0].real

            lo = float(U[i])
            if lam[i].real == 0.0:      # neutral at U[i] (e.g. undamped at U = 0)
                lo += 1e-6 * (U[i + 1] - U[i])
                if g(lo) > 0:
                    return lo, pk_step(model, lo, *start, tol, max_iter)[0]
            Uc = brentq(g, lo, float(U[i + 1]), xtol=1e-9 * float(U[i + 1]), rtol=1e-12)
            log.debug("modal-pk onset of a mode at %.6g m/s", Uc)
            return Uc, pk_step(model, Uc, *start, tol, max_iter)[0]
        return None
