"""The in-wind frequency and damping of a flutter result against wind speed.

The paper's Fig. 23 kind: two stacked panels sharing the wind-speed axis,

- top: ``frequency`` (Hz) of every tracked branch,
- bottom: ``damping_ratio`` (1) of every branch, with the zero-damping line,

one colour per branch (legend: mode number and ``mode_label``), the critical
point ``(critical_wind_speed, critical_frequency)`` marked on the top panel
and ``(critical_wind_speed, 0)`` on the bottom one.  A point without a
converged oscillatory eigenvalue (``frequency`` or ``damping_ratio`` NaN,
``converged`` false, or ``overdamped`` true where a solver stores a
placeholder there) is a gap in the line, never a zero; the figure's
footnote counts the gaps (by ``point_status`` where the result has it) and
repeats the solver's ``note``.  With ``k_method=True`` a result's
``k_method_damping`` (the K-method's artificial damping g, a search
function that equals the damping ratio only at g = 0) is added dashed with
its own legend entry.  Every artist carries a ``gid`` (``"frequency"``,
``"damping"``, ``"k-method"``, ``"critical"``, ``"zero-damping"``) so that
a figure can be inspected.
"""
from __future__ import annotations

import numpy as np

from ._common import add_footnote, axis_label, pyplot, wrap

#: the variables a flutter result must hold to be plotted
FLUTTER_VARIABLES = ("frequency", "damping_ratio")
#: one marker per ten branches (the colours repeat after ten)
_MARKERS = (".", "x", "+", "1")


def check_flutter(ds, *, k_method=False, source="result"):
    """Raise ValueError unless ``ds`` is a flutter result that can be drawn."""
    missing = [v for v in FLUTTER_VARIABLES if v not in ds]
    if missing:
        raise ValueError(f"{source}: not a flutterbench flutter result (lacks "
                         f"{', '.join(missing)})")
    names = FLUTTER_VARIABLES + (("k_method_damping",) if k_method and "k_method_damping" in ds
                                 else ())
    for name in names:
        dims = set(ds[name].dims)
        if dims != {"wind_speed", "mode"}:
            extra = sorted(dims - {"wind_speed", "mode"})
            hint = (f"; select one with ds.sel({extra[0]}=...) or ds.isel({extra[0]}=0)"
                    if extra else "")
            raise ValueError(f"{source}: {name} has dimensions {tuple(ds[name].dims)}, "
                             f"expected (wind_speed, mode){hint}")
    if k_method and "k_method_damping" not in ds:
        raise ValueError(f"{source}: k_method: the result holds no k_method_damping "
                         f"variable (solver {ds.attrs.get('solver', 'unknown')}); only a "
                         f"solver that keeps the K-method's search function stores it")


def gaps(ds) -> np.ndarray:
    """(n_speeds, n_modes) bool: no converged oscillatory eigenvalue there."""
    f = _table(ds, "frequency")
    z = _table(ds, "damping_ratio")
    bad = ~np.isfinite(f) | ~np.isfinite(z)
    if "converged" in ds:
        bad |= ~_table(ds, "converged").astype(bool)
    if "overdamped" in ds:
        bad |= _table(ds, "overdamped").astype(bool)
    return bad


def _table(ds, name):
    return np.asarray(ds[name].transpose("wind_speed", "mode").values)


def _branch_label(ds, mode):
    lab = ds.mode_label.sel(mode=mode).item() if "mode_label" in ds.coords else ""
    return f"mode {int(mode)} ({lab})" if lab else f"mode {int(mode)}"


def _critical(ds):
    """(U, f, mode) of the flutter point, or None."""
    if ds.attrs.get("status") != "flutter" or "critical_wind_speed" not in ds:
        return None
    u = float(ds.critical_wind_speed)
    f = float(ds.critical_frequency) if "critical_frequency" in ds else np.nan
    if not np.isfinite(u):
        return None
    mode = int(ds.critical_mode) if "critical_mode" in ds else 0
    return u, f, mode


def _title(ds, crit, U):
    name = ds.attrs.get("model_name") or "result"
    head = f"{name}: {ds.attrs.get('solver', 'flutter')} solver"
    if crit is None:
        lo, hi = (float(np.nanmin(U)), float(np.nanmax(U))) if len(U) else (np.nan, np.nan)
        text = f"{head}, no flutter in {lo:g}-{hi:g} m/s"
        reason = ds.attrs.get("status_reason", "")
        return f"{text} ({reason})" if reason else text
    u, f, mode = crit
    lab = (f", mode {mode} {ds.mode_label.sel(mode=mode).item()}"
           if "mode_label" in ds.coords and mode in ds.mode.values else "")
    return f"{head}, flutter at {u:.2f} m/s, {f:.4g} Hz{lab}"


def _footnote(ds, bad):
    lines = []
    n = int(bad.sum())
    if n:
        text = (f"gaps: {n} (speed, branch) point{'s' if n > 1 else ''} without a converged "
                f"oscillatory eigenvalue")
        if "point_status" in ds:
            st = _table(ds, "point_status").astype(str)[bad]
            kinds, counts = np.unique(st, return_counts=True)
            text += " (" + ", ".join(f"{k or 'no reason'}: {c}"
                                     for k, c in zip(kinds, counts)) + ")"
        lines.append(text)
    if ds.attrs.get("note"):
        lines.append(f"solver's note: {ds.attrs['note']}")
    return "\n".join(wrap(t, 120) for t in lines)


def plot_flutter(ds, *, k_method=False, title=None):
    """The in-wind frequency and damping ratio of each branch against wind speed.

    Parameters
    ----------
    ds : xarray.Dataset
        A flutter result of any solver (``fb.solve`` or ``fb.load_result``):
        ``frequency`` (Hz) and ``damping_ratio`` (1) over ``(wind_speed, mode)``.
    k_method : bool
        Add the result's ``k_method_damping`` (the K-method's artificial
        damping g, dashed, labelled as such; ValueError if absent).
    title : str, optional
        Replaces the default title (model, solver, critical point or "no
        flutter in U0-U1 m/s").

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: frequency (top), damping ratio (bottom), shared x.
    """
    check_flutter(ds, k_method=k_method)
    plt = pyplot()
    from matplotlib.lines import Line2D
    U = np.asarray(ds.wind_speed.values, float)
    f, z = _table(ds, "frequency").astype(float), _table(ds, "damping_ratio").astype(float)
    bad = gaps(ds)
    f, z = np.where(bad, np.nan, f), np.where(bad, np.nan, z)
    g = _table(ds, "k_method_damping").astype(float) if k_method else None
    fig, (ax_f, ax_z) = plt.subplots(2, 1, sharex=True, figsize=(9.5, 7), layout="constrained")
    handles = []
    for j, mode in enumerate(ds.mode.values):
        c = f"C{j % 10}"
        mk = _MARKERS[(j // 10) % len(_MARKERS)]
        (h,) = ax_f.plot(U, f[:, j], "-", color=c, lw=1.4, marker=mk, ms=3,
                         label=_branch_label(ds, mode), gid="frequency")
        ax_z.plot(U, z[:, j], "-", color=c, lw=1.4, marker=mk, ms=3, gid="damping",
                  label="_nolegend_")
        handles.append(h)
        if g is not None:
            ax_z.plot(U, g[:, j], "--", color=c, lw=1.0, gid="k-method", label="_nolegend_")
    ax_z.axhline(0.0, color="0.35", lw=0.8, gid="zero-damping", label="_nolegend_")
    crit = _critical(ds)
    if crit is not None:
        u, fc, mode = crit
        lab = f"flutter: {u:.2f} m/s, {fc:.4g} Hz"
        mk = dict(marker="o", ms=9, mfc="none", mec="k", mew=1.8, ls="none", gid="critical")
        (hc,) = ax_f.plot([u], [fc], label=lab, **mk)
        ax_z.plot([u], [0.0], label="_nolegend_", **mk)
        handles.append(hc)
    if g is not None:
        handles.append(Line2D([], [], color="k", ls="--", lw=1.0,
                              label="K-method artificial damping g\n(search function, "
                                    "not a damping ratio)"))
    su = ds.wind_speed.attrs.get("units", "m s-1")
    ax_z.set_xlabel(axis_label("wind speed U", su))
    ax_f.set_ylabel(axis_label("in-wind frequency", ds.frequency.attrs.get("units", "Hz")))
    ax_z.set_ylabel(axis_label("damping ratio", ds.damping_ratio.attrs.get("units", "1")))
    for ax in (ax_f, ax_z):
        ax.grid(alpha=0.3)
    fig.legend(handles=handles, loc="outside right upper", fontsize=8,
               ncol=1 + len(handles) // 24)
    ax_f.set_title(title if title is not None else wrap(_title(ds, crit, U), 80), fontsize=10)
    add_footnote(fig, _footnote(ds, bad), line_height=0.025)
    return fig

