"""Figures and tables of the ``modes-convergence`` study.

For each case, the relative error of multimode's critical wind speed with an
``m``-mode basis against the full-order critical speed,
``e(m) = (U_mm(m) - U_fo) / U_fo``, and the number of modes multimode needs:
the smallest ``m`` of the grid from which on every basis finds flutter within
``tol`` (default 1 %) of full-order.  A basis that finds no flutter in the
range, or the flutter of another mode, shows as such.

With a ``residual`` dimension (``[grid] residual = ["none", "static"]``)
every multimode basis is solved with and without the static residual
correction (:mod:`flutterbench.solvers.frequency.residual`): rows, curves
(dashed: corrected) and ``modes_needed`` per residual setting.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

TOL = 0.01


def residuals(ds) -> list:
    """The residual settings of a study (``["none"]`` without that dimension)."""
    return [str(r) for r in ds["residual"].values] if "residual" in ds.dims else ["none"]


def convergence_rows(ds) -> list:
    """One dict per (case, residual, modes): multimode and full-order values
    and the error."""
    rows = []
    has_res = "residual" in ds.dims
    for case in ds["case"].values:
        fo = ds.sel(solver="full-order", case=case).isel(modes=0)
        if has_res:
            fo = fo.isel(residual=0)          # full-order has no residual option
        ufo = float(fo["critical_wind_speed"])
        for res in residuals(ds):
            for m in ds["modes"].values:
                mm = ds.sel(solver="multimode", case=case, modes=m)
                if has_res:
                    mm = mm.sel(residual=res)
                u = float(mm["critical_wind_speed"])
                rows.append({"case": str(case), "residual": res, "modes": int(m),
                             "multimode_m_s": u,
                             "multimode_mode": int(mm["critical_mode"]),
                             "multimode_status": str(mm["status"].item()),
                             "full_order_m_s": ufo,
                             "full_order_mode": int(fo["critical_mode"]),
                             "relative_error": ((u - ufo) / ufo if np.isfinite(u + ufo)
                                                else np.nan)})
    return rows


def modes_needed(rows, case, tol=TOL, residual="none"):
    """Smallest m from which on every basis of the grid is within ``tol``
    (None if even the largest is not)."""
    r = sorted((x for x in rows if x["case"] == case and x["residual"] == residual),
               key=lambda x: x["modes"])
    need = None
    for x in reversed(r):
        if np.isfinite(x["relative_error"]) and abs(x["relative_error"]) < tol:
            need = x["modes"]
        else:
            break
    return need


def _curves(ax1, ax2, rows, case, res, k, color, style, tol):
    """The two panels' curves of one case and residual setting."""
    r = [x for x in rows if x["case"] == case and x["residual"] == res]
    m = np.array([x["modes"] for x in r])
    ratio = np.array([x["multimode_m_s"] / x["full_order_m_s"] for x in r])
    err = np.abs([x["relative_error"] for x in r])
    ufo, mode = r[0]["full_order_m_s"], r[0]["full_order_mode"]
    tag = "" if res == "none" else f", residual {res}"
    name = Path(case).stem if case.endswith(".toml") else case       # a case file: its name
    ax1.plot(m, ratio, style, ms=3, color=color,
             label=f"{name}{tag} (full-order {ufo:.1f} m/s, mode {mode})")
    ax2.semilogy(m, np.where(np.isnan(err) | (err > 0), err, 1e-16), style, ms=3,
                 color=color, label=f"{name}{tag}")
    miss = ~np.isfinite(ratio)
    if miss.any():
        ax1.plot(m[miss], np.full(miss.sum(), 0.5 + 0.04 * k), "x", color=color, ms=7)
        ax2.plot(m[miss], np.full(miss.sum(), 1.5 * 1.4 ** k), "x", color=color, ms=7)
    wrong = np.array([x["multimode_mode"] != mode and np.isfinite(x["multimode_m_s"])
                      for x in r])
    if wrong.any():
        ax1.plot(m[wrong], ratio[wrong], "s", mfc="none", color=color, ms=8)
    if res != "none":
        return
    need = modes_needed(rows, case, tol)
    if need is not None:
        ax2.axvline(need, color=color, ls=":", lw=1)
        ax2.annotate(f"{name}: {need} modes", (need, tol), xytext=(3, -12 - 12 * k),
                     textcoords="offset points", color=color, fontsize=8)
    if case == "humen" and need is not None:
        ax1.axvline(mode, color=color, ls="--", lw=0.8)
        ax1.annotate(f"humen flutters in natural mode {mode}:\nmultimode needs "
                     f">= {need} modes", (mode, 1.0), xytext=(6, 30),
                     textcoords="offset points", color=color, fontsize=8)


def figure(ds, tol=TOL):
    """Two panels: U_mm / U_fo and |error| against the number of modes."""
    from matplotlib.figure import Figure
    rows = convergence_rows(ds)
    cases = [str(c) for c in ds["case"].values]
    fig = Figure(figsize=(11, 4.6), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    colors = dict(zip(cases, ("C0", "C1", "C2", "C3", "C4", "C5")))
    styles = {"none": "o-", "static": "s--"}
    for case in cases:
        for res in residuals(ds):
            _curves(ax1, ax2, rows, case, res, cases.index(case), colors[case],
                    styles.get(res, "o:"), tol)
    ax1.axhline(1.0, color="0.5", lw=0.7)
    ax1.set_xlabel("modes in the multimode basis m")
    ax1.set_ylabel("U_cr multimode / U_cr full-order")
    ax1.set_title("critical wind speed (x: no flutter found; square: another mode)",
                  fontsize=9)
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    ax2.axhline(tol, color="k", lw=0.7, ls="--")
    ax2.set_xlabel("modes in the multimode basis m")
    ax2.set_ylabel("|U_mm - U_fo| / U_fo")
    ax2.set_title(f"relative error (x: no flutter found; dotted: modes needed for "
                  f"< {tol:.0%})", fontsize=9)
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3, which="both")
    fig.suptitle("How many modes does multimode need? (flutterbench study "
                 f"{ds.attrs.get('study_name', 'modes-convergence')})")
    return fig


def write_outputs(ds, out_dir, stem, tol=TOL) -> list:
    """Write ``STEM.png`` (the figure) and ``STEM.csv`` (the table); return the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = convergence_rows(ds)
    png, csv = out / f"{stem}.png", out / f"{stem}.csv"
    figure(ds, tol).savefig(png, dpi=130)
    keys = list(rows[0])
    lines = [",".join(keys)] + [",".join(f"{r[k]:.10g}" if isinstance(r[k], float) else
                                         str(r[k]) for k in keys) for r in rows]
    csv.write_text("\n".join(lines) + "\n")
    return [png, csv]


def summary(ds, tol=TOL) -> dict:
    """Case -> (full-order U_cr, mode, modes needed for ``tol``; with a
    residual dimension also ``modes_needed_<residual>`` for the others)."""
    rows = convergence_rows(ds)
    out = {}
    for c in ds["case"].values:
        c = str(c)
        first = next(r for r in rows if r["case"] == c)
        out[c] = {"full_order_m_s": first["full_order_m_s"],
                  "full_order_mode": first["full_order_mode"],
                  "modes_needed": modes_needed(rows, c, tol)}
        for res in residuals(ds):
            if res != "none":
                out[c][f"modes_needed_{res}"] = modes_needed(rows, c, tol, res)
    return out
