"""``two-mode``: the classical two-degree-of-freedom Theodorsen flutter solution.

Independent of the flutter-derivative and matrix layers: the lift and
moment per unit length come straight from Theodorsen's theory (elastic axis
at mid-chord, half chord b = B/2, h down, alpha nose-up, k = b w / U)::

    L_up = pi rho b^2 (h'' + U a') + 2 pi rho U b C(k) (h' + U a + b/2 a')
    M    = pi rho b^2 (-U b/2 a' - b^2/8 a'') + pi rho U b^2 C(k) (h' + U a + b/2 a')

projected on the fundamental vertical mode (h = phi_h q_h) and torsional mode
(alpha = phi_a q_a) of the model, whose generalised masses are 1 (mass-
normalised modes) and stiffnesses w_h^2, w_a^2.  With U = b w / k every
force is ``w^2 Q(k) q``::

    Q = pi rho b^2 [[(1 - 2iC/k) G_hh,      -b (i/k + 2C/k^2 + iC/k) G_ha],
                    [i b C/k G_ah,  b^2 (1/8 - i/(2k) + C/k^2 + iC/(2k)) G_aa]]

with the coupling integrals ``G_hh = int phi_h^2``, ``G_ha = int phi_h phi_a``,
``G_aa = int phi_a^2`` over the deck.  The flutter condition, a real w for
which ``det(Kg + i w Cg - w^2 (I + Q)) = 0``, is found by the K-search of
:mod:`.ksearch` (the exact determinant solution of Theodorsen and Bleich).
Selberg's and Van der Put's estimates are reported beside it.
"""
from __future__ import annotations

import numpy as np

from ...aero.theodorsen import theodorsen_function
from ..base import Solver, register
from ..estimates import estimates, fundamental_pair
from .ksearch import ReducedModel
from ..common import ksearch_dataset, prepare_speeds


def deck_shapes(problem, j):
    """(h, alpha) of natural mode j (0-based) at the aerodynamic stations (the
    deck nodes of a frame), and the stations' tributary lengths."""
    st = problem.aero.stations
    x = st.motion(problem.modes.shapes[:, j])
    return x[:, 0], x[:, 2], st.tributary


def coupling_integrals(problem, v, t):
    """G_hh, G_ha, G_aa of vertical mode v and torsional mode t (0-based)."""
    hv, _, w = deck_shapes(problem, v)
    _, at, _ = deck_shapes(problem, t)
    return float(w @ hv**2), float(w @ (hv * at)), float(w @ at**2)


def theodorsen_model(problem, v, t, approximation="exact") -> ReducedModel:
    """The 2-DOF ReducedModel of modes v (vertical) and t (torsional)."""
    rho = problem.air_density
    B = problem.width
    b = B / 2
    Ghh, Gha, Gaa = coupling_integrals(problem, v, t)
    wv, wt = problem.modes.omega[[v, t]]

    def aero(K):
        k = K / 2
        C = complex(theodorsen_function(k, approximation))
        q = np.pi * rho * b**2
        Q = q * np.array([
            [(1 - 2j * C / k) * Ghh, -b * (1j / k + 2 * C / k**2 + 1j * C / k) * Gha],
            [1j * b * C / k * Gha, b**2 * (1 / 8 - 0.5j / k + C / k**2 + 0.5j * C / k) * Gaa]])
        return Q.real, Q.imag

    d = problem.damping
    return ReducedModel(Mg=np.eye(2), Kg=np.diag([wv**2, wt**2]), aero=aero, width=B,
                        alpha=0.0 if d is None else d.alpha,
                        beta=0.0 if d is None else d.beta,
                        modified=d is not None and d.form == "modified")


def uniform_beam_closed_form(span, width, EI, GJ, mass, mass_moment, air_density,
                             wind_speeds=(0.0, 300.0), damping=None, n=1,
                             approximation="exact"):
    """Exact two-mode flutter of a simply supported uniform beam (continuum).

    Modes ``sin(n pi x / L)`` in bending and torsion, natural frequencies
    ``w_h = (n pi / L)^2 sqrt(EI/m)`` and ``w_a = (n pi / L) sqrt(GJ/I_m)``,
    all coupling integrals L/2.  This is the "exact solution" of the paper's
    Table 2, free of any discretisation.

    Returns
    -------
    dict with ``wind_speed`` (m/s), ``frequency`` (Hz), ``omega_h``, ``omega_a``
    (rad/s); NaN speed if no flutter in ``wind_speeds``.
    """
    from .ksearch import ksearch_sweep
    L = float(span)
    wh = (n * np.pi / L) ** 2 * np.sqrt(EI / mass)
    wa = (n * np.pi / L) * np.sqrt(GJ / mass_moment)
    G = L / 2
    b = width / 2
    # mass-normalised generalised coordinates (h, alpha scaled by
    # 1/sqrt(m G), 1/sqrt(I_m G)), as the solvers' modal models: in raw
    # (m, rad) coordinates the generalised masses (1e7-1e11) make the
    # K-search's companion pencil so badly scaled that its QZ eigenvalues
    # can be wrong (a 153 m wide deck gave a spurious onset at 978 m/s for
    # the true 1014 m/s)
    T = np.diag([1 / np.sqrt(mass * G), 1 / np.sqrt(mass_moment * G)])

    def aero(K):
        k = K / 2
        C = complex(theodorsen_function(k, approximation))
        q = np.pi * air_density * b**2 * G
        Q = q * np.array([
            [1 - 2j * C / k, -b * (1j / k + 2 * C / k**2 + 1j * C / k)],
            [1j * b * C / k, b**2 * (1 / 8 - 0.5j / k + C / k**2 + 0.5j * C / k)]])
        Q = T @ Q @ T
        return Q.real, Q.imag

    alpha, beta = (0.0, 0.0) if damping is None else damping
    model = ReducedModel(Mg=np.eye(2), Kg=np.diag([wh**2, wa**2]), aero=aero, width=width,
                         alpha=alpha, beta=beta)
    _, _, onsets = ksearch_sweep(model, np.asarray(wind_speeds, float))
    if not onsets:
        return {"wind_speed": float("nan"), "frequency": float("nan"),
                "omega_h": wh, "omega_a": wa}
    Uc, wc = min(onsets.values())
    return {"wind_speed": Uc, "frequency": wc / (2 * np.pi), "omega_h": wh, "omega_a": wa}


@register
class TwoModeSolver(Solver):
    """Exact two-degree-of-freedom Theodorsen flutter determinant."""

    name = "two-mode"
    description = ("classical Theodorsen 2-DOF determinant on the fundamental vertical "
                   "and torsional modes; Selberg and Van der Put estimates")
    basis = "modal"
    max_modes = 2

    def solve(self, problem, *, wind_speeds=None, modes=None, approximation="exact", n_k=300):
        """Two-mode flutter solution.

        Parameters
        ----------
        problem : FlutterProblem
        wind_speeds : array_like, shape (n,), m s-1, optional
        modes : (int, int), optional
            1-based (vertical, torsional) natural modes; default: the first
            torsional mode and the first vertical mode of the same symmetry.
        approximation : {'exact', 'jones'}
            Theodorsen's function, exact or R.T. Jones's approximation.
        n_k : int
            Points of the reduced-frequency grid.
        """
        if modes is None:
            pair = fundamental_pair(problem.modes)
            if pair is None:
                raise ValueError("the model has no vertical and torsional modes among its "
                                 f"natural modes ({', '.join(problem.modes.labels)}); "
                                 "name them with modes=(v, t)")
        else:
            if len(modes) != 2:
                raise ValueError(f"modes must be a pair (vertical, torsional), got {modes!r}")
            pair = tuple(int(m) - 1 for m in modes)
            if min(pair) < 0 or max(pair) >= problem.modes.n_modes or pair[0] == pair[1]:
                raise ValueError(f"modes must be two distinct numbers in 1..{problem.modes.n_modes}")
        v, t = pair
        U = prepare_speeds(problem, wind_speeds)
        model = theodorsen_model(problem, v, t, approximation)
        Phi = problem.modes.shapes[:, [v, t]]
        Ghh, Gha, Gaa = coupling_integrals(problem, v, t)
        options = {"modes": f"{v + 1},{t + 1}", "approximation": approximation, "n_k": n_k,
                   "coupling_ratio": Gha / np.sqrt(Ghh * Gaa)}
        ds = ksearch_dataset(problem, self.name, model, Phi, [v + 1, t + 1],
                             [problem.modes.labels[v], problem.modes.labels[t]],
                             problem.modes.frequencies[[v, t]], U, options, n_k)
        est = estimates(problem)
        ds.attrs.update({"estimate_selberg": est["selberg"],
                         "estimate_van_der_put": est["van_der_put"],
                         "estimate_van_der_put_as_printed": est["van_der_put_as_printed"]})
        return ds
