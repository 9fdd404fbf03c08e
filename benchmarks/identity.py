"""Critical speeds of eleven fixed runs, written or compared with a reference.

    python3 benchmarks/identity.py --write benchmarks/results/identity.json
    python3 benchmarks/identity.py --compare benchmarks/results/identity.json

A refactor must not move them (issue 13 asked for 1e-12): case1 (full-order
sweep and critical point, multimode, two-mode, damped full-order,
time-domain), dongting (full-order critical point, multimode) and humen
(full-order critical point, multimode, full-order on mode 12).  Each run
gives explicit natural modes, speeds and modes, so the flutter band's
defaults do not enter; the certificate is off (it does not change these
answers, and it is checked elsewhere).  ``--compare`` prints the relative
differences and exits 1 above ``--rtol`` (default 1e-12).  About a minute.
"""
from __future__ import annotations

import argparse
import json
import sys
import warnings

import numpy as np


def _runs():
    U1, Ud, Uh = np.arange(0, 181, 10.0), np.arange(0, 401, 20.0), np.arange(0, 121, 10.0)
    return [
        ("case1", {}, "full-order", dict(wind_speeds=U1, modes=10)),
        ("case1", {}, "full-order", dict(wind_speeds=U1, modes=10, critical_only=True)),
        ("case1", {}, "multimode", dict(wind_speeds=U1, modes=10)),
        ("case1", {}, "two-mode", dict(wind_speeds=U1)),
        ("case1", dict(damping_ratio=0.005), "full-order", dict(wind_speeds=U1, modes=10)),
        ("case1", {}, "time-domain", dict(wind_speeds=np.arange(120, 150, 10.0), modes=[2])),
        ("dongting", {}, "full-order", dict(wind_speeds=Ud, modes=10, critical_only=True)),
        ("dongting", {}, "multimode", dict(wind_speeds=Ud, modes=10)),
        ("humen", dict(n=15), "full-order", dict(wind_speeds=Uh, modes=15, critical_only=True)),
        ("humen", dict(n=20), "multimode", dict(wind_speeds=Uh, modes=20)),
        ("humen", dict(n=15), "full-order", dict(wind_speeds=Uh, modes=[12])),
    ]


def run() -> dict:
    from flutterbench.cases import build_problem
    from flutterbench.solvers import get_solver
    out = {}
    for case, build, solver, opts in _runs():
        build = dict(build)
        p = build_problem(case, n_modes=build.pop("n", 10), **build)
        ds = get_solver(solver).run(p, certify=False, progress=False, **opts)
        key = f"{case} {build or ''} {solver} " + " ".join(
            f"{k}={'%g:%g:%d' % (v[0], v[-1], len(v)) if isinstance(v, np.ndarray) else v}"
            for k, v in opts.items())
        out[key] = [float(ds.critical_wind_speed), float(ds.critical_frequency),
                    int(ds.critical_mode)]
        print(f"{key}: {out[key][0]:.12f} m/s, {out[key][1]:.12f} Hz, mode {out[key][2]}",
              flush=True)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", metavar="JSON")
    g.add_argument("--compare", metavar="JSON")
    ap.add_argument("--rtol", type=float, default=1e-12)
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    if args.compare:
        ref = json.loads(open(args.compare).read())
    now = run()
    if args.write:
        with open(args.write, "w") as f:
            json.dump(now, f, indent=1)
        return 0
    worst = 0.0
    for k, (u, f, m) in ref.items():
        if k not in now:
            print(f"missing: {k}")
            worst = np.inf
            continue
        du, df = abs(now[k][0] / u - 1), abs(now[k][1] / f - 1)
        worst = max(worst, du, df, 0.0 if now[k][2] == m else np.inf)
        print(f"{du:.1e} {df:.1e} mode {m}->{now[k][2]}  {k}")
    print(f"largest relative difference {worst:.2e} (rtol {args.rtol:g})")
    return 0 if worst <= args.rtol else 1


if __name__ == "__main__":
    sys.exit(main())
