"""Newton's method on ``T(lambda; U, w) x = 0`` with a normalisation.

Two square nonlinear systems share one solver.  Both have the unknowns
``x`` (complex N-vector) and two real parameters ``p = (p1, p2)``, and the
equations ``T x = 0``, ``c^H x = 1`` (2N + 2 real equations):

- ``eigen`` (a damped eigenpair at a fixed wind speed U, consistent with
  its own frequency, i.e. the converged frequency iteration of the paper's
  steps 4-5): ``p = (sigma, w)``, ``lambda = sigma + i w``, the aeroelastic
  matrices at (U, w);
- ``flutter`` (the critical point): ``p = (U, w)``, ``lambda = i w``.

A Newton step needs ``T^-1`` applied to the two Jacobian columns
``dT/dp1 x`` and ``dT/dp2 x`` and to the residual ``r = T x``; with
``u_k = T^-1 dT/dp_k x`` the bordered system reduces to a real 2 x 2 system
for ``dp`` (block elimination on the bordered Jacobian
``[T, J1, J2; c^H, 0, 0]``).  One sparse LU serves several steps: after the
first step at a factorisation the iteration continues as a chord method
(once the Newton step is small; one back-substitution per step, the
Jacobian frozen), and the pencil is factorised again only when the
contraction rate of the steps gets worse than :data:`REFACTOR_RATE`.  From a
close start (the previous wind speed, the modal estimate) that is one or two
LUs per solve.

Accuracy on fine meshes.  Every step uses the *computed* residual
``r = T x`` (also right after a factorisation, where ``T^-1 T x = x`` would
save a column): the iteration is then an iterative refinement whose
accuracy is set by the residual, not by the LU.  The LU's backward error
grows with K's conditioning, ``(L/h)^4`` for a beam of elements of length h;
a step that trusted it moved the flutter speed by 1e-6 relative on a
3000 m deck with 3 m elements, every time the pencil was factorised again,
so the iteration never converged.  The residual's ``K x`` is formed in
extended precision (:meth:`.pencil.Pencil.products`).

Stopping.  Convergence is judged on the step size (relative to |lambda|,
or to U and w) against ``max(tol, FLOOR_FACTOR * floor)``, where ``floor``
is the step that the residual's own round-off
(:meth:`.pencil.Pencil.residual_noise`) would cause, measured at every new
Jacobian with one more back-substitution: the tolerance follows the model's
round-off floor rather than an absolute number.  ``reason`` says ``'step'``
(below ``tol``) or ``'floor'`` (below the floor bound, above ``tol``).  The
first residual is always precise; where the double-precision floor is far
below ``tol`` (:data:`DOUBLE_MARGIN`) the rest use double precision.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: chord steps whose size shrinks by less than this factor trigger a new LU
REFACTOR_RATE = 0.2
#: chord steps follow a Newton step only once its relative size is below this
CHORD_START = 0.02
#: a step below this multiple of the measured round-off floor counts as converged
FLOOR_FACTOR = 10.0
#: double-precision residuals are used once their floor (x FLOOR_FACTOR) is below
#: this fraction of the tolerance
DOUBLE_MARGIN = 0.1
#: largest relative change of lambda (or of U, w) allowed in one step
MAX_STEP = 0.25


@dataclass
class NewtonResult:
    """Outcome of :func:`newton`."""

    lam: complex
    U: float
    omega: float
    x: np.ndarray
    converged: bool
    n_iter: int
    n_factor: int
    step: float
    reason: str = ""
    #: the last LU used (reusable by a nearby solve)
    factor: object = field(default=None, repr=False)
    #: relative step that the residual's round-off alone causes (measured)
    floor: float = 0.0

    @property
    def damping_ratio(self) -> float:
        a = abs(self.lam)
        return -self.lam.real / a if a > 0 else 0.0


def _params(kind, p, U_fixed):
    """(lambda, U, w) from the two real parameters."""
    if kind == "eigen":
        return complex(p[0], p[1]), U_fixed, p[1]
    return complex(0.0, p[1]), p[0], p[1]


def _columns(pencil, prods, kind, lam, U, omega, residual_only=False):
    """Residual ``T x`` and the Jacobian columns ``dT/dp1 x``, ``dT/dp2 x``."""
    if residual_only:
        return pencil.apply(prods, lam, U, omega, which=("T",))["T"], None, None
    if kind == "eigen":
        if U == 0.0:
            v = pencil.apply(prods, lam, U, omega, which=("T", "lam"))
            return v["T"], v["lam"], 1j * v["lam"]
        v = pencil.apply(prods, lam, U, omega, which=("T", "lam", "omega"))
        return v["T"], v["lam"], 1j * v["lam"] + v["omega"]
    v = pencil.apply(prods, lam, U, omega, which=("T", "lam", "omega", "U"))
    return v["T"], v["U"], 1j * v["lam"] + v["omega"]


def newton(pencil, kind, x0, p0, *, U=None, tol=1e-10, max_iter=30, c=None,
           min_omega=0.0, factor=None, max_factor=8):
    """Solve the ``eigen`` or ``flutter`` system from a start ``(x0, p0)``.

    Parameters
    ----------
    pencil : Pencil
    kind : {'eigen', 'flutter'}
    x0 : complex ndarray, shape (N,)
        Start vector (need not be normalised).
    p0 : (float, float)
        ``(Re lambda, w)`` for ``eigen`` (s-1, rad/s); ``(U, w)`` for
        ``flutter`` (m/s, rad/s).
    U : float, m/s
        Wind speed of an ``eigen`` solve.
    tol : float
        Relative step size at which the iteration has converged.
    max_iter : int
        Newton and chord steps allowed.
    c : complex ndarray, shape (N,), optional
        Normalisation ``c^H x = 1`` (default: ``x0 / ||x0||^2``).
    min_omega : float, rad/s
        An iterate with ``w <= min_omega`` stops the iteration (``reason``
        ``'omega->0'``: the branch has no oscillating solution, e.g. it is
        overdamped).
    factor : Factor, optional
        An LU of the pencil at a nearby point to start the chord steps with
        (e.g. from the previous solve); a new one is made when it converges
        too slowly.
    max_factor : int
        Factorisations allowed before giving up (``reason`` ``'slow'``).

    Returns
    -------
    NewtonResult
        ``reason`` is ``'step'`` (step below ``tol``), ``'floor'`` (step
        below :data:`FLOOR_FACTOR` times the measured round-off floor
        ``floor``, which is above ``tol``), or why it failed: ``'omega->0'``,
        ``'singular'``, ``'slow'``, ``'max_iter'``.  Its ``factor`` is the
        last LU (for reuse).
    """
    if kind not in ("eigen", "flutter"):
        raise ValueError(f"kind must be 'eigen' or 'flutter', got {kind!r}")
    x = np.asarray(x0, complex)
    c = x / np.vdot(x, x).real if c is None else np.asarray(c, complex)
    x = x / np.vdot(c, x)
    p = np.array(p0, float)
    Uf = None if U is None else float(U)
    F = factor
    new_epoch = True       # Jacobian columns to (re)compute with F
    fresh = False          # F was made at the current iterate
    prev_eta = eta = np.inf
    floor = 0.0
    precise = True         # residual products in extended precision (see pencil)
    n_factor = 0

    def result(ok, it, reason):
        lam_, U_, om_ = _params(kind, p, Uf)
        return NewtonResult(lam_, U_, om_, x, ok, it, n_factor, eta, reason, F, floor)

    def relative(dp, lam, Ut, om):
        scale = (np.array([abs(lam), abs(lam)]) if kind == "eigen"
                 else np.array([abs(Ut), abs(om)]))
        return float(np.max(np.abs(dp) / scale))

    for it in range(1, max_iter + 1):
        lam, Ut, om = _params(kind, p, Uf)
        if om <= min_omega or (kind == "flutter" and Ut <= 0):
            return result(False, it - 1, "omega->0")
        if F is None:
            if n_factor >= max_factor:
                return result(False, it - 1, "slow")
            F = pencil.factor(lam, Ut, om)
            n_factor += 1
            fresh = new_epoch = True
        prods = pencil.products(x, precise=precise)
        r, J1, J2 = _columns(pencil, prods, kind, lam, Ut, om, residual_only=not new_epoch)
        if new_epoch:
            cols = [J1, J2, r, pencil.residual_noise(prods, lam, precise)]
            if precise:
                cols.append(pencil.residual_noise(prods, lam, False))
            u = F.solve(np.column_stack(cols))
            u1, u2, w = u[:, 0], u[:, 1], u[:, 2]
            a1, a2 = np.vdot(c, u1), np.vdot(c, u2)
            A = np.array([[a1.real, a2.real], [a1.imag, a2.imag]])
            try:
                floors = [relative(np.linalg.solve(A, [g.real, g.imag]), lam, Ut, om)
                          for g in np.conj(c) @ u[:, 3:]]
            except np.linalg.LinAlgError:
                return result(False, it, "singular")
            floor = floors[0]
            if precise and FLOOR_FACTOR * floors[1] < DOUBLE_MARGIN * tol:
                precise = False      # double precision resolves tol: cheaper products
                floor = floors[1]
            new_epoch = False
        else:
            w = F.solve(r)
        g = -np.vdot(c, w)
        dp = np.linalg.solve(A, np.array([g.real, g.imag]))
        dx = -w - u1 * dp[0] - u2 * dp[1]
        eta = relative(dp, lam, Ut, om)
        t = min(1.0, MAX_STEP / eta) if eta > 0 else 1.0
        p = p + t * dp
        x = x + t * dx
        x = x / np.vdot(c, x)
        if eta <= tol:
            return result(True, it, "step")
        if eta <= FLOOR_FACTOR * floor:
            return result(True, it, "floor")
        rate = eta / prev_eta
        if (fresh and eta > CHORD_START) or (not fresh and rate > REFACTOR_RATE):
            F = None          # far from the solution, or slow chord steps: refactorise
        fresh = False
        prev_eta = eta
    return result(False, max_iter, "max_iter")
