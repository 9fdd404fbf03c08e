"""Cost of the default multimode solve (K-search + per-speed table) on the
built-in cases, for a before/after comparison of two checkouts.

    python benchmarks/bench_pk.py                      # this checkout
    python benchmarks/bench_pk.py --compare /work/main # and another, alternating

Each (checkout, case) runs in its own subprocess with ``PYTHONPATH`` set to the
checkout: one untimed warm-up solve, then the median of ``--repeats`` solves
(full per-speed table, ``certify=False``); the checkouts alternate per repeat
so that both see the same machine load.  Prints a table and the ratio.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

#: case, natural modes, top speed (m/s), speed step (m/s): the issue's settings
CASES = (("case1", 6, 200.0, 5.0), ("humen", 16, 130.0, 2.5), ("dongting", 12, 320.0, 5.0))

_CHILD = r"""
import json, sys, time, warnings
import numpy as np
import flutterbench as fb
from flutterbench.cases import build_problem, get_case
name, nm, top, step, algo = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
p = build_problem(get_case(name), n_modes=nm)
U = np.arange(0.0, top + step / 2, step)
opts = {} if algo == "default" else {"algorithm": algo}
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    ds = fb.solve(p, "multimode", wind_speeds=U, certify=False, **opts)
    t = []
    for _ in range(3):
        t0 = time.perf_counter()
        ds = fb.solve(p, "multimode", wind_speeds=U, certify=False, **opts)
        t.append(time.perf_counter() - t0)
print(json.dumps({"time": sorted(t)[1], "ucr": float(ds.critical_wind_speed)}))
"""


def run(checkout, case, algo="default"):
    env = dict(os.environ, PYTHONPATH=str(checkout), OMP_NUM_THREADS="1",
               OPENBLAS_NUM_THREADS="1")
    name, nm, top, step = case
    out = subprocess.run([sys.executable, "-c", _CHILD, name, str(nm), str(top), str(step), algo],
                         env=env, cwd=str(checkout), capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--compare", help="another checkout (e.g. /work/main)")
    ap.add_argument("--repeats", type=int, default=2, help="alternating rounds (default 2)")
    ap.add_argument("--iteration", action="store_true",
                    help="also time algorithm='iteration' in this checkout")
    a = ap.parse_args(argv)
    here = Path(__file__).resolve().parents[1]
    print(f"{'case':<10} {'this (s)':>9} {'other (s)':>10} {'ratio':>6} {'iter (s)':>9} "
          f"{'U_cr this':>12} {'U_cr other':>12}")
    for case in CASES:
        mine, other, it = [], [], []
        for _ in range(a.repeats):
            mine.append(run(here, case))
            if a.compare:
                other.append(run(Path(a.compare), case))
            if a.iteration:
                it.append(run(here, case, "iteration"))
        tm = min(r["time"] for r in mine)
        to = min(r["time"] for r in other) if other else float("nan")
        ti = min(r["time"] for r in it) if it else float("nan")
        uo = other[0]["ucr"] if other else float("nan")
        print(f"{case[0]:<10} {tm:9.3f} {to:10.3f} {tm / to:6.2f} {ti:9.3f} "
              f"{mine[0]['ucr']:12.8g} {uo:12.8g}", flush=True)


if __name__ == "__main__":
    main()
