"""The time-domain solver, its Newmark integrator and its growth measurement.

On case 1 its critical speed matches full-order to 1e-4 and its measured
eigenvalues the frequency-domain ones (1e-5); below the onset the response
decays, above it grows; iterating on the response frequency needs no
eigen-solve and an impulse start gives the same onset; the average-
acceleration scheme conserves the energy of a free vibration to round-off,
and the Cayley map undoes its amplitude and period error on a sampled
oscillator; the envelope and matrix-pencil fits recover known growth rates;
unresolved settings are refused; records are bounded and stop early on
growth; results survive netCDF; the figure script draws Figs. 9-11.
"""
import numpy as np
import pytest
import scipy.sparse as sp

from flutterbench.cases import case1
from flutterbench.results import load_result, save_result, work_count
from flutterbench import solve
from flutterbench.cases import build_problem
from flutterbench.solvers import available_solvers, get_solver
from flutterbench.solvers.time.growth import fit_envelope, fit_pencil
from flutterbench.solvers.time.integrators import (AverageAcceleration, continuous_eigenvalue,
                                              energy)
from flutterbench.solvers.time.time_domain import midspan_node

#: m/s: full-order critical speed of case 1 (30 lumped-mass elements, complete
#: Theodorsen derivatives) as measured, 137.8304 m/s; the README and Table 2 of
#: docs/reproduction.md record it (the paper's 135.1 m/s is 2 % lower, within what
#: DATA.md expects of the complete Theodorsen aerodynamics)
FULL_ORDER_CASE1 = 137.83
# coarse but resolved settings keep the default suite fast
FAST = dict(steps_per_period=24, periods=8, skip_periods=1.0)


@pytest.fixture(scope="module")
def problem():
    return build_problem(case1(30))


@pytest.fixture(scope="module")
def full_order(problem):
    return solve(problem, "full-order", wind_speeds=[0.0, 120.0, 150.0], modes=[2])


@pytest.fixture(scope="module")
def td(problem):
    return solve(problem, "time-domain", wind_speeds=[0.0, 120.0, 150.0], modes=[2], **FAST)


def test_registered():
    assert "time-domain" in available_solvers()
    s = get_solver("time-domain")
    assert s.basis == "physical"
    for name in ("wind_speeds", "modes", "frequency", "time_step", "duration", "measure",
                 "speed_tol", "max_samples", "max_growth"):
        assert name in s.option_names()


def test_critical_speed_matches_full_order(td, full_order):
    u_td, u_fo = float(td.critical_wind_speed), float(full_order.critical_wind_speed)
    assert td.attrs["status"] == "flutter" and int(td.critical_mode) == 2
    assert abs(u_fo / FULL_ORDER_CASE1 - 1) < 1e-4
    assert abs(u_td / u_fo - 1) < 1e-2          # the required agreement (1 %)
    assert abs(u_td / u_fo - 1) < 1e-4          # what the measurement actually achieves
    f_td, f_fo = float(td.critical_frequency), float(full_order.critical_frequency)
    assert abs(f_td / f_fo - 1) < 1e-3
    # the measured eigenvalues are the frequency-domain ones at the same (U, w)
    lam, lam_fd = td.eigenvalue.values, td.frequency_domain_eigenvalue.values
    np.testing.assert_allclose(lam, lam_fd, rtol=1e-5)
    np.testing.assert_allclose(lam, full_order.eigenvalue.values, rtol=1e-5)


def _envelope_trend(ds, role):
    """Ratio of the largest |torsion| in the last and in the second period."""
    a = ds.midspan_torsion.sel(history=role).dropna("time")
    t = a.time.values
    period = 1.0 / float(ds.history_frequency.sel(history=role))
    early = np.abs(a.values[(t >= period) & (t < 2 * period)]).max()
    late = np.abs(a.values[t >= t[-1] - period]).max()
    return late / early


@pytest.mark.parametrize("measure, rtol", [("pencil", 1e-4), ("envelope", 5e-2)])
def test_decay_below_growth_above(problem, measure, rtol):
    uc = FULL_ORDER_CASE1
    ds = solve(problem, "time-domain", wind_speeds=[0.0, 0.95 * uc, 1.05 * uc], modes=[2],
               measure=measure, **FAST)
    g = ds.growth_rate.sel(mode=2).values
    assert g[1] < 0 < g[2], g
    # the sizes match the frequency-domain eigenvalues at the same speeds (the
    # envelope is biased by the decaying partner mode left in the record)
    fd = ds.frequency_domain_eigenvalue.sel(mode=2).values.real
    np.testing.assert_allclose(g[1:], fd[1:], rtol=rtol)
    assert abs(float(ds.critical_wind_speed) / uc - 1) < 1e-2
    # and the stored mid-span histories show it without any fitting
    assert list(ds.history.values) == ["below", "critical", "above"]
    np.testing.assert_allclose(ds.history_wind_speed.values[[0, 2]], [0.95 * uc, 1.05 * uc])
    assert _envelope_trend(ds, "below") < 0.9
    assert _envelope_trend(ds, "above") > 1.1
    assert 0.95 < _envelope_trend(ds, "critical") < 1.05


def test_response_frequency_iteration_needs_no_eigensolver(problem, td):
    ds = solve(problem, "time-domain", wind_speeds=[0.0, 120.0, 150.0], modes=[2],
               frequency="response", **FAST)
    assert work_count(ds, "eigen_solves") == 0
    assert np.isnan(ds.frequency_domain_eigenvalue.values).all()
    assert abs(float(ds.critical_wind_speed) / float(td.critical_wind_speed) - 1) < 1e-4
    assert abs(float(ds.critical_frequency) / float(td.critical_frequency) - 1) < 1e-4
    assert (ds.n_iterations.sel(wind_speed=150.0) > 1).all()


def test_impulse_initial_condition(problem, td):
    ds = solve(problem, "time-domain", wind_speeds=[0.0, 120.0, 150.0], modes=[2],
               initial="impulse", **FAST)
    assert abs(float(ds.critical_wind_speed) / float(td.critical_wind_speed) - 1) < 1e-4
    assert float(ds.midspan_torsion.sel(history="below").isel(time=0)) == 0.0
    with pytest.raises(ValueError, match="does not excite mode 3"):
        solve(problem, "time-domain", wind_speeds=[0.0, 50.0], modes=[3], initial="impulse")


def test_energy_conserved_over_100_periods(problem):
    """No wind, no damping: the energy of a free vibration stays constant."""
    M, K = problem.system.M, problem.system.K
    T1 = 2 * np.pi / problem.modes.omega[0]
    dt = T1 / 40
    ig = AverageAcceleration(M, sp.csr_matrix(M.shape), K, dt)
    # a mid-span kick: many modes, with and without mass DOFs involved
    node = midspan_node(problem.system.structure)
    v = np.zeros(problem.system.n_dofs)
    dofs = list(problem.system.dofs)
    for comp, val in ((2, 1.0), (3, 0.02), (1, 0.5)):
        v[dofs.index(6 * node + comp)] = val
    x = 0.5 * problem.modes.shapes[:, 1] * 1e-3
    e0 = energy(M, K, x, v)
    drift = 0.0
    for _ in range(100 * 40):
        x, v = ig.step(x, v)
        drift = max(drift, abs(energy(M, K, x, v) / e0 - 1))
    assert drift < 1e-3
    assert drift < 1e-9  # average acceleration conserves it to round-off


def test_integrator_eigenvalue_map():
    """A damped oscillator sampled by the scheme: the Cayley map undoes the
    scheme's amplitude and period error exactly; the raw values are off by
    -(w dt)^2 / 4 and -(w dt)^2 / 12."""
    lam = complex(-0.05, 2.0)
    m, c, k = 1.0, -2 * lam.real, abs(lam) ** 2
    dt = 2 * np.pi / 2.0 / 20
    ig = AverageAcceleration(np.eye(1) * m, np.eye(1) * c, np.eye(1) * k, dt)
    tr = ig.run(np.ones(1), np.zeros(1), 400, np.eye(1))
    fit = fit_pencil(tr.time, tr.outputs[:, 0], omega=2.0)
    raw = complex(fit.growth_rate, fit.omega)
    back = continuous_eigenvalue(fit.growth_rate, fit.omega, dt)
    assert abs(back - lam) < 1e-9
    wdt = lam.imag * dt
    assert abs(raw.imag / lam.imag - 1 + wdt**2 / 12) < 0.1 * wdt**2 / 12
    assert abs(raw.real / lam.real - 1 + wdt**2 / 4) < 0.1 * wdt**2 / 4
    assert abs(raw - lam) > 1e-3


def test_singular_effective_stiffness_is_refused():
    z = sp.csr_matrix((2, 2))
    with pytest.raises(ValueError, match="singular"):
        AverageAcceleration(z, z, z, 0.1)
    with pytest.raises(ValueError, match="dt"):
        AverageAcceleration(sp.eye(2), z, sp.eye(2), 0.0)


def test_growth_fits_on_synthetic_signals():
    t = np.linspace(0.0, 80.0, 3201)
    for sigma in (-0.05, 0.0, 0.03):
        s = np.exp(sigma * t) * np.cos(1.5 * t + 1.0)
        for fit in (fit_envelope(t, s), fit_pencil(t, s, omega=1.4)):
            assert abs(fit.growth_rate - sigma) < 1e-5, (fit.method, sigma)
            assert abs(fit.omega - 1.5) < 1e-4
    # a strong decaying partner at another frequency spoils the envelope, not the pencil
    s = np.exp(-0.01 * t) * np.cos(1.5 * t) + 5 * np.exp(-0.05 * t) * np.cos(0.4 * t)
    assert abs(fit_pencil(t, s, omega=1.5).growth_rate + 0.01) < 1e-6
    assert abs(fit_envelope(t, s).growth_rate + 0.01) > 1e-3
    # a non-oscillating divergence (fixed-frequency aerodynamics) is not picked
    s = np.exp(-0.02 * t) * np.cos(1.5 * t) + 1e-6 * np.exp(0.2 * t)
    assert abs(fit_pencil(t, s, omega=1.5).growth_rate + 0.02) < 1e-6
    # a long record is fitted on a bounded number of samples
    tl = np.linspace(0.0, 4000.0, 400_001)
    fit = fit_pencil(tl, np.exp(-1e-3 * tl) * np.cos(1.5 * tl), omega=1.5)
    assert fit.n_points <= 1200 and abs(fit.growth_rate + 1e-3) < 1e-7
    assert not fit_envelope(t[:2], s[:2]).ok


@pytest.mark.parametrize("options, match", [
    (dict(steps_per_period=10), "steps_per_period"),
    (dict(periods=2), "periods"),
    (dict(periods=4, skip_periods=3), "skip_periods"),
    (dict(time_step=0.2), "steps per period"),
    (dict(duration=4.0), "periods"),
    (dict(time_step=1e-4, max_steps=10_000), "max_steps"),
    (dict(frequency="fourier"), "eigen, response"),
    (dict(measure="fft"), "envelope, pencil"),
    (dict(initial="kick"), "mode, impulse"),
    (dict(max_samples=0), "max_samples"),
    (dict(speed_tol=0.0), "speed_tol"),
])
def test_refuses_unresolved_settings(problem, options, match):
    with pytest.raises(ValueError, match=match):
        solve(problem, "time-domain", wind_speeds=[0.0, 100.0], modes=[2], **options)


def test_memory_bounded_and_early_stop(problem):
    ds = solve(problem, "time-domain", wind_speeds=[0.0, 120.0, 180.0], modes=[2],
               periods=60, max_samples=150, max_growth=20.0, steps_per_period=24)
    assert ds.sizes["time"] <= 150
    above = ds.midspan_torsion.sel(history="above")
    assert bool(ds.stopped_early.sel(wind_speed=180.0, mode=2))
    assert not bool(ds.stopped_early.sel(wind_speed=120.0, mode=2))
    assert np.isnan(above.values[-1]) and np.isfinite(above.values[0])
    # stopped once the modal amplitude reached max_growth x its start
    q = np.abs(ds.modal_coordinate.sel(history="above").dropna("time").values)
    assert q.max() < 20.0 * 1.5 * q[0]
    # the shortened run still measures the growth
    g = float(ds.growth_rate.sel(wind_speed=180.0, mode=2))
    fd = float(ds.frequency_domain_eigenvalue.sel(wind_speed=180.0, mode=2).real)
    assert abs(g / fd - 1) < 1e-2


def test_netcdf_round_trip(td, tmp_path):
    back = load_result(save_result(td, tmp_path / "td.nc"))
    np.testing.assert_array_equal(back.midspan_torsion.values, td.midspan_torsion.values)
    np.testing.assert_array_equal(back.eigenvalue.values, td.eigenvalue.values)
    assert list(back.history.values) == ["below", "critical", "above"]
    assert back.stopped_early.dtype == bool
    for name in ("time", "midspan_vertical", "midspan_torsion", "growth_rate"):
        assert back[name].attrs["units"]


def test_no_flutter_keeps_the_highest_run(problem):
    ds = solve(problem, "time-domain", wind_speeds=[0.0, 60.0, 100.0], modes=[2], **FAST)
    assert ds.attrs["status"] == "no-flutter" and np.isnan(float(ds.critical_wind_speed))
    assert list(ds.history.values) == ["highest"]
    assert ds.history_wind_speed.values.tolist() == [100.0]


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:frequency iteration did not converge")
@pytest.mark.filterwarnings("ignore:time-domain check failed")
def test_thorough_time_domain_check(problem):
    """Fine steps, long runs, every measurement: the onset within 0.01 %."""
    fo = solve(problem, "full-order", wind_speeds=np.arange(0.0, 181.0, 10.0), modes=[1, 2])
    for measure in ("pencil", "envelope"):
        ds = solve(problem, "time-domain", wind_speeds=np.arange(0.0, 181.0, 10.0),
                   modes=[1, 2], steps_per_period=80, periods=40, skip_periods=4,
                   measure=measure, speed_tol=1e-4)
        assert abs(float(ds.critical_wind_speed) / float(fo.critical_wind_speed) - 1) < 1e-4


def test_figure_script_writes_figs_9_to_11(tmp_path):
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "paper_figures" / "fig09_11_time_histories.py"
    spec = importlib.util.spec_from_file_location("fig09_11", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = mod.main(tmp_path, periods=8, steps_per_period=24)
    assert [p.name for p in out] == [name for _, _, name in mod.FIGURES]
    for p in out:
        assert p.stat().st_size > 10_000 and p.read_bytes()[:4] == b"\x89PNG"
