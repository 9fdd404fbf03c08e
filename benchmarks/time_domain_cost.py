"""Cost of the time-domain solver: time per Newmark step against model size,
and a case-1 solve beside the full-order one.

Run from the repository root: ``python3 benchmarks/time_domain_cost.py``.
Numbers are printed, never asserted.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def step_cost(elements=(30, 120, 480), n_steps=2000):
    from threadpoolctl import threadpool_limits

    from flutterbench.cases import case1
    from flutterbench.cases import build_problem
    from flutterbench.solvers.frequency.physical import PhysicalBasis
    from flutterbench.solvers.time.integrators import AverageAcceleration
    rows = []
    with threadpool_limits(1, user_api="blas"):
        for n in elements:
            p = build_problem(case1(n), n_modes=3)
            b = PhysicalBasis(p)
            D, S = b.operators(137.0, 2.4)
            x = p.modes.shapes[:, 1].copy()
            obs = np.vstack([b.M @ x] * 3)
            t0 = time.perf_counter()
            ig = AverageAcceleration(b.M, D, S, 0.05)
            t1 = time.perf_counter()
            ig.run(x, np.zeros_like(x), n_steps, obs)
            t2 = time.perf_counter()
            rows.append((n, b.dim, (t1 - t0) * 1e3, (t2 - t1) / n_steps * 1e6))
    return rows


def solve_cost():
    from flutterbench.cases import case1
    from flutterbench import solve
    from flutterbench.cases import build_problem
    p = build_problem(case1(30))
    speeds = np.arange(0.0, 181.0, 10.0)
    out = {}
    for name, opts in (("full-order", {}), ("time-domain", {}),
                       ("time-domain", {"frequency": "response"})):
        t = time.perf_counter()
        ds = solve(p, name, wind_speeds=speeds, modes=[2], **opts)
        key = name + (" (response)" if opts else "")
        out[key] = (time.perf_counter() - t, float(ds.critical_wind_speed))
    return out


def main():
    print("elements  DOFs  LU (ms)  per step (us)")
    for n, dofs, lu, step in step_cost():
        print(f"{n:8d} {dofs:5d} {lu:8.2f} {step:14.1f}")
    print("case 1, mode 2, 0:180:10 m/s")
    for k, (t, u) in solve_cost().items():
        print(f"  {k:<24s} {t:6.2f} s   U_cr = {u:.6f} m/s")


if __name__ == "__main__":
    main()
