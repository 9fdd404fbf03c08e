"""How full-order tracks its modes across wind speeds.

- From zero wind on a small model, every mode: at U = 0 the shift of the
  first eigen-solve is exactly a natural eigenvalue and the start vector
  exactly its mode (an exactly singular pencil, or an Arnoldi factorization
  that cannot start).
- The correlation of Eq. (15) it reports is unit-free (mass-weighted): the
  same under lengths x s and frequencies x phi.

Both were found by the property suite (:mod:`test_properties`), each on the
example that found it.
"""
import warnings

import pytest

import property_checks as pc
from flutterbench import solve
from flutterbench.cases import build_problem, case1
from strategies import UNIT_FREE_DECK, UNIT_FREE_SCALES, unit_free_derivatives


@pytest.mark.parametrize("elements", [4, 6])
def test_full_order_tracks_every_mode_of_a_small_model_from_zero_wind(elements):
    """At U = 0 the shift of the first eigen-solve is exactly a natural
    eigenvalue and the start vector exactly its mode: the sparse LU of the
    pencil was exactly singular (case1(4), modes 8 and 10) or ARPACK could
    not build its Arnoldi factorization (case1(6), modes 2 and 13)."""
    case = case1(elements)
    problem = build_problem(case, n_modes=pc.mass_dofs(case))
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "frequency iteration did not converge",
                                RuntimeWarning)
        ds = solve(problem, "full-order", wind_speeds=[0.0, 100.0])
    pc.check_zero_wind(problem, ds)


def test_full_order_tracking_is_invariant_under_similarity():
    """Lengths x 3.68, frequencies x 2.36 (mass ratio, radius of gyration and
    frequency ratios kept): the correlations full-order reports must not
    change, whatever the units.  On this deck (near-degenerate S-L/S-T pair
    with lateral-torsional derivatives) the plain Eq. (15) correlation of
    physical eigenvectors, which mixes metres and radians, let the tracked
    torsional mode take another branch at the larger scale, and full-order
    missed the flutter that multimode finds at both scales.  The
    mass-weighted correlation compares kinetic energies and is unit-free."""
    pc.check_unit_free_tracking(UNIT_FREE_DECK, unit_free_derivatives(), *UNIT_FREE_SCALES)
