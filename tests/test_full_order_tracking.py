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

import numpy as np
import pytest

import property_checks as pc
from flutterbench import solve
from flutterbench.cases import build_problem, case1
from strategies import DeckSpec, PerturbedTheodorsen, TabulatedDerivatives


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
    spec = DeckSpec(span=947.0452657484332, width=58.99076038736283, mass=43429.27444226912,
                    mass_moment=12301964.975518825, EI_vertical=2654680418966295.0,
                    EI_lateral=3407017903309196.5, GJ=29565852470718.12,
                    EA=12831162560608.027, supports="clamped-pinned", air_density=1.248)
    base = PerturbedTheodorsen(
        a=[-0.097, 0.144, -0.0, 0.1, 0.0, -0.012, 0.0, 0.175],
        b=[0.0, 0.0, -0.197, -0.0, 0.078, -0.114, -0.094, -0.048], K0=1.43,
        extra=[0.0, 0.0, 0.0118, -0.1, -0.1129, 0.0, -0.0748, 0.0, 0.0, -0.0716])
    d = TabulatedDerivatives.sample(base, np.geomspace(0.5, 60, 16), "paper")
    s, phi = 3.684315041729221, 2.3551843179337806
    speeds = spec.wind_speeds(9, 2.5)
    corr, crit = [], []
    for sp_, U in ((spec, speeds), (spec.scaled(s, phi), speeds * s * phi)):
        problem = build_problem(sp_.case(8, d))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            ds = solve(problem, "full-order", wind_speeds=U, modes=[3])
        corr.append(ds.correlation.values[:3, 0])
        crit.append(float(ds.critical_wind_speed))
    np.testing.assert_allclose(corr[1], corr[0], rtol=1e-6)
    assert np.isfinite(crit[0]) and abs(crit[1] / (crit[0] * s * phi) - 1) < 1e-6
