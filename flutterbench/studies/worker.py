"""What runs on a Dask worker: build (or reuse) the problem of a point and solve it.

A task carries the case name or path and the point's parameters only.  The
worker builds the structure once per (case, natural modes, formulation,
derivative set) -- assembly, natural modes, aeroelastic patterns -- and keeps
it in a small LRU cache; every variant of a point is an exact, cheap
transformation of that base problem (:meth:`FlutterProblem.scaled`,
:meth:`~FlutterProblem.with_air_density`,
:meth:`~FlutterProblem.with_derivatives` with a
:class:`~flutterbench.aero.ScaledDerivatives` set,
:meth:`~FlutterProblem.with_damping`), equal to the problem
:func:`flutterbench.cases.build_problem` would build for it.

A point that fails returns status ``"failed"`` and the exception as its
reason; it never raises.
"""
from __future__ import annotations

import functools
import os
import time
import traceback

import numpy as np

from .._warnings import thread_warnings

FAILED = "failed"


#: exceptions a point's parameters can cause (bad input, no convergence); any
#: other is a bug, and its reason says where it happened
INPUT_ERRORS = (ValueError, OSError, ArithmeticError, RuntimeError, np.linalg.LinAlgError)


def failed_row(index, reason: str = "") -> dict:
    """The row of a point without a result (every column of a point row:
    :data:`~.checkpoint.FIELDS`); :func:`solve_point` fills it in."""
    return {"index": int(index), "critical_wind_speed": np.nan, "critical_frequency": np.nan,
            "critical_mode": 0, "status": FAILED, "reason": reason, "max_wind_speed": np.nan,
            "warnings": "", "certificate": "", "solve_time": np.nan, "worker": -1}


@functools.lru_cache(maxsize=8)
def study_case(case: str, case_digest: str):
    """The :class:`~flutterbench.cases.Case` of a name or file (cached;
    ``case_digest`` changes when a case file's content does, so a long-lived
    worker never reuses a stale model)."""
    from ..cases import get_case
    return get_case(case)


@functools.lru_cache(maxsize=8)
def base_problem(case: str, case_digest: str, n_modes: int, formulation: str,
                 derivatives: str | None):
    """The undamped problem of a case: assembly, natural modes, aeroelastic
    patterns (cached)."""
    from ..cases import build_problem
    return build_problem(study_case(case, case_digest), n_modes=n_modes,
                         formulation=formulation, derivatives=derivatives, damping_ratio=None)


def fresh_derivatives(task: dict):
    """A new instance of the point's derivative set (the study's, else the
    case's), so that a table's warn-once state belongs to the point and a
    point's warnings do not depend on what its worker solved before."""
    from ..aero import get_derivatives
    name = task["problem"]["derivatives"]
    if name is not None:
        return get_derivatives(name)
    case = study_case(task["case"], task["case_digest"])
    return get_derivatives(case.derivatives, **case.derivative_options)


def point_problem(task: dict):
    """The :class:`~flutterbench.problem.FlutterProblem` of one task."""
    from ..aero import ScaledDerivatives
    pr, v = task["problem"], task["variant"]
    p = base_problem(task["case"], task["case_digest"], pr["n_modes"], v["formulation"],
                     pr["derivatives"])
    p = p.scaled(stiffness=v["stiffness"], mass=v["mass"])
    if v["air_density"] is not None:
        p = p.with_air_density(v["air_density"])
    d, source = fresh_derivatives(task), p.derivatives_source
    if v["derivatives"]:
        d = ScaledDerivatives(d, v["derivatives"])
        factors = ", ".join(f"{k} x {x:.10g}" for k, x in d.factors.items())
        source = f"{source} scaled ({factors})"
    p = p.with_derivatives(d, source=source)
    if v["damping"]:
        modes = pr["damping_modes"]
        p = p.with_damping(v["damping"], pr["damping_fit"], pr["damping_form"],
                           None if modes is None else list(modes))
    return p


def point_speeds(task: dict, problem):
    """Wind speeds passed to the solver: the study's, else the solver's
    default range (:func:`~flutterbench.solvers.estimates.default_wind_speeds`,
    what a solver uses when given none); only the two ends for the
    ``'ends'`` policy."""
    U = task["speeds"]
    if U is None:
        from ..solvers.estimates import default_wind_speeds
        U = [float(u) for u in default_wind_speeds(problem)]
    if task["speeds_policy"] == "ends":
        return [float(U[0]), float(U[-1])]
    return U


def solve_point(task: dict) -> dict:
    """Solve one point; a dict of the critical values, status and timing.

    Returns
    -------
    dict
        ``index``, ``critical_wind_speed`` (m/s), ``critical_frequency``
        (Hz), ``critical_mode``, ``status`` (``flutter``, ``no-flutter`` or
        ``failed``), ``reason``, ``max_wind_speed`` (top of the searched
        range, m/s), ``warnings``, ``certificate`` (the solver's
        certificate outcome), ``solve_time`` (s), ``worker`` (process id).
    """
    from ..solvers import get_solver
    t0 = time.perf_counter()
    out = failed_row(task["index"])
    # every warning of this point's thread, each time; not the other points' of
    # a threaded worker (thread_warnings: warnings.catch_warnings is not thread-safe)
    with thread_warnings() as caught:
        try:
            problem = point_problem(task)
            opts = dict(task["options"])
            U = point_speeds(task, problem)
            opts["wind_speeds"] = U
            ds = get_solver(task["solver"]).run(problem, **opts)
            out.update(critical_wind_speed=float(ds["critical_wind_speed"]),
                       critical_frequency=float(ds["critical_frequency"]),
                       critical_mode=int(ds["critical_mode"]), status=str(ds.attrs["status"]),
                       reason=str(ds.attrs.get("status_reason", "")),
                       max_wind_speed=float(max(U)),
                       certificate=str(ds.attrs.get("certificate_status", "")))
        except Exception as exc:  # noqa: BLE001 - a failed point is a result
            out["reason"] = f"{type(exc).__name__}: {exc}"
            if not isinstance(exc, INPUT_ERRORS):
                # not bad input but a bug: keep where it happened (the study goes on)
                where = traceback.extract_tb(exc.__traceback__)[-3:]
                out["reason"] += " (a bug, please report; at " + " <- ".join(
                    f"{os.path.basename(f.filename)}:{f.lineno} {f.name}"
                    for f in reversed(where)) + ")"
    msgs = list(dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught))
    out["warnings"] = " | ".join(msgs)[:2000]
    out["solve_time"] = time.perf_counter() - t0
    out["worker"] = os.getpid()
    return out
