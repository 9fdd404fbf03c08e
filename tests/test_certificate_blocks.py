"""The certificate's kept modes searched in blocks that do not couple
(:mod:`flutterbench.solvers.certificate_blocks`).

References: the K-search over every kept mode as one block (the search the
blocks replace); the symmetry of case 1's uniform simply supported deck,
whose modes of different half-wave numbers do no work on each other (the
blocks must be its pairs of vertical and torsional modes of one shape); the
closed-form onset of a planted galloping weak mode
(``tests/test_certificate_fast.py``)."""
import types

import numpy as np
import pytest

from flutterbench.cases import build_problem
from flutterbench.solvers import certificate as C
from flutterbench.solvers import certificate_blocks as cbk
from flutterbench.solvers.frequency.ksearch import GeneralizedModel, k_grid
from flutterbench.solvers.frequency.modal import ModalBasis

from test_certificate_fast import TOP, lowest, with_weak_mode


@pytest.fixture(scope="module")
def case1():
    p = build_problem("case1", damping_ratio=0.005)
    model = ModalBasis(p).generalized_model()
    K = k_grid(model, [0.0, TOP], C.N_K)
    Ks, Cs = model.aero_at(K)
    return p, model, K, Ks + 1j * Cs


@pytest.fixture
def small_blocks(monkeypatch):
    monkeypatch.setattr(cbk, "MIN_BLOCK", 1)


def test_blocks_are_the_deck_shapes(case1, small_blocks):
    """Case 1's deck: one block per half-wave shape (its vertical and
    torsional modes together), the lateral modes alone (Theodorsen's
    derivatives have no drag terms); the coupling across blocks is round-off
    of the lumped stations."""
    p, model, K, A = case1
    blocks, ratio = cbk.coupling_blocks(A, range(p.modes.n_modes))
    assert len(blocks) >= 5
    assert ratio < 1e-5
    sym = np.asarray(p.modes.symmetry)
    for b in blocks:
        assert len(set(np.sign(sym[list(b)]))) == 1         # one symmetry per block
        assert len(b) <= 2
    # a vertical mode and the torsional mode of its shape share a block
    assert (0, 1) in blocks


def fake_natural(n, labels=None):
    """What :func:`.certificate._search` reads of the natural modes, for a
    modal model given directly (shapes: the modal coordinates)."""
    return types.SimpleNamespace(n_modes=n, shapes=np.eye(n),
                                 labels=tuple(labels or [f"m{j}" for j in range(n)]))


def search_kept(problem, model, K, natural):
    A = np.stack([a + 1j * b for a, b in zip(*model.aero_at(K))])
    return C._search_kept(problem, [0.0, TOP], natural, range(natural.n_modes), K, model, A,
                          TOP)


def test_block_search_has_the_one_block_onset(case1, small_blocks, monkeypatch):
    """Searched block by block, the lowest onset is that of the search over
    every kept mode as one block (to Newton's accuracy: the coupling across
    blocks is 5e-7 relative)."""
    p, model, K, A = case1
    nat = fake_natural(model.Mg.shape[0])
    found, _, branches, blocks = search_kept(p, model, K, nat)
    assert blocks.n >= 5 and blocks.ratio < 0.5
    assert len(branches) == model.Mg.shape[0]
    U_ref, mode_ref = lowest(model, TOP)[:2]
    assert found[0].mode == mode_ref + 1
    np.testing.assert_allclose(found[0].U, U_ref, rtol=1e-8)
    # and as one block, when nothing may split
    monkeypatch.setattr(cbk, "BLOCK_COUPLING", -1.0)
    one = search_kept(p, model, K, nat)
    assert one[3].n == 1
    np.testing.assert_allclose(found[0].U, one[0][0].U, rtol=1e-8)


def test_blocks_that_couple_fail_the_check(case1, small_blocks, monkeypatch):
    """Split where the modes do couple (a vertical mode from its torsional
    mode), the bound sees it: the check fails and the kept modes are searched
    as one block, with the same lowest onset."""
    p, model, K, A = case1
    blocks, ratio = cbk.coupling_blocks(A, range(model.Mg.shape[0]), threshold=np.inf)
    assert len(blocks) == model.Mg.shape[0] and ratio > 0.1
    nat = fake_natural(model.Mg.shape[0])
    per = []
    for b in blocks:
        _, bm, br, _ = C._search(p, [0.0, TOP], nat, indices=b, K=K, lowest=True, full=model)
        per.append((bm, br))
    bad, r, _ = cbk.block_violations(model, A, K, blocks, per, TOP)
    assert bad and r >= 0.5
    monkeypatch.setattr(cbk, "BLOCK_COUPLING", np.inf)         # every mode alone
    found, _, _, blk = search_kept(p, model, K, nat)
    assert blk.n == 1
    np.testing.assert_allclose(found[0].U, lowest(model, TOP)[0], rtol=1e-8)


def test_a_planted_lower_flutter_in_a_later_block_is_found(case1, small_blocks):
    """A weak mode moving only the antisymmetric deck modes, with a galloping
    of its own at 70 % of the deck's coupled flutter, sits in an
    antisymmetric block searched after the symmetric one that holds the
    coupled flutter: its onset is the certificate's lowest, where the
    closed form and the one-block search put it."""
    p, deck, K, A = case1
    n = deck.Mg.shape[0]
    sym = np.asarray(p.modes.symmetry)
    U_c = lowest(deck, TOP)[0]
    f_w = 0.45
    u = np.where(sym < 0, 1.0, 0.0)
    w_w = 2 * np.pi * f_w
    U_w = 0.7 * U_c
    g = deck.width * (deck.alpha + deck.beta * w_w**2) / U_w
    model = with_weak_mode(deck, 1e-3, u, f_w, g=g)
    Km = k_grid(model, [0.0, TOP], C.N_K)
    nat = fake_natural(n + 1)
    found, _, _, blocks = search_kept(p, model, Km, nat)
    assert blocks.n >= 2
    weak_block = [b for b in blocks.members if n in b][0]
    assert min(weak_block) > 0 and all(sym[j] < 0 for j in weak_block if j < n)
    assert found[0].mode == n + 1
    np.testing.assert_allclose(found[0].U, U_w, rtol=2e-3)
    np.testing.assert_allclose(found[0].U, lowest(model, TOP)[0], rtol=1e-8)


def test_dongting_like_certificate_records_its_blocks(monkeypatch):
    """End to end on damped case 1 with small blocks allowed: the result
    records the blocks, and the certificate's lowest onset is that of the
    search as one block."""
    from flutterbench import solve
    monkeypatch.setattr(cbk, "MIN_BLOCK", 1)
    ds = solve(build_problem("case1", damping_ratio=0.005), "full-order", critical_only=True)
    assert "blocks of" in ds.attrs["certificate_blocks"]
    assert "blocks that do not couple" in ds.attrs["certificate_basis"]
    monkeypatch.setattr(cbk, "BLOCK_COUPLING", -1.0)
    ref = solve(build_problem("case1", damping_ratio=0.005), "full-order", critical_only=True)
    assert ref.attrs["certificate_blocks"] == "one block"
    assert ds.attrs["certificate_status"] == ref.attrs["certificate_status"] == "passed"
    assert ds.attrs["certificate_lowest_mode"] == ref.attrs["certificate_lowest_mode"]
    np.testing.assert_allclose(ds.attrs["certificate_lowest_wind_speed"],
                               ref.attrs["certificate_lowest_wind_speed"], rtol=1e-9)


@pytest.mark.parametrize("seed", range(6))
def test_random_weak_modes_leave_the_lowest_onset_unchanged(case1, small_blocks, seed):
    """Random weak modes (coupling 1e-5 to 1e-2, moving one symmetry class of
    the deck modes or both, a galloping of their own from none to an onset
    at a third of the deck's flutter): searched in blocks (or, where the
    bound fails, as one), the lowest onset and its branch are those of the
    search over every mode as one block."""
    p, deck, _, _ = case1
    rng = np.random.default_rng(100 + seed)
    n = deck.Mg.shape[0]
    sym = np.asarray(p.modes.symmetry)
    side = rng.choice([-1, 0, 1])
    u = rng.standard_normal(n) * (np.sign(sym) == side if side else 1.0)
    eps, f_w = 10 ** rng.uniform(-5, -2), rng.uniform(0.1, 1.5)
    w_w = 2 * np.pi * f_w
    g = rng.uniform(0.0, 1.0) * deck.width * (deck.alpha + deck.beta * w_w**2) / 45.0
    model = with_weak_mode(deck, eps, u, f_w, g=g)
    K = k_grid(model, [0.0, TOP], C.N_K)
    found, _, _, blocks = search_kept(p, model, K, fake_natural(n + 1))
    U_ref, mode_ref = lowest(model, TOP)[:2]
    if not np.isfinite(U_ref):
        assert not found
        return
    assert found[0].mode == mode_ref + 1
    np.testing.assert_allclose(found[0].U, U_ref, rtol=1e-7)


# --- two blocks whose coupling passes the grid-point bound but moves an onset
# (found in review): mode X with its own aerodynamic damping, mode Y damped by
# 2.05 times their coupling; both at 0.5 Hz, modal mass 1e4, Y with a large
# added stiffness so that their relative coupling is below BLOCK_COUPLING.

def two_close_modes(kind):
    B, w0, M = 30.0, 2 * np.pi * 0.5, 1e4
    gam = 0.005 * M
    eps = 0.028 * gam
    probe = GeneralizedModel(Mg=M * np.eye(2), Kg=np.diag([w0**2 * M] * 2),
                               aero=lambda K: (np.zeros((2, 2)),) * 2, width=B)
    K = k_grid(probe, [0.0, TOP], C.N_K, stable=False)
    i = int(np.searchsorted(-K, -B * w0 / 100.0))
    if kind == "crossing":                     # X's own onset just after a grid point
        bump, KX = 1.0, K[i] * (1 - 1e-3)

        def aero(Kr):
            return (np.diag([0.0, bump * M]),
                    np.array([[gam * (KX / Kr - 1), eps], [eps, -2.05 * eps]]))
    else:                                      # X's damping dips between grid points
        # (dip: Y with an added stiffness; veering: both modes alike, the dip off-centre)
        bump, off, bottom, edge = (0.2, 0.0, 0.1, 2.1) if kind == "dip" else \
            (0.0, 0.1, 0.3, 2.2)
        h = np.log(K[i - 1] / K[i])
        Km = K[i] * np.exp(-(0.5 + off) * h)
        q0, q2 = bottom * 0.028, (edge - bottom) * 0.028 / (0.5 - off)**2

        def aero(Kr):
            t = np.log(Kr / Km) / h
            return (np.diag([0.0, bump * M]),
                    np.array([[-gam * (q0 + q2 * t**2), eps], [eps, -2.05 * eps]]))
    model = GeneralizedModel(Mg=M * np.eye(2), Kg=np.diag([w0**2 * M, w0**2 * M * (1 + bump)]),
                               aero=aero, width=B)
    A = np.stack([a + 1j * b for a, b in zip(*model.aero_at(K))])
    return model, K, A


@pytest.mark.parametrize("kind, onset", [("crossing", 101.4944), ("dip", 104.535)])
def test_a_coupling_that_moves_an_onset_is_not_split(small_blocks, monkeypatch, kind, onset):
    """Split, X's block would put the onset 1.4 % high (its own crossing, which
    Newton's method cannot move to the coupled one within 1 %), or find none
    (X's dip stays above the axis, the coupled one crosses it). The split is
    not trusted: a branch comes within the coupling's reach of the axis, or
    its onset is beyond Newton's reach, and the two modes are searched as one
    block, which finds the onset of a brute-force scan of 20 001 K."""
    model, K, A = two_close_modes(kind)
    blocks, rel = cbk.coupling_blocks(A, [0, 1])
    assert len(blocks) == 2 and rel < cbk.BLOCK_COUPLING      # would be split
    nat = fake_natural(2, ["X", "Y"])
    found, _, _, blk = C._search_kept(None, [0.0, TOP], nat, [0, 1], K, model, A, TOP)
    assert blk.n == 1
    np.testing.assert_allclose(found[0].U, onset, rtol=1e-4)


@pytest.mark.xfail(strict=True, reason="known limitation (review, 2026-12-20): in a veering "
                   "of two modes at one frequency the K-search's dip refinement follows the "
                   "other branch and misses a shallow unstable window (damping ratio -1e-5)")
def test_a_shallow_window_in_a_veering_is_found():
    """Two modes at 0.5 Hz coupled strongly enough to stay one block; mode X's
    damping dips between grid points. A brute-force scan of 20 001 K finds an
    unstable window from 105.76 to 107.36 m/s (smallest Im w -3.4e-5 rad/s);
    the K-search over both modes finds no onset.  Strict: when the search
    finds it, this test fails and is to be turned into a plain one."""
    model = two_close_modes("veering")[0]
    U_ref = lowest(model, TOP)[0]
    np.testing.assert_allclose(U_ref, 105.758, rtol=1e-3)
