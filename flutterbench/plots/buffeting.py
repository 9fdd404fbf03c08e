"""The buffeting response: RMS against wind speed, and spectra at one speed.

A buffeting result (``attrs["result_kind"] == "buffeting"``) holds
``rms_displacement`` (wind_speed, station, component) and
``psd_displacement`` (wind_speed, station, component, frequency), one-sided
per Hz, with component in ("lateral", "vertical", "torsional") (m, m, rad),
coordinates ``station`` (int) with ``station_position`` (m) and
``frequency`` (Hz).  A speed at or above the flutter speed of the basis holds
NaN (and ``stable`` false where the result has that variable).

The figure has two rows and one column per component:

- top: RMS displacement against wind speed at each chosen station (NaN
  speeds are gaps; the unstable range is shaded, ``flutter_wind_speed``
  dashed where the result has it, the footnote gives each unstable speed's
  ``reason``),
- bottom: the displacement spectra at one wind speed, log-log (points that
  are zero, negative or NaN are left out).

Default stations: the one nearest mid-span and the one nearest quarter-span
(of the range of ``station_position``); default speed: the highest stable
speed, marked by a dotted line on the top row.  Artists carry a ``gid``
(``"rms"``, ``"psd"``, ``"unstable"``, ``"spectra-speed"``, ``"flutter-speed"``,
``"footnote"``) for inspection.
"""
from __future__ import annotations

from numbers import Integral, Real

import numpy as np

from ..errors import InputTypeError
from ._common import add_footnote, format_ranges, format_values, pyplot, wrap

#: component -> unit of the displacement (the PSD is in unit^2/Hz)
COMPONENT_UNITS = {"lateral": "m", "vertical": "m", "torsional": "rad"}
BUFFETING_VARIABLES = ("rms_displacement", "psd_displacement")
_DIMS = ("wind_speed", "station", "component")
#: reasons for missing responses listed in the footnote, at most
_MAX_REASONS = 5


def is_buffeting(ds) -> bool:
    return ds.attrs.get("result_kind") == "buffeting"


def check_buffeting(ds, source="result"):
    """Raise ValueError unless ``ds`` is a buffeting result that can be drawn."""
    missing = [v for v in BUFFETING_VARIABLES if v not in ds]
    missing += [c for c in ("station", "component", "frequency") if c not in ds.coords]
    if missing:
        raise ValueError(f"{source}: an incomplete buffeting result (lacks "
                         f"{', '.join(missing)})")
    if set(ds.rms_displacement.dims) != set(_DIMS):
        raise ValueError(f"{source}: rms_displacement has dimensions "
                         f"{tuple(ds.rms_displacement.dims)}, expected {_DIMS}")
    if not set(_DIMS) < set(ds.psd_displacement.dims) or ds.psd_displacement.ndim != 4:
        raise ValueError(f"{source}: psd_displacement has dimensions "
                         f"{tuple(ds.psd_displacement.dims)}, expected {_DIMS + ('frequency',)}")


def stable_speeds(ds) -> np.ndarray:
    """(n_speeds,) bool: the speed has a (finite) response."""
    rms = ds.rms_displacement.transpose(*_DIMS).values
    ok = np.isfinite(rms).any(axis=(1, 2))
    if "stable" in ds:
        ok &= np.asarray(ds.stable.values, bool)
    return ok


def _positions(ds):
    if "station_position" in ds.coords or "station_position" in ds:
        return np.asarray(ds.station_position.values, float)
    return np.asarray(ds.station.values, float)


def default_stations(ds) -> list:
    """The stations nearest mid-span and quarter-span (one if they coincide)."""
    x = _positions(ds)
    lo, hi = np.nanmin(x), np.nanmax(x)
    out = []
    for target in (lo + 0.5 * (hi - lo), lo + 0.25 * (hi - lo)):
        s = int(ds.station.values[int(np.nanargmin(np.abs(x - target)))])
        if s not in out:
            out.append(s)
    return out


def check_stations(ds, stations, name="stations") -> list:
    """The chosen station numbers as ints, each one of the result's."""
    if stations is None:
        return default_stations(ds)
    items = [stations] if isinstance(stations, Integral) else stations
    try:
        items = list(items)
    except TypeError:
        raise InputTypeError(f"{name} must be a station number or a list of them, got "
                             f"{stations!r}") from None
    have = [int(s) for s in ds.station.values]
    out = []
    for s in items:
        if isinstance(s, bool) or not isinstance(s, Integral):
            raise InputTypeError(f"{name}: station numbers are integers, got {s!r}")
        if int(s) not in have:
            raise ValueError(f"{name}: station {int(s)} is not in the result; its stations "
                             f"are {format_ranges(have)}")
        if int(s) not in out:
            out.append(int(s))
    if not out:
        raise ValueError(f"{name}: give at least one station ({format_ranges(have)})")
    return out


def check_speed(ds, speed, name="speed"):
    """The index of the chosen wind speed (default: the highest stable one),
    or None when the result has no stable speed and none was chosen."""
    U = np.asarray(ds.wind_speed.values, float)
    ok = stable_speeds(ds)
    if speed is None:
        idx = np.flatnonzero(ok)
        return int(idx[np.argmax(U[idx])]) if len(idx) else None
    if isinstance(speed, bool) or not isinstance(speed, Real):
        raise InputTypeError(f"{name} must be a wind speed in m/s, got {speed!r}")
    hit = np.flatnonzero(np.abs(U - float(speed)) <= 1e-9 * max(1.0, abs(float(speed))))
    if not len(hit):
        raise ValueError(f"{name} {float(speed):g}: not a wind speed of the result; its "
                         f"speeds are {format_values(U, 'm/s')}")
    i = int(hit[0])
    if not ok[i]:
        good = U[ok]
        which = (f"the stable speeds are {format_values(good, 'm/s')}" if len(good)
                 else "the result has no stable speed")
        raise ValueError(f"{name} {float(speed):g}: the response there is NaN (at or above "
                         f"the flutter speed, or not computed); {which}")
    return i


def _station_label(ds, s):
    if "station_position" in ds.coords or "station_position" in ds:
        x = float(ds.station_position.sel(station=s))
        return f"station {s} (x = {x:g} m)"
    return f"station {s}"


def _unstable_spans(U, ok):
    """(start, stop) wind-speed intervals over the unstable speeds."""
    order = np.argsort(U)
    U, ok = U[order], ok[order]
    spans, i = [], 0
    while i < len(U):
        if ok[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(U) and not ok[j + 1]:
            j += 1
        a = 0.5 * (U[i - 1] + U[i]) if i > 0 else U[i]
        b = 0.5 * (U[j] + U[j + 1]) if j + 1 < len(U) else U[j]
        spans.append((a, b))
        i = j + 1
    return spans


def _frequencies(ds, i):
    f = ds.frequency
    if "wind_speed" in f.dims:
        f = f.isel(wind_speed=i)
    return np.asarray(f.values, float)


def plot_buffeting(ds, *, stations=None, speed=None, title=None):
    """RMS displacements against wind speed and spectra at one speed.

    Parameters
    ----------
    ds : xarray.Dataset
        A buffeting result (``attrs["result_kind"] == "buffeting"``).
    stations : int or sequence of int, optional
        Station numbers (the ``station`` coordinate) to draw; default the
        station nearest mid-span and the one nearest quarter-span.
    speed : float, optional, m s-1
        The wind speed of the spectra (one of the result's, with a finite
        response); default the highest stable speed.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
        2 x n_components axes: RMS (top row), PSD on log axes (bottom row).
    """
    check_buffeting(ds)
    chosen = check_stations(ds, stations)
    i_speed = check_speed(ds, speed)
    plt = pyplot()
    comps = [str(c) for c in ds.component.values]
    U = np.asarray(ds.wind_speed.values, float)
    ok = stable_speeds(ds)
    rms = ds.rms_displacement.transpose(*_DIMS)
    fdim = [d for d in ds.psd_displacement.dims if d not in _DIMS][0]
    psd = ds.psd_displacement.transpose(*_DIMS, fdim)
    fig, axes = plt.subplots(2, len(comps), figsize=(4.2 * len(comps), 7.2),
                             layout="constrained", squeeze=False)
    spans = _unstable_spans(U, ok)
    u_cr = float(ds.flutter_wind_speed) if "flutter_wind_speed" in ds else np.nan
    for k, comp in enumerate(comps):
        unit = COMPONENT_UNITS.get(comp, ds.rms_displacement.attrs.get("units", ""))
        ax_r, ax_p = axes[0, k], axes[1, k]
        for j, s in enumerate(chosen):
            lab = _station_label(ds, s)
            y = np.asarray(rms.sel(station=s, component=comp).values, float)
            ax_r.plot(U, np.where(ok, y, np.nan), "-", marker=".", color=f"C{j % 10}",
                      label=lab, gid="rms")
            if i_speed is not None:
                f = _frequencies(ds, i_speed)
                p = np.asarray(psd.isel(wind_speed=i_speed).sel(station=s, component=comp)
                               .values, float)
                keep = (f > 0) & (p > 0) & np.isfinite(p) & np.isfinite(f)
                ax_p.plot(f[keep], p[keep], "-", color=f"C{j % 10}", lw=1.1, label=lab,
                          gid="psd")
        if i_speed is not None:
            ax_r.axvline(U[i_speed], color="0.4", ls=":", lw=1, gid="spectra-speed",
                         label=f"spectra below: {U[i_speed]:g} m/s" if k == 0 else "_nolegend_")
        if np.isfinite(u_cr):
            ax_r.axvline(u_cr, color="k", ls="--", lw=1, gid="flutter-speed",
                         label=f"flutter speed of the basis:\n{u_cr:g} m/s" if k == 0
                         else "_nolegend_")
        for n, (a, b) in enumerate(spans):
            ax_r.axvspan(a, b, color="0.85", gid="unstable",
                         label="unstable: no response" if n == 0 else "_nolegend_")
        ax_r.set_title(f"{comp}", fontsize=10)
        ax_r.set_xlabel("wind speed U (m/s)")
        ax_r.set_ylabel(f"RMS {comp} displacement ({unit})")
        ax_p.set_xlabel("frequency (Hz)")
        ax_p.set_ylabel(f"PSD of {comp} displacement ({unit}$^2$/Hz)")
        if i_speed is None:
            ax_p.text(0.5, 0.5, "no stable wind speed:\nno spectra", ha="center",
                      va="center", transform=ax_p.transAxes)
        else:
            ax_p.set_xscale("log")
            ax_p.set_yscale("log")
        for ax in (ax_r, ax_p):
            ax.grid(alpha=0.3, which="both" if ax is ax_p else "major")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title if title is not None else _title(ds, U, i_speed), fontsize=11)
    add_footnote(fig, _footnote(ds, U, ok), line_height=0.022)
    return fig


def _footnote(ds, U, ok):
    """The speeds without a response, grouped by the result's ``reason``."""
    if ok.all():
        return ""
    reasons = (np.asarray(ds.reason.values, str) if "reason" in ds
               else np.full(len(U), "", dtype=object))
    lines = []
    kinds = list(dict.fromkeys(reasons[~ok]))
    for r in kinds[:_MAX_REASONS]:
        at = U[~ok & (reasons == r)]
        lines.append(wrap(f"no response at {format_values(at, 'm/s')}"
                          + (f": {r}" if r else ""), 140))
    if len(kinds) > _MAX_REASONS:
        at = U[~ok & ~np.isin(reasons, kinds[:_MAX_REASONS])]
        lines.append(f"no response at {format_values(at, 'm/s')}: {len(kinds) - _MAX_REASONS} "
                     f"further reasons (the result's 'reason' variable)")
    return "\n".join(lines)


def _title(ds, U, i_speed):
    name = ds.attrs.get("model_name") or "result"
    head = f"{name}: buffeting response ({ds.attrs.get('solver', 'unknown solver')})"
    tail = ("no stable wind speed in the result" if i_speed is None
            else f"spectra at U = {U[i_speed]:g} m/s")
    return wrap(f"{head}; {tail}", 100)
