"""The reduced-frequency template: search over K = B w / U on a small model.

At fixed K = B w / U the flutter derivatives are fixed and every
self-excited term scales with w^2, so a reduced model (a few modal
coordinates) needs one dense eigen-solve per K and no iteration
(:mod:`.frequency.ksearch`).  :class:`ReducedFrequencySolver` owns the
K-search: branch tracking over the K grid, the first onset of every branch
(with dips of its damping between grid points refined), the per-speed table
(skipped with ``critical_only=True``) and the result.  A subclass provides
one hook:

``_reduced_model(ctx, job) -> Reduced``
    The :class:`~.frequency.ksearch.ReducedModel` and the map from its
    coordinates to the physical DOFs (for energy shares and shapes).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Outcome, Solver
from .energy import energy_shares
from .frequency.ksearch import ReducedModel, k_grid, ksearch_onsets, ksearch_table, track_branches


#: critical-only results: the critical branch at U_cr (1 -+ this) and at U_cr
CRITICAL_BRACKET = 0.02


@dataclass
class Reduced:
    """A reduced model and what its coordinates mean.

    ``Phi`` (N, m): physical shape of each coordinate (None: no shapes);
    ``positions``: the coordinate each result column starts from;
    ``n_k``: points of the K grid; ``energy``: ``fn(V)``, the deck energy
    shares of coordinate vectors (None: :func:`~.energy.energy_shares` of ``Phi``).
    """

    model: ReducedModel
    Phi: np.ndarray | None
    positions: list
    n_k: int = 300
    energy: object = None


@dataclass(frozen=True)
class _Onset:
    U: float
    lam: complex
    vec: np.ndarray | None = None


class ReducedFrequencySolver(Solver):
    """Template of K-search solvers (see the module docstring)."""

    basis = "modal"

    def _reduced_model(self, ctx, job) -> Reduced:  # pragma: no cover - abstract
        raise NotImplementedError

    @classmethod
    def supports_critical_only(cls) -> bool:
        return True

    def _compute(self, ctx, job) -> Outcome:
        red = self._reduced_model(ctx, job)
        U = job.wind_speeds
        branches = track_branches(red.model, k_grid(red.model, U, red.n_k), red.positions)
        onsets = {c: _Onset(Uc, complex(0.0, wc), q)
                  for c, (Uc, wc, q) in ksearch_onsets(red.model, branches, U).items()}
        columns = list(job.modes)
        method = "K-search: onset where Im(w) of a branch changes sign, by root finding in K"
        if job.critical_only:
            method = "K-search (critical only: no per-speed table)"
            if onsets:       # the critical branch below, at and above its onset
                c = min(onsets, key=lambda k: onsets[k].U)
                Uc = onsets[c].U
                U = Uc * np.array([1 - CRITICAL_BRACKET, 1.0, 1 + CRITICAL_BRACKET])
                branches, columns, onsets = [branches[c]], [columns[c]], {0: onsets[c]}
            else:
                U = U[[0, -1]]
        lam, vecs, n_fallback = ksearch_table(red.model, branches, U)
        if job.critical_only and onsets:
            lam[1, 0] = onsets[0].lam        # the onset itself: real frequency, zero damping
        energy = None
        if red.Phi is not None:
            fn = red.energy or energy_shares(job.problem.system, red.Phi)
            energy = np.full(lam.shape + (4,), np.nan)
            for c in range(lam.shape[1]):
                have = [i for i in range(len(U)) if vecs[i][c] is not None]
                if have:
                    energy[have, c] = fn(np.column_stack([vecs[i][c] for i in have]))
        out = Outcome(U, columns, lam, onsets, converged=np.isfinite(lam), energy=energy,
                      method=method)
        out.attrs["note"] = ("off the critical point, eigenvalues are the k-method's "
                             "lambda = i w at U = B Re(w) / K")
        out.attrs["table_fallbacks"] = int(n_fallback)
        return out

    def _confirm(self, ctx, job, candidate):
        """A candidate of the enlarged basis is this method's own answer on a
        larger basis: adopt it (default modes only; see the template)."""
        return _Onset(candidate.U, candidate.lam, candidate.q)
