"""The built-in studies run through the command and write their figures.

The quick variants run in the default suite.  The full studies (2 to 40
modes on three bridges, 120 solves; 200 Monte Carlo samples on humen: 426 s
and 353 s measured on 2 cores at a load average of about 10) are ``slow``
and run only with ``FLUTTERBENCH_FULL_STUDIES=1``, to keep CI's run short.
"""
import json
import os

import numpy as np
import pytest
import xarray as xr

from flutterbench.cli import main
from flutterbench.studies.builtin import builtin_spec
from flutterbench.studies.builtin.modes_convergence import convergence_rows, summary


def run_builtin(tmp_path, name, quick):
    out = tmp_path / f"{name}.nc"
    argv = ["study", "--builtin", name, "-o", str(out), "--no-progress"]
    assert main(argv + (["--quick"] if quick else [])) == 0
    return xr.load_dataset(out)


def check_modes_convergence(tmp_path, ds):
    png = tmp_path / "modes-convergence.png"
    assert png.stat().st_size > 20_000 and (tmp_path / "modes-convergence.csv").exists()
    assert set(ds["case"].values) == {"case1", "dongting", "humen"}
    assert (ds["status"].sel(solver="full-order") == "flutter").all()
    s = summary(ds)
    # humen flutters in its S-T mode, natural mode 12: a basis without it
    # misses that flutter, a basis with it finds it within 1 %
    mode = s["humen"]["full_order_mode"]
    assert ds.attrs["n_failed"] == 0
    rows = [r for r in convergence_rows(ds) if r["case"] == "humen" and r["residual"] == "none"]
    for r in rows:
        ok = np.isfinite(r["relative_error"]) and abs(r["relative_error"]) < 0.01
        assert ok == (r["modes"] >= mode), r
    assert s["humen"]["modes_needed"] == min(r["modes"] for r in rows if r["modes"] >= mode)
    # case 1: two modes (S-V, S-T) already give the full-order flutter
    assert s["case1"]["modes_needed"] == 2
    # the residual dimension: with the correction, every basis that holds the
    # flutter mode is at least as close as natural modes alone (or within 1e-7)
    assert list(ds["residual"].values) == ["none", "static"]
    both = {(r["case"], r["modes"], r["residual"]): r["relative_error"]
            for r in convergence_rows(ds)}
    for (case, m, res), e in both.items():
        if res == "static" and m >= s[case]["full_order_mode"]:
            assert abs(e) <= max(abs(both[case, m, "none"]), 1e-7), (case, m, e)
    return s


def check_uncertainty(tmp_path, ds, n):
    assert (tmp_path / "derivative-uncertainty.png").stat().st_size > 20_000
    js = json.loads((tmp_path / "derivative-uncertainty.json").read_text())
    assert js["n_samples"] == n and js["n_failed"] == 0
    u = ds["critical_wind_speed"].isel(solver=0).values
    assert ds["factor"].shape == (n, 9) and len(np.unique(u[np.isfinite(u)])) > n // 2
    p = js["probability_of_flutter_at_or_below"]
    assert list(p.values()) == sorted(p.values()) and p["200"] == js["n_flutter"] / n
    assert js["quantiles_m_s"]["0.05"] < js["nominal_m_s"] < js["quantiles_m_s"]["0.95"]
    return js


def test_modes_convergence_quick(tmp_path):
    ds = run_builtin(tmp_path, "modes-convergence", quick=True)
    assert list(ds["modes"].values) == list(builtin_spec("modes-convergence", True)
                                            .grid["modes"])
    check_modes_convergence(tmp_path, ds)


def test_derivative_uncertainty_quick(tmp_path):
    ds = run_builtin(tmp_path, "derivative-uncertainty", quick=True)
    check_uncertainty(tmp_path, ds, 12)


full = pytest.mark.skipif(os.environ.get("FLUTTERBENCH_FULL_STUDIES") != "1",
                          reason="full built-in study: set FLUTTERBENCH_FULL_STUDIES=1")


@pytest.mark.slow
@full
def test_modes_convergence_full(tmp_path):
    ds = run_builtin(tmp_path, "modes-convergence", quick=False)
    assert list(ds["modes"].values) == list(range(2, 41))
    print(check_modes_convergence(tmp_path, ds))


@pytest.mark.slow
@full
def test_derivative_uncertainty_full(tmp_path):
    ds = run_builtin(tmp_path, "derivative-uncertainty", quick=False)
    print(check_uncertainty(tmp_path, ds, 200))
