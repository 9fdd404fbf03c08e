"""The reduced-frequency template: search over K = B w / U on a small model.

At fixed K = B w / U the flutter derivatives are fixed and every
self-excited term scales with w^2, so a reduced model (a few modal
coordinates) needs one dense eigen-solve per K and no iteration
(:mod:`.frequency.ksearch`).  :class:`ReducedFrequencySolver` owns the
K-search: branch tracking over the K grid, the first onset of every branch
(with dips of its damping between grid points refined), the per-speed table
and the result.  The table holds the physical p-k eigenvalue of every branch
at every speed (:mod:`.frequency.pk`, continued from still air along the
speeds); the K-method's value there (``lambda = i w`` at ``U = B Re(w) / K``,
the search function) is kept as ``k_method_damping``.  With
``critical_only=True`` the table has the critical branch at U_cr (1 -+
:data:`CRITICAL_BRACKET`) and at U_cr only, each point from the K-search's
pair.  A subclass provides one hook:

``_ksearch_setup(ctx, job) -> KSearchSetup``
    The :class:`~.frequency.ksearch.GeneralizedModel` and the map from its
    coordinates to the physical DOFs (for energy shares and shapes).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Outcome, Solver
from .energy import energy_shares
from .frequency.ksearch import (GeneralizedModel, branches_at_speeds, k_grid, ksearch_onsets,
                                ksearch_at_speeds, track_branches)
from .frequency.residual import continue_branches
from .frequency.pk import pk_eigenpairs


#: critical-only results: the critical branch at U_cr (1 -+ this) and at U_cr
CRITICAL_BRACKET = 0.02
#: least Eq. (15) correlation of a p-k point with the previous speed (a context
#: without ``opts.min_correlation``)
PK_MIN_CORRELATION = 0.9
#: what the table's damping_ratio is
PK_KIND = ("p-k: physical in-wind eigenvalue (the derivatives read at the response "
           "frequency), Newton continuation over the wind speeds after the K-search")
K_METHOD_ATTRS = {
    "units": "1", "long_name": "K-method damping",
    "comment": "Im(w) / |w| of the K-search branch's complex frequency w at U = B Re(w) / K: "
               "the artificial damping that harmonic motion at that reduced frequency K "
               "needs (the K-method's search function, positive: decaying); it equals the "
               "physical damping ratio only where it is zero, at the flutter point. NaN "
               "where the branch does not reach the speed."}


def _zeta(lam):
    """-Re(lambda) / |lambda| (NaN where lambda is)."""
    mag = np.abs(lam)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(mag > 0, -lam.real / mag, np.nan)


@dataclass
class KSearchSetup:
    """A reduced model and what its coordinates mean.

    ``Phi`` (N, m): physical shape of each coordinate (None: no shapes);
    ``positions``: the coordinate each result column starts from;
    ``n_k``: points of the K grid; ``energy``: ``fn(V)``, the deck energy
    shares of coordinate vectors (None: :func:`~.energy.energy_shares` of ``Phi``).
    """

    model: GeneralizedModel
    Phi: np.ndarray | None
    positions: list
    n_k: int = 300
    energy: object = None
    #: optional GeneralizedModel of the leading coordinates (the natural modes of a
    #: residual-corrected basis): the branches are tracked on it and continued
    #: into ``model`` by Newton's method (:func:`.frequency.residual.continue_branches`)
    sub: GeneralizedModel | None = None


@dataclass(frozen=True)
class _Onset:
    U: float
    lam: complex
    vec: np.ndarray | None = None


class ReducedFrequencySolver(Solver):
    """Template of K-search solvers (see the module docstring)."""

    basis = "modal"

    def _ksearch_setup(self, ctx, job) -> KSearchSetup:
        """The hook (module docstring).  A subclass that still defines the old
        name ``_reduced_model`` is called through it, with a DeprecationWarning."""
        old = getattr(self, "_reduced_model", None)
        if old is None:
            raise NotImplementedError(f"{type(self).__name__} must define "
                                      f"_ksearch_setup(ctx, job)")
        import warnings
        warnings.warn(f"{type(self).__name__}._reduced_model is deprecated; name the hook "
                      f"_ksearch_setup", DeprecationWarning, stacklevel=2)
        return old(ctx, job)

    @classmethod
    def supports_critical_only(cls) -> bool:
        return True

    def _compute(self, ctx, job) -> Outcome:
        red = self._ksearch_setup(ctx, job)
        U = job.wind_speeds
        K_grid = k_grid(red.model, U, red.n_k)
        n_dense = None
        if red.sub is None:
            branches = track_branches(red.model, K_grid, red.positions)
        else:
            branches, n_dense = continue_branches(
                red.model, track_branches(red.sub, K_grid, red.positions), top=float(U.max()))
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
        lam_k, vecs_k, n_fallback = ksearch_at_speeds(red.model, branches, U)
        table = self._pk(ctx, red, branches, U, lam_k, vecs_k, continuation=not job.critical_only)
        lam, status = table.lam, table.status
        vecs = [[table.Q[i, c] if status[i, c] == "ok" else None for c in range(lam.shape[1])]
                for i in range(len(U))]
        if job.critical_only and onsets:
            # the onset itself: real frequency, zero damping (the p-k point there too)
            lam[1, 0], status[1, 0] = onsets[0].lam, "ok"
            if onsets[0].vec is not None:
                vecs[1][0] = onsets[0].vec
        energy = None
        if red.Phi is not None:
            fn = red.energy or energy_shares(job.problem.system, red.Phi)
            energy = np.full(lam.shape + (4,), np.nan)
            for c in range(lam.shape[1]):
                have = [i for i in range(len(U)) if vecs[i][c] is not None]
                if have:
                    energy[have, c] = fn(np.column_stack([vecs[i][c] for i in have]))
        out = Outcome(U, columns, lam, onsets, converged=status == "ok",
                      n_iterations=table.n_iter, energy=energy, method=method,
                      status=status, damping_kind=PK_KIND)
        out.variables["k_method_damping"] = (("wind_speed", "mode"), _zeta(lam_k),
                                             K_METHOD_ATTRS)
        out.attrs["note"] = ("frequency, damping_ratio and eigenvalue are the p-k eigenvalue "
                             "at each speed (Newton continuation after the K-search); the "
                             "K-method's search function is k_method_damping")
        out.attrs["table_fallbacks"] = int(n_fallback)
        out.attrs["pk_retries"] = int(table.n_retries)
        out.attrs["ksearch_k_grid"] = k_grid_text(K_grid, red.n_k, red.model.width)
        if n_dense is not None:
            out.attrs["continuation_dense_solves"] = int(n_dense)
        return out

    def _pk(self, ctx, red, branches, U, lam_k, vecs_k, continuation=True):
        """The p-k table of the branches (:func:`.frequency.pk.pk_eigenpairs`)."""
        model = red.model
        m = model.Mg.shape[0]
        Qk = np.full(lam_k.shape + (m,), np.nan + 0j)
        for i, row in enumerate(vecs_k):
            for c, v in enumerate(row):
                if v is not None:
                    Qk[i, c] = v
        w0, Q0, _ = branches_at_speeds(model, branches, np.array([0.0]))
        opts = getattr(ctx, "opts", None)
        corr = getattr(opts, "min_correlation", PK_MIN_CORRELATION)
        return pk_eigenpairs(model, (1j * w0[0], Q0[0]), U, lam_k, Qk, continuation=continuation,
                             min_correlation=corr)

    def _confirm(self, ctx, job, candidate):
        """A candidate of the enlarged basis is this method's own answer on a
        larger basis: adopt it (default modes only; see the template)."""
        return _Onset(candidate.U, candidate.lam, candidate.q)


def k_grid_text(K_grid, n_k, width):
    """What the K-search's grid covered, for the result (``ksearch_k_grid``):
    its points, reduced frequencies and reduced velocities ``U / (f B) = 2 pi
    / K``, and the points added towards low speeds where a branch grew at the
    grid's first K (:func:`.frequency.branches.stable_start`)."""
    K = np.asarray(K_grid, float)
    text = (f"{len(K)} reduced frequencies K = B w / U from {K[0]:.4g} to {K[-1]:.4g} "
            f"(U/(fB) {2 * np.pi / K[0]:.3g} to {2 * np.pi / K[-1]:.3g}), log-spaced")
    extra = len(K) - int(n_k)
    if extra > 0:
        text += (f"; {extra} of them added above K = {K[extra]:.4g} (towards low speeds): a "
                 f"branch was still growing at the default grid's first K")
    return text

