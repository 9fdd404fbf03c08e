#!/usr/bin/env python3
"""Scaling study of the flutter solvers from about 2 000 to 200 000 DOFs.

    python3 benchmarks/run.py            # full study (about 15-20 min on 2 cores)
    python3 benchmarks/run.py --quick    # 2 000 and 20 000 DOFs only (a few minutes)

Writes ``benchmarks/results/`` (``--quick``: ``benchmarks/results/quick/``):
``results.csv`` and ``results.md`` (one row per model size), ``threads.csv``
(1 vs 2 BLAS threads), ``dense.csv`` (the dense state-space baseline),
``scaling.png`` (log-log time vs DOFs) and ``env.json`` (the machine); a full
run also updates the results section of ``benchmarks/README.md``.

Every model size runs in its own subprocess (a clean peak-memory figure, no
caches shared between sizes).  Timings are medians of ``--repeats`` runs
(single runs where marked); ratios compare numbers measured in the same run.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import resource
import subprocess
import sys
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

#: about N DOFs -> approach spans per side of the continuous deck (300 m main
#: span, 24 m approach spans, 2 m elements; see flutterbench.cases.continuous)
SIZES = {2_000: 8, 5_000: 30, 10_000: 67, 20_000: 140, 50_000: 361, 100_000: 729,
         200_000: 1464}
QUICK_SIZES = (2_000, 20_000)
DAMPING = 0.005           # modal damping ratio of the benchmark models (Rayleigh, LSQ fit)
SWEEP_SPEEDS = 11         # speeds of the plotted sweep (0 to the default maximum)
PLAIN_MAX = 20_000        # the paper's procedure (Arnoldi) is run up to this size
DENSE_SIZE = 2_000        # dense state-space baseline at this size
THREAD_SIZES = (20_000, 200_000)


def median_time(fn, repeats, budget=2.0, most=9):
    """(median wall time s, last result) of at least ``repeats`` calls; short
    calls are repeated until they have taken ``budget`` seconds (at most
    ``most`` calls), so that a burst of load on the shared machine moves the
    median less."""
    times, out = [], None
    while len(times) < repeats or (sum(times) < budget and len(times) < most):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return float(np.median(times)), out


def log(msg):
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


# ----------------------------------------------------------------- one size
def worker(size, repeats, quick):
    """All measurements at one model size, with 1 BLAS thread (as Solver.run)."""
    from threadpoolctl import threadpool_limits
    with threadpool_limits(limits=1, user_api="blas"):
        return _worker(size, repeats, quick)


def _worker(size, repeats, quick):
    from flutterbench.aero import AeroelasticModel, get_derivatives
    from flutterbench.cases.continuous import continuous_case
    from flutterbench.cases import build_problem
    from flutterbench.solvers import get_solver
    from flutterbench.solvers.frequency.physical import PhysicalBasis
    from flutterbench.solvers.estimates import default_wind_speeds
    from flutterbench.solvers.frequency.newton import newton
    from flutterbench.problem import FlutterProblem, make_damping
    from flutterbench.results import work_count
    from flutterbench.structure import assemble, natural_modes

    warnings.simplefilter("ignore", RuntimeWarning)
    r = {"size": size}
    fo, mm = get_solver("full-order"), get_solver("multimode")
    # warm-up (imports, first-call costs) on the smallest model of the family, untimed
    small = build_problem(continuous_case(0, damping_ratio=DAMPING))
    fo.run(small, critical_only=True)
    mm.run(small, modes=10, wind_speeds=[0.0, 200.0])
    natural_modes(small.system, 20)
    case = continuous_case(SIZES[size], damping_ratio=DAMPING)
    r["t_assembly"], system = median_time(lambda: assemble(case.structure), repeats)
    r["n_dofs"], r["nnz_K"] = system.n_dofs, system.K.nnz
    r["t_modes10"], modes10 = median_time(lambda: natural_modes(system, 10), repeats)
    r["t_modes20"], _ = median_time(lambda: natural_modes(system, 20), repeats)
    aero = AeroelasticModel(system, get_derivatives(case.derivatives), case.air_density)
    damping = make_damping(modes10, DAMPING)

    def problem_with(modes):
        return FlutterProblem(system, modes, aero, damping, name=case.name)

    problem = problem_with(modes10)
    speeds = default_wind_speeds(problem)
    ends = [speeds[0], speeds[-1]]
    log(f"{size}: N={r['n_dofs']} assembled, modes done")

    # full-order critical point (solve only, and with its modal analysis)
    r["t_fo_crit"], ds = median_time(lambda: fo.run(problem, critical_only=True), repeats)
    r["t_fo_crit_incl_modes"], _ = median_time(
        lambda: fo.run(problem_with(natural_modes(system, 10)), critical_only=True), repeats)
    r["fo_crit_lus"] = work_count(ds, "factorizations")
    r["U_fast"], r["f_fast"] = float(ds.critical_wind_speed), float(ds.critical_frequency)
    r["mode_fast"] = int(ds.critical_mode)
    r["fo_crit_method"] = ds.attrs.get("critical_method", "")
    U_lo, lam_lo = float(ds.wind_speed[0]), complex(ds.eigenvalue.values[0, 0])
    log(f"{size}: full-order critical {r['U_fast']:.6f} m/s in {r['t_fo_crit']:.3f} s")

    # multimode critical point, 10 and 20 modes, with its modal analysis
    for m in (10, 20):
        t, dm = median_time(lambda: mm.run(problem_with(natural_modes(system, m)), modes=m,
                                           wind_speeds=ends), repeats)
        r[f"t_mm{m}_incl_modes"], r[f"U_mm{m}"] = t, float(dm.critical_wind_speed)
    r["ratio_fo_mm10"] = r["t_fo_crit_incl_modes"] / r["t_mm10_incl_modes"]

    # one damped eigen-solve at the lower bracket speed, near the flutter mode
    basis = PhysicalBasis(problem)
    pen = basis.pencil
    x_nat = problem.modes.shapes[:, r["mode_fast"] - 1].astype(complex)
    r["t_eig_arnoldi"], _ = median_time(
        lambda: basis.eig_near(U_lo, lam_lo.imag, lam_lo, 3, x_nat), repeats)
    r["t_eig_newton"], nr = median_time(
        lambda: newton(pen, "eigen", x_nat, (0.0, lam_lo.imag), U=U_lo, tol=1e-8), repeats)
    r["eig_newton_lus"], r["eig_newton_steps"] = nr.n_factor, nr.n_iter
    r["t_lu"], F = median_time(lambda: pen.factor(lam_lo, U_lo, lam_lo.imag), repeats)
    b = np.ones(pen.n, complex)
    r["t_solve"], _ = median_time(lambda: F.solve(b), repeats)
    r["lu_nnz"] = int(F.lu.L.nnz + F.lu.U.nnz)
    r["lu_mb"] = r["lu_nnz"] * (16 + 4) / 2**20

    # memory: numpy/Python allocations of one critical-point solve (tracemalloc)
    tracemalloc.start()
    fo.run(problem, critical_only=True)
    r["traced_peak_mb_fo_crit"] = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()

    # the sweep that fills the Dataset (single run), and the paper's procedure
    t = time.perf_counter()
    sw = fo.run(problem, wind_speeds=np.linspace(speeds[0], speeds[-1], SWEEP_SPEEDS))
    r["t_fo_sweep"] = time.perf_counter() - t
    r["U_sweep"] = float(sw.critical_wind_speed)
    r["sweep_lus"] = work_count(sw, "factorizations")
    log(f"{size}: sweep {r['U_sweep']:.6f} m/s in {r['t_fo_sweep']:.1f} s")
    if size <= PLAIN_MAX:
        t = time.perf_counter()
        pl = fo.run(problem, wind_speeds=np.linspace(speeds[0], speeds[-1], SWEEP_SPEEDS),
                    modes=[r["mode_fast"]], eigensolver="arnoldi")
        r["t_plain_mode"] = time.perf_counter() - t
        r["U_plain"] = float(pl.critical_wind_speed)
    for k in ("U_sweep", "U_plain", "U_mm10", "U_mm20"):
        if k in r:
            r["rel_" + k[2:]] = abs(r[k] / r["U_fast"] - 1)

    if size == DENSE_SIZE:
        r.update(dense_study(problem, speeds, U_lo, lam_lo, repeats, quick))
        r["ratio_dense_fo"] = r["t_dense_estimate"] / r["t_fo_crit_incl_modes"]
    if size in THREAD_SIZES and not (quick and size > max(QUICK_SIZES)):
        r["threads"] = thread_study(fo, problem, pen, lam_lo, U_lo, repeats)
    r["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return r


def dense_study(problem, speeds, U_lo, lam_lo, repeats, quick):
    """The dense baseline: eigen-solves of the paper's procedure x the time of
    one dense 2N x 2N solve; checked end to end on a small model."""
    from dense_baseline import DenseStateSpaceBasis, dense_eig_time, run_procedure
    from flutterbench.cases import case1
    from flutterbench.cases import build_problem
    from flutterbench.solvers.frequency.physical import PhysicalBasis
    from flutterbench.solvers.estimates import default_wind_speeds
    out = {}
    t = time.perf_counter()
    u, n = run_procedure(problem, PhysicalBasis(problem), speeds)
    out["t_paper_sparse"] = time.perf_counter() - t
    out["U_paper"], out["paper_solves"] = u, n
    log(f"dense: paper's procedure with sparse Arnoldi: {n} solves, {u:.6f} m/s")
    out["t_dense_eig"] = dense_eig_time(problem, U_lo, lam_lo.imag, lam_lo,
                                        1 if quick else repeats)
    out["t_dense_estimate"] = out["paper_solves"] * out["t_dense_eig"]
    log(f"dense: one 2N eig {out['t_dense_eig']:.1f} s")
    # end-to-end check of the estimate on a small model
    small = build_problem(case1(10))
    sp_ = default_wind_speeds(small)
    u_s, n_s = run_procedure(small, PhysicalBasis(small), sp_)
    t = time.perf_counter()
    u_d, n_d = run_procedure(small, DenseStateSpaceBasis(small), sp_)
    t_d = time.perf_counter() - t
    te = dense_eig_time(small, 100.0, 2.5, complex(-0.01, 2.5), 5)
    out.update(check_n_dofs=small.system.n_dofs, check_sparse_solves=n_s,
               check_dense_solves=n_d, check_dense_measured=t_d,
               check_dense_estimate=n_s * te, check_U_sparse=u_s, check_U_dense=u_d)
    return out


def thread_study(fo, problem, pen, lam, U, repeats):
    """1 vs 2 BLAS threads for the big sparse kernels and the critical point."""
    from threadpoolctl import threadpool_limits

    from flutterbench.structure import natural_modes
    rows = []
    b = np.ones(pen.n, complex)
    for k in (1, 2):
        with threadpool_limits(limits=k, user_api="blas"):
            t_lu, F = median_time(lambda: pen.factor(lam, U, lam.imag), repeats)
            t_sv, _ = median_time(lambda: F.solve(b), repeats)
            t_md, _ = median_time(lambda: natural_modes(problem.system, 10), repeats)
        fo.blas_threads = k
        t_fo, _ = median_time(lambda: fo.run(problem, critical_only=True), repeats)
        fo.blas_threads = 1
        rows.append({"threads": k, "t_lu": t_lu, "t_solve": t_sv, "t_modes10": t_md,
                     "t_fo_crit": t_fo})
    return rows


# ----------------------------------------------------------------- reporting
COLUMNS = [  # key, header, format
    ("n_dofs", "DOFs", "{:d}"),
    ("t_assembly", "assembly s", "{:.3f}"),
    ("t_modes10", "modes (10) s", "{:.3f}"),
    ("t_modes20", "modes (20) s", "{:.3f}"),
    ("t_eig_arnoldi", "1 eig, Arnoldi s", "{:.4f}"),
    ("t_eig_newton", "1 eig, Newton s", "{:.4f}"),
    ("t_fo_crit", "FO critical s", "{:.3f}"),
    ("t_fo_crit_incl_modes", "FO critical + modes s", "{:.3f}"),
    ("t_mm10_incl_modes", "MM10 + modes s", "{:.3f}"),
    ("t_mm20_incl_modes", "MM20 + modes s", "{:.3f}"),
    ("ratio_fo_mm10", "FO / MM10", "{:.2f}"),
    ("t_fo_sweep", "FO sweep (1 run) s", "{:.2f}"),
    ("peak_rss_mb", "peak RSS MB", "{:.0f}"),
]
AGREE = [
    ("n_dofs", "DOFs", "{:d}"),
    ("U_fast", "U_cr critical-only m/s", "{:.8f}"),
    ("U_sweep", "U_cr sweep m/s", "{:.8f}"),
    ("rel_sweep", "rel. diff", "{:.1e}"),
    ("U_plain", "U_cr Arnoldi/Brent m/s", "{:.8f}"),
    ("rel_plain", "rel. diff", "{:.1e}"),
    ("U_mm10", "U_cr MM10 m/s", "{:.6f}"),
    ("rel_mm10", "rel. diff", "{:.1e}"),
    ("U_mm20", "U_cr MM20 m/s", "{:.6f}"),
    ("rel_mm20", "rel. diff", "{:.1e}"),
    ("f_fast", "f_cr Hz", "{:.6f}"),
    ("fo_crit_lus", "LUs (crit.)", "{:d}"),
    ("sweep_lus", "LUs (sweep)", "{:d}"),
    ("traced_peak_mb_fo_crit", "traced peak MB (crit.)", "{:.1f}"),
    ("lu_mb", "one LU MB", "{:.1f}"),
]


def fmt(row, key, f):
    v = row.get(key)
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "-"
    return f.format(int(v) if "d}" in f else v)


def md_table(rows, cols):
    lines = ["| " + " | ".join(h for _, h, _ in cols) + " |",
             "|" + "|".join("---:" for _ in cols) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(fmt(row, k, f) for k, _, f in cols) + " |")
    return "\n".join(lines)


def exponent(rows, key):
    pts = [(r["n_dofs"], r[key]) for r in rows if r.get(key)]
    if len(pts) < 2:
        return float("nan")
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def environment():
    import numpy
    import scipy
    from threadpoolctl import threadpool_info
    cpu = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    blas = [f"{i.get('internal_api')} {i.get('version')} ({i.get('num_threads')} threads max)"
            for i in threadpool_info() if i.get("user_api") == "blas"]
    return {"nproc": os.cpu_count(), "cpu": cpu, "memory_gib": round(mem, 1),
            "python": platform.python_version(), "numpy": numpy.__version__,
            "scipy": scipy.__version__, "blas": "; ".join(blas),
            "platform": platform.platform(), "date": time.strftime("%Y-%m-%d %H:%M %Z"),
            "load_average_start": os.getloadavg()}


def report(rows, env, out, elapsed):
    rows = sorted(rows, key=lambda r: r["n_dofs"])
    keys = sorted({k for r in rows for k in r if k != "threads"})
    with open(out / "results.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in keys})
    threads = [dict(n_dofs=r["n_dofs"], **t) for r in rows for t in r.get("threads", [])]
    if threads:
        with open(out / "threads.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(threads[0]))
            w.writeheader()
            w.writerows(threads)
    dense = [r for r in rows if "t_dense_eig" in r]
    ex = {k: exponent(rows, k) for k in ("t_assembly", "t_modes10", "t_modes20", "t_fo_crit",
                                          "t_fo_crit_incl_modes", "t_mm10_incl_modes",
                                          "t_mm20_incl_modes", "t_eig_newton", "t_eig_arnoldi",
                                          "t_fo_sweep")}
    lines = [f"Machine: {env['nproc']} CPUs ({env['cpu']}), {env['memory_gib']} GiB; "
             f"Python {env['python']}, numpy {env['numpy']}, scipy {env['scipy']}, "
             f"BLAS {env['blas']}; 1 BLAS thread; {env['date']}; load average at start "
             f"{', '.join(f'{x:.2f}' for x in env['load_average_start'])}; "
             f"study took {elapsed / 60:.1f} min.", "",
             "Times (s, medians of repeated runs unless marked):", "", md_table(rows, COLUMNS),
             "", "Fitted exponents p of time ~ N^p (least squares over all sizes): "
             + ", ".join(f"{k[2:]} {v:.2f}" for k, v in ex.items() if np.isfinite(v)) + ".",
             "", "Critical speeds and agreement (relative to the critical-only result):", "",
             md_table(rows, AGREE)]
    if dense:
        d = dense[0]
        lines += ["", "Dense state-space baseline (the paper's procedure, one dense 2N x 2N "
                  "eigen-solve per frequency iteration):", "",
                  f"- at N = {d['n_dofs']}: the procedure (10 modes, default "
                  f"{61} speeds, stop at flutter, Brent onset) makes {d['paper_solves']} "
                  f"eigen-solves (counted with the sparse Arnoldi solver, same algorithm; "
                  f"it took {d['t_paper_sparse']:.1f} s, U_cr = {d['U_paper']:.6f} m/s); one "
                  f"dense eigen-solve takes {d['t_dense_eig']:.1f} s, so the dense baseline "
                  f"costs about {d['t_dense_estimate']:.0f} s "
                  f"({d['t_dense_estimate'] / 3600:.1f} h) = "
                  f"**{d['ratio_dense_fo']:.0f} x** the full-order critical point with its "
                  f"modal analysis ({d['t_fo_crit_incl_modes']:.3f} s);",
                  f"- end-to-end check on case 1 (N = {d['check_n_dofs']}): dense procedure "
                  f"{d['check_dense_solves']} solves in {d['check_dense_measured']:.1f} s "
                  f"(estimate from the sparse count {d['check_sparse_solves']} x one dense "
                  f"solve: {d['check_dense_estimate']:.1f} s); U_cr dense "
                  f"{d['check_U_dense']:.8f}, sparse {d['check_U_sparse']:.8f} m/s."]
    if threads:
        tcols = [("n_dofs", "DOFs", "{:d}"), ("threads", "BLAS threads", "{:d}"),
                 ("t_lu", "pencil LU s", "{:.4f}"), ("t_solve", "LU solve s", "{:.4f}"),
                 ("t_modes10", "modes (10) s", "{:.3f}"), ("t_fo_crit", "FO critical s",
                                                          "{:.3f}")]
        lines += ["", "BLAS threads (medians):", "", md_table(threads, tcols)]
    text = "\n".join(lines) + "\n"
    (out / "results.md").write_text(text)
    (out / "env.json").write_text(json.dumps(env, indent=2, default=str))
    plot(rows, out / "scaling.png", ex)
    return text


def plot(rows, path, ex):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    N = np.array([r["n_dofs"] for r in rows], float)
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    series = [("t_assembly", "assembly", "o-"), ("t_modes10", "natural modes (10)", "s-"),
              ("t_eig_arnoldi", "one damped eigen-solve (Arnoldi)", "v-"),
              ("t_eig_newton", "one damped eigen-solve (Newton)", "^-"),
              ("t_fo_crit", "full-order critical point", "D-"),
              ("t_fo_crit_incl_modes", "full-order critical + modes", "D--"),
              ("t_mm10_incl_modes", "multimode 10 + modes", "x-"),
              ("t_mm20_incl_modes", "multimode 20 + modes", "+-"),
              ("t_fo_sweep", f"full-order sweep ({SWEEP_SPEEDS} speeds, 1 run)", ".:")]
    for key, label, style in series:
        y = np.array([r.get(key, np.nan) for r in rows], float)
        if np.isfinite(y).any():
            p = ex.get(key, float("nan"))
            ax.loglog(N, y, style, label=label + (f" (N^{p:.2f})" if np.isfinite(p) else ""))
    d = [r for r in rows if "t_dense_estimate" in r]
    if d:
        ax.loglog([d[0]["n_dofs"]], [d[0]["t_dense_estimate"]], "k*", ms=12,
                  label="dense baseline, paper's procedure (estimate)")
        ax.loglog([d[0]["n_dofs"]], [d[0]["t_dense_eig"]], "k+", ms=12,
                  label="one dense 2N x 2N eigen-solve")
    ax.set_xlabel("DOFs N")
    ax.set_ylabel("wall time, s (1 BLAS thread)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper right", framealpha=0.85)
    ax.set_title("flutterbench: cost vs model size (continuous decks, 2 m elements)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def update_readme(text):
    readme = HERE / "README.md"
    start, end = "<!-- results:start -->", "<!-- results:end -->"
    body = readme.read_text()
    i, j = body.index(start) + len(start), body.index(end)
    readme.write_text(body[:i] + "\n" + text + body[j:])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help=f"sizes {', '.join(map(str, QUICK_SIZES))} only; one dense solve")
    ap.add_argument("--sizes", help="comma-separated subset of " + ",".join(map(str, SIZES)))
    ap.add_argument("--repeats", type=int, default=3, help="runs per timing (median)")
    ap.add_argument("--out", help="output directory (default benchmarks/results[/quick])")
    ap.add_argument("--worker", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.worker, args.repeats, args.quick)))
        return 0
    sizes = (QUICK_SIZES if args.quick else tuple(SIZES)) if not args.sizes else \
        tuple(int(s) for s in args.sizes.split(","))
    for s in sizes:
        if s not in SIZES:
            ap.error(f"unknown size {s}; valid: {', '.join(map(str, SIZES))}")
    out = Path(args.out) if args.out else HERE / "results" / ("quick" if args.quick else "")
    out.mkdir(parents=True, exist_ok=True)
    env = environment()
    t0 = time.perf_counter()
    rows = []
    for s in sizes:
        log(f"size {s} ...")
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", str(s),
               "--repeats", str(args.repeats)] + (["--quick"] if args.quick else [])
        envv = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get(
            "PYTHONPATH", ""))
        res = subprocess.run(cmd, capture_output=True, text=True, env=envv, check=False)
        if res.returncode != 0:
            sys.stderr.write(res.stderr)
            raise SystemExit(f"size {s} failed")
        sys.stderr.write(res.stderr)
        rows.append(json.loads(res.stdout.strip().splitlines()[-1]))
        (out / "raw.json").write_text(json.dumps(rows, indent=1, default=float))
    env["load_average_end"] = os.getloadavg()
    text = report(rows, env, out, time.perf_counter() - t0)
    if not args.quick and not args.sizes and not args.out:
        update_readme(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
