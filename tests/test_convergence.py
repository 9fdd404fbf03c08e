"""Mesh convergence of a uniform deck to the analytic frequencies, by log-log slope.

Observed orders (relative frequency error vs element length h), simply
supported and clamped decks:

- vertical bending, lumped mass (massless rotations): slope ~4.0, from below.
  The condensed Hermite stiffness is exact at the nodes, so only the mass
  lumping errs, and that at fourth order for the beam operator.
- vertical bending, consistent mass: slope ~4.0 (= 2 (p + 1 - m) for cubic
  elements, p = 3, m = 2), from above (Rayleigh-Ritz upper bound).
- torsion, linear elements: slope ~2.0 for both lumped (from below) and
  consistent mass (from above).

Flutter on refined meshes of a wide deck converges to the continuum closed
form (:func:`property_checks.check_refinement`).
"""
import numpy as np
import pytest

import property_checks as pc
from flutterbench.cases import uniform_deck
from flutterbench.structure import Section, natural_modes
from strategies import DeckSpec

L, EI, GJ, M, IM = 300.0, 2.1e12, 4.1e11, 2.0e4, 4.5e6
SECTION = Section(EA=2.1e14, EI_y=EI, EI_z=1e3 * EI, GJ=GJ, mass=M, mass_moment=IM)
MESHES = (16, 32, 64)
BETA_CLAMPED = (4.730040744862704, 7.853204624095838)


def analytic(kind, n, supports):
    if kind == "torsion":
        return n / (2 * L) * np.sqrt(GJ / IM)  # fork bearings twist-fixed at both ends
    if supports == "simply-supported":
        return n**2 * np.pi / (2 * L**2) * np.sqrt(EI / M)
    return BETA_CLAMPED[n - 1] ** 2 / (2 * np.pi * L**2) * np.sqrt(EI / M)


def nth_frequency(modes, kind, n):
    col = {"bending": 0, "torsion": 2}[kind]  # vertical, torsional energy share
    hits = np.flatnonzero(modes.energy_share[:, col] > 0.99)
    return modes.frequencies[hits[n - 1]]


def errors(kind, n, mass_kind, supports):
    f = analytic(kind, n, supports)
    return np.array([
        nth_frequency(natural_modes(uniform_deck(L, ne, 40.0, SECTION, supports), 8,
                                    mass_kind=mass_kind), kind, n) / f - 1
        for ne in MESHES])


def slope(err):
    h = L / np.asarray(MESHES)
    return np.polyfit(np.log(h), np.log(np.abs(err)), 1)[0]


CASES = [
    # kind, mass, supports, expected slope, sign of the error
    ("bending", "lumped", "simply-supported", 4.0, -1),
    ("bending", "consistent", "simply-supported", 4.0, +1),
    ("bending", "lumped", "clamped", 4.0, -1),
    ("bending", "consistent", "clamped", 4.0, +1),
    ("torsion", "lumped", "simply-supported", 2.0, -1),
    ("torsion", "consistent", "simply-supported", 2.0, +1),
]


@pytest.mark.parametrize("n", [1, 2])
@pytest.mark.parametrize("kind, mass_kind, supports, order, sign", CASES)
def test_convergence_slope(kind, mass_kind, supports, order, sign, n):
    err = errors(kind, n, mass_kind, supports)
    assert np.all(np.sign(err) == sign), err
    assert np.all(np.diff(np.abs(err)) < 0)  # monotone
    assert abs(err[-1]) < 2e-3
    assert slope(err) == pytest.approx(order, abs=0.15), err


# ----------------------------------------------------------------- flutter
# A wide deck (B = 153 m, span/B = 6) on which the closed form gave a
# spurious onset, 978.0 m/s instead of 1014.0 m/s, while the FE solvers
# converge to 1014 (1007.1, 1012.3, 1013.6 m/s at 8, 16, 32 elements): in raw
# (m, rad) coordinates the K-search's companion pencil was so badly scaled
# that QZ returned eigenvalues with residuals of 5e-4 (found by the property
# suite, test_properties.test_solvers_agree_and_converge_to_the_closed_form).
WIDE = DeckSpec(span=916.9790994581297, width=152.82984990968828, mass=175095.5166374867,
                mass_moment=324299893.9765879, EI_vertical=8180070527539769.0,
                EI_lateral=2944825389914316.5, GJ=1950494126823749.5, EA=44750149565342.84,
                supports="simply-supported", air_density=1.15)


def test_closed_form_follows_the_flutter_branch_on_a_wide_deck():
    """two-mode, multimode and full-order agree, and converge like h^2 to the
    continuum closed form (8 -> 16 elements)."""
    pc.check_refinement(WIDE, meshes=(8, 16))
