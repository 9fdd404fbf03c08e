"""Counterparts of the paper's figures, drawn from result Datasets.

Each function returns a matplotlib Figure; :func:`save_figure` writes it.
"""
from __future__ import annotations

import numpy as np

from ..aero import DERIVATIVE_NAMES, TheodorsenDerivatives


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def fig_derivatives(derivatives=None, reduced_velocities=None, convention="full-width",
                    title="Theodorsen flutter derivatives (Fig. 4)"):
    """H1*-H4* and A1*-A4* against the reduced velocity U/(fB)."""
    plt = _plt()
    d = derivatives or TheodorsenDerivatives()
    ur = np.linspace(0.5, 20, 200) if reduced_velocities is None else reduced_velocities
    vals = d.values(2 * np.pi / ur, convention)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    for ax, fam in zip(axes, "HA"):
        for i in range(1, 5):
            j = DERIVATIVE_NAMES.index(f"{fam}{i}")
            ax.plot(ur, vals[j], label=f"{fam}{i}*")
        ax.axhline(0, color="0.6", lw=0.6)
        ax.set_xlabel("reduced velocity U/(fB)")
        ax.set_ylabel(f"{fam}i* ({convention} convention)")
        ax.legend()
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    return fig


def eigenvalue_kind(results: dict) -> str:
    """What the eigenvalues of a figure's results are, from their ``damping_kind``."""
    kinds = [ds["damping_ratio"].attrs.get("damping_kind", "") for ds in results.values()]
    if kinds and all(k.startswith("p-k") for k in kinds):
        return "every curve the physical in-wind (p-k) eigenvalue"
    return "eigenvalues of different kinds: " + "; ".join(
        f"{n}: {k or 'not stated'}" for n, k in zip(results, kinds))


def fig_eigenvalues(results: dict, title, modes=None):
    """Real and imaginary parts of the tracked eigenvalues vs wind speed
    (Fig. 7, 18, 22-24); one line style per solver, the critical point marked."""
    plt = _plt()
    fig, (ax_re, ax_im) = plt.subplots(1, 2, figsize=(11, 4.2))
    styles = ["-", "--", ":", "-."]
    for (name, ds), ls in zip(results.items(), styles):
        sel = ds if modes is None else ds.sel(mode=[m for m in modes if m in ds.mode])
        for k, mode in enumerate(sel.mode.values):
            lam = sel.eigenvalue.sel(mode=mode).values.copy()
            ok = (sel.point_status.sel(mode=mode).values == "ok" if "point_status" in sel
                  else sel.converged.sel(mode=mode).values)
            lam[~ok] = complex(np.nan, np.nan)  # unconverged / overdamped: a gap in both parts
            lab = f"{mode} {sel.mode_label.sel(mode=mode).item()}" if ls == "-" else None
            c = f"C{k % 10}"
            ax_re.plot(sel.wind_speed, lam.real, ls, color=c, lw=1.2, label=lab)
            ax_im.plot(sel.wind_speed, lam.imag / (2 * np.pi), ls, color=c, lw=1.2)
        if ds.attrs.get("status") == "flutter":
            u, f = float(ds.critical_wind_speed), float(ds.critical_frequency)
            ax_re.plot([u], [0.0], "kx", ms=9)
            ax_im.plot([u], [f], "kx", ms=9)
            ax_re.annotate(f"{name}: {u:.1f} m/s", (u, 0.0), xytext=(5, 8 + 12 * styles.index(ls)),
                           textcoords="offset points", fontsize=8)
    ax_re.axhline(0, color="0.5", lw=0.6)
    ax_re.set_xlabel("wind speed U (m/s)")
    ax_re.set_ylabel("Re(lambda) (1/s)")
    ax_im.set_xlabel("wind speed U (m/s)")
    ax_im.set_ylabel("Im(lambda)/(2 pi) (Hz)")
    ax_re.set_title("(a) real part")
    ax_im.set_title("(b) imaginary part")
    ax_re.legend(fontsize=7, ncol=2, title="mode (solid: " + next(iter(results)) + ")")
    others = list(results)[1:]
    if others:
        ax_im.text(0.02, 0.02, "dashed: " + ", ".join(others) + f" ({eigenvalue_kind(results)})",
                   transform=ax_im.transAxes, fontsize=8)
    for ax in (ax_re, ax_im):
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    return fig


def fig_generalised_mass(ds, mode, title="Generalised mass of the flutter mode (Fig. 8)"):
    """Vertical and torsional shares of the tracked mode's deck kinetic energy."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    e = ds.energy_share.sel(mode=mode)
    ax.plot(ds.wind_speed, e.sel(component="vertical"), label="vertical")
    ax.plot(ds.wind_speed, e.sel(component="torsional"), label="torsional")
    if ds.attrs.get("status") == "flutter":
        ax.axvline(float(ds.critical_wind_speed), color="k", ls=":", lw=1,
                   label=f"critical {float(ds.critical_wind_speed):.1f} m/s")
    ax.set_xlabel("wind speed U (m/s)")
    ax.set_ylabel("share of generalised mass (1)")
    ax.set_ylim(-0.02, 1.02)
    ax.legend()
    ax.grid(alpha=0.3)
    ax.set_title(f"{title}\nmode {mode} ({ds.mode_label.sel(mode=mode).item()})")
    return fig


def fig_rayleigh_fit(omegas, ratios, alpha, beta, labels=None,
                     title="Least-squares fit of the Rayleigh coefficients (Fig. 19)"):
    """Eq. (14): ``2 w_i xi_i`` against ``w_i`` from the assumed modal damping
    ratios (markers) and from the fitted ``alpha + beta w^2`` (line)."""
    plt = _plt()
    w = np.asarray(omegas, float)
    xi = np.broadcast_to(np.asarray(ratios, float), w.shape)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(w, 2 * w * xi, "o", label="assumed: 2 w_i xi_i")
    ax.plot(w, alpha + beta * w ** 2, "s", mfc="none", label="fitted at w_i: alpha + beta w_i^2")
    ww = np.linspace(0.0, 1.05 * w.max(), 200)
    ax.plot(ww, alpha + beta * ww ** 2, "-", color="C1", lw=1,
            label=f"alpha = {alpha:.4g} 1/s, beta = {beta:.4g} s")
    if labels is not None:
        for wi, yi, lab in zip(w, 2 * w * xi, labels):
            ax.annotate(str(lab), (wi, yi), xytext=(3, 4), textcoords="offset points",
                        fontsize=7)
    ax.set_xlabel("circular frequency w_i (rad/s)")
    ax.set_ylabel("2 w_i xi_i (1/s)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title(title)
    return fig
