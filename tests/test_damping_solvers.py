"""Mechanical (Rayleigh) damping in every solver.

With Eq. (10), Eq. (14) and the modified form of Eq. (12) on case 1, all
solvers agree on the critical point, which damping raises; at zero wind each
mode has the prescribed Rayleigh damping; results record the damping they
used (and say so when there is none); Eq. (12) gives another onset than
plain Rayleigh damping; a TOML ``[damping]`` table selects damping.
"""
import warnings

import numpy as np
import pytest

from flutterbench.cases import case1
from flutterbench import solve
from flutterbench.cases import build_problem

SPEEDS = [0.0, 120.0, 150.0]
FREQUENCY_DOMAIN = ("full-order", "multimode", "two-mode")
TD_FAST = dict(steps_per_period=24, periods=8, skip_periods=1.0)
RATIO = 0.005
#: m/s: the undamped full-order critical speed of case 1 as measured (137.8304 m/s;
#: recorded in the README and Table 2 of docs/reproduction.md)
UNDAMPED = 137.83

CONFIGS = {
    # Eq. (10) on the first and last fitted modes: exact ratio at both
    "eq10": dict(damping_fit="two-mode", damping_modes=(1, 2), damping_form="rayleigh"),
    # Eq. (14) least squares over the first ten modes (the paper's Dongting choice)
    "eq14": dict(damping_fit="least-squares", damping_modes=None, damping_form="rayleigh"),
    # the paper's modified form, Eq. (12)
    "eq12": dict(damping_fit="two-mode", damping_modes=(1, 2), damping_form="modified"),
}


def _solve_all(problem):
    out = {}
    with warnings.catch_warnings():
        # mode 1 becomes an overdamped (non-oscillating) branch before 150 m/s
        warnings.filterwarnings("ignore", "frequency iteration did not converge")
        warnings.filterwarnings("ignore", "time-domain check failed")
        out["full-order"] = solve(problem, "full-order", wind_speeds=SPEEDS, modes=[1, 2])
        out["multimode"] = solve(problem, "multimode", wind_speeds=SPEEDS)
        out["two-mode"] = solve(problem, "two-mode", wind_speeds=SPEEDS)
        out["time-domain"] = solve(problem, "time-domain", wind_speeds=SPEEDS, modes=[1, 2],
                                   **TD_FAST)
    return out


@pytest.fixture(scope="module", params=sorted(CONFIGS))
def damped(request):
    problem = build_problem(case1(30), damping_ratio=RATIO, **CONFIGS[request.param])
    return request.param, problem, _solve_all(problem)


def test_solvers_agree_with_damping(damped):
    name, problem, res = damped
    u = {k: float(v.critical_wind_speed) for k, v in res.items()}
    f = {k: float(v.critical_frequency) for k, v in res.items()}
    ufd = np.array([u[k] for k in FREQUENCY_DOMAIN])
    ffd = np.array([f[k] for k in FREQUENCY_DOMAIN])
    assert np.all(np.isfinite(ufd)), u
    assert np.ptp(ufd) / ufd.mean() < 5e-3, u
    assert np.ptp(ffd) / ffd.mean() < 1e-2, f
    assert abs(u["time-domain"] / u["full-order"] - 1) < 1e-2, u
    assert abs(f["time-domain"] / f["full-order"] - 1) < 1e-2, f
    # damping delays this flutter (it is no numerical no-op)
    assert u["full-order"] > UNDAMPED + 0.5
    for ds in res.values():
        assert ds.attrs["status"] == "flutter" and int(ds.critical_mode) == 2


def test_zero_wind_damping_is_the_prescribed_one(damped):
    name, problem, res = damped
    d = problem.damping
    w = problem.modes.omega
    expected = d.modal_ratios(w)
    if d.fit == "two-mode":
        # Eq. (10): exactly the prescribed ratio at the two fitted modes
        np.testing.assert_allclose(expected[[0, 1]], RATIO, rtol=1e-12)
    else:
        # Eq. (14) over ten modes: on the Rayleigh curve, not exact at any one mode
        assert abs(expected[1] / RATIO - 1) > 0.05
    for solver, ds in res.items():
        z0 = ds.damping_ratio.sel(wind_speed=0.0)
        rtol = 1e-4 if solver == "time-domain" else 1e-8
        for m in ds.mode.values:
            np.testing.assert_allclose(float(z0.sel(mode=m)), expected[m - 1], rtol=rtol,
                                       err_msg=f"{solver} mode {m} ({name})")


def test_results_record_the_damping(damped):
    name, problem, res = damped
    d = problem.damping
    for solver, ds in res.items():
        a = ds.attrs
        assert a["problem_damping_ratio"] == RATIO
        assert a["problem_damping_fit"] == d.fit
        assert a["problem_damping_form"] == d.form
        assert a["problem_damping_alpha"] == d.alpha and a["problem_damping_beta"] == d.beta
        assert a["problem_damping_fit_modes"] == ",".join(str(m) for m in d.fit_modes)
        ratios = np.array(a["problem_damping_mode_ratios"].split(","), float)
        np.testing.assert_allclose(ratios, d.modal_ratios(problem.modes.omega), rtol=1e-5)
    if d.fit == "two-mode" and CONFIGS[name]["damping_modes"] == (1, 2):
        assert res["full-order"].attrs["problem_damping_fit_modes"] == "1,2"


def test_modified_form_differs_from_plain_rayleigh():
    """Eq. (12) adds beta (K - Kae) and beta Kae: a different onset than C = alpha M + beta K."""
    u = {}
    for form in ("rayleigh", "modified"):
        p = build_problem(case1(30), damping_ratio=RATIO,
                                     **{**CONFIGS["eq12"], "damping_form": form})
        u[form] = float(solve(p, "full-order", wind_speeds=SPEEDS, modes=[2]).critical_wind_speed)
    assert abs(u["modified"] - u["rayleigh"]) > 0.1, u


def test_undamped_results_say_so():
    problem = build_problem(case1(30))
    ds = solve(problem, "two-mode", wind_speeds=SPEEDS)
    a = ds.attrs
    assert a["problem_damping_form"] == "none" and a["problem_damping_fit"] == "none"
    assert a["problem_damping_ratio"] == 0.0 and a["problem_damping_alpha"] == 0.0


def test_toml_damping_table_selects_damping(tmp_path):
    deck = """
name = "damped-deck"
[deck]
span = 300.0
elements = 30
supports = "simply-supported"
width = 40.0
[deck.section]
EI_vertical = 2.1e12
EI_lateral = 1.8e13
GJ = 4.1e11
mass = 2.0e4
mass_moment = 4.5e6
EA = 2.1e12
[aero]
air_density = 1.248
[damping]
ratio = 0.005
"""
    path = tmp_path / "deck.toml"
    path.write_text(deck)
    problem = build_problem(str(path), damping_fit="two-mode", damping_modes=(1, 2))
    assert problem.damping is not None and problem.damping.ratio == 0.005
    ds = solve(problem, "time-domain", wind_speeds=[0.0, 120.0, 150.0], modes=[2], **TD_FAST)
    assert ds.attrs["problem_damping_ratio"] == 0.005
    np.testing.assert_allclose(float(ds.damping_ratio.sel(wind_speed=0.0, mode=2)), 0.005,
                               rtol=1e-4)
    undamped = build_problem(str(path), damping_ratio=None)
    assert undamped.damping is None
