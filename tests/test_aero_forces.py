"""Self-excited forces against Theodorsen's physical lift and moment.

Theodorsen (1935, NACA Report 496) for a thin airfoil in harmonic motion,
elastic axis at mid-chord (a = 0), half chord b = B/2, h positive downward,
alpha nose-up, lift positive *upward*, moment nose-up:

    L_up = pi rho b^2 (h'' + U a') + 2 pi rho U b C(k) (h' + U a + b/2 a')
    M    = pi rho b^2 (-U b/2 a' - b^2/8 a'') + pi rho U b^2 C(k) (h' + U a + b/2 a')

with k = b w / U.  The lift is the general-a form
``pi rho b^2 (h'' + U a' - b a a'') + 2 pi rho U b C (h' + U a + b (1/2 - a) a')``
(Bisplinghoff, Ashley & Halfman 1955, ch. 5) at a = 0; the moment follows
from the quarter-chord moment ``-pi rho b^3 (h''/2 + U a' + b/8 a'')`` plus
the lift times the lever b/2 from the quarter chord to mid-chord.  These
formulas are written here from those sources, not from the package.
The Scanlan lift L (positive downward) is ``-L_up``.
"""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from flutterbench.aero import (DERIVATIVE_NAMES, AeroelasticModel, TabulatedDerivatives,
                               TheodorsenDerivatives, theodorsen_function)
from flutterbench.cases import uniform_deck
from flutterbench.structure import Section, assemble

speeds = st.floats(1.0, 200.0)
omegas = st.floats(0.05, 20.0)
widths = st.floats(1.0, 60.0)
amplitudes = st.complex_numbers(min_magnitude=0.1, max_magnitude=10.0, allow_nan=False,
                                allow_infinity=False)


def theodorsen_physical(U, w, B, rho, h, a, approximation="exact"):
    """(L downward, M nose-up) per unit span for h = h e^{iwt}, alpha = a e^{iwt}."""
    b = B / 2
    C = theodorsen_function(b * w / U, approximation)
    s = 1j * w
    hd, hdd, ad, add = s * h, s * s * h, s * a, s * s * a
    quasi = hd + U * a + b / 2 * ad
    L_up = np.pi * rho * b**2 * (hdd + U * ad) + 2 * np.pi * rho * U * b * C * quasi
    M = np.pi * rho * b**2 * (-U * b / 2 * ad - b**2 / 8 * add) \
        + np.pi * rho * U * b**2 * C * quasi
    return -L_up, M


def scanlan_forces(d, U, w, B, rho, h, p, a):
    """(L, D, M) of Eq. (2) with full-width derivatives d (18,), 1/2 rho U^2 B."""
    H = dict(zip(DERIVATIVE_NAMES, d))
    K = B * w / U
    s = 1j * w
    hd, pd, ad = s * h, s * p, s * a
    q = 0.5 * rho * U**2 * B
    L = q * (K * H["H1"] * hd / U + K * H["H2"] * B * ad / U + K**2 * H["H3"] * a
             + K**2 * H["H4"] * h / B + K * H["H5"] * pd / U + K**2 * H["H6"] * p / B)
    D = q * (K * H["P1"] * pd / U + K * H["P2"] * B * ad / U + K**2 * H["P3"] * a
             + K**2 * H["P4"] * p / B + K * H["P5"] * hd / U + K**2 * H["P6"] * h / B)
    M = q * B * (K * H["A1"] * hd / U + K * H["A2"] * B * ad / U + K**2 * H["A3"] * a
                 + K**2 * H["A4"] * h / B + K * H["A5"] * pd / U + K**2 * H["A6"] * p / B)
    return L, D, M


@pytest.mark.parametrize("approximation", ["exact", "jones"])
@settings(deadline=None, max_examples=60)
@given(U=speeds, w=omegas, B=widths, h=amplitudes, a=amplitudes)
def test_theodorsen_set_gives_theodorsen_forces(approximation, U, w, B, h, a):
    rho = 1.248
    d = TheodorsenDerivatives(approximation)(B * w / U)
    L, D, M = scanlan_forces(d, U, w, B, rho, h, 0.0, a)
    L_ref, M_ref = theodorsen_physical(U, w, B, rho, h, a, approximation)
    assert abs(L - L_ref) <= 1e-10 * abs(L_ref)
    assert abs(M - M_ref) <= 1e-10 * abs(M_ref)
    assert D == 0


def test_each_motion_separately():
    """Pure heave and pure pitch, so that no term hides behind another."""
    U, w, B, rho = 60.0, 2.0, 30.0, 1.2
    d = TheodorsenDerivatives()(B * w / U)
    for h, a in ((1.0, 0.0), (0.0, 1.0), (1j, 0.0), (0.0, 1j)):
        L, _, M = scanlan_forces(d, U, w, B, rho, h, 0.0, a)
        L_ref, M_ref = theodorsen_physical(U, w, B, rho, h, a)
        assert L == pytest.approx(L_ref, rel=1e-12)
        assert M == pytest.approx(M_ref, rel=1e-12)


# ----------------------------------------------------------- assembled matrices

SPAN, N_EL, WIDTH, RHO = 120.0, 12, 30.0, 1.25
SECTION = Section(EA=1e11, EI_y=1e11, EI_z=1e12, GJ=1e10, mass=1e4, mass_moment=1e6)


@pytest.fixture(scope="module")
def deck_system():
    return assemble(uniform_deck(SPAN, N_EL, WIDTH, SECTION))


@pytest.fixture(scope="module")
def general_set():
    """All 18 derivatives nonzero, constant in U/(fB): exercises every sign."""
    rng = np.random.default_rng(7)
    vals = rng.uniform(-3, 3, 18)
    return TabulatedDerivatives([0.5, 100.0], np.repeat(vals[:, None], 2, axis=1))


def _full_matrices(model, U, w):
    d = model.derivatives(model.reduced_frequency(U, w))
    kinds = model.kinds()
    Kf = sum(d[j] * model.full_patterns[n] for j, n in enumerate(DERIVATIVE_NAMES) if kinds[j])
    Cf = sum(d[j] * model.full_patterns[n] for j, n in enumerate(DERIVATIVE_NAMES)
             if not kinds[j])
    return w**2 * Kf, w * Cf


def _uniform_field(n_nodes, h, p, a):
    x = np.zeros(6 * n_nodes, complex)
    x[2::6], x[1::6], x[3::6] = -h, p, -a      # h = -uz, p = uy, alpha = -rx
    return x


CASES = [("theodorsen", 80.0, 2.1), ("theodorsen", 15.0, 0.7), ("general", 50.0, 1.3)]


@pytest.mark.parametrize("formulation", ["lumped", "consistent"])
@pytest.mark.parametrize("which,U,w", CASES)
def test_nodal_forces_all_dofs(deck_system, general_set, formulation, which, U, w):
    """Full-DOF patterns: every node carries force per length x tributary length."""
    ds = TheodorsenDerivatives() if which == "theodorsen" else general_set
    model = AeroelasticModel(deck_system, ds, RHO, formulation)
    h, p, a = 0.3 - 0.2j, (0.1 + 0.4j) * (which == "general"), 0.02 + 0.01j
    Kf, Cf = _full_matrices(model, U, w)
    n = deck_system.structure.n_nodes
    F = (Kf + 1j * w * Cf) @ _uniform_field(n, h, p, a)
    L, D, M = scanlan_forces(ds(WIDTH * w / U), U, w, WIDTH, RHO, h, p, a)
    if which == "theodorsen":
        L_ref, M_ref = theodorsen_physical(U, w, WIDTH, RHO, h, a)
        assert L == pytest.approx(L_ref, rel=1e-12) and M == pytest.approx(M_ref, rel=1e-12)
    le = SPAN / N_EL
    trib = np.full(n, le)
    trib[[0, -1]] = le / 2
    scale = max(abs(L), abs(D), abs(M)) * le
    np.testing.assert_allclose(F[2::6], -L * trib, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(F[1::6], D * trib, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(F[3::6], -M * trib, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(F[0::6], 0, atol=1e-12 * scale)
    # bending moments: none lumped; consistent ones cancel inside and are
    # -/+ q le^2 / 12 at the ends (uz = -h: F_ry = L le^2/12 at x = 0)
    ry, rz = np.zeros(n, complex), np.zeros(n, complex)
    if formulation == "consistent":
        ry[[0, -1]] = np.array([1, -1]) * L * le**2 / 12
        rz[[0, -1]] = np.array([1, -1]) * D * le**2 / 12
    np.testing.assert_allclose(F[4::6], ry, atol=1e-12 * scale * le)
    np.testing.assert_allclose(F[5::6], rz, atol=1e-12 * scale * le)


@pytest.mark.parametrize("formulation", ["lumped", "consistent"])
@pytest.mark.parametrize("which,U,w", CASES)
def test_reduced_matrices_interior_nodes(deck_system, general_set, formulation, which, U, w):
    """``matrices(U, w)`` on the constrained DOFs, F_se = (Kae + i w Cae) x."""
    ds = TheodorsenDerivatives() if which == "theodorsen" else general_set
    model = AeroelasticModel(deck_system, ds, RHO, formulation)
    Kae, Cae = model.matrices(U, w)
    h, p, a = 0.3 - 0.2j, (0.1 + 0.4j) * (which == "general"), 0.02 + 0.01j
    n = deck_system.structure.n_nodes
    q = _uniform_field(n, h, p, a)[deck_system.dofs]   # supported DOFs drop out
    F = np.zeros(6 * n, complex)
    F[deck_system.dofs] = (Kae + 1j * w * Cae) @ q
    L, D, M = scanlan_forces(ds(WIDTH * w / U), U, w, WIDTH, RHO, h, p, a)
    le = SPAN / N_EL
    inner = np.arange(2, n - 2)      # away from the supports' missing motion
    node = F.reshape(n, 6)[inner]
    scale = max(abs(L), abs(D), abs(M)) * le
    np.testing.assert_allclose(node[:, 2], -L * le, atol=1e-12 * scale)
    np.testing.assert_allclose(node[:, 1], D * le, atol=1e-12 * scale)
    np.testing.assert_allclose(node[:, 3], -M * le, atol=1e-12 * scale)
    np.testing.assert_allclose(node[:, [0, 4, 5]], 0, atol=1e-12 * scale * le)


def test_nodal_matrices_match_reduced(deck_system):
    """The per-node 3x3 blocks (Matrix27 content) are the lumped matrices."""
    model = AeroelasticModel(deck_system, "theodorsen", RHO, "lumped")
    U, w = 70.0, 1.9
    Kn, Cn = model.nodal_matrices(U, w)
    d = model.derivatives(WIDTH * w / U)
    H = dict(zip(DERIVATIVE_NAMES, d))
    le = SPAN / N_EL
    k = 5
    assert Kn[k, 0, 0] == pytest.approx(0.5 * RHO * w**2 * WIDTH**2 * H["H4"] * le, rel=1e-14)
    assert Cn[k, 2, 2] == pytest.approx(0.5 * RHO * w * WIDTH**4 * H["A2"] * le, rel=1e-14)
    assert Kn[0, 2, 0] == pytest.approx(0.5 * RHO * w**2 * WIDTH**3 * H["A4"] * le / 2,
                                        rel=1e-14)


def test_zero_wind_gives_zero_forces(deck_system):
    model = AeroelasticModel(deck_system, "theodorsen", RHO)
    Kae, Cae = model.matrices(0.0, 1.0)
    assert Kae.nnz == 0 and Cae.nnz == 0


@pytest.mark.parametrize("formulation", ["lumped", "consistent"])
def test_projected_patterns_are_the_plain_projection(general_set, formulation):
    """``Phi^T P_j Phi`` on the DOFs the patterns touch (humen: its cables,
    hangers and towers carry no self-excited force) equals the plain product
    over every DOF, for a random Phi; patterns replaced are projected anew."""
    from flutterbench.cases import get_case
    system = assemble(get_case("humen").structure)
    model = AeroelasticModel(system, general_set, 1.25, formulation)
    Phi = np.random.default_rng(3).standard_normal((system.n_dofs, 7))
    plain = np.stack([Phi.T @ (model.patterns[k] @ Phi) for k in DERIVATIVE_NAMES])
    P = model.projected_patterns(Phi)
    assert P.shape == (18, 7, 7)
    np.testing.assert_allclose(P, plain, rtol=0, atol=1e-13 * np.abs(plain).max())
    # one mode as a 1-D vector
    np.testing.assert_allclose(model.projected_patterns(Phi[:, 2])[:, 0, 0], plain[:, 2, 2],
                               rtol=0, atol=1e-13 * np.abs(plain).max())
    # a new set of patterns (here: one of them doubled) is not projected from the old one
    model.patterns = dict(model.patterns, H4=2 * model.patterns["H4"])
    i = DERIVATIVE_NAMES.index("H4")
    np.testing.assert_allclose(model.projected_patterns(Phi)[i], 2 * plain[i], rtol=0,
                               atol=2e-13 * np.abs(plain).max())
