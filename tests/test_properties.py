"""Property-based solver agreement tests (the properties are listed in docs/testing.md).

Each test draws bounded, realistic examples from :mod:`strategies` and runs a
check of :mod:`property_checks`.  The number of examples comes from the
hypothesis profile (``ci`` by default, ``thorough`` with
``pytest --hypothesis-profile=thorough`` or ``FLUTTERBENCH_HYPOTHESIS=thorough``;
see ``tests/conftest.py``).  That every property can fail is shown in
:mod:`test_properties_catch_breaks`.
"""
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import property_checks as pc
from flutterbench.cases import build_problem
from flutterbench.solvers import available_solvers, get_solver
from flutterbench.structure import assemble
from strategies import (convention_names, decks, derivative_sets,
                        derivative_values, harmonic_motions, perturbed_theodorsen)

#: pure-numpy properties afford many more examples than solver runs
FAST = settings(max_examples=25 * settings.default.max_examples)


@pytest.fixture(autouse=True)
def _quiet_unconverged():
    """Unconverged (speed, mode) points are flagged in the result and
    excluded by the checks; their RuntimeWarning is expected noise here."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", ".*did not converge", RuntimeWarning)
        yield


@pytest.mark.parametrize("solver", sorted(available_solvers()))
@given(spec=decks(), derivatives=derivative_sets(), elements=st.integers(8, 16))
def test_zero_wind_gives_natural_frequencies(solver, spec, derivatives, elements):
    problem = build_problem(spec.case(elements, derivatives))
    s = get_solver(solver)
    ds = s.run(problem, wind_speeds=spec.wind_speeds(2, 0.5))
    pc.check_zero_wind(problem, ds, rtol=s.rtol_frequency)


@pytest.mark.slow
@given(spec=decks(), derivatives=derivative_sets(), elements=st.integers(4, 6),
       damping_form=st.sampled_from(["rayleigh", "modified"]))
def test_multimode_on_all_modes_equals_full_order(spec, derivatives, elements, damping_form):
    pc.check_all_modes(spec.case(elements, derivatives), spec.wind_speeds(9, 2.0),
                       damping_form=damping_form)


@pytest.mark.slow
@given(spec=decks(supports="simply-supported", damping=False))
def test_solvers_agree_and_converge_to_the_closed_form(spec):
    pc.check_refinement(spec, meshes=(8, 16))


@pytest.mark.slow
@given(spec=decks(), derivatives=derivative_sets(), elements=st.integers(8, 10),
       data=st.data())
def test_renumbering_changes_nothing(spec, derivatives, elements, data):
    case = spec.case(elements, derivatives)
    n_dofs = assemble(case.structure).n_dofs
    nodes = data.draw(st.permutations(range(elements + 1)), label="node permutation")
    dofs = data.draw(st.permutations(range(n_dofs)), label="DOF permutation")
    pc.check_renumbering(case, spec.wind_speeds(6, 2.0), np.array(nodes), np.array(dofs))


@pytest.mark.slow
@given(spec=decks(), derivatives=derivative_sets(),
       length=st.floats(0.2, 5.0), frequency=st.floats(0.3, 3.0))
def test_dimensional_similarity(spec, derivatives, length, frequency):
    pc.check_similarity(spec, length, frequency, elements=8, derivatives=derivatives)


@FAST
@given(values=derivative_values(), source=convention_names, target=convention_names,
       motion=harmonic_motions(), K=st.floats(0.05, 20.0), U=st.floats(5.0, 150.0),
       B=st.floats(5.0, 60.0), rho=st.floats(1.0, 1.4))
def test_conventions_round_trip_and_keep_forces(values, source, target, motion, K, U, B,
                                                rho):
    pc.check_conventions(values, source, target, motion, K, U, B, rho)


@pytest.mark.slow
@given(spec=decks(damping=False), base=perturbed_theodorsen(), convention=convention_names,
       nodes=st.integers(12, 25))
def test_table_convention_does_not_change_the_solution(spec, base, convention, nodes):
    pc.check_table_convention(spec.case(8), base, np.geomspace(0.5, 60.0, nodes), convention,
                              spec.wind_speeds(9, 2.0))


@pytest.mark.slow
@given(spec=decks(damping=False), derivatives=derivative_sets(), elements=st.integers(8, 12))
def test_aerodynamic_work_vanishes_at_the_critical_speed(spec, derivatives, elements):
    problem = build_problem(spec.case(elements, derivatives))
    out = pc.check_work(problem, spec.wind_speeds(9, 2.0))
    assume(out is not None)
