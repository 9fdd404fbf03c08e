"""With default options, every general solver finds the lowest flutter.

The defaults under test: the natural modes of the flutter band (every mode up
to 2.5 x the first torsional deck mode), the tracked or basis modes chosen
from it by physics, the default speed range, the refinement of damping dips
between grid speeds and the "no lower flutter" certificate.  The references
are independent of all of them:

- random simply supported decks whose second harmonic pair can flutter before
  the fundamental one (f_T1 / f_V1 near 2): the lowest of the continuum
  two-mode closed forms of the harmonics n = 1, 2, 3, which decouple exactly
  on such a deck (:meth:`strategies.DeckSpec.lowest_flutter`);
- a deck with a narrow instability window between grid speeds (a "hump"
  torsional mode): multimode on a dense speed grid;
- the built-in humen and dongting cases: multimode on 40 natural modes.

:mod:`test_properties_catch_breaks` shows each check failing on a broken
framework.
"""
import warnings

import numpy as np
import pytest
from hypothesis import given, settings

import property_checks as pc
from flutterbench import solve
from flutterbench.cases import build_problem, case1
from strategies import SECOND_HARMONIC_DECK, harmonic_decks, hump_derivatives

#: the general solvers and how they are called with their defaults
GENERAL = {"full-order": {}, "full-order --critical-only": {"critical_only": True},
           "multimode": {}}


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", ".*did not converge", RuntimeWarning)
        yield


@pytest.mark.parametrize("solver", list(GENERAL))
def test_second_harmonic_pair_is_found(solver):
    """A deck whose A-V/A-T pair (n = 2) flutters 5 % below the fundamental
    pair: the defaults must report the n = 2 flutter."""
    U, f, n = SECOND_HARMONIC_DECK.lowest_flutter()
    assert n == 2
    ds = pc.solve_with_defaults(SECOND_HARMONIC_DECK.case(40), solver)
    pc.check_lowest(ds, U, f, rtol=5e-3)
    assert ds.attrs["critical_mode_label"] == "A-T"


@settings(max_examples=max(2, settings.default.max_examples // 2))
@given(spec=harmonic_decks())
def test_defaults_find_the_lowest_harmonic_flutter(spec):
    U, f, n = spec.lowest_flutter()
    for solver in GENERAL:
        pc.check_lowest(pc.solve_with_defaults(spec.case(40), solver), U, f, rtol=5e-3,
                        what=f"{solver} (harmonic {n})")


@pytest.fixture(scope="module")
def hump_case():
    return case1(30).with_derivatives(hump_derivatives())


@pytest.fixture(scope="module")
def hump_reference(hump_case):
    """The window's onset from multimode on a 0.05 m/s grid around it."""
    ds = solve(build_problem(hump_case, n_modes=10), "multimode",
               wind_speeds=np.arange(60.0, 90.0, 0.05), certify=False)
    return float(ds.critical_wind_speed), float(ds.critical_frequency)


@pytest.mark.parametrize("solver", list(GENERAL))
@pytest.mark.parametrize("speeds", [None, np.arange(0.0, 181.0, 10.0)],
                         ids=["default-speeds", "10-m/s-steps"])
def test_narrow_window_is_found(solver, speeds, hump_case, hump_reference):
    """The torsional mode of the hump deck is unstable only between about 74.2
    and 75.1 m/s: no speed of either grid lies in the window (nor, in
    general, a point of the K-search's grid), and the coupled flutter at
    137.8 m/s is the wrong answer."""
    U, f = hump_reference
    assert 74.0 < U < 74.4
    ds = pc.solve_with_defaults(hump_case, solver, wind_speeds=speeds)
    pc.check_lowest(ds, U, f, rtol=1e-4)


@pytest.mark.parametrize("case", ["humen", "dongting"])
@pytest.mark.parametrize("solver", ["full-order --critical-only", "multimode"])
def test_bridges_with_defaults_match_multimode_on_40_modes(case, solver, bridge_reference):
    """``flutterbench solve humen`` with defaults (the issue that made this
    file: the first ten modes of humen hold four cable modes and not its S-T
    mode, and the old defaults reported a cable mode at 124 m/s)."""
    U, f = bridge_reference(case)
    ds = pc.solve_with_defaults(case, solver)
    pc.check_lowest(ds, U, f, rtol=1e-2)


@pytest.mark.slow
@pytest.mark.parametrize("case", ["humen", "dongting"])
def test_bridges_full_order_sweep_with_defaults(case, bridge_reference):
    U, f = bridge_reference(case)
    pc.check_lowest(pc.solve_with_defaults(case, "full-order"), U, f, rtol=1e-2)


@pytest.fixture(scope="module")
def bridge_reference():
    cache = {}

    def ref(case):
        if case not in cache:
            ds = solve(build_problem(case, n_modes=40), "multimode", modes=40,
                       wind_speeds=[0.0, 400.0], certify=False)
            cache[case] = float(ds.critical_wind_speed), float(ds.critical_frequency)
        return cache[case]
    return ref
