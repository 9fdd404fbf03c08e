"""Cost of multimode's static residual correction (issue 23, item 1).

    python3 benchmarks/bench_residual.py [--case humen] [--repeat 3]

Times multimode on the case's default basis (the flutter band) with
``residual='none'`` and ``residual='static'``, interleaved in one run (the
machine is shared: compare the ratio, not the seconds), for the default run
(per-speed table and certificate) and for ``critical_only=True`` without the
certificate (the K-search alone, where the enlarged basis costs most: one
dense eigen-solve of 2 (m + r) unknowns per reduced frequency).  Also prints
the critical speeds' errors against ``full-order --critical-only``.  The
issue asks for at most 2x on humen.
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from flutterbench.cases import build_problem  # noqa: E402
from flutterbench.solvers import get_solver  # noqa: E402

MODES = {"default": {}, "critical-only": {"critical_only": True, "certify": False}}


def measure(problem, repeat):
    """Best and median seconds per (setting, residual), and the last results."""
    times = {(k, r): [] for k in MODES for r in ("none", "static")}
    last = {}
    solver = get_solver("multimode")
    for _ in range(repeat):
        for k, opts in MODES.items():
            for r in ("none", "static"):
                t = time.perf_counter()
                last[k, r] = solver.run(problem, residual=r, **opts)
                times[k, r].append(time.perf_counter() - t)
    return times, last


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="humen")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", RuntimeWarning)
    p = build_problem(args.case)
    fo = get_solver("full-order").run(p, critical_only=True, certify=False)
    Uf = float(fo.critical_wind_speed)
    times, last = measure(p, args.repeat)
    print(f"case {args.case}: {p.system.n_dofs} DOFs, {p.modes.n_modes} natural modes; "
          f"full-order --critical-only {Uf:.6f} m/s")
    for k in MODES:
        a, b = (np.array(times[k, r]) for r in ("none", "static"))
        ds = last[k, "static"]
        err = [abs(float(last[k, r].critical_wind_speed) / Uf - 1) for r in ("none", "static")]
        print(f"{k:14s} none {a.min():.2f} s (median {np.median(a):.2f}), static "
              f"{b.min():.2f} s (median {np.median(b):.2f}): ratio best {b.min() / a.min():.2f},"
              f" median {np.median(b) / np.median(a):.2f}; {ds.attrs['residual_vectors']} "
              f"vectors; error {err[0]:.2g} -> {err[1]:.2g}")


if __name__ == "__main__":
    main()
