"""Studies on real Dask clusters: the default local cluster, and a
``dask scheduler`` with two ``dask worker`` processes started by hand on
loopback; seeded Monte Carlo; interrupt (SIGKILL, SIGINT) and resume.

Every cell is compared with the single solve of its point, built from
scratch through the public API (``build_problem`` of the varied case and
``get_solver(name).run``), not through the study's own code path.
"""
import os
import signal
import socket
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np
import pytest
import xarray as xr

from flutterbench.aero import ScaledDerivatives
from flutterbench.cases import build_problem, get_case
from flutterbench.solvers import get_solver
from flutterbench.studies import load_study, parse_study, run_study
from flutterbench.studies.checkpoint import Checkpoint

from helpers.casefiles import scaled_case1

GRID = """\
case = "case1"
solvers = ["full-order", "multimode"]
speeds = "0:180:10"
[grid]
damping = [0.0, 0.01]
air_density = [1.248, 1.4]
modes = [4, 6]
"""

MC = """\
case = "case1"
solvers = ["multimode"]
speeds = "0:220:10"
[options.multimode]
modes = 4
[sample]
n = 4
seed = 3
[sample.scale]
stiffness = 0.05
mass = 0.05
A2 = 0.1
"""

#: cheap points for the interrupt tests (about 3 s on 2 idle workers)
N_LONG = 30
LONG = """\
case = "case1"
solvers = ["multimode"]
speeds = "0:180:10"
[options.multimode]
modes = 4
[grid]
damping = [%s]
""" % ", ".join(f"{0.0005 * k:.4f}" for k in range(N_LONG))


def data_only(ds):
    out = ds.copy()
    out.attrs = {}
    return out


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def flutterbench_cmd(*args):
    return [sys.executable, "-m", "flutterbench", *args]


#: the CLI with Ctrl-C handled as in a terminal: a test run in the background
#: (``cmd &``, nohup) ignores SIGINT, and a child inherits that
INTERACTIVE = ("import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
               "from flutterbench.cli import main; sys.exit(main(sys.argv[1:]))")


@pytest.fixture(scope="module")
def grid_local(tmp_path_factory):
    """The grid study on the default local cluster (2 worker processes)."""
    d = tmp_path_factory.mktemp("grid")
    (d / "grid.toml").write_text(GRID)
    run_study(load_study(d / "grid.toml"), d / "local.nc", workers=2, progress=False)
    return d


@pytest.fixture(scope="module")
def scheduler():
    """``dask scheduler`` and two ``dask worker`` processes on loopback."""
    from distributed import Client
    port = free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    procs = [subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host",
                               "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "dask", "worker", addr, "--nthreads", "1",
                 "--nworkers", "1", "--host", "127.0.0.1", "--no-dashboard"],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env))
        with Client(addr, timeout=60) as c:
            c.wait_for_workers(2, timeout=120)
        yield addr
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


def direct(solver, speeds, modes, damping, rho):
    """The single solve of one grid point, from a rebuilt case."""
    case = replace(get_case("case1"), air_density=rho)
    p = build_problem(case, n_modes=10, damping_ratio=damping or None)
    opts = {"modes": int(modes)}
    if solver == "full-order":
        opts.update(critical_only=True, wind_speeds=speeds)
    else:
        opts["wind_speeds"] = [speeds[0], speeds[-1]]
    return get_solver(solver).run(p, **opts)


def test_grid_equals_single_solves(grid_local):
    ds = xr.load_dataset(grid_local / "local.nc")
    assert ds["critical_wind_speed"].dims == ("solver", "damping", "air_density", "modes")
    assert ds.attrs["n_points"] == 16 and ds.attrs["n_failed"] == 0
    assert "LocalCluster (2 worker processes" in ds.attrs["engine"]
    assert ds.attrs["study"] == GRID and ds.attrs["dask_version"]
    speeds = list(np.arange(0.0, 181.0, 10.0))
    worst = 0.0
    for s in ds.solver.values:
        for d in ds.damping.values:
            for rho in ds.air_density.values:
                for m in ds.modes.values:
                    cell = ds.sel(solver=s, damping=d, air_density=rho, modes=m)
                    ref = direct(str(s), speeds, m, float(d), float(rho))
                    assert str(cell["status"].values) == ref.attrs["status"] == "flutter"
                    assert int(cell["critical_mode"]) == int(ref["critical_mode"])
                    for v in ("critical_wind_speed", "critical_frequency"):
                        err = abs(float(cell[v]) / float(ref[v]) - 1)
                        worst = max(worst, err)
                        assert err < 1e-9, (s, d, rho, m, v, err)
    # the grid moves the results: damping raises U_cr, air density lowers it
    u = ds["critical_wind_speed"]
    assert (u.sel(damping=0.01) > u.sel(damping=0.0)).all()
    assert (u.sel(air_density=1.4) < u.sel(air_density=1.248)).all()
    print(f"largest relative difference from the single solves: {worst:.2e}")


def test_scheduler_with_two_workers_gives_identical_output(grid_local, scheduler):
    out = grid_local / "scheduler.nc"
    r = subprocess.run(flutterbench_cmd("study", str(grid_local / "grid.toml"), "-o", str(out),
                                        "--scheduler", scheduler, "--no-progress"),
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert f"written to {out}" in r.stdout
    a, b = xr.load_dataset(grid_local / "local.nc"), xr.load_dataset(out)
    assert f"scheduler at {scheduler} (2 workers" in b.attrs["engine"]
    xr.testing.assert_identical(data_only(a), data_only(b))
    assert not (grid_local / "scheduler.nc.parts").exists()


def test_seeded_monte_carlo_repeats_and_perturbs(tmp_path, scheduler):
    spec = parse_study(MC)
    a = run_study(spec, tmp_path / "a.nc", scheduler=scheduler, progress=False)
    b = run_study(spec, tmp_path / "b.nc", scheduler=scheduler, progress=False)
    xr.testing.assert_identical(data_only(a), data_only(b))
    xr.testing.assert_identical(data_only(a), data_only(xr.load_dataset(tmp_path / "a.nc")))
    assert a["sample_seed"].dtype == np.uint64
    u = a["critical_wind_speed"].sel(solver="multimode").values
    assert np.all(np.isfinite(u)) and len(np.unique(u)) == 4
    nominal = float(direct("multimode", [0.0, 220.0], 4, 0.0, 1.248).critical_wind_speed)
    assert np.all(np.abs(u / nominal - 1) > 1e-6)
    # another seed, other samples
    c = run_study(replace(spec, sample=replace(spec.sample, seed=4)), tmp_path / "c.nc",
                  scheduler=scheduler, progress=False)
    assert not np.array_equal(c["factor"].values, a["factor"].values)
    # each sample equals the single solve of a model rebuilt with its factors
    for i in (0, 3):
        f = dict(zip(a["quantity"].values, a["factor"].isel(sample=i).values))
        case = scaled_case1(stiffness=f["stiffness"], mass=f["mass"])
        p = build_problem(case, n_modes=10)
        p = p.with_derivatives(ScaledDerivatives(p.aero.derivatives, {"A2": f["A2"]}))
        ref = get_solver("multimode").run(p, modes=4, wind_speeds=[0.0, 220.0])
        cell = a.isel(solver=0, sample=i)
        assert float(cell["critical_wind_speed"]) == pytest.approx(
            float(ref.critical_wind_speed), rel=1e-9)
        assert float(cell["critical_frequency"]) == pytest.approx(
            float(ref.critical_frequency), rel=1e-9)


def _interrupt(tmp_path, sig, min_parts=4):
    """Start the LONG study in a subprocess, send ``sig`` to its process group
    once ``min_parts`` checkpoint parts exist; return (output, checkpointed rows)."""
    study = tmp_path / "long.toml"
    study.write_text(LONG)
    out = tmp_path / "long.nc"
    parts = tmp_path / "long.nc.parts"
    proc = subprocess.Popen([sys.executable, "-c", INTERACTIVE, "study", str(study), "-o",
                             str(out), "--workers", "2", "--no-progress",
                             "--checkpoint-interval", "0.01"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        t0 = time.monotonic()
        while len(list(parts.glob("part-*.nc"))) < min_parts:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() - t0 < 300, "no checkpoint written"
            time.sleep(0.02)
        os.killpg(proc.pid, sig)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert not out.exists(), "the study finished before it was interrupted"
    rows = Checkpoint(out, load_study(study).digest()).load()
    assert min_parts <= len(rows) < N_LONG
    return out, rows, proc.returncode, err


def _resume(out, rows, scheduler):
    spec = load_study(out.with_suffix(".toml"))
    with pytest.raises(ValueError, match="pass --resume"):
        run_study(spec, out, scheduler=scheduler, progress=False)
    ds = run_study(spec, out, scheduler=scheduler, resume=True, progress=False)
    assert ds.attrs["points_resumed"] == len(rows)
    assert ds.attrs["points_computed"] == N_LONG - len(rows)
    assert ds.attrs["n_missing"] == 0 and (ds["status"] == "flutter").all()
    assert not Checkpoint(out, spec.digest()).exists()
    # the checkpointed cells are kept as they were, not recomputed
    flat = ds["critical_wind_speed"].values.ravel()
    for k, r in rows.items():
        assert flat[k] == r["critical_wind_speed"]
    return ds


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory, scheduler):
    """The LONG study run to the end without interruption (the reference of
    every interrupted and resumed run, whichever test runs first or alone)."""
    d = tmp_path_factory.mktemp("long")
    return run_study(parse_study(LONG), d / "long.nc", scheduler=scheduler, progress=False)


def test_killed_study_resumes_missing_points_only(tmp_path, scheduler, uninterrupted):
    out, rows, code, _ = _interrupt(tmp_path, signal.SIGKILL)
    assert code == -signal.SIGKILL
    ds = _resume(out, rows, scheduler)
    xr.testing.assert_identical(data_only(ds), data_only(uninterrupted))


def test_ctrl_c_leaves_valid_checkpoint(tmp_path, scheduler, uninterrupted):
    """Ctrl-C (SIGINT to the study's own process group, in a subprocess of
    its own): exit code 130, a valid checkpoint, and the resumed study equal
    to the uninterrupted one."""
    out, rows, code, err = _interrupt(tmp_path, signal.SIGINT, min_parts=2)
    assert code == 130 and "interrupted" in err
    ds = _resume(out, rows, scheduler)
    xr.testing.assert_identical(data_only(ds), data_only(uninterrupted))
