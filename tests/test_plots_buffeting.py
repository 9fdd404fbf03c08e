"""``fb.plot`` and ``flutterbench plot`` on buffeting results.

The Datasets are built here following the buffeting result schema (issue 22:
``result_kind = "buffeting"``, ``rms_displacement`` and ``psd_displacement``
over wind_speed, station, component (and frequency), ``station_position``,
NaN at and above the flutter speed with ``stable`` false): a single-mode
response per component whose RMS grows as U^2 / (U_cr - U) and whose spectrum
is a resonance peak.  The figure's lines are read back and held against the
Dataset.
"""
import numpy as np
import pytest
import xarray as xr
from scipy.integrate import trapezoid

import flutterbench as fb
from flutterbench.cli import main
from flutterbench.errors import InputTypeError
from helpers.plots import close_figures, lines  # noqa: F401 (a fixture)

COMPONENTS = ("lateral", "vertical", "torsional")


def buffeting_dataset(speeds=(10.0, 20.0, 30.0, 40.0, 50.0, 60.0), u_cr=55.0,
                      stations=range(1, 10), positions=None, n_freq=120):
    U = np.asarray(speeds, float)
    st = np.asarray(list(stations), int)
    x = np.linspace(0.0, 300.0, len(st)) if positions is None else np.asarray(positions, float)
    span = x.max() - x.min()
    f = np.geomspace(0.01, 3.0, n_freq)
    fn = np.array([0.15, 0.12, 0.40])
    shape = np.sin(np.pi * (x - x.min()) / span) + 0.05
    rms = np.empty((len(U), len(st), 3))
    psd = np.empty((len(U), len(st), 3, n_freq))
    for i, u in enumerate(U):
        for c in range(3):
            a = 1e-3 * u ** 2 / abs(u_cr - u) * (0.1 if c == 2 else 1.0)
            rms[i, :, c] = a * shape
            zeta = 0.01 + 0.02 * abs(1 - u / u_cr)
            peak = 1.0 / ((1 - (f / fn[c]) ** 2) ** 2 + (2 * zeta * f / fn[c]) ** 2)
            psd[i, :, c] = (a * shape[:, None]) ** 2 * peak / trapezoid(peak, f)
    stable = U < u_cr
    rms[~stable] = np.nan
    psd[~stable] = np.nan
    dims = ("wind_speed", "station", "component")
    attrs = {"units": "m or rad", "long_name": "displacement"}
    return xr.Dataset(
        {"rms_displacement": (dims, rms, attrs),
         "mean_displacement": (dims, 0.2 * rms, attrs),
         "peak_displacement": (dims, 3.6 * rms, attrs),
         "psd_displacement": (dims + ("frequency",), psd,
                              {"units": "m2 Hz-1 or rad2 Hz-1", "long_name": "spectrum"}),
         "stable": (("wind_speed",), stable, {"units": "1", "long_name": "stable"}),
         "reason": (("wind_speed",), np.where(stable, "", "at or above the flutter speed"),
                    {"units": "1", "long_name": "reason"}),
         "flutter_wind_speed": ((), u_cr, {"units": "m s-1", "long_name": "flutter speed"})},
        coords={"wind_speed": ("wind_speed", U, {"units": "m s-1", "long_name": "wind speed"}),
                "station": ("station", st, {"units": "1", "long_name": "station"}),
                "station_position": ("station", x, {"units": "m", "long_name": "position"}),
                "component": ("component", list(COMPONENTS)),
                "frequency": ("frequency", f, {"units": "Hz", "long_name": "frequency"})},
        attrs={"result_kind": "buffeting", "solver": "multimode", "model_name": "synthetic",
               "Conventions": "CF-1.8"})


pytestmark = pytest.mark.usefixtures("close_figures")


def test_rms_and_spectra_at_default_stations_and_speed():
    ds = buffeting_dataset()
    fig = fb.plot(ds)
    axes = np.array(fig.axes).reshape(2, 3)
    # mid-span x = 150 m is station 5, quarter-span x = 75 m station 3 (9 stations, 0-300 m)
    stable = ds.wind_speed.values < 55.0
    for k, comp in enumerate(COMPONENTS):
        unit = "rad" if comp == "torsional" else "m"
        ax_r, ax_p = axes[:, k]
        assert ax_r.get_xlabel() == "wind speed U (m/s)"
        assert ax_r.get_ylabel() == f"RMS {comp} displacement ({unit})"
        assert ax_p.get_ylabel() == f"PSD of {comp} displacement ({unit}$^2$/Hz)"
        assert ax_p.get_xscale() == ax_p.get_yscale() == "log"
        rl, pl = lines(ax_r, "rms"), lines(ax_p, "psd")
        assert [ln.get_label() for ln in rl] == ["station 5 (x = 150 m)", "station 3 (x = 75 m)"]
        for ln, s in zip(rl, (5, 3)):
            y = np.asarray(ln.get_ydata(), float)
            ref = ds.rms_displacement.sel(station=s, component=comp).values
            np.testing.assert_array_equal(y[stable], ref[stable])
            assert np.isnan(y[~stable]).all()
        # spectra at the highest stable speed, 50 m/s
        for ln, s in zip(pl, (5, 3)):
            ref = ds.psd_displacement.sel(wind_speed=50.0, station=s, component=comp).values
            np.testing.assert_array_equal(ln.get_xdata(), ds.frequency.values)
            np.testing.assert_array_equal(ln.get_ydata(), ref)
        (v,) = lines(ax_r, "spectra-speed")
        assert list(v.get_xdata()) == [50.0, 50.0]
        (span,) = [p for p in ax_r.patches if p.get_gid() == "unstable"]
        x0, x1 = span.get_x(), span.get_x() + span.get_width()
        assert x0 == pytest.approx(55.0) and x1 == pytest.approx(60.0)
        (fl,) = lines(ax_r, "flutter-speed")
        assert list(fl.get_xdata()) == [55.0, 55.0]
    assert "spectra at U = 50 m/s" in fig._suptitle.get_text()
    (note,) = [t for t in fig.texts if t.get_gid() == "footnote"]
    assert note.get_text() == "no response at 60 m/s: at or above the flutter speed"


def test_default_stations_follow_positions_not_numbers():
    # stations numbered 11-19, unevenly placed from 100 to 500 m: mid-span 300 m,
    # quarter-span 200 m
    x = [100.0, 140.0, 190.0, 230.0, 260.0, 310.0, 380.0, 450.0, 500.0]
    ds = buffeting_dataset(stations=range(11, 20), positions=x)
    rl = lines(fb.plot(ds).axes[0], "rms")
    assert [ln.get_label().split(" (")[0] for ln in rl] == ["station 16", "station 13"]


def test_chosen_stations_and_speed():
    ds = buffeting_dataset()
    fig = fb.plot(ds, stations=[2, 8, 9], speed=30.0)
    axes = np.array(fig.axes).reshape(2, 3)
    assert len(lines(axes[0, 1], "rms")) == 3
    (ln,) = [p for p in lines(axes[1, 1], "psd") if p.get_label().startswith("station 8 ")]
    ref = ds.psd_displacement.sel(wind_speed=30.0, station=8, component="vertical").values
    np.testing.assert_array_equal(ln.get_ydata(), ref)
    assert len(lines(fb.plot(ds, stations=4).axes[0], "rms")) == 1


def test_zero_psd_values_are_left_out_on_log_axes():
    ds = buffeting_dataset()
    ds.psd_displacement.values[:, :, :, :5] = 0.0
    ds.psd_displacement.values[:, :, :, 7] = np.nan
    fig = fb.plot(ds, stations=[5])
    (ln,) = lines(fig.axes[3], "psd")
    keep = np.r_[5:7, 8:ds.sizes["frequency"]]
    np.testing.assert_array_equal(ln.get_xdata(), ds.frequency.values[keep])
    ref = ds.psd_displacement.sel(wind_speed=50.0, station=5, component="lateral").values
    np.testing.assert_array_equal(ln.get_ydata(), ref[keep])


def test_no_stable_speed():
    ds = buffeting_dataset(u_cr=5.0)
    fig = fb.plot(ds)
    assert all(not lines(ax, "psd") for ax in fig.axes)
    assert "no stable wind speed" in fig._suptitle.get_text()


def test_bad_stations_and_speeds_name_the_valid_ones():
    ds = buffeting_dataset()
    with pytest.raises(ValueError, match=r"station 99 is not in the result; its stations "
                                         r"are 1-9"):
        fb.plot(ds, stations=[5, 99])
    with pytest.raises(ValueError, match=r"speed 35: not a wind speed of the result; its "
                                         r"speeds are 10, 20, 30, 40, 50, 60 m/s"):
        fb.plot(ds, speed=35)
    with pytest.raises(ValueError, match=r"speed 60: the response there is NaN.*stable "
                                         r"speeds are 10, 20, 30, 40, 50 m/s"):
        fb.plot(ds, speed=60.0)
    with pytest.raises(InputTypeError, match="station numbers are integers"):
        fb.plot(ds, stations="5")
    with pytest.raises(ValueError, match="k_method: only for flutter results"):
        fb.plot(ds, k_method=True)
    with pytest.raises(ValueError, match="incomplete buffeting result .*psd_displacement"):
        fb.plot(ds.drop_vars("psd_displacement"))


def test_saved_buffeting_result_and_cli(tmp_path, capsys):
    ds = buffeting_dataset()
    path = fb.save_result(ds, tmp_path / "b.nc")
    out = tmp_path / "b.svg"
    assert main(["plot", str(path), "--stations", "5,3", "--speed", "30", "-o", str(out)]) == 0
    assert str(out) in capsys.readouterr().out
    assert out.read_bytes()[:5] == b"<?xml"
    fig = fb.plot(path, speed=30.0)
    ref = ds.psd_displacement.sel(wind_speed=30.0, station=5, component="lateral").values
    np.testing.assert_allclose(lines(fig.axes[3], "psd")[0].get_ydata(), ref, rtol=0, atol=0)


@pytest.mark.parametrize("argv, words", [
    (["--stations", "5,99"], ["--stations: station 99 is not in the result", "1-9"]),
    (["--stations", "5,x"], ["--stations 5,x: expected station numbers"]),
    (["--speed", "35"], ["--speed 35: not a wind speed of the result",
                         "10, 20, 30, 40, 50, 60 m/s"]),
    (["--speed", "fast"], ["--speed fast: expected a wind speed in m/s"]),
    (["--k-method"], ["--k-method: only for flutter results"]),
])
def test_cli_bad_buffeting_options(tmp_path, capsys, argv, words):
    path = fb.save_result(buffeting_dataset(), tmp_path / "b.nc")
    assert main(["plot", str(path), *argv]) == 2
    captured = capsys.readouterr()
    lines_ = captured.err.strip().splitlines()
    assert len(lines_) == 1 and lines_[0].startswith("flutterbench: error: ")
    for w in words:
        assert w in lines_[0]
    assert not path.with_suffix(".png").exists()


def test_many_reasons_are_summarised():
    ds = buffeting_dataset(speeds=np.arange(10.0, 100.0, 10.0), u_cr=15.0)
    ds["reason"] = ("wind_speed", np.array([""] + [f"reason {i}" for i in range(1, 9)]))
    (note,) = [t for t in fb.plot(ds).texts if t.get_gid() == "footnote"]
    rows = note.get_text().splitlines()
    assert rows[:5] == [f"no response at {10 * (i + 1)} m/s: reason {i}" for i in range(1, 6)]
    assert rows[5] == ("no response at 70, 80, 90 m/s: 3 further reasons (the result's "
                       "'reason' variable)")
