"""``fb.plot`` and ``flutterbench plot`` on flutter results of every solver.

The figure's content is read back from its artists (their ``gid``) and held
against the Dataset it was drawn from: one frequency and one damping line per
branch with the Dataset's values, gaps (NaN) exactly where the point has no
converged oscillatory eigenvalue and never a zero there, the critical point
at (U_cr, f_cr) and (U_cr, 0), labels with units, legend from the mode labels.
"""
import warnings

import numpy as np
import pytest
import xarray as xr

import flutterbench as fb
from flutterbench.cli import main
from flutterbench.errors import InputTypeError
from helpers.cli import run_error
from helpers.plots import close_figures, lines  # noqa: F401 (a fixture)

SOLVERS = ("full-order", "multimode", "two-mode", "time-domain")
#: few speeds, flutter (137.83 m/s on case1) inside, mode 1 overdamped at the top
SPEEDS = [0.0, 50.0, 100.0, 130.0, 150.0, 180.0]


@pytest.fixture(scope="module")
def results():
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for s in SOLVERS:
            out[s] = fb.solve("case1", s, wind_speeds=SPEEDS, certify=False)
    return out


pytestmark = pytest.mark.usefixtures("close_figures")


def expected_gaps(ds):
    """Where a solver has no converged oscillatory eigenvalue (independently
    of the plotting code: NaN, a converged flag off, or an overdamped flag)."""
    f, z = ds.frequency.values, ds.damping_ratio.values
    gap = np.isnan(f) | np.isnan(z) | ~ds.converged.values.astype(bool)
    if "overdamped" in ds:
        gap |= ds.overdamped.values.astype(bool)
    return gap


def check_curves(fig, ds):
    ax_f, ax_z = fig.axes
    modes = list(ds.mode.values)
    fl, dl = lines(ax_f, "frequency"), lines(ax_z, "damping")
    assert len(fl) == len(dl) == len(modes)
    gap = expected_gaps(ds)
    for j, (a, b) in enumerate(zip(fl, dl)):
        np.testing.assert_array_equal(a.get_xdata(), ds.wind_speed.values)
        fy, zy = np.asarray(a.get_ydata(), float), np.asarray(b.get_ydata(), float)
        assert np.isnan(fy[gap[:, j]]).all() and np.isnan(zy[gap[:, j]]).all()
        np.testing.assert_array_equal(fy[~gap[:, j]], ds.frequency.values[~gap[:, j], j])
        np.testing.assert_array_equal(zy[~gap[:, j]], ds.damping_ratio.values[~gap[:, j], j])
        assert a.get_color() == b.get_color()
    return gap


@pytest.mark.parametrize("solver", SOLVERS)
def test_each_solver_result_plots(results, solver):
    ds = results[solver]
    fig = fb.plot(ds)
    ax_f, ax_z = fig.axes
    assert ax_f.get_ylabel() == "in-wind frequency (Hz)"
    assert ax_z.get_ylabel() == "damping ratio (1)"
    assert ax_z.get_xlabel() == "wind speed U (m/s)"
    assert ax_f.get_shared_x_axes().joined(ax_f, ax_z)
    check_curves(fig, ds)
    # the critical point on both panels, at the result's values
    assert ds.attrs["status"] == "flutter"
    ucr, fcr = float(ds.critical_wind_speed), float(ds.critical_frequency)
    (cf,), (cz,) = lines(ax_f, "critical"), lines(ax_z, "critical")
    assert list(cf.get_xdata()) == [ucr] and list(cf.get_ydata()) == [fcr]
    assert list(cz.get_xdata()) == [ucr] and list(cz.get_ydata()) == [0.0]
    (zero,) = lines(ax_z, "zero-damping")
    assert set(zero.get_ydata()) == {0.0}
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    labels = [f"mode {m} ({lab})" for m, lab in zip(ds.mode.values, ds.mode_label.values)]
    assert legend[:len(labels)] == labels
    assert legend[-1].startswith(f"flutter: {ucr:.2f} m/s")
    assert f"flutter at {ucr:.2f} m/s" in ax_f.get_title()


def test_gaps_are_present_and_counted(results):
    """case1's first branch loses its oscillation at high speed: the gaps the
    other test checks are really there (full-order stores a placeholder 0
    with an overdamped flag; multimode NaN)."""
    for solver in ("full-order", "multimode"):
        ds = results[solver]
        gap = expected_gaps(ds)
        assert gap[:, 0].any(), solver
        fig = fb.plot(ds)
        y = lines(fig.axes[0], "frequency")[0].get_ydata()
        assert not (np.asarray(y)[gap[:, 0]] == 0).any()
        (note,) = [t for t in fig.texts if t.get_gid() == "footnote"]
        n = int(gap.sum())
        assert f"gaps: {n} (speed, branch) point" in note.get_text()


def test_nan_and_flagged_points_are_gaps_with_reasons(results):
    ds = results["two-mode"].copy(deep=True)
    before = expected_gaps(ds)
    assert not before[2, 0] and not before[3, 1]
    f, z, conv = ds.frequency.values, ds.damping_ratio.values, ds.converged.values
    f[2, 0] = z[2, 0] = np.nan                # no oscillatory eigenvalue: NaN
    f[3, 1] = z[3, 1] = 0.0                   # a placeholder zero, flagged unconverged
    conv[3, 1] = False
    f[1, 0] = z[1, 0] = 0.0                   # a placeholder zero, flagged overdamped only
    over = np.zeros(f.shape, bool)
    over[1, 0] = True
    ds["overdamped"] = (("wind_speed", "mode"), over, {"units": "1", "long_name": "overdamped"})
    status = np.where(before, "overdamped", "ok").astype(object)
    status[1, 0] = status[2, 0] = "overdamped"
    status[3, 1] = "not converged"
    ds["point_status"] = (("wind_speed", "mode"), status.astype(str),
                          {"units": "1", "long_name": "point status"})
    fig = fb.plot(ds)
    gap = check_curves(fig, ds)
    assert gap.sum() == before.sum() + 3
    for j, i in ((0, 1), (0, 2), (1, 3)):
        assert np.isnan(lines(fig.axes[0], "frequency")[j].get_ydata()[i])
        assert np.isnan(lines(fig.axes[1], "damping")[j].get_ydata()[i])
    (note,) = [t for t in fig.texts if t.get_gid() == "footnote"]
    assert "not converged: 1" in note.get_text()
    assert f"overdamped: {before.sum() + 2}" in note.get_text()


def test_no_flutter_in_range_has_no_marker_and_says_so(results):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        ds = fb.solve("case1", "two-mode", wind_speeds=[0.0, 50.0, 100.0], certify=False)
    assert ds.attrs["status"] == "no-flutter"
    fig = fb.plot(ds)
    assert all(not lines(ax, "critical") for ax in fig.axes)
    assert "no flutter in 0-100 m/s" in fig.axes[0].get_title()
    assert not any(t.get_text().startswith("flutter:") for t in fig.legends[0].get_texts())


def with_k_method(ds):
    out = ds.copy(deep=True)
    g = 2.0 * out.damping_ratio.values + 0.01
    out["k_method_damping"] = (("wind_speed", "mode"), g, {
        "units": "1", "long_name": "K-method artificial damping"})
    return out


def test_k_method_damping_dashed_and_named_for_what_it_is(results):
    ds = with_k_method(results["multimode"])
    assert not lines(fb.plot(ds).axes[1], "k-method")
    fig = fb.plot(ds, k_method=True)
    ax_z = fig.axes[1]
    kl = lines(ax_z, "k-method")
    assert len(kl) == ds.sizes["mode"]
    for j, ln in enumerate(kl):
        assert ln.get_linestyle() == "--"
        np.testing.assert_array_equal(ln.get_ydata(), ds.k_method_damping.values[:, j])
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    (entry,) = [t for t in legend if "K-method" in t]
    assert "artificial damping" in entry and "not a damping ratio" in entry
    assert ax_z.get_ylabel() == "damping ratio (1)"   # the physical one, unchanged
    check_curves(fig, ds)


def test_k_method_without_the_variable_is_an_error(results):
    # full-order has no K-method search function (two-mode and multimode do)
    assert "k_method_damping" not in results["full-order"]
    with pytest.raises(ValueError, match="k_method.*no k_method_damping"):
        fb.plot(results["full-order"], k_method=True)


def test_saved_result_plots_the_same(results, tmp_path):
    ds = results["full-order"]
    path = fb.save_result(ds, tmp_path / "r.nc")
    a, b = fb.plot(ds), fb.plot(str(path))
    for ax_a, ax_b in zip(a.axes, b.axes):
        for gid in ("frequency", "damping", "critical"):
            for la, lb in zip(lines(ax_a, gid), lines(ax_b, gid)):
                np.testing.assert_array_equal(la.get_ydata(), lb.get_ydata())
    check_curves(b, fb.load_result(path))


def test_bad_python_input(results):
    with pytest.raises(InputTypeError, match="result must be an xarray.Dataset"):
        fb.plot(42)
    with pytest.raises(ValueError, match="not a flutterbench result"):
        fb.plot(xr.Dataset({"x": ("t", [1.0, 2.0])}))
    with pytest.raises(ValueError, match="stations: only for buffeting results"):
        fb.plot(results["two-mode"], stations=[1])
    with pytest.raises(ValueError, match="select one with ds.sel"):
        fb.plot(xr.concat([results["two-mode"]] * 2, dim="solver"))
    with pytest.raises(ValueError, match="no such file"):
        fb.plot("/nonexistent/r.nc")


# ----- the command line -------------------------------------------------------

@pytest.fixture(scope="module")
def saved(results, tmp_path_factory):
    # full-order: a result without k_method_damping (for the --k-method error)
    return fb.save_result(results["full-order"], tmp_path_factory.mktemp("plot") / "r.nc")


def test_cli_writes_png_beside_the_input(saved, capsys):
    png = saved.with_suffix(".png")
    png.unlink(missing_ok=True)
    assert main(["plot", str(saved)]) == 0
    out = capsys.readouterr().out
    assert str(png) in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("suffix, magic", [(".pdf", b"%PDF"), (".svg", b"<?xml")])
def test_cli_writes_pdf_and_svg(saved, tmp_path, capsys, suffix, magic):
    out = tmp_path / f"fig{suffix}"
    assert main(["plot", str(saved), "-o", str(out)]) == 0
    assert out.read_bytes()[:len(magic)] == magic
    assert str(out) in capsys.readouterr().out


def test_cli_bad_input(saved, tmp_path, capsys):
    msg = run_error(capsys, ["plot", str(tmp_path / "missing.nc")])
    assert "missing.nc: no such file" in msg
    text = tmp_path / "notes.nc"
    text.write_text("not netCDF\n")
    assert "not a netCDF result file" in run_error(capsys, ["plot", str(text)])
    other = tmp_path / "other.nc"
    xr.Dataset({"x": ("t", [1.0, 2.0])}).to_netcdf(other)
    assert "not a flutterbench result" in run_error(capsys, ["plot", str(other)])
    msg = run_error(capsys, ["plot", str(saved), "-o", str(tmp_path / "f.jpg")])
    assert "unknown figure format '.jpg'" in msg and ".png, .pdf, .svg" in msg
    msg = run_error(capsys, ["plot", str(saved), "-o", str(tmp_path / "no" / "f.png")])
    assert "does not exist" in msg
    msg = run_error(capsys, ["plot", str(saved), "--k-method"])
    assert "--k-method" in msg and "no k_method_damping" in msg
    msg = run_error(capsys, ["plot", str(saved), "--stations", "5"])
    assert "--stations: only for buffeting results" in msg
