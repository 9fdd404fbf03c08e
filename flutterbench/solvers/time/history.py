"""The time-domain result's own variables: per-point measurements and the
time histories below, at and above the onset."""
from __future__ import annotations

import numpy as np


def _var(dims, data, units, long_name, comment=None):
    attrs = {"units": units, "long_name": long_name}
    if comment:
        attrs["comment"] = comment
    return (dims, data, attrs)


def _field(table, fn, fill, dtype=float):
    out = np.full((len(table.U), len(table.columns)), fill, dtype=dtype)
    for i, row in enumerate(table.states):
        for c, p in enumerate(row):
            if p is not None:
                v = fn(p)
                if v is not None:
                    out[i, c] = v
    return out


def measurement_variables(table) -> dict:
    """Per (speed, mode) variables of a time-domain sweep table."""
    dims = ("wind_speed", "mode")
    nan = complex(np.nan, np.nan)
    lam = _field(table, lambda p: p.eigenvalue, nan, complex)
    return {
        "growth_rate": _var(dims, lam.real, "s-1", "growth rate",
                            "measured on the integrated response (> 0: growing)"),
        "aero_frequency": _var(dims, _field(table, lambda p: p.omega, np.nan) / (2 * np.pi),
                               "Hz", "aerodynamic frequency",
                               "frequency at which the aeroelastic matrices were evaluated"),
        "frequency_domain_eigenvalue": _var(
            dims, _field(table, lambda p: p.state.lam if p.state is not None else None, nan,
                         complex), "s-1", "frequency-domain eigenvalue",
            "the eigenvalue behind the aerodynamic frequency (frequency='eigen')"),
        "fit_residual": _var(dims, _field(table, lambda p: p.run.fit.residual
                                          if p.run is not None else None, np.nan), "1",
                             "growth fit residual", "see flutterbench.solvers.time.growth"),
        "stopped_early": _var(dims, _field(table, lambda p: p.run.stopped_early
                                           if p.run is not None else None, False, bool), "1",
                              "run stopped early",
                              "the amplitude exceeded max_growth (1) or not (0)"),
    }


def histories(table, checks, last):
    """The stored runs: (role, point, check) below, at and above the onset of
    the critical mode, or the highest speed of the first mode without flutter."""
    if not table.onsets:
        p = last[0]
        return [("highest", p, checks[p.j])] if p is not None and p.run is not None else []
    c = min(table.onsets, key=lambda k: table.onsets[k].U)
    s = table.onsets[c]
    a, b = table.brackets[c]
    chk = checks[s.j]
    return [("below", a, chk), ("critical", s, chk), ("above", b, chk)]


def history_variables(runs):
    """Coordinates and variables of the stored time histories."""
    chk = runs[0][2]
    n = int(np.ceil((chk.n_steps + 1) / chk.stride))
    data = np.full((len(runs), n, 3), np.nan)
    for k, (_, p, _) in enumerate(runs):
        out = p.run.outputs
        data[k, :len(out)] = out
    t = chk.dt * chk.stride * np.arange(n)
    h = ("history",)
    hv = ("history", "time")
    coords = {
        "history": _var(h, np.array([r for r, _, _ in runs]), "1", "stored run",
                        "role of the stored run: below, critical, above the onset; highest "
                        "speed"),
        "time": _var(("time",), t, "s", "time", "time since the disturbance"),
    }
    return coords, {
        "history_wind_speed": _var(h, np.array([p.U for _, p, _ in runs]), "m s-1",
                                   "wind speed of the stored run"),
        "history_growth_rate": _var(h, np.array([p.eigenvalue.real for _, p, _ in runs]),
                                    "s-1", "growth rate of the stored run"),
        "history_frequency": _var(h, np.array([p.eigenvalue.imag for _, p, _ in runs])
                                  / (2 * np.pi), "Hz", "response frequency of the stored run"),
        "modal_coordinate": _var(hv, data[..., 0], "kg1/2 m", "modal coordinate",
                                 "phi^T M x of the checked natural mode"),
        "midspan_vertical": _var(hv, data[..., 1], "m", "mid-span vertical displacement",
                                 "h, positive downward"),
        "midspan_torsion": _var(hv, data[..., 2], "rad", "mid-span torsion",
                                "alpha, positive nose-up"),
    }
