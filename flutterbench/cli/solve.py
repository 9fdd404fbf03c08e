"""``flutterbench solvers`` and ``flutterbench solve``: the registered flutter
solvers, and the flutter analysis of a case with one of them.

The options are checked (:mod:`.options`) before the computation starts.
"""
from __future__ import annotations

import json

from ..errors import TooManyModesError
from .commands import UsageError, command

#: what each point status that is not "ok" means, in a line (results.schema.POINT_STATUS)
POINT_MEANING = {"overdamped": "the branch lost its oscillation: a physical outcome",
                 "not converged": "no converged solution",
                 "not reached": "the branch has no solution there"}
from .options import (check_output, damping_options, derivative_options, modes_option,
                      parse_speeds, positive_int)


@command("solvers", "list the registered flutter solvers")
def _solvers(p):
    p.add_argument("--json", action="store_true",
                   help="print JSON (name, description, basis, options)")

    def run(args):
        from ..solvers import available_solvers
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
                   "1.5 x the larger of the Selberg and Van der Put estimates in round steps, "
                   "at most 61 speeds)")
    p.add_argument("--modes", help="N (the first N natural modes) or a list such as 2,5,12: "
                   "the modes tracked (full-order, time-domain) or the basis (multimode); "
                   "V,T for two-mode (default: chosen by the solver from the flutter band)")
    p.add_argument("--natural-modes", type=positive_int, metavar="N",
                   help="natural modes computed (default: the flutter band, every mode up to "
                        "2.5 x the first torsional deck mode, at least 10)")
    p.add_argument("--no-certificate", action="store_true",
                   help="skip the check that no branch of an enlarged modal basis flutters "
                        "lower")
    p.add_argument("--damping", type=float, default=None, metavar="RATIO",
                   help="modal damping ratio in [0, 1) (overrides the case's; 0 for none)")
    p.add_argument("--damping-form", choices=("rayleigh", "modified"), default=None,
                   help="plain Rayleigh damping (default) or the paper's Eq. (12)")
    p.add_argument("--damping-fit", choices=("least-squares", "two-mode"), default=None,
                   help="Rayleigh fit: Eq. (14) (default) or Eq. (10)")
    p.add_argument("--damping-modes", metavar="M,N,...",
                   help="1-based natural modes the Rayleigh fit uses (default: all computed)")
    p.add_argument("--formulation", choices=("lumped", "consistent"), default="lumped",
                   help="aeroelastic matrix formulation")
    p.add_argument("--derivatives", metavar="FILE",
                   help="flutter-derivative table (overrides the case's derivatives), or "
                        "'theodorsen'")
    p.add_argument("--derivatives-layout", choices=("named", "paper-macro"),
                   help="layout of the table: named columns (default) or the paper macro's "
                        "positional drv.txt")
    p.add_argument("--derivative-convention", choices=("full-width", "half-width", "paper"),
                   help="normalisation of the table's values (default: the file's "
                        "'# convention:' line, else full-width; paper-macro: paper)")
    p.add_argument("--out-of-range", choices=("warn-clamp", "clamp", "error", "extrapolate"),
                   help="outside the table's reduced velocities (default warn-clamp)")
    p.add_argument("-o", "--output", metavar="FILE.nc",
                   help="write the result Dataset to this netCDF file")
    p.add_argument("--json", action="store_true", help="print only a JSON summary")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--critical-only", action="store_true",
                   help="compute only the critical point (full-order: modal estimate, Newton "
                        "flutter point and a two-speed bracket; multimode, two-mode: the K-search "
                        "without its per-speed table)")
    p.add_argument("--residual", choices=("none", "static"), default=None,
                   help="multimode: 'static' adds the static residual vectors of the left-out "
                        "modes to the basis (needs the physical K and M; default none)")

    def run(args):
        import numpy as np
        from ..results import save_result, summary
        from ..cases import build_problem, get_case
        from ..solvers import available_solvers, get_solver
        solver = get_solver(args.solver)
        if args.critical_only and not solver.supports_critical_only():
            able = [k for k, v in available_solvers().items() if v.supports_critical_only()]
            raise UsageError(f"--critical-only: solver {solver.name!r} has no critical-only "
                             f"mode (solvers that have one: {', '.join(able)})")
        if args.residual is not None and "residual" not in solver.own_options():
            raise UsageError(f"--residual: solver {solver.name!r} has no residual option "
                             f"(multimode has)")
        if args.output:
            check_output(args.output)
        speeds = parse_speeds(args.speeds) if args.speeds else None
        modes = modes_option(solver.name, args.modes)
        case = get_case(args.case)
        damping, damping_modes = damping_options(args, case)
        table_options = derivative_options(args, case)
        need = max(modes if isinstance(modes, int) else max(modes or (0,)),
                   max(damping_modes or (0,)))

        def build(n):
            return build_problem(
                case, n_modes=n, formulation=args.formulation,
                derivatives=args.derivatives, damping_ratio=damping,
                damping_fit=args.damping_fit or "least-squares",
                damping_form=args.damping_form or "rayleigh",
                damping_modes=damping_modes, derivative_options=table_options)

        n_nat, problem = args.natural_modes, None
        if n_nat is None:
            try:
                problem = build(None)
            except ValueError:
                if not need:
                    raise
            if problem is not None and need > problem.modes.n_modes:
                problem = None          # the options name modes beyond the band
            n_nat = need if problem is None else None
        if problem is None:
            try:
                problem = build(n_nat)
            except TooManyModesError as exc:
                given = ([f"--natural-modes {args.natural_modes}"] if args.natural_modes
                         else [f"{o} {v}" for o, v in (("--modes", args.modes),
                                                       ("--damping-modes", args.damping_modes))
                               if v])
                raise ValueError(f"{args.case}: {', '.join(given) or 'the options'}: "
                                 f"{exc.n} natural modes asked for, the model has at most "
                                 f"{exc.limit}") from None
        opts = {}
        if speeds is not None:
            opts["wind_speeds"] = speeds
        if modes is not None:
            opts["modes"] = modes

        if args.critical_only:
            opts["critical_only"] = True
        if args.no_certificate:
            opts["certify"] = False
        if args.residual is not None:
            opts["residual"] = args.residual
        opts["progress"] = not (args.no_progress or args.json)
        ds = solver.run(problem, **opts)
        if args.output:
            save_result(ds, args.output)
        s = summary(ds)
        n_fb = int(ds.attrs.get("count_newton_fallbacks", 0))
        if n_fb:
            s["newton_fallbacks"] = n_fb
        if "residual_vectors" in ds.attrs:
            s["residual_vectors"] = int(ds.attrs["residual_vectors"])
            s["residual_estimate"] = float(ds.attrs["residual_estimate"])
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
        if s["status"] == "flutter" and s.get("status_reason"):
            print(f"note: {s['status_reason']}")
        print(f"modes: {ds.attrs.get('modes_selected', '')} ({ds.attrs.get('modes_rule', '')})")
        print(f"certificate: {ds.attrs.get('certificate_outcome', 'not run')}"
              + (f" [basis: {ds.attrs['certificate_basis']}; speeds "
                 f"{ds.attrs['certificate_speed_range']}]" if "certificate_basis" in ds.attrs
                 else ""))
        if "residual_vectors" in ds.attrs:
            print(f"residual correction: {ds.attrs['residual_vectors']} static vectors added "
                  f"(estimate {ds.attrs['residual_estimate']:.3g} before, "
                  f"{ds.attrs['residual_estimate_after']:.3g} after)")
        if ds.attrs.get("fallbacks"):
            print(f"warning: {ds.attrs['fallbacks']} (slower than the fast path)")
        for kind, head in (("overdamped", "note"), ("not converged", "warning"),
                           ("not reached", "note")):
            rows = [r for r in s["points_not_ok"] if r["status"] == kind]
            if rows:
                where = "; ".join(f"mode {r['mode']} ({r['label']}) at {r['count']} speeds "
                                  f"from {r['from_speed']:g} to {r['to_speed']:g} m/s"
                                  for r in rows)
                print(f"{head}: {sum(r['count'] for r in rows)} (speed, mode) points "
                      f"{kind} ({POINT_MEANING[kind]}): {where}")
        if not s["converged"] and not s["points_not_ok"]:
            print("warning: some (speed, mode) points have no converged solution "
                  "(see the result's 'converged' variable)")
        for k in ("estimate_selberg", "estimate_van_der_put"):
            if k in ds.attrs and np.isfinite(ds.attrs[k]):
                print(f"{k.replace('estimate_', '')} estimate: {ds.attrs[k]:.1f} m/s")
        if args.output:
            print(f"result written to {args.output}")
        return 0
    return run
