#!/usr/bin/env python3
"""Scaling study of the flutter solvers on four model families, 10^3 to 10^6 DOFs.

    python3 benchmarks/run.py                     # every family (about an hour on 2 cores)
    python3 benchmarks/run.py --quick             # two small sizes per family (minutes)
    python3 benchmarks/run.py --family fine,humen --repeats 5 --out /tmp/bench
    python3 benchmarks/run.py --family multispan --dense --threads   # + the extra studies

Families (``benchmarks/families.py``): ``fine`` (one 3000 m span refined from
10 m to 0.5 m elements), ``humen`` and ``dongting`` (the bridge generators
with their elements subdivided, to about 10^5 DOFs), ``multispan``
(continuous decks with 2 m elements, to 10^6 DOFs).

Writes ``benchmarks/results/`` (``--quick``: ``benchmarks/results/quick/``):
``results.csv`` and ``results.md`` (one row per model), ``raw.json``,
``env.json`` (the machine), ``scaling.png`` (log-log time vs DOFs per
family), with ``--threads`` ``threads.csv``, with ``--dense`` the dense
state-space baseline; a full run also updates the results section of
``benchmarks/README.md``.

Every model runs in its own subprocess (a clean peak-memory figure, no
caches shared between sizes).  Timings are medians of ``--repeats`` runs
(single runs where marked); ratios compare numbers measured in the same run.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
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

from common import environment, exponent, log, md_table, median_time  # noqa: E402
from families import FAMILIES, QUICK, family_case  # noqa: E402

DAMPING = 0.005           # modal damping ratio of every benchmark model (Rayleigh, LSQ fit)
#: natural modes of the problem (tracked by full-order, the multimode basis): the
#: subdivided bridges have string modes of their cables among their lowest modes
#: (Humen's S-T is its 16th mode once the back-stays are refined), so they use 20
MODES = {"fine": 10, "multispan": 10, "humen": 20, "dongting": 20}
SWEEP_SPEEDS = 11         # speeds of the full-order sweep (0 to the default maximum)
SWEEP_MAX = 20_000        # the sweep and the paper's procedure (Arnoldi) up to this size
SINGLE_RUN = 300_000      # above this size, timings are single runs (marked)
CERTIFY_MAX = 1_100_000   # the certified (default) critical point up to this size
DENSE_SIZE = ("multispan", "2k")   # dense state-space baseline (--dense) on this model
THREAD_SIZES = (("multispan", "20k"), ("multispan", "200k"))   # --threads


# ----------------------------------------------------------------- one model
def worker(family, label, repeats, quick, extras):
    """All measurements on one model, with 1 BLAS thread (as Solver.run)."""
    from threadpoolctl import threadpool_limits
    with threadpool_limits(limits=1, user_api="blas"):
        return _worker(family, label, repeats, quick, extras)


def _warm_up(family, fo, mm, m):
    from flutterbench.cases import build_problem
    small = build_problem(family_case(family, FAMILIES[family][next(iter(FAMILIES[family]))]),
                          n_modes=m, damping_ratio=DAMPING)
    fo.run(small, critical_only=True, certify=False)
    mm.run(small, modes=m, critical_only=True, certify=False)


def _worker(family, label, repeats, quick, extras):
    from flutterbench.aero import AeroelasticModel, get_derivatives
    from flutterbench.problem import FlutterProblem, make_damping
    from flutterbench.results import work_count
    from flutterbench.solvers import get_solver
    from flutterbench.solvers.estimates import default_wind_speeds
    from flutterbench.structure import assemble, natural_modes

    warnings.simplefilter("ignore", RuntimeWarning)
    m = MODES[family]
    r = {"family": family, "label": label, "modes": m}
    fo, mm = get_solver("full-order"), get_solver("multimode")
    _warm_up(family, fo, mm, m)
    t = time.perf_counter()
    case = family_case(family, FAMILIES[family][label])
    r["t_build"] = time.perf_counter() - t
    system = assemble(case.structure)
    big = system.n_dofs > SINGLE_RUN
    reps = 1 if big else repeats
    r["single_run"] = big
    r["t_assembly"], system = median_time(lambda: assemble(case.structure), reps,
                                          budget=0 if big else 2.0)
    r["n_dofs"], r["nnz_K"] = system.n_dofs, system.K.nnz
    r["t_modes"], modes = median_time(lambda: natural_modes(system, m), reps)
    aero = AeroelasticModel(system, get_derivatives(case.derivatives), case.air_density)
    damping = make_damping(modes, DAMPING)

    def problem_with(md):
        return FlutterProblem(system, md, aero, damping, name=case.name)

    problem = problem_with(modes)
    speeds = default_wind_speeds(problem)
    ends = [speeds[0], speeds[-1]]
    log(f"{family} {label}: N={r['n_dofs']} assembled, {m} modes in {r['t_modes']:.2f} s")

    # full-order critical point (solve only, and with its modal analysis); the
    # solvers are compared without the certificate, which is timed on its own below
    r["t_fo_crit"], ds = median_time(
        lambda: fo.run(problem, critical_only=True, certify=False), reps)
    r["t_fo_crit_incl_modes"], _ = median_time(
        lambda: fo.run(problem_with(natural_modes(system, m)), critical_only=True,
                       certify=False), reps)
    r["fo_crit_lus"] = work_count(ds, "factorizations")
    r["fo_fallbacks"] = int(work_count(ds, "newton_fallbacks"))
    r["fo_fallback_reason"] = ds.attrs.get("status_reason", "") if r["fo_fallbacks"] else ""
    r["U_fast"], r["f_fast"] = float(ds.critical_wind_speed), float(ds.critical_frequency)
    r["mode_fast"] = int(ds.critical_mode)
    r["label_fast"] = str(ds.mode_label.values[0]) if ds.sizes["mode"] == 1 else ""
    r["fo_crit_method"] = ds.attrs.get("critical_method", "")
    log(f"{family} {label}: full-order critical {r['U_fast']:.6f} m/s in "
        f"{r['t_fo_crit']:.3f} s, {r['fo_crit_lus']} LUs, {r['fo_fallbacks']} fallbacks")

    # multimode critical point with its modal analysis (K-search; speeds [0, U_max]),
    # and its critical-only form
    r["t_mm_incl_modes"], dm = median_time(
        lambda: mm.run(problem_with(natural_modes(system, m)), modes=m, wind_speeds=ends,
                       certify=False), reps)
    r["t_mm_crit_incl_modes"], dmc = median_time(
        lambda: mm.run(problem_with(natural_modes(system, m)), modes=m, wind_speeds=ends,
                       critical_only=True, certify=False), reps)
    r["U_mm"] = float(dm.critical_wind_speed)
    r["ratio_fo_mm"] = r["t_fo_crit_incl_modes"] / r["t_mm_incl_modes"]

    # the default critical point: certified (the extra natural modes up to 4 x f_T1 and
    # the K-search over every branch of them), single run on a fresh problem
    if r["n_dofs"] <= CERTIFY_MAX:
        # the same call without the certificate, on a fresh problem too (the ratio's
        # denominator: the certified run differs from it only by certify=True)
        r["t_fo_crit_fresh"], _ = median_time(
            lambda: fo.run(problem_with(modes), critical_only=True, certify=False), reps)
        t = time.perf_counter()
        dc = fo.run(problem_with(modes), critical_only=True)
        r["t_fo_crit_certified"] = time.perf_counter() - t
        r["ratio_certified"] = r["t_fo_crit_certified"] / r["t_fo_crit_fresh"]
        r["certificate_searched"] = int(dc.attrs.get("certificate_searched_modes", 0))
        r["certificate"] = dc.attrs.get("certificate_status", "")
        r["certificate_basis"] = dc.attrs.get("certificate_basis", "")
        r["U_certified"] = float(dc.critical_wind_speed)

    # memory: numpy/Python allocations of one critical-point solve (tracemalloc)
    tracemalloc.start()
    fo.run(problem, critical_only=True, certify=False)
    r["traced_peak_mb_fo_crit"] = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()

    # the sweep that fills the Dataset, and the paper's procedure (Arnoldi/Brent)
    if r["n_dofs"] <= SWEEP_MAX:
        t = time.perf_counter()
        sw = fo.run(problem, wind_speeds=np.linspace(speeds[0], speeds[-1], SWEEP_SPEEDS),
                    certify=False)
        r["t_fo_sweep"] = time.perf_counter() - t
        r["U_sweep"] = float(sw.critical_wind_speed)
        r["sweep_lus"] = work_count(sw, "factorizations")
        r["sweep_fallbacks"] = int(work_count(sw, "newton_fallbacks"))
        r["sweep_fallback_reason"] = (sw.attrs.get("status_reason", "")
                                      if r["sweep_fallbacks"] else "")
        log(f"{family} {label}: sweep {r['U_sweep']:.6f} m/s in {r['t_fo_sweep']:.1f} s")
        if np.isfinite(r["U_fast"]):
            t = time.perf_counter()
            pl = fo.run(problem, wind_speeds=np.linspace(speeds[0], speeds[-1], SWEEP_SPEEDS),
                        modes=[r["mode_fast"]], eigensolver="arnoldi", certify=False)
            r["t_plain_mode"] = time.perf_counter() - t
            r["U_plain"] = float(pl.critical_wind_speed)
    for k in ("U_sweep", "U_plain", "U_mm"):
        if k in r:
            r["rel_" + k[2:]] = abs(r[k] / r["U_fast"] - 1)

    if family == "multispan" and r["n_dofs"] <= 250_000:
        r.update(single_solves(problem, ds, r["mode_fast"], reps))
    if extras.get("dense") and (family, label) == DENSE_SIZE:
        U_lo, lam_lo = float(ds.wind_speed[0]), complex(ds.eigenvalue.values[0, 0])
        r.update(dense_study(problem, speeds, U_lo, lam_lo, repeats, quick))
        r["ratio_dense_fo"] = r["t_dense_estimate"] / r["t_fo_crit_incl_modes"]
    if extras.get("threads") and (family, label) in THREAD_SIZES:
        from flutterbench.solvers.frequency.physical import PhysicalBasis
        U_lo, lam_lo = float(ds.wind_speed[0]), complex(ds.eigenvalue.values[0, 0])
        pen = PhysicalBasis(problem).pencil
        r["threads"] = thread_study(fo, problem, pen, lam_lo, U_lo, repeats)
    r["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return r


def single_solves(problem, ds, mode, repeats):
    """One damped eigen-solve (Arnoldi, Newton) and one LU at the lower bracket speed."""
    from flutterbench.solvers.frequency.newton import newton
    from flutterbench.solvers.frequency.physical import PhysicalBasis
    out = {}
    U_lo, lam_lo = float(ds.wind_speed[0]), complex(ds.eigenvalue.values[0, 0])
    basis = PhysicalBasis(problem)
    pen = basis.pencil
    x_nat = problem.modes.shapes[:, mode - 1].astype(complex)
    out["t_eig_arnoldi"], _ = median_time(
        lambda: basis.eig_near(U_lo, lam_lo.imag, lam_lo, 3, x_nat), repeats)
    out["t_eig_newton"], nr = median_time(
        lambda: newton(pen, "eigen", x_nat, (0.0, lam_lo.imag), U=U_lo, tol=1e-8), repeats)
    out["eig_newton_lus"], out["eig_newton_steps"] = nr.n_factor, nr.n_iter
    out["t_lu"], F = median_time(lambda: pen.factor(lam_lo, U_lo, lam_lo.imag), repeats)
    out["lu_nnz"] = int(F.lu.L.nnz + F.lu.U.nnz)
    out["lu_mb"] = out["lu_nnz"] * (16 + 4) / 2**20
    return out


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
    ("label", "model", "{}"),
    ("n_dofs", "DOFs", "{:d}"),
    ("t_assembly", "assembly s", "{:.3f}"),
    ("t_modes", "modes s", "{:.3f}"),
    ("t_fo_crit", "FO critical s", "{:.3f}"),
    ("t_fo_crit_incl_modes", "FO critical + modes s", "{:.3f}"),
    ("t_mm_incl_modes", "MM + modes s", "{:.3f}"),
    ("t_mm_crit_incl_modes", "MM crit.-only + modes s", "{:.3f}"),
    ("ratio_fo_mm", "FO / MM", "{:.2f}"),
    ("fo_crit_lus", "LUs (FO crit.)", "{:d}"),
    ("fo_fallbacks", "Newton fallbacks", "{:d}"),
    ("t_fo_sweep", "FO sweep (1 run) s", "{:.2f}"),
    ("sweep_fallbacks", "sweep fallbacks", "{:d}"),
    ("t_fo_crit_certified", "FO crit. + modes + certificate (default) s", "{:.2f}"),
    ("ratio_certified", "certified / uncertified", "{:.2f}"),
    ("certificate_searched", "certificate modes searched", "{:d}"),
    ("certificate", "certificate", "{}"),
    ("peak_rss_mb", "peak RSS MB", "{:.0f}"),
]
AGREE = [
    ("label", "model", "{}"),
    ("n_dofs", "DOFs", "{:d}"),
    ("label_fast", "mode", "{}"),
    ("U_fast", "U_cr critical-only m/s", "{:.8f}"),
    ("U_sweep", "U_cr sweep m/s", "{:.8f}"),
    ("rel_sweep", "rel. diff", "{:.1e}"),
    ("U_plain", "U_cr Arnoldi/Brent m/s", "{:.8f}"),
    ("rel_plain", "rel. diff", "{:.1e}"),
    ("U_mm", "U_cr multimode m/s", "{:.8f}"),
    ("rel_mm", "rel. diff", "{:.1e}"),
    ("f_fast", "f_cr Hz", "{:.6f}"),
    ("traced_peak_mb_fo_crit", "traced peak MB (crit.)", "{:.1f}"),
]
SINGLE = [
    ("label", "model", "{}"), ("n_dofs", "DOFs", "{:d}"),
    ("t_eig_arnoldi", "1 eig, Arnoldi s", "{:.4f}"), ("t_eig_newton", "1 eig, Newton s", "{:.4f}"),
    ("eig_newton_lus", "LUs", "{:d}"), ("t_lu", "one LU s", "{:.4f}"),
    ("lu_mb", "one LU MB", "{:.1f}"),
]
EXPONENT_KEYS = ("t_assembly", "t_modes", "t_fo_crit", "t_fo_crit_incl_modes",
                 "t_mm_incl_modes", "t_mm_crit_incl_modes")


def family_text(family, rows):
    rows = sorted(rows, key=lambda r: r["n_dofs"])
    ex = {k: exponent(rows, k) for k in EXPONENT_KEYS}
    m = MODES[family]
    big = [r["label"] for r in rows if r.get("single_run")]
    lines = [f"### Family `{family}` ({m} modes)", "",
             "Times (s, medians of repeated runs" + (f"; single runs for {', '.join(big)}"
                                                    if big else "") + "):", "",
             md_table(rows, COLUMNS), "",
             "Fitted exponents p of time ~ N^p (least squares over the family): "
             + ", ".join(f"{k[2:]} {v:.2f}" for k, v in ex.items() if np.isfinite(v)) + ".",
             "", "Critical speeds and agreement (relative to the full-order critical-only "
             "result):", "", md_table(rows, AGREE)]
    reasons = [f"{r['label']}{what}: {r[key]}" for r in rows
               for key, what in (("fo_fallback_reason", ""),
                                 ("sweep_fallback_reason", " (sweep)")) if r.get(key)]
    if reasons:
        lines += ["", "Fallbacks: " + "; ".join(reasons) + "."]
    if any("t_eig_newton" in r for r in rows):
        lines += ["", "Single solves at the lower bracket speed (medians):", "",
                  md_table([r for r in rows if "t_eig_newton" in r], SINGLE)]
    return "\n".join(lines), ex


def dense_text(d):
    return "\n".join([
        "", "Dense state-space baseline (the paper's procedure, one dense 2N x 2N "
        "eigen-solve per frequency iteration):", "",
        f"- at N = {d['n_dofs']}: the procedure (10 modes, default 61 speeds, stop at "
        f"flutter, Brent onset) makes {d['paper_solves']} eigen-solves (counted with the "
        f"sparse Arnoldi solver, same algorithm; it took {d['t_paper_sparse']:.1f} s, U_cr = "
        f"{d['U_paper']:.6f} m/s); one dense eigen-solve takes {d['t_dense_eig']:.1f} s, so "
        f"the dense baseline costs about {d['t_dense_estimate']:.0f} s "
        f"({d['t_dense_estimate'] / 3600:.1f} h) = **{d['ratio_dense_fo']:.0f} x** the "
        f"full-order critical point with its modal analysis "
        f"({d['t_fo_crit_incl_modes']:.3f} s);",
        f"- end-to-end check on case 1 (N = {d['check_n_dofs']}): dense procedure "
        f"{d['check_dense_solves']} solves in {d['check_dense_measured']:.1f} s (estimate "
        f"from the sparse count {d['check_sparse_solves']} x one dense solve: "
        f"{d['check_dense_estimate']:.1f} s); U_cr dense {d['check_U_dense']:.8f}, sparse "
        f"{d['check_U_sparse']:.8f} m/s."])


def report(rows, env, out, elapsed):
    keys = sorted({k for r in rows for k in r if k != "threads"})
    with open(out / "results.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in keys})
    la = env["load_average_start"]
    lines = [f"Machine: {env['nproc']} CPUs ({env['cpu']}), {env['memory_gib']} GiB; "
             f"Python {env['python']}, numpy {env['numpy']}, scipy {env['scipy']}, "
             f"BLAS {env['blas']}; 1 BLAS thread; {env['date']}; load average at start "
             f"{', '.join(f'{x:.2f}' for x in la)}, at end "
             f"{', '.join(f'{x:.2f}' for x in env.get('load_average_end', la))}; "
             f"study took {elapsed / 60:.1f} min.", ""]
    exps = {}
    for family in FAMILIES:
        fr = [r for r in rows if r["family"] == family]
        if fr:
            text, exps[family] = family_text(family, fr)
            lines += [text, ""]
    dense = [r for r in rows if "t_dense_eig" in r]
    if dense:
        lines.append(dense_text(dense[0]))
    threads = [dict(n_dofs=r["n_dofs"], **t) for r in rows for t in r.get("threads", [])]
    if threads:
        with open(out / "threads.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(threads[0]))
            w.writeheader()
            w.writerows(threads)
        tcols = [("n_dofs", "DOFs", "{:d}"), ("threads", "BLAS threads", "{:d}"),
                 ("t_lu", "pencil LU s", "{:.4f}"), ("t_solve", "LU solve s", "{:.4f}"),
                 ("t_modes10", "modes (10) s", "{:.3f}"), ("t_fo_crit", "FO critical s",
                                                          "{:.3f}")]
        lines += ["", "BLAS threads (medians):", "", md_table(threads, tcols)]
    text = "\n".join(lines) + "\n"
    (out / "results.md").write_text(text)
    (out / "env.json").write_text(json.dumps(env, indent=2, default=str))
    plot(rows, out / "scaling.png", exps)
    return text


def plot(rows, path, exps):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fams = [f for f in FAMILIES if any(r["family"] == f for r in rows)]
    fig, axes = plt.subplots(1, len(fams), figsize=(4.2 * len(fams), 4.2), squeeze=False)
    series = [("t_modes", "natural modes", "s-"), ("t_fo_crit", "FO critical", "D-"),
              ("t_fo_crit_incl_modes", "FO critical + modes", "D--"),
              ("t_mm_incl_modes", "multimode + modes", "x-"),
              ("t_fo_sweep", f"FO sweep ({SWEEP_SPEEDS} speeds)", ".:")]
    for ax, fam in zip(axes[0], fams):
        fr = sorted([r for r in rows if r["family"] == fam], key=lambda r: r["n_dofs"])
        N = np.array([r["n_dofs"] for r in fr], float)
        for key, label, style in series:
            y = np.array([r.get(key, np.nan) for r in fr], float)
            if np.isfinite(y).any():
                p = exps.get(fam, {}).get(key, float("nan"))
                ax.loglog(N, y, style, label=label + (f" (N^{p:.2f})" if np.isfinite(p) else ""))
        ax.set_title(f"{fam} ({MODES[fam]} modes)")
        ax.set_xlabel("DOFs N")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[0][0].set_ylabel("wall time, s (1 BLAS thread)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def update_readme(text):
    readme = HERE / "README.md"
    start, end = "<!-- results:start -->", "<!-- results:end -->"
    body = readme.read_text()
    i, j = body.index(start) + len(start), body.index(end)
    readme.write_text(body[:i] + "\n" + text + body[j:])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--family", help="comma-separated families (default all): "
                    + ", ".join(FAMILIES))
    ap.add_argument("--quick", action="store_true", help="two small models per family")
    ap.add_argument("--sizes", help="comma-separated model labels within the families "
                    "(e.g. h10,h1,x4,20k)")
    ap.add_argument("--repeats", type=int, default=3, help="runs per timing (median)")
    ap.add_argument("--dense", action="store_true", help="dense state-space baseline study")
    ap.add_argument("--threads", action="store_true", help="1 vs 2 BLAS threads study")
    ap.add_argument("--out", help="output directory (default benchmarks/results[/quick])")
    ap.add_argument("--worker", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    extras = {"dense": args.dense, "threads": args.threads}
    if args.worker:
        print(json.dumps(worker(args.worker[0], args.worker[1], args.repeats, args.quick,
                                extras), default=float))
        return 0
    families = args.family.split(",") if args.family else list(FAMILIES)
    for f in families:
        if f not in FAMILIES:
            ap.error(f"unknown family {f!r}; valid: {', '.join(FAMILIES)}")
    todo = []
    for f in families:
        labels = QUICK[f] if args.quick else tuple(FAMILIES[f])
        if args.sizes:
            labels = [s for s in args.sizes.split(",") if s in FAMILIES[f]]
        todo += [(f, lab) for lab in labels]
    if args.sizes:
        known = {lab for f in families for lab in FAMILIES[f]}
        for s in args.sizes.split(","):
            if s not in known:
                ap.error(f"unknown model {s!r}; valid: {', '.join(sorted(known))}")
    out = Path(args.out) if args.out else HERE / "results" / ("quick" if args.quick else "")
    out.mkdir(parents=True, exist_ok=True)
    env = environment()
    t0 = time.perf_counter()
    rows = []
    for f, lab in todo:
        log(f"{f} {lab} ...")
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", f, lab,
               "--repeats", str(args.repeats)] + (["--quick"] if args.quick else []) \
            + (["--dense"] if args.dense else []) + (["--threads"] if args.threads else [])
        envv = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get(
            "PYTHONPATH", ""))
        res = subprocess.run(cmd, capture_output=True, text=True, env=envv, check=False)
        sys.stderr.write(res.stderr)
        if res.returncode != 0:
            raise SystemExit(f"{f} {lab} failed")
        rows.append(json.loads(res.stdout.strip().splitlines()[-1]))
        (out / "raw.json").write_text(json.dumps(rows, indent=1, default=float))
    env["load_average_end"] = os.getloadavg()
    text = report(rows, env, out, time.perf_counter() - t0)
    if not args.quick and not args.sizes and not args.out and not args.family:
        update_readme(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
