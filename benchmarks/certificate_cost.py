#!/usr/bin/env python3
"""What the default certificate costs: certified / uncertified full-order critical point.

    python3 benchmarks/certificate_cost.py                       # humen x4, dongting x1, multispan 2k
    python3 benchmarks/certificate_cost.py humen:x1 humen:x16 --repeats 5
    python3 benchmarks/certificate_cost.py --profile humen:x4    # cProfile's top items too

Each model of the scaling families (``benchmarks/families.py``, with the
study's settings of ``benchmarks/run.py``: its number of natural modes,
0.5 % Rayleigh damping) is built once; then, alternately, ``--repeats``
times each, the full-order critical point on a fresh problem given those
modes with ``certify=False`` and with the default certificate, one BLAS
thread.  The ratio of the medians is the certificate's cost (the same call,
the same load).  Prints one Markdown row per model (and the certificate's
outcome, basis and set-aside modes), and with ``--json FILE`` writes them.

``--baseline DIR`` compares with another checkout (e.g. ``git worktree`` or
``git archive`` of the commit before a change) in the same run: for each
model, ``--repeats`` times, this script runs once (``--repeats 1``) in a
fresh process on DIR's code and once on this code, alternately, and prints
the medians of both ratios and both certificates' answers.

    python3 benchmarks/certificate_cost.py humen:x4 --repeats 3 --baseline /tmp/base
"""
from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from families import FAMILIES, family_case  # noqa: E402

DEFAULT = ("humen:x4", "dongting:x1", "multispan:2k")


def measure(family, label, repeats, profile=False):
    from threadpoolctl import threadpool_limits
    from run import DAMPING, MODES
    from flutterbench.aero import AeroelasticModel, get_derivatives
    from flutterbench.problem import FlutterProblem, make_damping
    from flutterbench.solvers import get_solver
    from flutterbench.structure import assemble, natural_modes

    warnings.simplefilter("ignore", RuntimeWarning)
    with threadpool_limits(limits=1, user_api="blas"):
        case = family_case(family, FAMILIES[family][label])
        system = assemble(case.structure)
        aero = AeroelasticModel(system, get_derivatives(case.derivatives), case.air_density)
        modes = natural_modes(system, MODES[family])
        damping = make_damping(modes, DAMPING)
        fo = get_solver("full-order")

        def fresh():
            return FlutterProblem(system, modes, aero, damping, name=case.name)

        fo.run(fresh(), critical_only=True, certify=False)      # warm-up
        t_off, t_on = [], []
        for _ in range(repeats):
            t = time.perf_counter()
            d0 = fo.run(fresh(), critical_only=True, certify=False)
            t_off.append(time.perf_counter() - t)
            t = time.perf_counter()
            d1 = fo.run(fresh(), critical_only=True)
            t_on.append(time.perf_counter() - t)
        row = {"model": f"{family} {label}", "n_dofs": system.n_dofs,
               "t_uncertified": float(np.median(t_off)), "t_certified": float(np.median(t_on)),
               "U_uncertified": float(d0.critical_wind_speed),
               "U_certified": float(d1.critical_wind_speed)}
        row["ratio"] = row["t_certified"] / row["t_uncertified"]
        for k in ("certificate_status", "certificate_outcome", "certificate_basis",
                  "certificate_set_aside", "certificate_searched_modes",
                  "certificate_lowest_wind_speed", "certificate_lowest_mode"):
            v = d1.attrs.get(k)
            row[k] = v.item() if hasattr(v, "item") else v
        if profile:
            pr = cProfile.Profile()
            pr.enable()
            fo.run(fresh(), critical_only=True)
            pr.disable()
            out = io.StringIO()
            pstats.Stats(pr, stream=out).sort_stats("cumulative").print_stats(25)
            row["profile"] = out.getvalue()
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("models", nargs="*", default=list(DEFAULT),
                    help="family:label, e.g. humen:x4 (default: " + " ".join(DEFAULT) + ")")
    ap.add_argument("--repeats", type=int, default=3, help="runs of each (median)")
    ap.add_argument("--profile", action="store_true", help="cProfile one certified run")
    ap.add_argument("--json", help="write the rows to this file")
    ap.add_argument("--baseline", metavar="DIR",
                    help="also run DIR's code (a checkout of the project), alternately")
    args = ap.parse_args(argv)
    for spec in args.models:
        family, _, label = spec.partition(":")
        if family not in FAMILIES or label not in FAMILIES[family]:
            ap.error(f"unknown model {spec!r}; valid: " + ", ".join(
                f"{f}:{lab}" for f in FAMILIES for lab in FAMILIES[f]))
    if args.baseline:
        base = Path(args.baseline).resolve()
        if not (base / "benchmarks" / "certificate_cost.py").is_file():
            ap.error(f"--baseline {args.baseline}: no benchmarks/certificate_cost.py there")
        return compare(args.models, args.repeats, base, args.json)
    rows = []
    print("| model | DOFs | uncertified s | certified s | certified / uncertified | "
          "searched | certificate |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for spec in args.models:
        family, _, label = spec.partition(":")
        r = measure(family, label, args.repeats, args.profile)
        rows.append(r)
        print(f"| {r['model']} | {r['n_dofs']} | {r['t_uncertified']:.3f} | "
              f"{r['t_certified']:.3f} | {r['ratio']:.2f} | "
              f"{r.get('certificate_searched_modes', '-')} | {r['certificate_status']} |",
              flush=True)
    for r in rows:
        print(f"\n{r['model']}: {r['certificate_outcome']}\n  basis: {r['certificate_basis']}"
              f"\n  set aside: {r.get('certificate_set_aside', '-')}")
        if "profile" in r:
            print(r["profile"])
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1, default=str))
    return 0


def _run_once(root, spec):
    """One row of ``root``'s copy of this script on ``spec`` (a fresh process)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "row.json"
        subprocess.run([sys.executable, str(root / "benchmarks" / "certificate_cost.py"), spec,
                        "--repeats", "1", "--json", str(out)], check=True, cwd=root,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       env={**os.environ, "PYTHONPATH": str(root)})
        return json.loads(out.read_text())[0]


def compare(models, repeats, base, json_path=None):
    """``--baseline``: DIR's code and this code alternately on each model."""
    here = HERE.parent
    print("| model | base: certified / uncertified | this: certified / uncertified | "
          "base: certified s | this: certified s | searched base / this | status base / this "
          "| lowest onset base / this m/s | critical base / this m/s |")
    print("|---|---:|---:|---:|---:|---|---|---|---|")
    out = []
    for spec in models:
        runs = {"base": [], "this": []}
        for _ in range(repeats):
            runs["base"].append(_run_once(base, spec))
            runs["this"].append(_run_once(here, spec))
        med = {k: float(np.median([r["ratio"] for r in v])) for k, v in runs.items()}
        tc = {k: float(np.median([r["t_certified"] for r in v])) for k, v in runs.items()}
        b, t = runs["base"][-1], runs["this"][-1]
        print(f"| {spec} | {med['base']:.2f} | {med['this']:.2f} | {tc['base']:.3f} | "
              f"{tc['this']:.3f} | {b['certificate_searched_modes']} / "
              f"{t['certificate_searched_modes']} | {b['certificate_status']} / "
              f"{t['certificate_status']} | {b['certificate_lowest_wind_speed']:.9f} / "
              f"{t['certificate_lowest_wind_speed']:.9f} | {b['U_certified']:.9f} / "
              f"{t['U_certified']:.9f} |", flush=True)
        out.append({"model": spec, "runs": runs, "median_ratio": med})
    if json_path:
        Path(json_path).write_text(json.dumps(out, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
