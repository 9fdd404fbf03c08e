"""The critical point alone (``full-order`` with ``critical_only=True``).

A user who needs only the critical flutter speed pays only for it:

1. **Modal estimate.**  The K-search of :mod:`.ksearch` on the problem's
   natural modes predicts the onset (U, w, shape) of every tracked branch,
   at a cost independent of the size of the model.
2. **Flutter point.**  Newton's method on ``T(i w; U, w) x = 0``, ``c^H x = 1``
   in full order (:mod:`.newton`), started from the estimate of every
   candidate: each branch whose predicted onset lies within
   :data:`CANDIDATE_MARGIN` of the lowest one.  The lowest converged flutter
   point is the critical point.
3. **Bracket.**  The critical mode's full-order eigenvalue at
   ``U_cr (1 -+ BRACKET)``, continued from the flutter point on its LU, must be
   stable below and unstable above: a genuine crossing, not a touch.

If the modal estimate has no onset in the speed range, or a check fails, the
onset is bracketed by the full-order sweep itself, which stops at the first
speed past an onset (step 6 of the paper), and refined by the same Newton
solve; with no onset at all the result is that sweep's "no flutter".

The estimate sees only the modes of the problem's basis: a branch that the
truncated modal model does not predict to flutter first (for instance a
hump mode that the modal model misses) is not a candidate.  The sweep
(``critical_only=False``) has no such blind spot within its grid.
"""
from __future__ import annotations

import json
import logging

import numpy as np

from .modal import ModalBasis
from .physical import FLUTTER_TOL, PhysicalBasis
from ..common import sweep_dataset
from .ksearch import branch_onset_state, k_grid, track_branches
from .newton import newton
from .tracking import SweepResult, TrackState, correlation, crossed, sweep

log = logging.getLogger(__name__)

#: candidates: branches predicted to flutter within this fraction of the lowest onset
CANDIDATE_MARGIN = 0.05
#: half-width of the bracket around the critical speed, relative
BRACKET = 0.02


def modal_candidates(problem, mode_indices, wind_speeds, n_k=300):
    """Predicted onsets of the tracked branches from the K-search on the
    problem's natural modes.

    Returns
    -------
    list of (U, w, x, c)
        Onset speed (m/s), frequency (rad/s), full-order start vector
        (N,) and the index c into ``mode_indices``, lowest speed first;
        only onsets within the speed range.
    """
    basis = ModalBasis(problem)
    model = basis.reduced_model()
    U = np.asarray(wind_speeds, float)
    branches = track_branches(model, k_grid(model, U, n_k), mode_indices)
    out = []
    for c, br in enumerate(branches):
        hit = branch_onset_state(model, br)
        if hit is None:
            continue
        Kc, wc, q = hit
        Uc = problem.width * wc.real / Kc
        if U[0] <= Uc <= U[-1] and wc.real > 0:
            out.append((float(Uc), float(wc.real), basis.physical(q), c))
    return sorted(out, key=lambda t: t[0])


def bracket_flutter_point(basis: PhysicalBasis, r, opts, width=BRACKET):
    """States (below, at, above) the flutter point ``r`` of a Newton solve.

    Returns None unless the mode is stable at ``U (1 - width)`` and unstable
    at ``U (1 + width)``.
    """
    x = r.x / np.linalg.norm(r.x)
    out = []
    for Ub in (r.U * (1 - width), r.U * (1 + width)):
        s = newton(basis.pencil, "eigen", x, (0.0, r.omega), U=Ub, tol=opts.tol,
                   max_iter=opts.max_iter, factor=r.factor)
        basis.n_solves += s.n_factor
        if not s.converged or s.omega <= 0:
            return None
        xs = s.x / np.linalg.norm(s.x)
        out.append(TrackState(float(Ub), complex(s.lam), xs, True, s.n_iter,
                              correlation(x, xs)))
    lo, hi = out
    if not crossed(lo, hi) or min(lo.correlation, hi.correlation) < opts.min_correlation:
        return None
    return lo, TrackState(float(r.U), complex(0.0, r.omega), x, True, r.n_iter, 1.0), hi


def critical_point(problem, basis: PhysicalBasis, mode_indices, wind_speeds, opts,
                   energy_fn, n_k=300):
    """The critical point of the tracked modes.

    Returns
    -------
    (states, c, info) or (None, sweep_result, info)
        ``states`` = (below, critical, above) TrackStates of the critical
        mode ``mode_indices[c]``; without flutter in the range, the
        fallback sweep's :class:`~.tracking.SweepResult`.
    """
    U = np.asarray(wind_speeds, float)
    info = {"critical_method": "modal estimate + Newton flutter point"}
    cands = modal_candidates(problem, mode_indices, U, n_k)
    found = []
    why = "no modal onset in the range"
    if cands:
        why = "Newton flutter point failed"
        lowest = cands[0][0]
        cands = [t for t in cands if t[0] <= (1 + CANDIDATE_MARGIN) * lowest]
        info["modal_estimate_wind_speed"] = lowest
        info["candidate_modes"] = json.dumps([mode_indices[t[3]] + 1 for t in cands])
        for Um, wm, x0, c in cands:
            r = newton(basis.pencil, "flutter", x0, (Um, wm), tol=FLUTTER_TOL,
                       max_iter=max(opts.max_iter, 30))
            basis.n_solves += r.n_factor
            log.debug("candidate mode %d: estimate %.6g m/s, Newton %s at %.8g m/s",
                      mode_indices[c] + 1, Um, r.reason, r.U)
            if r.converged and r.omega > 0 and U[0] <= r.U <= U[-1]:
                found.append((r, c))
    for r, c in sorted(found, key=lambda t: t[0].U):
        states = bracket_flutter_point(basis, r, opts)
        if states is not None:
            return states, c, info
        log.info("flutter point of mode %d at %.6g m/s failed its bracket check",
                 mode_indices[c] + 1, r.U)
        why = "bracket check failed"
        break
    log.info("critical point: modal estimate unusable; bracketing by the full-order sweep")
    info["critical_method"] = "full-order sweep bracket + Newton flutter point"
    basis.note_fallback(f"critical point: {why} -> full-order sweep")
    sw = sweep(basis, U, mode_indices, opts, energy_fn, stop_at_flutter=True)
    if not sw.onsets:
        return None, sw, info
    c = min(sw.onsets, key=lambda k: sw.onsets[k].U)
    a, b = sw.brackets[c]
    return (a, sw.onsets[c], b), c, info


def critical_dataset(problem, solver, states, c, mode_indices, options, energy_fn, info):
    """Result Dataset of a critical-only solve: the critical mode at the two
    bracketing speeds and at the critical point."""
    j = mode_indices[c]
    n = len(states)
    sw = SweepResult(
        wind_speed=np.array([s.U for s in states]),
        lam=np.array([[s.lam] for s in states]),
        converged=np.array([[s.converged] for s in states]),
        n_iter=np.array([[s.n_iter] for s in states]),
        corr=np.array([[s.correlation] for s in states]),
        energy=np.asarray(energy_fn(np.column_stack([s.vec for s in states]))).reshape(n, 1, 4),
        onsets={}, overdamped=np.zeros((n, 1), bool))
    crit = states[1]
    critical = {"status": "flutter", "wind_speed": crit.U,
                "frequency": crit.lam.imag / (2 * np.pi), "mode": j + 1}
    ds = sweep_dataset(problem, solver, sw, [j], critical, options)
    ds.attrs.update(info)
    return ds
