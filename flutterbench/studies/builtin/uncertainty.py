"""Figures and tables of the ``derivative-uncertainty`` study.

The distribution of the critical wind speed over the Monte Carlo samples: a
histogram, and the empirical CDF ``P(U_cr <= U)`` -- the probability of
flutter at or below the wind speed ``U`` -- with a 95 % Dvoretzky-Kiefer-
Wolfowitz band ``+-sqrt(ln(2 / 0.05) / (2 n))``.  A sample without flutter
in the speed range counts as fluttering above its top (the CDF stays below
1 there); failed samples are left out and counted.
"""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np


def _samples(ds, solver=None):
    solver = solver or str(ds["solver"].values[0])
    sub = ds.sel(solver=solver)
    others = [d for d in sub["critical_wind_speed"].dims if d != "sample"]
    if others:
        sub = sub.isel({d: 0 for d in others})
    return solver, sub


def nominal_point(ds, solver=None) -> dict:
    """Solve the study's nominal point (every factor 1) on this process."""
    from ..points import tasks
    from ..spec import parse_study
    from ..worker import solve_point
    path = ds.attrs.get("study_file") or None
    spec = replace(parse_study(ds.attrs["study"], path), sample=None)
    solver = solver or str(ds["solver"].values[0])
    task = next(t for t in tasks(spec) if t["solver"] == solver)
    return solve_point(task)


def ecdf(values, n_total):
    """Sorted finite values and ``P(U_cr <= value)`` over ``n_total`` samples."""
    v = np.sort(np.asarray(values, float)[np.isfinite(values)])
    return v, np.arange(1, v.size + 1) / max(n_total, 1)


def summary(ds, nominal=None, speeds=None, solver=None) -> dict:
    """Counts, moments, quantiles and ``P(U_cr <= U)`` at ``speeds`` (m/s)."""
    solver, sub = _samples(ds, solver)
    status = sub["status"].values.astype(str)
    u = sub["critical_wind_speed"].values
    valid = status != "failed"
    n = int(valid.sum())
    fl = u[valid & (status == "flutter")]
    top = float(np.nanmax(sub["max_wind_speed"].values)) if n else np.nan
    speeds = np.arange(10.0, top + 1e-9, 10.0) if speeds is None else np.asarray(speeds)
    out = {"solver": solver, "n_samples": int(u.size), "n_flutter": int(fl.size),
           "n_no_flutter": int(np.count_nonzero(status == "no-flutter")),
           "n_failed": int(np.count_nonzero(~valid)), "max_wind_speed_m_s": top,
           "mean_m_s": float(fl.mean()) if fl.size else np.nan,
           "std_m_s": float(fl.std(ddof=1)) if fl.size > 1 else np.nan,
           "quantiles_m_s": {f"{q:g}": float(np.quantile(fl, q)) for q in (0.05, 0.5, 0.95)}
           if fl.size else {},
           "probability_of_flutter_at_or_below": {
               f"{s:g}": float(np.count_nonzero(fl <= s) / n) if n else np.nan
               for s in speeds}}
    if nominal is not None:
        out["nominal_m_s"] = float(nominal["critical_wind_speed"])
        out["nominal_mode"] = int(nominal["critical_mode"])
    return out


def _derivatives(ds) -> str:
    """The derivative set the samples perturb (a stand-in when the case's is)."""
    if ds.attrs.get("derivatives", "case") != "case":
        return ds.attrs["derivatives"]
    from ...cases import get_case
    try:
        return str(get_case(ds.attrs.get("case", "")).derivatives)
    except ValueError:
        return "the case's"


def figure(ds, nominal=None, solver=None):
    """Histogram of U_cr, and its empirical CDF with a 95 % DKW band."""
    from matplotlib.figure import Figure
    solver, sub = _samples(ds, solver)
    status = sub["status"].values.astype(str)
    u = sub["critical_wind_speed"].values
    n = int(np.count_nonzero(status != "failed"))
    fl = u[status == "flutter"]
    top = float(np.nanmax(sub["max_wind_speed"].values))
    fig = Figure(figsize=(11, 4.4), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    ax1.hist(fl, bins=max(8, int(np.sqrt(max(fl.size, 1))) + 2), color="C0", alpha=0.8,
             edgecolor="white")
    v, p = ecdf(fl, n)
    eps = np.sqrt(np.log(2 / 0.05) / (2 * max(n, 1)))
    x = np.concatenate([[min(v.min() * 0.97, v.min() - 1) if v.size else 0.0], v, [top]])
    y = np.concatenate([[0.0], p, [p[-1] if p.size else 0.0]])
    ax2.step(x, y, where="post", color="C0", label=f"empirical CDF ({n} samples)")
    ax2.fill_between(x, np.clip(y - eps, 0, 1), np.clip(y + eps, 0, 1), step="post",
                     color="C0", alpha=0.2, label="95 % band (DKW)")
    for ax in (ax1, ax2):
        if fl.size:
            ax.axvline(np.median(fl), color="k", lw=0.8, ls=":", label="median")
        if nominal is not None and np.isfinite(nominal["critical_wind_speed"]):
            ax.axvline(nominal["critical_wind_speed"], color="C3", lw=1.2,
                       label=f"nominal {nominal['critical_wind_speed']:.1f} m/s")
        ax.set_xlabel("critical wind speed U_cr (m/s)")
        ax.grid(alpha=0.3)
    ax1.set_ylabel("samples")
    ax1.set_title(f"{fl.size} of {u.size} samples flutter below {top:g} m/s"
                  + (f" ({u.size - n} failed)" if u.size > n else ""), fontsize=9)
    ax1.legend(fontsize=8)
    ax2.set_ylabel("probability of flutter at or below U")
    ax2.set_ylim(0, 1)
    if v.size:
        hi = top if fl.size < n else v.max()
        pad = 0.05 * (hi - v.min() + 1.0)
        ax2.set_xlim(v.min() - pad, hi + pad)
    ax2.set_title("P(U_cr <= U)", fontsize=9)
    ax2.legend(fontsize=8, loc="lower right")
    cov = ", ".join(f"{q} {c:g}" for q, c in zip(ds["quantity"].values, ds["cov"].values))
    fig.suptitle(f"{ds.attrs.get('case', '')} ({_derivatives(ds)} derivatives), {solver}: "
                 f"lognormal factors, c.o.v. {cov}", fontsize=10)
    return fig


def write_outputs(ds, out_dir, stem, nominal=None) -> list:
    """Write ``STEM.png`` and ``STEM.json`` (the summary, nominal point
    included, solved here when not given); return the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    nominal = nominal_point(ds) if nominal is None else nominal
    png, js = out / f"{stem}.png", out / f"{stem}.json"
    figure(ds, nominal).savefig(png, dpi=130)
    js.write_text(json.dumps(summary(ds, nominal), indent=1) + "\n")
    return [png, js]
