"""Studies on Dask: throughput with 1 and 2 workers, per-task overhead vs solve time.

    python3 benchmarks/bench_study.py [--points 24] [--out benchmarks/results/study]

For two kinds of point on case 1 -- ``multimode`` with 4 modes (two speeds,
the study's default for a solver without a critical-only mode) and
``full-order`` critical point -- it measures:

* the serial solve time of one point in this process (``solve_point``, the
  worker's function, after a warm-up that builds the cached structure);
* for a local cluster of 1 and of 2 single-threaded worker processes: the
  cluster's start-up time, and the wall time of a study of ``--points``
  points (``run_study`` on the running cluster, checkpoints and the output
  file included, after a warm-up study), hence points per second, the
  speed-up of 2 workers over 1, and the per-task overhead
  ``wall x workers / points - mean solve time`` (solve time measured on the
  workers);
* the same points solved by 1 and 2 plain processes without Dask (what the
  machine gives at that moment: on a shared machine 2 processes may not get
  2 cores), and Dask's throughput relative to it;
* the bare Dask round trip of a trivial task (``client.map`` of 200 no-ops).

Writes ``results.json`` and ``results.md`` to ``--out`` and rewrites the
study section of ``benchmarks/README.md`` (unless ``--no-readme``).  The
machine is shared: the load average is recorded with the results, and
ratios compare numbers of the same run.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from flutterbench.studies import dask_client, parse_study, run_study  # noqa: E402
from flutterbench.studies.points import tasks  # noqa: E402
from flutterbench.studies.worker import solve_point  # noqa: E402

KINDS = {
    "multimode, 4 modes": ('solvers = ["multimode"]\n[options.multimode]\nmodes = 4\n'),
    "full-order, critical point": ('solvers = ["full-order"]\n'),
}


def study_text(kind, n, offset=0.0):
    """``n`` points of one kind: a grid of damping ratios on case 1."""
    d = ", ".join(f"{offset + 1e-4 * k:.5f}" for k in range(n))
    return f'case = "case1"\nspeeds = "0:180:10"\n{KINDS[kind]}[grid]\ndamping = [{d}]\n'


def serial(kind, n):
    spec = parse_study(study_text(kind, n))
    ts = list(tasks(spec))
    solve_point(ts[0])                       # warm-up: imports and the cached structure
    times = [solve_point(t)["solve_time"] for t in ts[1:]]
    return float(np.median(times))


def _batch(kind, n):
    """Serial loop in one process: (start, end) wall-clock times after a warm-up."""
    ts = list(tasks(parse_study(study_text(kind, n + 1))))
    solve_point(ts[0])
    t0 = time.time()
    for t in ts[1:]:
        solve_point(t)
    return t0, time.time()


def plain_processes(kind, procs, n):
    """Points per second of ``procs`` plain processes solving ``n`` points each
    (no Dask): what the machine gives at that moment, the baseline of the
    clusters' speed-up (a shared machine may not have ``procs`` free cores)."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(procs, mp_context=mp.get_context("spawn")) as ex:
        spans = list(ex.map(_batch, [kind] * procs, [n] * procs))
    wall = max(b for _, b in spans) - min(a for a, _ in spans)
    return procs * n / wall


def trivial(x):
    return x


def on_cluster(workers, kinds, n):
    out = {"workers": workers}
    t0 = time.perf_counter()
    with dask_client(workers=workers) as (client, engine):
        out["startup_s"] = time.perf_counter() - t0
        addr = client.scheduler.address
        client.gather(client.map(trivial, range(20)))
        t1 = time.perf_counter()
        client.gather(client.map(trivial, range(200), pure=False))
        out["trivial_task_ms"] = (time.perf_counter() - t1) / 200 * 1e3
        with tempfile.TemporaryDirectory() as tmp:
            for kind in kinds:
                warm = parse_study(study_text(kind, 2 * workers, offset=0.5))
                run_study(warm, Path(tmp) / "warm.nc", scheduler=addr, progress=False)
                spec = parse_study(study_text(kind, n))
                t2 = time.perf_counter()
                ds = run_study(spec, Path(tmp) / "s.nc", scheduler=addr, progress=False)
                wall = time.perf_counter() - t2
                solve = float(ds.attrs["mean_solve_time_s"])
                out[kind] = {"wall_s": wall, "points_per_s": n / wall,
                             "mean_solve_s": solve,
                             "overhead_per_task_s": wall * workers / n - solve,
                             "failed": int(ds.attrs["n_failed"])}
    return out


def environment():
    import dask
    import numpy
    import scipy
    return {"nproc": os.cpu_count(), "python": platform.python_version(),
            "numpy": numpy.__version__, "scipy": scipy.__version__, "dask": dask.__version__,
            "date": time.strftime("%Y-%m-%d %H:%M %Z"), "load_average_start": os.getloadavg()}


def table(res) -> str:
    env = res["env"]
    lines = [f"Machine: {env['nproc']} CPUs, Python {env['python']}, numpy {env['numpy']}, "
             f"scipy {env['scipy']}, dask {env['dask']}; {env['date']}; load average "
             f"{', '.join(f'{x:.2f}' for x in env['load_average_start'])} at start, "
             f"{', '.join(f'{x:.2f}' for x in env['load_average_end'])} at end; "
             f"{res['points']} points per study.", "",
             "| point | serial solve s | workers | points/s | speed-up | plain processes "
             "points/s | Dask / plain | mean solve on worker s | overhead per task s | "
             "overhead / solve |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for kind in res["kinds"]:
        base = None
        for c in res["clusters"]:
            r = c[kind]
            base = base or r["points_per_s"]
            plain = res["plain"][kind][str(c["workers"])]
            lines.append(f"| {kind} | {res['serial'][kind]:.3f} | {c['workers']} | "
                         f"{r['points_per_s']:.2f} | {r['points_per_s'] / base:.2f} | "
                         f"{plain:.2f} | {r['points_per_s'] / plain:.2f} | "
                         f"{r['mean_solve_s']:.3f} | {r['overhead_per_task_s']:.3f} | "
                         f"{r['overhead_per_task_s'] / r['mean_solve_s']:.2f} |")
    lines += ["", "| workers | cluster start-up s | trivial task round trip ms |",
              "|---:|---:|---:|"]
    for c in res["clusters"]:
        lines.append(f"| {c['workers']} | {c['startup_s']:.2f} | {c['trivial_task_ms']:.2f} |")
    return "\n".join(lines) + "\n"


def update_readme(md):
    path = ROOT / "benchmarks" / "README.md"
    text = path.read_text()
    a, b = "<!-- study-results:start -->", "<!-- study-results:end -->"
    if a in text and b in text:
        head, rest = text.split(a, 1)
        path.write_text(head + a + "\n" + md + rest[rest.index(b):])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=24, help="points per study")
    ap.add_argument("--workers", default="1,2", help="cluster sizes, e.g. 1,2")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "study"))
    ap.add_argument("--no-readme", action="store_true")
    args = ap.parse_args(argv)
    res = {"env": environment(), "points": args.points, "kinds": list(KINDS)}
    res["serial"] = {k: serial(k, 6) for k in KINDS}
    sizes = [int(w) for w in args.workers.split(",")]
    res["plain"] = {k: {str(w): plain_processes(k, w, max(4, args.points // w)) for w in sizes}
                    for k in KINDS}
    res["clusters"] = [on_cluster(w, KINDS, args.points) for w in sizes]
    res["env"]["load_average_end"] = os.getloadavg()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(res, indent=1) + "\n")
    md = table(res)
    (out / "results.md").write_text(md)
    print(md)
    if not args.no_readme:
        update_readme(md)


if __name__ == "__main__":
    main()
