"""The certificate of "no lower flutter".

Whatever a solver answers, the template (:meth:`.base.Solver.run`) checks
cheaply that no branch of an enlarged modal basis becomes unstable at a lower
speed:

- **basis**: every natural mode up to
  :data:`~flutterbench.band.CERTIFICATE_FACTOR` times the first torsional
  deck mode's frequency, and at least :data:`ENLARGE` times as many modes as
  the solver used (cable, tower and lateral modes included);
- **method**: the multimode K-search (:mod:`.frequency.ksearch`: one dense
  eigen-solve per reduced frequency, no iteration; eigenvalues first and the
  vectors by inverse iteration, :mod:`.certificate_eigs`) over every branch, with
  the dips of a branch's damping between grid points refined (an
  instability confined to a narrow speed window is not stepped over);
- **speeds**: from 0 to :data:`MARGIN` above the solver's critical speed
  (or to the top of the range when it found no flutter); the bounds that
  set modes aside hold up to that speed.

The candidates of the kept modes are moved to the onsets of the whole
basis by Newton's method (:func:`polished`): the set-aside modes shift an
onset slightly, and the polished one is that of the search over every mode.

A branch predicted to flutter more than :data:`MARGIN` below the answer is a
lower flutter candidate.  With the default modes the solver confirms it with
its own method (full-order: the flutter point from the estimate) and the
result reports the lower speed; with modes the user chose, the candidate is
reported and warned about but not adopted.  The result's ``certificate_*``
attributes say what was checked (basis, speeds) and the outcome.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace

import numpy as np

from ..band import CERTIFICATE_FACTOR, flutter_band
from .certificate_basis import (SetAside, enlarged_modes, kept_violations, partition,
                                set_aside, submodel)
from .certificate_blocks import block_violations, coupling_blocks, near_axis
from .certificate_eigs import values_first
from .frequency.branches import stable_start
from .frequency.ksearch import (Branch, branch_dip_onset, branch_onset_state, k_grid,
                               ksearch_onsets, track_branches)
from .frequency.modal import ModalBasis
from .frequency.onsets import newton_onset
from .frequency.tracking import correlation

log = logging.getLogger(__name__)

#: relative margin: a candidate more than this below the answer is a lower flutter
MARGIN = 0.01
#: the certificate uses at least this many times the modes the solver used
ENLARGE = 1.5
#: K grid of the certificate's K-search
N_K = 100
#: rounds of moving set-aside modes back into the search before searching every mode
ROUNDS = 3


@dataclass(frozen=True)
class Candidate:
    """A branch's onset predicted by a modal K-search."""

    U: float              # m/s
    omega: float          # rad/s
    mode: int             # 1-based natural mode the branch starts from
    label: str
    x: np.ndarray = field(repr=False)   # physical shape (independent DOFs), complex
    q: np.ndarray = field(repr=False)   # modal vector

    @property
    def lam(self) -> complex:
        return complex(0.0, self.omega)

    def describe(self) -> str:
        return (f"mode {self.mode} ({self.label}) at {self.U:.6g} m/s, "
                f"{self.omega / (2 * np.pi):.4g} Hz")


@dataclass
class Certificate:
    """What the certificate checked and found."""

    basis: str
    n_modes: int
    speed_range: tuple
    answer: float                   # the solver's critical speed (NaN: none)
    candidates: list
    status: str = "passed"
    outcome: str = ""
    #: the partition of the basis (kept, set aside; :mod:`.certificate_basis`)
    part: SetAside = None
    aside_text: str = "none"
    #: how the kept modes were searched (:class:`Blocks`)
    blocks: "Blocks" = None

    @property
    def lowest(self):
        return self.candidates[0] if self.candidates else None

    @property
    def lowest_below(self):
        """The lowest candidate more than :data:`MARGIN` below the answer, or None."""
        c = self.lowest
        if c is None:
            return None
        if np.isfinite(self.answer) and c.U >= (1 - MARGIN) * self.answer:
            return None
        return c

    def confirm(self, solver, U):
        self.status = "lower flutter confirmed"
        self.outcome = (f"lower flutter found: {self.lowest_below.describe()} (modal estimate); "
                        f"confirmed by {solver} at {U:.6g} m/s and reported as the critical "
                        f"speed")

    def reject(self, why):
        self.status = "lower flutter found"
        self.outcome = (f"lower flutter found: {self.lowest_below.describe()} (modal "
                        f"estimate), below this result; not adopted: {why}")


def modal_candidates(problem, wind_speeds, natural, starts=None, n_k=N_K, indices=None):
    """Predicted onsets of the branches of a modal basis within the speeds.

    Parameters
    ----------
    problem : FlutterProblem
    wind_speeds : array_like, m s-1
        Only onsets between its first and last value count.
    natural : Modes
        The natural modes of the basis.
    starts : sequence of int, optional
        0-based modes whose branches are followed (default: all of the basis).
    n_k : int
        Points of the K grid.
    indices : sequence of int, optional
        0-based natural modes of the basis (default: all of ``natural``).

    Returns
    -------
    list of Candidate, lowest speed first
    """
    return _search(problem, wind_speeds, natural, starts, n_k, indices)[0]


def _search(problem, wind_speeds, natural, starts=None, n_k=N_K, indices=None, K=None,
            lowest=False, full=None, cap=None, memo=None):
    """:func:`modal_candidates`, the model and branches it searched, and the
    positions of the branches with an onset (``lowest``: only the lowest onset
    is sure to be among them, :func:`_lowest_onsets`, and none above ``cap``
    is solved).  ``full``: the reduced model of all of ``natural``, if built
    already; ``memo``: a dict of the models and branches already tracked on
    the grid ``K`` (by modes), read and filled."""
    U = np.asarray(wind_speeds, float)
    idx = list(range(natural.n_modes)) if indices is None else [int(i) for i in indices]
    Phi = natural.shapes[:, idx]
    pos = {j: k for k, j in enumerate(idx)}
    starts = list(idx) if starts is None else list(starts)
    key = (tuple(idx), tuple(starts))
    if memo is not None and K is not None and key in memo:
        model, branches = memo[key]
    else:
        if full is None:
            model = ModalBasis(problem, indices=idx, natural=natural).generalized_model()
        else:
            model = full if len(idx) == natural.n_modes else submodel(full, idx)
        branches = track_branches(model, k_grid(model, U, n_k) if K is None else K,
                                  [pos[j] for j in starts])
        if memo is not None and K is not None:
            memo[key] = (model, branches)
    # one candidate per branch: its lowest onset (dips refined)
    onsets = ksearch_onsets(model, branches, U) if not lowest else _lowest_onsets(
        model, branches, U, cap)
    out = [Candidate(float(Uc), float(wc), starts[c] + 1, natural.labels[starts[c]],
                     Phi @ q, q)
           for c, (Uc, wc, q) in onsets.items()]
    out.sort(key=lambda c: c.U)
    return out, model, branches, set(onsets)


def _lowest_onsets(model, branches, U, cap=None):
    """:func:`.frequency.ksearch.ksearch_onsets` for the certificate, which
    needs the lowest onset only: the branches' crossings of the grid from
    the lowest, then the dips of the damping, each solved only where it can
    be lower than the lowest onset so far, the top of the range and ``cap``
    (m/s: a lower onset found elsewhere; a stop at the first onset below the
    answer)."""
    out = {}
    ceiling = float(U[-1]) if cap is None else min(float(U[-1]), float(cap))

    def keep(c, hit):
        if hit is None:
            return
        Kc, wc, q = hit
        Uc = model.width * wc.real / Kc
        if U[0] <= Uc <= U[-1] and wc.real > 0 and (c not in out or Uc < out[c][0]):
            out[c] = (Uc, wc.real, q)

    def best():
        return min([v[0] for v in out.values()] + [ceiling])

    def first_crossing_speed(br):
        """Speed of the grid point before a branch's first crossing (inf: none)."""
        im = br.w.imag
        hit = np.flatnonzero((im[:-1] > 0) & (im[1:] < 0))
        return model.width * br.w[hit[0]].real / br.K[hit[0]] if len(hit) else np.inf

    # the lowest crossings first: those above the lowest onset so far are not solved
    for c in sorted(range(len(branches)), key=lambda k: first_crossing_speed(branches[k])):
        keep(c, branch_onset_state(model, branches[c], below=best()))
    for c, br in enumerate(branches):
        keep(c, branch_dip_onset(model, br, below=best()))
    return out


def certificate_modes(problem, n_used):
    """The certificate's natural modes and their description."""
    f_cut, at_least, rule = certificate_need(problem, n_used)
    modes, how = enlarged_modes(problem, f_cut, at_least)
    log.debug("certificate basis: %d natural modes (%s)", modes.n_modes, how)
    return modes, f"{modes.n_modes} {rule}"


def certificate_need(problem, n_used):
    """What the certificate's basis must hold: ``(f_cut, at_least, rule)``,
    every natural mode up to ``f_cut`` (Hz; 0 without a torsional deck mode)
    and at least ``at_least`` modes, and that rule in words."""
    ft = problem.torsion_frequency
    if not np.isfinite(ft) and problem.band is None:
        # modes given by count, none torsional: the band's search finds T1 beyond
        # them (a problem with a band has had that search: nothing to repeat)
        key = ("band",)
        if key not in problem._cache:
            problem._cache[key] = flutter_band(problem.system)[1]
        ft = problem._cache[key].torsion_frequency
    at_least = max(int(np.ceil(ENLARGE * n_used)), n_used + 2, problem.modes.n_modes)
    if np.isfinite(ft):
        f_cut = CERTIFICATE_FACTOR * ft
        rule = (f"natural modes up to {CERTIFICATE_FACTOR:g} x f_T1 = {f_cut:.4g} Hz, at least "
                f"{at_least}")
    else:
        f_cut = 0.0
        rule = f"the lowest {at_least} natural modes (no torsional deck mode found)"
    return f_cut, at_least, rule


def certify(problem, wind_speeds, critical, n_used) -> Certificate:
    """Check that no branch of the enlarged basis flutters below ``critical``.

    The modes that provably cannot flutter below the top of the range, and
    cannot move a kept branch onto the real axis, are set aside
    (:mod:`.certificate_basis`); the K-search runs over the others.  The
    branches' onsets are computed once per
    problem, basis and top speed (cached on the problem: a solver run on
    the same problem with an answer no higher reuses them)."""
    U = np.asarray(wind_speeds, float)
    answer = critical.wind_speed if critical.status == "flutter" else float("nan")
    # only onsets up to (1 + MARGIN) x the answer count: the search stops there
    top = (1 + MARGIN) * answer if np.isfinite(answer) else float(U[-1])
    modes, rule = certificate_modes(problem, n_used)
    key = ("certificate", modes.n_modes, float(modes.frequencies[-1]))
    # a search of the same basis up to a higher speed holds every onset below ``top``
    done = [k for k in problem._cache
            if isinstance(k, tuple) and len(k) == 4 and k[:3] == key and k[3] >= top]
    if done:
        found, part, blocks = problem._cache[min(done, key=lambda k: k[3])]
    else:
        found, part, blocks = problem._cache.setdefault(key + (top,),
                                                        _search_basis(problem, top, modes))
    hi = (1 + MARGIN) * answer if np.isfinite(answer) else top
    cands = [c for c in found if c.U <= hi]
    basis = rule
    if part.aside:
        basis += f"; {len(part.kept)} searched, {len(part.aside)} set aside"
    if blocks.n > 1:
        basis += f"; searched in {blocks.n} blocks that do not couple"
    cert = Certificate(basis, modes.n_modes, (0.0, hi), answer, cands, part=part,
                       aside_text=part.describe(modes.labels), blocks=blocks)
    low = cert.lowest
    if cert.lowest_below is not None:
        cert.status = "lower flutter found"
        cert.outcome = f"lower flutter found: {low.describe()} (modal estimate)"
    elif low is not None:
        cert.outcome = (f"passed: the lowest modal onset ({low.describe()}) is within "
                        f"{MARGIN:.0%} of the answer")
    else:
        cert.outcome = ("passed: no branch of the basis becomes unstable between 0 and "
                        f"{hi:.6g} m/s")
    log.info("certificate (%s): %s", basis, cert.outcome)
    return cert


def _search_basis(problem, top, modes):
    """Candidates of the certificate basis up to ``top`` (m/s), lowest first,
    the partition searched (:class:`.certificate_basis.SetAside`) and the
    blocks the kept modes were searched in (:class:`Blocks`).

    The modes that cannot flutter are set aside; if the kept branches show
    that some of them could move a kept branch onto the real axis
    (:func:`.certificate_basis.kept_violations`), those are searched too (at
    most :data:`ROUNDS` times, then every mode)."""
    speeds = [0.0, top]
    # eigenvalues first, vectors by inverse iteration (:mod:`.certificate_eigs`)
    full = values_first(ModalBasis(problem, natural=modes).generalized_model())
    K = k_grid(full, speeds, N_K, stable=False)
    part, A = set_aside(full, modes, K, top)
    part = prescreen(problem, modes, full, A, K, part, top)
    # the stable start on the kept modes' branches (the set-aside ones cannot
    # reach the real axis on the grid); a grid extended for them is re-partitioned
    K_start = stable_start(submodel(full, part.kept) if part.aside else full, K,
                           range(len(part.kept)))
    if len(K_start) != len(K):
        K = K_start
        part, A = set_aside(full, modes, K, top)
        part = prescreen(problem, modes, full, A, K, part, top)
    memo = {}          # blocks tracked in one round, unchanged in the next, are not again
    for _ in range(ROUNDS):
        if not part.aside:
            break
        found, model, branches, blocks = _search_kept(problem, speeds, modes, part.kept, K,
                                                      full, A, top, memo)
        blame, ratio = kept_violations(full, A, K, part, model, branches, top)
        if not blame:
            return polished(full, modes, part.kept, found), replace(part, ratio=ratio), blocks
        log.info("certificate: %d set-aside modes could move a kept branch (largest share "
                 "%.3g): searched too", len(blame), blame[0][1])
        part = partition(modes, range(modes.n_modes),
                         set(part.aside) - {j for j, _ in blame})
    every = tuple(range(modes.n_modes))
    found, _, _, blocks = _search_kept(problem, speeds, modes, every, K, full, A, top, memo)
    if blocks.n > 1:
        found = polished(full, modes, every, found)
    return found, SetAside(every, (), 0.0, 0.0), blocks


@dataclass(frozen=True)
class Blocks:
    """How the kept modes were searched (:mod:`.certificate_blocks`)."""

    members: tuple = ()        # the blocks (0-based modes of the basis); () for one
    coupling: float = 0.0      # largest relative coupling between two blocks
    ratio: float = 0.0         # largest eps_X ||P_XX^-1||_F checked (below 1/2)

    @property
    def n(self) -> int:
        """Blocks searched one by one."""
        return max(len(self.members), 1)

    def describe(self) -> str:
        if self.n < 2:
            return "one block"
        sizes = "+".join(str(len(b)) for b in self.members)
        return (f"{self.n} blocks of {sizes} modes that do not "
                f"couple (relative coupling at most {self.coupling:.2g}; bound at most "
                f"{self.ratio:.2g} of each block's smallest singular value at its branches)")


def _search_kept(problem, speeds, modes, kept, K, full, A, top, memo=None):
    """:func:`_search` (lowest onset) of the kept modes, block by block where
    they split into blocks that do not couple (:mod:`.certificate_blocks`),
    else as one.  Returns the candidates (modal vectors in the coordinates
    of ``kept``), the kept modes' model, their branches and :class:`Blocks`."""
    kept = [int(j) for j in kept]
    blocks, coupling = coupling_blocks(A, kept)
    if len(blocks) > 1:
        pos = {j: k for k, j in enumerate(kept)}
        found, per, cap = [], [], None
        for b in blocks:
            f, bmodel, branches, _ = _search(problem, speeds, modes, indices=b, K=K,
                                             lowest=True, full=full, cap=cap, memo=memo)
            at = [pos[j] for j in b]
            for c in f:
                q = np.zeros(len(kept), complex)
                q[at] = c.q
                found.append(replace(c, q=q))
            per.append((bmodel, branches))
            if f:
                cap = f[0].U if cap is None else min(cap, f[0].U)
        bad, ratio, margin = block_violations(full, A, K, blocks, per, top)
        found.sort(key=lambda c: c.U)
        below = found[0].U if found else top
        kept_model = submodel(full, kept)
        if not bad:
            # a branch near the axis (the coupling could move it across), or an onset
            # that the coupling moved beyond Newton's reach: not trusted
            bad = {x for x, (bm, brs) in enumerate(per)
                   if near_axis(bm, brs, K, margin[:, x], below)}
        if not bad and found and polished(kept_model, None, range(len(kept)), found,
                                          strict=True) is None:
            bad = {-1}
        if not bad:
            return (found, kept_model, [br for _, brs in per for br in brs],
                    Blocks(tuple(blocks), coupling, ratio))
        log.info("certificate: the blocks couple more than their bounds allow (%d): the "
                 "kept modes searched as one", len(bad))
    found, model, branches, _ = _search(problem, speeds, modes, indices=kept, K=K,
                                        lowest=True, full=full, memo=memo)
    return found, model, branches, Blocks()


def polished(full, modes, kept, found, strict=False):
    """The candidates of the kept modes' search, each moved to the onset of
    the whole basis (every mode, the set-aside ones included) by Newton's
    method from it (:func:`onset_newton`): the set-aside modes cannot move a
    kept branch onto the real axis, but they shift its onset slightly (by
    their coupling); the polished onset is that of the search over every
    mode.  A candidate whose Newton iteration fails is kept as found (with
    ``strict``: None is returned).  ``modes`` None: the candidates keep their
    physical shapes."""
    kept = np.asarray(kept, int)
    n = full.Mg.shape[0]
    out = []
    for c in found:
        K0 = full.width * c.omega / c.U
        q0 = np.zeros(n, complex)
        q0[kept] = c.q
        hit = onset_newton(full, K0, c.omega, q0)
        if hit is None:
            if strict:
                return None
            out.append(c)
            continue
        Kc, wc, q = hit
        out.append(Candidate(float(full.width * wc / Kc), float(wc), c.mode, c.label,
                             modes.shapes @ q if modes is not None else c.x, q))
    out.sort(key=lambda c: c.U)
    return out


def onset_newton(model, K, w, q0, tol=1e-14, max_iter=12, h=1e-5):
    """The onset ``(K, w, q)`` (w real) of ``P(w; K) q = 0`` near ``(K, w, q0)``
    (:func:`.frequency.onsets.newton_onset`, the K-search's Newton step), or
    None if it does not converge within 1 % of the start."""
    K0, w0 = float(K), float(w)
    hit = newton_onset(model, K0, w0, q0, tol, max_iter, h)
    if hit is None:
        return None
    K, w, qn = hit
    if abs(K - K0) > 0.01 * K0 or abs(w - w0) > 0.01 * abs(w0) or \
            correlation(np.asarray(q0, complex), qn) < 0.9:
        return None
    return float(K), float(w), qn


def prescreen(problem, modes, full, A, K, part, top):
    """The partition after moving back the set-aside modes that
    :func:`.certificate_basis.kept_violations` blames on the kept modes'
    natural frequencies at every K (a cheap stand-in for their branches, so
    that the search itself rarely needs a second round)."""
    for _ in range(ROUNDS):
        if not part.aside:
            return part
        model = submodel(full, part.kept)
        w = np.sqrt(np.diag(model.Kg) / np.diag(model.Mg))
        d = (model.alpha * np.diag(model.Mg) + model.beta * np.diag(model.Kg)) / np.diag(model.Mg)
        # still-air eigenvalues w + i d / 2 (damping ratio d / 2w) as the stand-ins
        stand_in = [Branch(np.asarray(K), np.full(len(K), wk + 0.5j * dk), None, k)
                    for k, (wk, dk) in enumerate(zip(w, d))]
        blame, _ = kept_violations(full, A, K, part, model, stand_in, top)
        if not blame:
            return part
        part = partition(modes, range(modes.n_modes), set(part.aside) - {j for j, _ in blame})
    return part


def attributes(cert) -> dict:
    """The result attributes of a certificate (``certificate_*``)."""
    if cert is None:
        return {"certificate_status": "not run", "certificate_outcome": "certify=False"}
    low = cert.lowest
    return {"certificate_status": cert.status, "certificate_outcome": cert.outcome,
            "certificate_basis": cert.basis, "certificate_method": "multimode K-search "
            "over every branch, dips of the damping refined" + (
                "; the kept modes' onsets moved by Newton's method to the whole basis's"
                if (cert.part is not None and cert.part.aside)
                or (cert.blocks is not None and cert.blocks.n > 1) else ""),
            "certificate_speed_range": f"{cert.speed_range[0]:g} to {cert.speed_range[1]:.6g} m/s",
            "certificate_lowest_wind_speed": low.U if low else float("nan"),
            "certificate_lowest_mode": low.mode if low else 0,
            "certificate_set_aside": cert.aside_text,
            "certificate_blocks": cert.blocks.describe() if cert.blocks else "one block",
            "certificate_searched_modes": len(cert.part.kept) if cert.part else cert.n_modes,
            "certificate_coupling_ratio": cert.part.ratio if cert.part else 0.0}
