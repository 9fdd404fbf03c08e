"""The Dataset of a time-domain solve (common variables plus histories)."""
from __future__ import annotations

import numpy as np

from ...results import make_result, validate
from ..estimates import estimates
from .mode_check import Point


class Table:
    """Per (speed, mode) scalars of the sweep (the runs themselves are dropped)."""

    def __init__(self, n, m):
        nan = complex(np.nan, np.nan)
        self.lam = np.full((n, m), nan)
        self.lam_fd = np.full((n, m), nan)
        self.omega = np.full((n, m), np.nan)
        self.residual = np.full((n, m), np.nan)
        self.converged = np.zeros((n, m), bool)
        self.stopped = np.zeros((n, m), bool)
        self.n_iter = np.zeros((n, m), int)
        self.corr = np.full((n, m), np.nan)

    def put(self, i, c, p: Point):
        self.lam[i, c] = p.eigenvalue
        self.omega[i, c] = p.omega
        self.converged[i, c] = p.converged
        self.n_iter[i, c] = p.n_iter
        if p.state is not None:
            self.lam_fd[i, c] = p.state.lam
            self.corr[i, c] = p.state.correlation
        if p.run is not None:
            self.residual[i, c] = p.run.fit.residual
            self.stopped[i, c] = p.run.stopped_early

    def trim(self, last):
        for k, v in vars(self).items():
            setattr(self, k, v[:last])


def critical(onsets, brackets, checks, idx, U, last_points):
    if not onsets:
        crit = {"status": "no-flutter",
                "reason": f"no checked mode was measured growing between {U[0]:g} and "
                          f"{U[-1]:g} m/s"}
        p = last_points[0]
        return crit, ([("highest", p, checks[0])] if p.run is not None else [])
    c = min(onsets, key=lambda k: onsets[k].U)
    s = onsets[c]
    crit = {"status": "flutter", "wind_speed": s.U,
            "frequency": s.eigenvalue.imag / (2 * np.pi), "mode": idx[c] + 1}
    a, b = brackets[c]
    return crit, [("below", a, checks[c]), ("critical", s, checks[c]), ("above", b, checks[c])]


def _var(dims, data, units, long_name):
    return (dims, data, {"units": units, "long_name": long_name})


def dataset(problem, solver, U, idx, table, crit, onsets, histories, checks, options):
    modes = problem.modes
    attrs = {f"problem_{k}": v for k, v in problem.describe().items()}
    est = estimates(problem)
    attrs.update({"estimate_selberg": est["selberg"],
                  "estimate_van_der_put": est["van_der_put"],
                  "midspan_node": checks[0].node,
                  "time_steps": ",".join(f"{c.dt:.6g}" for c in checks),
                  "run_steps": ",".join(str(c.n_steps) for c in checks),
                  "note": "eigenvalue: growth rate and frequency measured on the "
                          "integrated response (continuous-time values)"})
    for c, s in onsets.items():
        attrs[f"onset_mode_{idx[c] + 1}"] = float(s.U)
    ds = make_result(
        solver=solver, wind_speed=U, modes=[i + 1 for i in idx],
        labels=[modes.labels[i] for i in idx], natural_frequency=modes.frequencies[idx],
        eigenvalue=table.lam, width=problem.width, converged=table.converged,
        n_iterations=table.n_iter, correlation=table.corr, critical=crit, options=options,
        model=problem.metadata(), extra_attrs=attrs)
    dims = ("wind_speed", "mode")
    ds = ds.assign({
        "growth_rate": _var(dims, table.lam.real, "s-1",
                            "measured growth rate of the checked mode (> 0: growing)"),
        "aero_frequency": _var(dims, table.omega / (2 * np.pi), "Hz",
                               "frequency at which the aeroelastic matrices were evaluated"),
        "frequency_domain_eigenvalue": _var(
            dims, table.lam_fd, "s-1",
            "frequency-domain eigenvalue behind the aerodynamic frequency ('eigen')"),
        "fit_residual": _var(dims, table.residual, "1",
                             "residual of the growth-rate fit (see flutterbench.solvers.growth)"),
        "stopped_early": _var(dims, table.stopped, "1",
                              "run stopped when the amplitude exceeded max_growth (1) or not"),
    })
    if histories:
        coords, data = _history_vars(histories)
        ds = ds.assign_coords(coords).assign(data)
        ds.attrs["history_mode"] = int(histories[0][2].j + 1)
    validate(ds)
    return ds


def _history_vars(histories):
    chk = histories[0][2]
    n = int(np.ceil((chk.n_steps + 1) / chk.stride))
    data = np.full((len(histories), n, 3), np.nan)
    for k, (_, p, _) in enumerate(histories):
        out = p.run.outputs
        data[k, :len(out)] = out
    t = chk.dt * chk.stride * np.arange(n)
    h = ("history",)
    hv = ("history", "time")
    coords = {
        "history": ("history", np.array([r for r, _, _ in histories]),
                    {"units": "1", "long_name": "role of the stored run (below, critical, "
                                                "above the onset; highest speed)"}),
        "time": ("time", t, {"units": "s", "long_name": "time since the disturbance"}),
    }
    return coords, {
        "history_wind_speed": _var(h, np.array([p.U for _, p, _ in histories]), "m s-1",
                                   "wind speed of the stored run"),
        "history_growth_rate": _var(h, np.array([p.eigenvalue.real for _, p, _ in histories]),
                                    "s-1", "measured growth rate of the stored run"),
        "history_frequency": _var(h, np.array([p.eigenvalue.imag for _, p, _ in histories])
                                  / (2 * np.pi), "Hz", "measured response frequency"),
        "modal_coordinate": _var(hv, data[..., 0], "kg1/2 m",
                                 "modal coordinate phi^T M x of the checked natural mode"),
        "midspan_vertical": _var(hv, data[..., 1], "m",
                                 "mid-span vertical displacement h (positive downward)"),
        "midspan_torsion": _var(hv, data[..., 2], "rad",
                                "mid-span torsional rotation alpha (positive nose-up)"),
    }
