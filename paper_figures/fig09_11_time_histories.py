"""Figs. 9-11 of Hua et al. (2007): mid-span response of case 1 in time.

The paper integrates its case-1 model (30 elements, Theodorsen
derivatives, no mechanical damping) from an initial disturbance and shows
the mid-span response at its critical speed 134.1 m/s (Fig. 9, neutral),
at 130 m/s (Fig. 10, decaying) and at 140 m/s (Fig. 11, growing).  Here the
``time-domain`` solver does the same with the torsional natural mode as the
disturbance; its critical speed is our own (137.83 m/s, the full-order
value), not the paper's, and the figure titles give both.

Run ``python3 paper_figures/fig09_11_time_histories.py [OUT_DIR]`` from the
repository root; :func:`main` writes ``fig09_time_history_critical.png``,
``fig10_time_history_130.png`` and ``fig11_time_history_140.png``.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script from anywhere
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

PAPER_CRITICAL = 134.1   # m/s, the paper's time-domain critical speed (Table 2)
BELOW, ABOVE = 130.0, 140.0  # m/s, the speeds of the paper's Figs. 10 and 11
FIGURES = (("critical", 9, "fig09_time_history_critical.png"),
           ("below", 10, "fig10_time_history_130.png"),
           ("above", 11, "fig11_time_history_140.png"))


def compute(periods=60, steps_per_period=40):
    """Time-domain result of case 1 bracketed by 130 and 140 m/s."""
    from flutterbench.cases import case1
    from flutterbench import solve
    from flutterbench.cases import build_problem
    problem = build_problem(case1(30))
    return solve(problem, "time-domain", wind_speeds=[0.0, BELOW, ABOVE], modes=[2],
                 periods=periods, steps_per_period=steps_per_period, amplitude=0.5)


def _title(role, number, ds):
    u = float(ds.history_wind_speed.sel(history=role))
    f = float(ds.history_frequency.sel(history=role))
    if role == "critical":
        what = f"critical speed U = {u:.2f} m/s (paper: {PAPER_CRITICAL} m/s)"
    else:
        what = f"U = {u:.1f} m/s ({'below' if role == 'below' else 'above'} critical)"
    return f"Fig. {number}: mid-span response of case 1, {what}; f = {f:.4f} Hz"


def plot(ds, out_dir):
    """Write the three figures; returns their paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    t = ds.time.values
    for role, number, name in FIGURES:
        h = ds.midspan_vertical.sel(history=role).values
        a = ds.midspan_torsion.sel(history=role).values
        sigma = float(ds.history_growth_rate.sel(history=role))
        fig, axes = plt.subplots(2, 1, figsize=(8.0, 5.6), sharex=True)
        for ax, y, label, unit in ((axes[0], h, "vertical displacement h", "m"),
                                   (axes[1], a, "torsional rotation \u03b1", "rad")):
            ok = np.isfinite(y)
            ax.plot(t[ok], y[ok], lw=0.9, label=f"mid-span {label}")
            # the measured exponential through the largest late peak
            late = ok & (t >= 0.5 * t[ok][-1])
            k = np.flatnonzero(late)[np.argmax(np.abs(y[late]))]
            env = np.abs(y[k]) * np.exp(sigma * (t[ok] - t[k]))
            ax.plot(t[ok], env, "k--", lw=0.8,
                    label=f"measured growth rate {sigma:+.2e} s$^{{-1}}$")
            ax.plot(t[ok], -env, "k--", lw=0.8)
            ax.set_ylabel(f"{label} ({unit})")
            ax.grid(alpha=0.3)
            ax.margins(y=0.35)  # room for the legend above the response
            ax.legend(loc="upper center", ncol=2, fontsize=8)
        axes[1].set_xlabel("time since the disturbance (s)")
        fig.suptitle(_title(role, number, ds), fontsize=10)
        fig.tight_layout()
        path = out_dir / name
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths


def main(out_dir=None, **options):
    """Compute and write Figs. 9-11 to ``out_dir`` (default: this folder)."""
    out_dir = Path(__file__).resolve().parent if out_dir is None else Path(out_dir)
    return plot(compute(**options), out_dir)


if __name__ == "__main__":
    for p in main(sys.argv[1] if len(sys.argv) > 1 else None):
        print(p)
