"""Exact problem transformations used by the studies, against rebuilt models.

``FlutterProblem.scaled`` (K x s, M x m: no new eigen-solve),
``with_air_density``, ``with_derivatives`` (``ScaledDerivatives``) and
``with_damping`` must give the problem that building the varied case from
scratch gives, to round-off: same frequencies, shapes (up to the sign of a
mode), damping and flutter results.
"""
import importlib
import warnings
from dataclasses import replace

import numpy as np
import pytest

from flutterbench.aero import ScaledDerivatives, TabulatedDerivatives, TheodorsenDerivatives
from flutterbench.cases import build_problem, get_case
from flutterbench.cases.case import Case
from flutterbench.cases.deck import uniform_deck
from flutterbench.solvers import get_solver
from flutterbench.structure import Section

N = 8
# the module (the package's attribute case1 is the function)
c1 = importlib.import_module("flutterbench.cases.case1")


def scaled_case1(stiffness=1.0, mass=1.0):
    """case1 rebuilt with every section stiffness x stiffness, masses x mass."""
    m = c1
    sec = Section(EA=m.EA * stiffness, EI_y=m.EI_VERTICAL * stiffness,
                  EI_z=m.EI_LATERAL * stiffness, GJ=m.GJ * stiffness, mass=m.MASS * mass,
                  mass_moment=m.MASS_MOMENT * mass)
    st = uniform_deck(m.SPAN, 30, m.WIDTH, sec, "simply-supported", name="case1")
    return Case(name="case1", structure=st, air_density=m.AIR_DENSITY)


def critical(problem, solver="multimode", **opts):
    opts.setdefault("modes", 6)
    ds = get_solver(solver).run(problem, wind_speeds=[0.0, 220.0], **opts)
    return float(ds.critical_wind_speed), float(ds.critical_frequency)


@pytest.mark.parametrize("s, m", [(1.3, 1.0), (1.0, 0.8), (0.7, 1.25)])
def test_scaled_equals_rebuilt_model(s, m):
    p = build_problem("case1", n_modes=N, damping_ratio=0.01)
    q = p.scaled(stiffness=s, mass=m)
    r = build_problem(scaled_case1(s, m), n_modes=N, damping_ratio=0.01)
    np.testing.assert_allclose(q.modes.omega, r.modes.omega, rtol=1e-10)
    np.testing.assert_allclose(q.modes.omega, p.modes.omega * np.sqrt(s / m), rtol=1e-14)
    sign = np.sign(np.einsum("ik,ik->k", q.modes.shapes, r.system.M @ r.modes.shapes))
    np.testing.assert_allclose(q.modes.shapes, r.modes.shapes * sign,
                               atol=1e-9 * np.abs(r.modes.shapes).max())
    assert q.modes.labels == r.modes.labels
    assert q.damping.alpha == pytest.approx(r.damping.alpha, rel=1e-10)
    assert q.damping.beta == pytest.approx(r.damping.beta, rel=1e-10)
    np.testing.assert_allclose(q.damping.modal_ratios(q.modes.omega),
                               r.damping.modal_ratios(r.modes.omega), rtol=1e-9)
    for solver, opts in (("multimode", {"modes": 6}), ("full-order", {"critical_only": True})):
        np.testing.assert_allclose(critical(q, solver, **opts), critical(r, solver, **opts),
                                   rtol=1e-9)
    # the original is untouched and the variant is recorded
    assert p.system.K is not q.system.K and p.scaled() is p
    assert q.options["stiffness_scale"] == s and any("stiffness x" in a for a in q.assumptions)


def test_with_air_density_equals_rebuilt_case():
    p = build_problem("case1", n_modes=N)
    q = p.with_air_density(1.5)
    r = build_problem(replace(get_case("case1"), air_density=1.5), n_modes=N)
    assert q.air_density == 1.5 and p.air_density == c1.AIR_DENSITY
    assert critical(q) == critical(r)
    with pytest.raises(ValueError, match="air_density"):
        p.with_air_density(-1.0)


def test_with_damping_equals_build_problem():
    p = build_problem("case1", n_modes=N)
    for kw in ({}, {"damping_fit": "two-mode"}, {"damping_modes": [1, 2, 4]},
               {"damping_form": "modified"}):
        r = build_problem("case1", n_modes=N, damping_ratio=0.02, **kw)
        q = p.with_damping(0.02, kw.get("damping_fit"), kw.get("damping_form"),
                           kw.get("damping_modes"))
        assert q.damping == r.damping
    assert p.with_damping(0.02).with_damping(None).damping is None


def test_scaled_derivatives_factor_each_derivative():
    th = TheodorsenDerivatives()
    K = np.array([0.3, 1.0, 2.5])
    f = {"A2": 1.2, "h1": 0.0, "P3*": 2.0}
    s = ScaledDerivatives(th, f)
    expect = th(K).copy()
    expect[7] *= 1.2
    expect[0] *= 0.0
    np.testing.assert_array_equal(s(K), expect)
    assert s.factors == {"H1": 0.0, "P3": 2.0, "A2": 1.2}
    np.testing.assert_array_equal(ScaledDerivatives(th, {})(K), th(K))
    with pytest.raises(ValueError, match="unknown flutter derivative 'Q1'"):
        ScaledDerivatives(th, {"Q1": 1.0})
    with pytest.raises(ValueError, match="finite"):
        ScaledDerivatives(th, {"A2": float("nan")})
    # a table keeps its range and out-of-range policy
    t = TabulatedDerivatives([2.0, 20.0], {"A2": [-0.1, -1.0]}, out_of_range="error")
    st = ScaledDerivatives(t, {"A2": 2.0})
    assert st.reduced_velocity_range == t.reduced_velocity_range
    assert st.nonzero() == ("A2",)
    with pytest.raises(ValueError, match="outside the tabulated range"):
        st(np.array([10.0]))


def test_with_derivatives_scaled_changes_flutter():
    p = build_problem("case1", n_modes=N)
    q = p.with_derivatives(ScaledDerivatives(p.aero.derivatives, {"A2": 1.0}))
    assert critical(q) == critical(p)
    lo = critical(p.with_derivatives(ScaledDerivatives(p.aero.derivatives, {"A2": 3.0})))
    assert lo[0] != critical(p)[0]
    assert "A2 x 3" in p.with_derivatives(
        ScaledDerivatives(p.aero.derivatives, {"A2": 3.0})).metadata()["derivatives"]


def test_scaled_derivatives_forward_the_tables_policy_and_description(tmp_path):
    """Issue 21: ScaledDerivatives kept the range but dropped the table's
    out-of-range policy, its deferral to the critical point and its
    description (path, layout, policy) in the result."""
    t = TabulatedDerivatives([2.0, 20.0], {"A2": [-0.1, -1.0], "H1": [-1.0, -9.0]},
                             out_of_range="clamp", path=tmp_path / "deck.csv", layout="named")
    st = ScaledDerivatives(t, {"A2": 2.0, "H1": 0.0})
    assert st.out_of_range == "clamp"
    d, base = st.describe(), t.describe()
    for k in ("kind", "path", "layout", "out_of_range", "reduced_velocity_min",
              "reduced_velocity_max"):
        assert d[k] == base[k], k
    assert d["table_derivatives"] == "A2"           # H1 scaled to zero
    assert "A2 x 2" in d["source"]
    # the solver template defers the policy: no warning inside the context
    w = ScaledDerivatives(TabulatedDerivatives([2.0, 20.0], {"A2": [-0.1, -1.0]}), {"A2": 2.0})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with w.deferred_range_policy():
            w(np.array([10.0]))
    with pytest.warns(RuntimeWarning, match="outside the tabulated range"):
        w(np.array([10.0]))
