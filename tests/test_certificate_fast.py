"""The cheap certificate (issue 23 item 3): the enlarged basis built in one
sparse eigen-solve, and the modes it sets aside (:mod:`flutterbench.solvers.certificate_basis`).

References: the natural modes of the growing-batch solve
(:func:`flutterbench.band.modes_up_to`); the K-search over every mode of a
basis (nothing set aside); the closed-form onset of a planted galloping-like
instability of a weakly coupled mode.

The weak modes are exact: case 1's modal model plus a mode whose deck motion
is ``eps`` times a combination ``u`` of the deck modes (the rest of its
motion off the deck, where no self-excited force acts), so its aeroelastic
coupling is ``eps u^T A`` and its own term ``eps^2 u^T A u``.  A planted
lower flutter adds to it a negative aerodynamic damping of its own (a
quasi-steady ``Cae = g U / B`` per unit modal mass, as a cable galloping),
which puts the mode's onset at ``U_w = B d_w / g`` (``d_w = 2 zeta_w w_w``,
its structural damping) whatever ``eps`` is.
"""
import numpy as np
import pytest

from flutterbench.band import modes_up_to
from flutterbench.cases import build_problem
from flutterbench.solvers import certificate as C
from flutterbench.solvers import certificate_basis as cb
from flutterbench.solvers.frequency.ksearch import (GeneralizedModel, k_grid,
                                                    ksearch_onsets, track_branches)
from flutterbench.solvers.frequency.modal import ModalBasis

@pytest.fixture(scope="module")
def damped_humen():
    return build_problem("humen", damping_ratio=0.005)


def test_mode_count_matches_the_natural_modes(damped_humen):
    p = damped_humen
    ref = modes_up_to(p.system, 1.2, 1)
    f = ref.frequencies
    assert cb.count_modes_below(p.system, 1.2) == ref.n_modes
    # between two modes: the count is the number below
    mid = 0.5 * (f[9] + f[10])
    assert cb.count_modes_below(p.system, mid) == 10


def test_enlarged_basis_in_one_solve_is_that_of_the_growing_batches(damped_humen):
    p = build_problem("humen", damping_ratio=0.005)     # a fresh cache
    f_cut = C.CERTIFICATE_FACTOR * p.torsion_frequency
    modes, how = cb.enlarged_modes(p, f_cut, 20)
    assert how.startswith("one solve")
    ref = modes_up_to(p.system, f_cut, 20)
    assert modes.n_modes == ref.n_modes
    np.testing.assert_allclose(modes.frequencies, ref.frequencies, rtol=1e-10)
    # the same shapes up to sign (the cable pairs of equal frequency span the same plane)
    G = np.abs(ref.shapes.T @ (p.system.M @ modes.shapes))
    np.testing.assert_allclose(np.linalg.svd(G, compute_uv=False), 1.0, atol=1e-8)


def test_undamped_modes_are_never_set_aside():
    """Without structural damping no bound holds: nothing is set aside."""
    p = build_problem("humen")
    modes, _ = C.certificate_modes(p, p.modes.n_modes)
    full = ModalBasis(p, natural=modes).generalized_model()
    ok, _ = cb.excluded(full, k_grid(full, [0.0, 100.0], C.N_K), 100.0)
    assert not ok.any()


@pytest.fixture(scope="module")
def deck_model():
    p = build_problem("case1", damping_ratio=0.005)
    return ModalBasis(p).generalized_model()


def with_weak_mode(base, eps, u, f_w, g=0.0):
    """``base`` plus a weak mode (see the module docstring), frequency f_w (Hz)."""
    n = base.Mg.shape[0]
    S = np.hstack([np.eye(n), eps * np.asarray(u, float)[:, None]])
    w2 = np.append(np.diag(base.Kg) / np.diag(base.Mg), (2 * np.pi * f_w) ** 2)

    def aero(K):
        Ks, Cs = base.aero(K)
        Ks, Cs = S.T @ Ks @ S, S.T @ Cs @ S
        Cs[-1, -1] += g / K                     # Cae = w Cs = g U / B: quasi-steady
        return Ks, Cs

    return GeneralizedModel(Mg=np.eye(n + 1), Kg=np.diag(w2), aero=aero, width=base.width,
                            alpha=base.alpha, beta=base.beta, modified=base.modified)


def lowest(model, top, idx=None):
    """Lowest onset (U, branch's starting mode, 0-based) of a model's K-search over ``idx``."""
    idx = list(range(model.Mg.shape[0])) if idx is None else list(idx)
    sub = model if len(idx) == model.Mg.shape[0] else cb.submodel(model, idx)
    K = k_grid(model, [0.0, top], C.N_K)
    br = track_branches(sub, K, range(len(idx)))
    ons = ksearch_onsets(sub, br, [0.0, top])
    if not ons:
        return np.inf, None, K, sub, br
    c = min(ons, key=lambda k: ons[k][0])
    return ons[c][0], idx[br[c].mode], K, sub, br


TOP = 200.0


def test_a_planted_galloping_weak_mode_is_kept_and_caught(deck_model):
    """A weakly coupled mode (eps = 1e-3) with a negative aerodynamic damping
    of its own flutters at 70 % of the deck's coupled flutter: the bound does
    not set it aside, and the search over the kept modes finds it where the
    closed form and the search over every mode put it."""
    U_c = lowest(deck_model, TOP)[0]
    assert 130.0 < U_c < 150.0                       # case 1's coupled flutter
    f_w, u = 0.45, np.r_[1.0, 0.5, 0.0, 0.3, np.zeros(deck_model.Mg.shape[0] - 4)]
    base = with_weak_mode(deck_model, 1e-3, u, f_w)
    w_w = 2 * np.pi * f_w
    U_w = 0.7 * U_c
    g = base.width * (base.alpha + base.beta * w_w**2) / U_w
    model = with_weak_mode(deck_model, 1e-3, u, f_w, g=g)
    weak = model.Mg.shape[0] - 1
    K = k_grid(model, [0.0, TOP], C.N_K)
    assert cb.excluded(base, K, TOP)[0][weak]          # unplanted: it may be set aside
    ok, A = cb.excluded(model, K, TOP)
    assert not ok[weak]                                  # planted: kept
    U_all, mode_all = lowest(model, TOP)[:2]
    assert mode_all == weak
    np.testing.assert_allclose(U_all, U_w, rtol=2e-3)    # the closed form (eps^2 terms aside)
    kept = [j for j in range(model.Mg.shape[0]) if not ok[j]]
    U_kept, mode_kept = lowest(model, TOP, kept)[:2]
    assert mode_kept == weak
    np.testing.assert_allclose(U_kept, U_all, rtol=1e-6)


@pytest.mark.parametrize("seed", range(8))
def test_set_aside_modes_change_no_onset(deck_model, seed):
    """Random weak modes (coupling 1e-5 to 2e-3, frequencies across the band,
    a planted galloping of their own from none to an onset at a third of the
    deck's flutter speed): a mode the bound sets aside never has an onset
    below the top of the range in the search over every mode, and when the
    kept branches show no violation the search over the kept modes has the
    lowest onset of the search over every mode."""
    rng = np.random.default_rng(seed)
    n = deck_model.Mg.shape[0]
    eps, f_w = 10 ** rng.uniform(-5, -2.7), rng.uniform(0.1, 1.5)
    w_w = 2 * np.pi * f_w
    d_w = deck_model.alpha + deck_model.beta * w_w**2
    g = rng.uniform(0.0, 1.0) * deck_model.width * d_w / 45.0   # onset at 45 m/s and above
    model = with_weak_mode(deck_model, eps, rng.standard_normal(n), f_w, g=g)
    weak = n
    U_all, _, K, full_sub, full_br = lowest(model, TOP)
    ok, A = cb.excluded(model, K, TOP)
    ons = ksearch_onsets(full_sub, full_br, [0.0, TOP])
    if not ok[weak]:
        return                                            # searched: nothing to show
    assert weak not in ons                                # its branch never becomes unstable
    part = cb.SetAside(tuple(range(n)), (weak,), 0.0, 0.0)
    U_kept, _, _, sub, br = lowest(model, TOP, part.kept)
    blame, ratio = cb.kept_violations(model, A, K, part, sub, br, TOP)
    if not blame:
        np.testing.assert_allclose(U_kept, U_all, rtol=1e-6)


def test_set_aside_is_recorded_and_changes_no_answer(damped_humen):
    """Damped humen with defaults: cable modes are set aside and recorded,
    and the certificate's lowest onset is that of the K-search over every
    mode of its basis."""
    from flutterbench import solve
    p = damped_humen
    ds = solve(p, "full-order", critical_only=True)
    n_basis = int(ds.attrs["certificate_basis"].split(" ")[0])
    searched = int(ds.attrs["certificate_searched_modes"])
    assert searched < n_basis
    assert f"{n_basis - searched} set aside" in ds.attrs["certificate_basis"]
    assert ds.attrs["certificate_set_aside"].startswith(f"{n_basis - searched} modes (")
    modes, _ = C.certificate_modes(p, p.modes.n_modes)
    ref = C.modal_candidates(p, [0.0, float(ds.critical_wind_speed) * (1 + C.MARGIN)], modes)
    assert ds.attrs["certificate_status"] == "passed"
    assert ds.attrs["certificate_lowest_mode"] == ref[0].mode
    np.testing.assert_allclose(ds.attrs["certificate_lowest_wind_speed"], ref[0].U, rtol=1e-5)


def test_kept_onsets_are_those_of_the_whole_basis(damped_humen):
    """The set-aside modes shift a kept branch's onset slightly (by their
    coupling; 7.5e-5 on damped humen with the scaled bound): the certificate
    polishes the kept modes' onsets on the whole basis, so its lowest onset
    is that of the K-search over every mode to Newton's accuracy."""
    from flutterbench import solve
    p = damped_humen
    ds = solve(p, "full-order", critical_only=True)
    n_basis = int(ds.attrs["certificate_basis"].split()[0])
    assert int(ds.attrs["certificate_searched_modes"]) < n_basis
    assert "moved by Newton's method" in ds.attrs["certificate_method"]
    modes, _ = C.certificate_modes(p, p.modes.n_modes)
    ref = C.modal_candidates(p, [0.0, float(ds.critical_wind_speed) * (1 + C.MARGIN)], modes)
    np.testing.assert_allclose(ds.attrs["certificate_lowest_wind_speed"], ref[0].U, rtol=1e-9)


def plain_violations(model, A, K, part, branches, top):
    """:func:`cb.kept_violations` point by point from the explicit polynomial
    ``P(w) = Kg + i w D - w^2 (Mg + A)`` (standard Rayleigh damping): the
    Schur-complement bound of the module docstring, written out."""
    kept, aside = list(part.kept), list(part.aside)
    D = model.alpha * model.Mg + model.beta * model.Kg
    blame, ratio = {}, 0.0
    for br in branches:
        im = br.w.imag
        cross = np.flatnonzero(np.sign(im[:-1]) != np.sign(im[1:]))
        for t, (Kt, wt) in enumerate(zip(br.K, br.w)):
            g = int(np.flatnonzero(K == Kt)[0])
            if t in cross or t - 1 in cross or not wt.real > 0 or \
                    model.width * wt.real / Kt > top:
                continue
            w = wt.real
            P = model.Kg + 1j * w * D - w**2 * (model.Mg + A[g])
            PB = P[np.ix_(aside, aside)]
            pjj = np.abs(np.diag(PB))
            rB = np.abs(PB).sum(axis=1) - pjj
            jA = np.linalg.norm(P[np.ix_(aside, kept)], axis=1)
            Aj = np.linalg.norm(P[np.ix_(kept, aside)], axis=0)
            mu = pjj - rB
            if np.any(mu <= 0):
                return None, np.inf                    # not used below
            terms = Aj * (jA + rB * np.max(jA / mu)) / pjj
            eps2 = terms.sum()
            if eps2 < cb.SCREEN * 2 * abs(wt) * abs(wt.imag):
                continue
            smin = 1.0 / np.linalg.norm(np.linalg.inv(P[np.ix_(kept, kept)]))
            ratio = max(ratio, eps2 / smin)
            if eps2 >= 0.5 * smin:
                order = np.argsort(-terms)
                left = eps2 - np.cumsum(terms[order])
                n = int(np.searchsorted(-left, -0.25 * smin)) + 1
                for i in order[:n]:
                    blame[aside[i]] = max(blame.get(aside[i], 0.0), terms[i] / eps2)
    return blame, ratio


@pytest.mark.parametrize("extra", [False, True])
def test_kept_violations_is_the_plain_bound(damped_humen, extra):
    """The vectorised bound equals the point-by-point one on damped humen's
    certificate basis (the kept modes' branches, crossings of the real axis
    among them), as set aside (no violation) and
    with the kept torsional deck modes set aside too (``extra``: violations,
    blamed)."""
    p = damped_humen
    modes, _ = C.certificate_modes(p, p.modes.n_modes)
    full = ModalBasis(p, natural=modes).generalized_model()
    assert not full.modified
    top = 100.0
    K = k_grid(full, [0.0, top], C.N_K)
    part, A = cb.set_aside(full, modes, K, top)
    assert part.aside
    if extra:
        torsion = {j for j in part.kept if modes.labels[j].endswith("-T")}
        assert len(torsion) >= 2
        part = cb.partition(modes, range(modes.n_modes), set(part.aside) | torsion)
    sub = cb.submodel(full, part.kept)
    branches = track_branches(sub, K, range(len(part.kept)))
    assert any(np.any(br.w.imag < 0) for br in branches)      # crossings in the range
    blame, ratio = cb.kept_violations(full, A, K, part, sub, branches, top)
    ref_blame, ref_ratio = plain_violations(full, A, K, part, branches, top)
    assert ref_blame is not None
    assert (ref_ratio > 0.5) == extra and (len(ref_blame) > 1) == extra
    np.testing.assert_allclose(ratio, ref_ratio, rtol=1e-9)
    assert sorted(j for j, _ in blame) == sorted(ref_blame)
    for j, share in blame:
        np.testing.assert_allclose(share, ref_blame[j], rtol=1e-9)


def test_round_off_coupling_leaves_the_other_radii_alone(deck_model):
    """A mode coupled by round-off only (random entries of 1e-14 of the
    largest at each K, not of the form e_j e_i a_ji) changes the scaled
    Gershgorin radii of the coupled modes by a fraction of them, not by
    their own size (with no floor on the weights: 300 times)."""
    K = k_grid(deck_model, [0.0, TOP], C.N_K)
    Ks, Cs = deck_model.aero_at(K)
    A = Ks + 1j * Cs
    n, m = A.shape[:2]
    rng = np.random.default_rng(5)
    noisy = np.zeros((n, m + 1, m + 1), complex)
    noisy[:, :m, :m] = A
    noise = (1e-14 * np.abs(A).max(axis=(1, 2))[:, None, None]
             * rng.standard_normal((n, 2, m + 1)))
    noisy[:, m, :], noisy[:, :, m] = noise[:, 0], noise[:, 1]
    s = cb.gershgorin_scaling(A)
    coupled = 1 / s > 1e-6 * np.max(1 / s)           # (case 1's lateral modes: round-off)
    assert 3 <= np.count_nonzero(coupled) < m
    R = cb.scaled_row_sums(np.abs(A), s)[:, coupled]
    R_noisy = cb.scaled_row_sums(np.abs(noisy), cb.gershgorin_scaling(noisy))[:, :m][:, coupled]
    np.testing.assert_allclose(R_noisy, R, rtol=1e-3, atol=1e-4 * R.max())
