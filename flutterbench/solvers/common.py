"""Pieces shared by the tracking solvers: mode selection, energy, Dataset."""
from __future__ import annotations

import numpy as np

from ..results import make_result
from ..structure.modes import deck_energy, deck_energy_matrices
from .base import check_wind_speeds
from .estimates import default_wind_speeds, estimates
from .frequency.ksearch import branch_onsets, branch_table, k_grid, track_branches


def select_modes(problem, modes, limit=None):
    """0-based indices of the modes to track (default: all natural modes)."""
    n = problem.modes.n_modes if limit is None else min(limit, problem.modes.n_modes)
    if modes is None:
        return list(range(n))
    if isinstance(modes, (int, np.integer)):
        if not 1 <= modes <= n:
            raise ValueError(f"modes must be between 1 and {n}, got {modes}")
        return list(range(int(modes)))
    idx = sorted(set(int(m) for m in modes))
    if not idx or idx[0] < 1 or idx[-1] > n:
        raise ValueError(f"mode numbers must be between 1 and {n}, got {list(modes)}")
    return [i - 1 for i in idx]


def prepare_speeds(problem, wind_speeds):
    if wind_speeds is None:
        return default_wind_speeds(problem)
    return check_wind_speeds(wind_speeds)


def energy_function(problem, basis):
    """``fn(V)``: deck energy shares (k, 4) of k shapes V (dim, k) of the basis
    (or (4,) for one shape (dim,))."""
    def fn(vec):
        v = np.asarray(vec)
        x = np.abs(basis.physical(v))
        share, _ = deck_energy(problem.system, x[:, None] if v.ndim == 1 else x)
        return share[0] if v.ndim == 1 else share
    return fn


def critical_from_onsets(onsets, mode_indices, wind_speeds):
    """The lowest onset among the tracked modes, as the result's ``critical``."""
    if not onsets:
        return {"status": "no-flutter",
                "reason": f"no tracked mode became unstable between "
                          f"{wind_speeds[0]:g} and {wind_speeds[-1]:g} m/s"}
    c = min(onsets, key=lambda k: onsets[k].U)
    s = onsets[c]
    return {"status": "flutter", "wind_speed": s.U, "frequency": s.lam.imag / (2 * np.pi),
            "mode": mode_indices[c] + 1}


def sweep_dataset(problem, solver, sw, mode_indices, critical, options):
    modes = problem.modes
    attrs = {f"problem_{k}": v for k, v in problem.describe().items()}
    est = estimates(problem)
    attrs.update({"estimate_selberg": est["selberg"],
                  "estimate_van_der_put": est["van_der_put"]})
    ds = make_result(
        solver=solver, wind_speed=sw.wind_speed, modes=[i + 1 for i in mode_indices],
        labels=[modes.labels[i] for i in mode_indices],
        natural_frequency=modes.frequencies[mode_indices], eigenvalue=sw.lam,
        width=problem.width, converged=sw.converged, n_iterations=sw.n_iter,
        correlation=sw.corr, energy_share=sw.energy, critical=critical, options=options,
        model=problem.metadata(), extra_attrs=attrs)
    if sw.overdamped is not None:
        ds["overdamped"] = (("wind_speed", "mode"), np.asarray(sw.overdamped, bool),
                            {"units": "1", "long_name": "branch overdamped (no oscillating "
                             "solution, w -> 0; eigenvalue NaN, not tracked further)"})
    return ds


def modal_energy_shares(E, Q):
    """Deck energy shares ``q^H E_c q / sum_c`` of modal vectors.

    E : (4, m, m) from :func:`~flutterbench.structure.modes.deck_energy_matrices`;
    Q : complex (..., m).  Returns (..., 4); NaN where Q is.
    """
    e = np.einsum("...i,cij,...j->...c", np.conj(Q), E, Q).real
    tot = e.sum(axis=-1, keepdims=True)
    return e / np.where(tot > 0, tot, 1.0)


#: critical-only K-search results: bracketing speeds at U_cr (1 -+ this)
CRITICAL_BRACKET = 0.02


def ksearch_dataset(problem, solver, model, Phi, mode_numbers, labels, nat_freq, U,
                    options, n_k=300, critical_only=False):
    """Run the K-search on a reduced model and package the result.

    ``critical_only``: no per-speed table; with flutter, the Dataset holds
    the critical branch at ``U_cr (1 -+ CRITICAL_BRACKET)`` and at the
    critical point (as ``full-order --critical-only``), without, every branch
    at the two ends of the range.
    """
    branches = track_branches(model, k_grid(model, U, n_k), range(model.Mg.shape[0]))
    onsets = branch_onsets(model, branches, U)
    if onsets:
        j = min(onsets, key=lambda k: onsets[k][0])
        Uc, wc = onsets[j]
        crit = {"status": "flutter", "wind_speed": Uc, "frequency": wc / (2 * np.pi),
                "mode": mode_numbers[j]}
    else:
        crit = {"status": "no-flutter",
                "reason": f"no branch became unstable between {U[0]:g} and {U[-1]:g} m/s"}
    if critical_only and onsets:
        U = np.array([Uc * (1 - CRITICAL_BRACKET), Uc, Uc * (1 + CRITICAL_BRACKET)])
        branches, mode_numbers = [branches[j]], [mode_numbers[j]]
        labels, nat_freq = [labels[j]], np.asarray(nat_freq)[[j]]
    elif critical_only:
        U = np.array([U[0], U[-1]])
    w, Q, n_fb = branch_table(model, branches, U)
    if critical_only and onsets:
        w[1, 0] = wc          # the onset itself: real frequency, zero damping
    options = dict(options, table_fallbacks=int(n_fb))
    lam = 1j * w
    energy = modal_energy_shares(deck_energy_matrices(problem.system, Phi), Q)
    attrs = {f"problem_{k}": v for k, v in problem.describe().items()}
    est = estimates(problem)
    attrs.update({"estimate_selberg": est["selberg"], "estimate_van_der_put": est["van_der_put"],
                  "note": "off the critical point, eigenvalues are the k-method's "
                          "lambda = i w at U = B Re(w) / K"})
    return make_result(solver=solver, wind_speed=U, modes=mode_numbers, labels=labels,
                       natural_frequency=nat_freq, eigenvalue=lam, width=problem.width,
                       converged=np.isfinite(lam), energy_share=energy, critical=crit,
                       options=options, model=problem.metadata(), extra_attrs=attrs)
