"""The frequency-domain solvers (full-order, multimode, two-mode) on case 1 and a TOML deck.

They agree on case 1's critical speed (0.5 %) and frequency (1 %), with the
S-T mode fluttering; at zero wind they return the natural frequencies and no
damping; full-order converges to the continuum closed form with a log-log
slope steeper than -1.8; a result survives a netCDF round trip; "no flutter"
is a result, not an error; unknown solvers and options, bad speeds and too
many modes raise ValueError or TypeError, and the CLI turns them into exit
code 2 (its ``solve --json`` prints the summary); a frequency iteration cut
short is flagged as not converged; on a TOML deck, with and without damping,
the solvers agree and the zero-wind damping is the Rayleigh value.
"""
import json

import numpy as np
import pytest

from flutterbench.cases import case1
from flutterbench.cases.case1 import EI_VERTICAL, GJ, MASS, MASS_MOMENT, SPAN, WIDTH
from flutterbench.cli import main
from flutterbench.results import load_result, save_result
from flutterbench import solve
from flutterbench.cases import build_problem
from flutterbench.solvers import get_solver
from flutterbench.solvers.frequency.two_mode import uniform_beam_closed_form
from helpers import shared

SPEEDS = np.arange(0.0, 181.0, 20.0)


@pytest.fixture(scope="module")
def problem():
    """case1(30) with its defaults (built once per session, :mod:`helpers.shared`)."""
    return shared.case1_problem(30)


@pytest.fixture(scope="module")
def results(problem):
    """The three frequency-domain solvers on case 1 over SPEEDS (the full-order
    sweep is shared with test_full_order_fast)."""
    assert np.array_equal(SPEEDS, shared.CASE1_SPEEDS)
    return {name: shared.case1_sweep(name) for name in ("full-order", "multimode", "two-mode")}


def test_solvers_agree_on_case1(results):
    u = {k: float(v.critical_wind_speed) for k, v in results.items()}
    f = {k: float(v.critical_frequency) for k, v in results.items()}
    ref_u, ref_f = u["full-order"], f["full-order"]
    assert 120 < ref_u < 160
    for k in u:
        assert abs(u[k] / ref_u - 1) < 5e-3, u
        assert abs(f[k] / ref_f - 1) < 1e-2, f
    for ds in results.values():
        assert ds.attrs["status"] == "flutter"
        assert ds.mode_label.sel(mode=int(ds.critical_mode)).item() == "S-T"


def test_zero_wind_gives_natural_modes(problem, results):
    for ds in results.values():
        d0 = ds.sel(wind_speed=0.0)
        np.testing.assert_allclose(d0.frequency, ds.natural_frequency, rtol=1e-9)
        np.testing.assert_allclose(d0.damping_ratio, 0.0, atol=1e-9)


def test_full_order_converges_to_closed_form():
    exact = uniform_beam_closed_form(SPAN, WIDTH, EI_VERTICAL, GJ, MASS, MASS_MOMENT, 1.248)
    errs = []
    for n in (30, 60, 120):
        ds = solve(build_problem(case1(n)), "full-order",
                   wind_speeds=np.array([0.0, 120.0, 150.0]), modes=[2])
        errs.append(abs(float(ds.critical_wind_speed) - exact["wind_speed"]))
    slope = np.polyfit(np.log([30, 60, 120]), np.log(errs), 1)[0]
    assert slope < -1.8, (errs, slope)
    assert errs[-1] / exact["wind_speed"] < 1e-4


def test_netcdf_round_trip(results, tmp_path):
    ds = results["full-order"]
    path = save_result(ds, tmp_path / "r.nc")
    back = load_result(path)
    np.testing.assert_array_equal(back.eigenvalue.values, ds.eigenvalue.values)
    assert back.converged.dtype == bool
    np.testing.assert_array_equal(back.converged.values, ds.converged.values)
    assert back.attrs["solver"] == "full-order"
    assert float(back.critical_wind_speed) == float(ds.critical_wind_speed)
    assert list(back.mode_label.values) == list(ds.mode_label.values)
    assert not list(tmp_path.glob("*.part"))


def test_no_flutter_is_a_result(problem):
    ds = solve(problem, "full-order", wind_speeds=[0.0, 50.0, 100.0], modes=3)
    assert ds.attrs["status"] == "no-flutter"
    assert np.isnan(float(ds.critical_wind_speed))
    assert "no tracked mode" in ds.attrs["status_reason"]


def test_unknown_solver_lists_valid_ones():
    with pytest.raises(ValueError, match="full-order"):
        get_solver("nope")


def test_unknown_option_is_rejected(problem):
    with pytest.raises(TypeError, match="valid options"):
        get_solver("full-order").run(problem, bogus=1)


def test_bad_speeds(problem):
    for bad in ([0.0], [0.0, 10.0, 5.0], [-1.0, 10.0], [0.0, np.nan]):
        with pytest.raises(ValueError):
            solve(problem, "multimode", wind_speeds=bad)


def test_modes_beyond_dofs():
    with pytest.raises(ValueError, match="n_modes"):
        build_problem(case1(2), n_modes=50)


def test_multimode_modes_beyond_problem(problem):
    with pytest.raises(ValueError, match="between 1 and 10"):
        solve(problem, "multimode", wind_speeds=SPEEDS, modes=11)


def test_unconverged_iteration_is_flagged(problem):
    with pytest.warns(RuntimeWarning, match="did not converge"):
        ds = solve(problem, "full-order", wind_speeds=[0.0, 100.0], modes=2, max_iter=1)
    assert not bool(ds.converged.sel(wind_speed=100.0).all())


@pytest.mark.parametrize("damping", [None, 0.005])
def test_toml_deck_solvers_agree(deck_file, damping):
    problem = build_problem(str(deck_file(damping)))
    assert (problem.damping is None) == (damping is None)
    speeds = np.linspace(0, 250, 11)
    res = {s: solve(problem, s, wind_speeds=speeds) for s in ("full-order", "multimode",
                                                               "two-mode")}
    u = np.array([float(r.critical_wind_speed) for r in res.values()])
    f = np.array([float(r.critical_frequency) for r in res.values()])
    assert np.all(np.isfinite(u))
    assert np.ptp(u) / u.mean() < 5e-3 and np.ptp(f) / f.mean() < 1e-2
    d0 = res["full-order"].sel(wind_speed=0.0)
    # undamped natural frequency = |lambda| / (2 pi) with proportional damping
    np.testing.assert_allclose(np.abs(d0.eigenvalue) / (2 * np.pi),
                               res["full-order"].natural_frequency, rtol=1e-9)
    if damping:
        # zero wind: each mode's damping is the Rayleigh value alpha/(2w) + beta w/2
        d = problem.damping
        w = problem.modes.omega
        for name, r in res.items():
            z = r.damping_ratio.sel(wind_speed=0.0).values
            np.testing.assert_allclose(z, (d.alpha / (2 * w) + d.beta * w / 2)[r.mode - 1],
                                       rtol=1e-6, err_msg=name)


def test_cli_solve_json(capsys, tmp_path):
    out = tmp_path / "r.nc"
    rc = main(["solve", "case1", "--solver", "two-mode", "--speeds", "0:180:30", "--json",
               "-o", str(out)])
    assert rc == 0
    s = json.loads(capsys.readouterr().out)
    assert s["status"] == "flutter" and s["solver"] == "two-mode" and s["case"] == "case1"
    assert 130 < s["critical_wind_speed"] < 145 and s["critical_mode"] == 2
    assert out.exists()


@pytest.mark.parametrize("argv, msg", [
    (["solve", "case1", "--solver", "nope"], "unknown solver"),
    (["solve", "case1", "--speeds", "0:100:0"], "step must be positive"),
    (["solve", "case1", "--speeds", "0:100"], "START:STOP:STEP"),
    (["solve", "case1", "--solver", "multimode", "--modes", "500"], "--modes 500"),
])
def test_cli_solve_errors(capsys, argv, msg):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert msg in err and "Traceback" not in err
