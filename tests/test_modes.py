"""Natural modes: solver paths, labels, energy shares, input checks."""
import numpy as np
import pytest
from dataclasses import replace

from flutterbench.cases import case1, uniform_deck
from flutterbench.structure import Section, assemble, natural_modes
from flutterbench.structure.modes import _solve_dense

ROUND = Section(EA=1e12, EI_y=1e11, EI_z=1e11, GJ=5e10, mass=1e4, mass_moment=1e5)


@pytest.mark.parametrize("mass_kind", ["lumped", "consistent"])
def test_dense_and_sparse_paths_agree(mass_kind):
    system = assemble(case1().structure, mass_kind)
    sparse = natural_modes(system, 8)
    lam, V = _solve_dense(system.K, system.M, 8)
    np.testing.assert_allclose(np.sqrt(lam), sparse.omega, rtol=1e-10)
    np.testing.assert_allclose(V.T @ system.M @ V, np.eye(8), atol=1e-10)


@pytest.mark.parametrize("mass_kind", ["lumped", "consistent"])
def test_repeated_frequencies_get_orthogonal_shapes(mass_kind):
    """A round section: every bending frequency is double (small model, dense path)."""
    st = uniform_deck(100.0, 6, 10.0, ROUND, "clamped")
    m = natural_modes(st, 6, mass_kind=mass_kind)
    assert m.system.n_dofs <= 60
    G = m.shapes.T @ (m.system.M @ m.shapes)
    np.testing.assert_allclose(G, np.eye(6), atol=1e-12)
    R = m.system.K @ m.shapes - (m.system.M @ m.shapes) * m.omega**2
    assert np.abs(R).max() < 1e-9 * np.abs(m.system.K).max()
    assert m.frequencies[0] == pytest.approx(m.frequencies[1], rel=1e-12)


def test_consistent_mass_deck_fraction_is_one():
    """All mass is deck mass; the consistent mass couples nodes and rotations
    (the old diagonal-only estimate gave 0.67-0.74 here)."""
    m = natural_modes(case1(mass_kind="consistent").structure, 10, mass_kind="consistent")
    np.testing.assert_allclose(m.deck_fraction, 1.0, atol=1e-12)
    assert m.labels == natural_modes(case1().structure, 10).labels


def test_labels_without_symmetry_plane_have_no_side():
    st = replace(case1().structure, symmetry_x=None)
    m = natural_modes(st, 4)
    assert m.labels == ("V", "T", "L", "V")
    assert np.all(np.isnan(m.symmetry))


def test_labels_asymmetric_supports_keep_side_by_correlation():
    st = uniform_deck(300.0, 30, 40.0, case1().structure.elements[0].section, "clamped-pinned")
    m = natural_modes(st, 4)
    assert all(lab[:2] in ("S-", "A-") for lab in m.labels)


def test_too_many_modes():
    st = uniform_deck(100.0, 4, 10.0, ROUND, "simply-supported")
    n_mass = int(np.count_nonzero(assemble(st).M.diagonal()))
    with pytest.raises(ValueError, match="n_modes"):
        natural_modes(st, n_mass + 1)
    assert natural_modes(st, n_mass).n_modes == n_mass
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="n_modes"):
            natural_modes(st, bad)


def test_shift_selects_nearest_modes_on_both_paths():
    sec = case1().structure.elements[0].section  # distinct frequencies
    small = uniform_deck(300.0, 6, 40.0, sec, "simply-supported")
    big = uniform_deck(300.0, 30, 40.0, sec, "simply-supported")
    for st in (small, big):
        ref = natural_modes(st, 8).omega ** 2
        sigma = 0.5 * (ref[4] + ref[5]) + 0.1 * (ref[5] - ref[4])  # nearest: 6, 5, then 7 or 4
        got = natural_modes(st, 2, sigma=sigma).omega ** 2
        np.testing.assert_allclose(got, ref[4:6], rtol=1e-9)


def test_shift_invert_modes_are_the_natural_modes_with_smaller_residuals():
    """Lumped humen (massless bending rotations): the modes nearest a shift
    inside the spectrum and the lowest ones are :func:`natural_modes`' (the
    same frequencies, shapes up to sign, labels), and their residuals
    ``||K x - w^2 M x|| / ||K x||`` are no larger; a consistent mass matrix
    takes natural_modes' own path."""
    from flutterbench.cases import get_case
    from flutterbench.structure.modes import shift_invert_modes
    system = assemble(get_case("humen").structure)
    assert np.count_nonzero(system.M.diagonal() == 0) > 0          # massless DOFs

    def residual(m):
        V = m.shapes
        return (np.linalg.norm(system.K @ V - (system.M @ V) * m.omega**2, axis=0)
                / np.linalg.norm(system.K @ V, axis=0))

    low = natural_modes(system, 40).omega ** 2
    for n, sigma in ((12, 0.5 * (low[25] + low[26])), (10, 0.0)):
        ref = natural_modes(system, n, sigma=sigma)
        got = shift_invert_modes(system, n, sigma=sigma)
        np.testing.assert_allclose(got.frequencies, ref.frequencies, rtol=1e-10)
        G = np.abs(ref.shapes.T @ (system.M @ got.shapes))
        np.testing.assert_allclose(np.linalg.svd(G, compute_uv=False), 1.0, atol=1e-8)
        np.testing.assert_allclose(got.shapes.T @ (system.M @ got.shapes), np.eye(n),
                                   atol=1e-10)
        assert got.labels == ref.labels
        assert residual(got).max() <= max(residual(ref).max(), 1e-10)
    consistent = assemble(get_case("humen").structure, "consistent")
    a, b = shift_invert_modes(consistent, 6), natural_modes(consistent, 6)
    np.testing.assert_array_equal(a.omega, b.omega)
