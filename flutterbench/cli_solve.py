"""``flutterbench solve`` and ``flutterbench solvers``."""
from __future__ import annotations

import json
import sys

import numpy as np

from .cli import UsageError, command


def parse_speeds(text):
    """``START:STOP:STEP`` -> array of speeds (m/s)."""
    from .solvers import speed_range
    parts = text.split(":")
    if len(parts) != 3:
        raise UsageError(f"--speeds must be START:STOP:STEP, got {text!r}")
    try:
        start, stop, step = (float(p) for p in parts)
    except ValueError:
        raise UsageError(f"--speeds must be three numbers START:STOP:STEP, got {text!r}") from None
    return speed_range(start, stop, step)


def _modes_option(solver, text):
    if text is None:
        return None
    try:
        vals = [int(v) for v in text.split(",")]
    except ValueError:
        raise UsageError(f"--modes must be an integer (or V,T for two-mode), got {text!r}") from None
    if solver == "two-mode":
        if len(vals) != 2:
            raise UsageError("for two-mode, --modes takes the pair V,T of 1-based mode numbers")
        return tuple(vals)
    if len(vals) != 1 or vals[0] < 1:
        raise UsageError(f"--modes must be a positive integer, got {text!r}")
    return vals[0]


@command("solvers", "list the registered flutter solvers")
def _solvers(p):
    p.add_argument("--json", action="store_true")

    def run(args):
        from .solvers import available_solvers
        s = available_solvers()
        if args.json:
            print(json.dumps({"solvers": [
                {"name": k, "description": v.description, "basis": v.basis,
                 "options": v.option_names()} for k, v in s.items()]}))
            return 0
        w = max(len(k) for k in s)
        for k, v in s.items():
            print(f"{k:<{w}}  [{v.basis}] {v.description}")
        return 0
    return run


@command("solve", "flutter analysis of a case with one solver")
def _solve(p):
    p.add_argument("case", help="built-in case name or path of a TOML case file")
    p.add_argument("--solver", default="full-order", help="solver name (see 'solvers')")
    p.add_argument("--speeds", help="wind speeds START:STOP:STEP in m/s (default: 0 to "
                   "1.5 x the larger of the Selberg and Van der Put estimates, 61 speeds)")
    p.add_argument("--modes", help="modes tracked (full-order) or in the basis (multimode); "
                   "V,T for two-mode")
    p.add_argument("--damping", type=float, default=None,
                   help="modal damping ratio (overrides the case's; 0 for none)")
    p.add_argument("--damping-form", choices=("rayleigh", "modified"), default="rayleigh",
                   help="plain Rayleigh damping or the paper's Eq. (12)")
    p.add_argument("--damping-fit", choices=("least-squares", "two-mode"),
                   default="least-squares", help="Rayleigh fit: Eq. (14) or Eq. (10)")
    p.add_argument("--damping-modes", metavar="M,N,...",
                   help="1-based natural modes the Rayleigh fit uses (default: all computed)")
    p.add_argument("--formulation", choices=("lumped", "consistent"), default="lumped",
                   help="aeroelastic matrix formulation")
    p.add_argument("--derivatives", help="flutter-derivative CSV table (overrides the case)")
    p.add_argument("-o", "--output", help="write the result Dataset to this netCDF file")
    p.add_argument("--json", action="store_true", help="print only a JSON summary")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--critical-only", action="store_true",
                   help="compute only the critical point (full-order: modal estimate, Newton "
                        "flutter point and a two-speed bracket; no sweep)")

    def run(args):
        from .results import save_result, summary
        from .cases import build_problem
        from .solvers import get_solver
        solver = get_solver(args.solver)
        if args.critical_only and "critical_only" not in solver.option_names():
            raise UsageError(f"--critical-only: solver {solver.name!r} has no critical-only "
                             f"mode (use --solver full-order)")
        modes = _modes_option(solver.name, args.modes)
        damping = "case" if args.damping is None else (args.damping or None)
        damping_modes = None
        if args.damping_modes:
            try:
                damping_modes = [int(v) for v in args.damping_modes.split(",")]
            except ValueError:
                raise UsageError(f"--damping-modes must be comma-separated mode numbers, "
                                 f"got {args.damping_modes!r}") from None
        n_nat = max(10, modes if isinstance(modes, int) else max(modes or (0,)),
                    max(damping_modes or (0,)))
        from .cases import get_case
        case = get_case(args.case)
        if getattr(case.system, "physical", True) is False:  # a modal model: its own modes
            n_nat = min(n_nat, max(case.system.n_dofs,
                                   modes if isinstance(modes, int) else max(modes or (0,))))
        problem = build_problem(
            case, n_modes=n_nat, formulation=args.formulation,
            derivatives=args.derivatives, damping_ratio=damping,
            damping_fit=args.damping_fit, damping_form=args.damping_form,
            damping_modes=damping_modes)
        opts = {}
        if args.speeds:
            opts["wind_speeds"] = parse_speeds(args.speeds)
        if modes is not None:
            opts["modes"] = modes
        elif not problem.physical and solver.name == "multimode":
            opts["modes"] = min(10, problem.modes.n_modes)   # a modal model may have fewer

        if args.critical_only:
            opts["critical_only"] = True
        if "progress" in solver.option_names():
            opts["progress"] = not (args.no_progress or args.json)
        ds = solver.run(problem, **opts)
        if args.output:
            save_result(ds, args.output)
        s = summary(ds)
        if args.json:
            print(json.dumps(s))
            return 0
        what = "critical point only, bracket" if args.critical_only else "wind speeds"
        print(f"case {s['case']!r}, solver {s['solver']!r}, {what} "
              f"{s['wind_speed_range'][0]:g}-{s['wind_speed_range'][1]:g} m/s")
        if s["status"] == "flutter":
            print(f"critical wind speed {s['critical_wind_speed']:.3f} m/s, flutter frequency "
                  f"{s['critical_frequency_hz']:.4f} Hz, mode {s['critical_mode']} "
                  f"({s['critical_mode_label']}), U/(fB) = {s['critical_reduced_velocity']:.3f}")
        else:
            print(f"no flutter: {s['reason']}")
        if not s["converged"]:
            print("warning: some (speed, mode) points have no converged solution "
                  "(see the result's 'converged' variable)")
        for k in ("estimate_selberg", "estimate_van_der_put"):
            if k in ds.attrs and np.isfinite(ds.attrs[k]):
                print(f"{k.replace('estimate_', '')} estimate: {ds.attrs[k]:.1f} m/s")
        if args.output:
            print(f"result written to {args.output}")
        return 0
    return run


@command("reproduce", "regenerate the paper's tables and figures beside the published values")
def _reproduce(p):
    p.add_argument("--out", default="reproduced", help="output folder (default reproduced/)")
    p.add_argument("--only", help="comma-separated parts, e.g. table1,table2")
    p.add_argument("--quick", action="store_true", help="reduced sweeps (smoke test)")
    p.add_argument("--derivatives", action="append", default=[], metavar="CASE=FILE.csv",
                   help="measured/digitised derivative table for a case's measured-data rows")
    p.add_argument("--no-progress", action="store_true")

    def run(args):
        from .harness.reproduce import reproduce
        overrides = {}
        for item in args.derivatives:
            if "=" not in item:
                raise UsageError(f"--derivatives takes CASE=FILE.csv, got {item!r}")
            k, v = item.split("=", 1)
            overrides[k.strip()] = v.strip()
        only = [s.strip() for s in args.only.split(",")] if args.only else None
        tables, failures = reproduce(args.out, only, args.quick, overrides,
                                     progress=not args.no_progress)
        print(f"wrote {len(tables)} tables to {args.out}/ (REPORT.md, tables/, results/, "
              f"figures/)")
        for k, v in failures.items():
            print(f"flutterbench: part {k} failed: {v}", file=sys.stderr)
        return 1 if failures else 0
    return run
