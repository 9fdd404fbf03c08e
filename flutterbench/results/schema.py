"""The result Dataset every solver returns.

Dimensions ``wind_speed`` and ``mode`` (and ``component`` for energy shares);
scalars ``critical_wind_speed``, ``critical_frequency``, ``critical_mode``
(NaN / 0 and a ``status`` of ``"no-flutter"`` when nothing flutters in the
range).  Every variable carries ``units`` and ``long_name``.
"""
from __future__ import annotations

import datetime as _dt
import json

import numpy as np
import xarray as xr

from .. import __version__

ENERGY_COMPONENTS = ("vertical", "lateral", "torsional", "longitudinal")

#: name -> (units, short long_name for plot labels, comment with the details)
_ATTRS = {
    "wind_speed": ("m s-1", "wind speed", "mean wind speed"),
    "mode": ("1", "mode", "tracked mode number (the 1-based natural mode it starts from)"),
    "mode_label": ("1", "mode label",
                   "S/A symmetric/antisymmetric; V, L, T, LS vertical, lateral, torsional, "
                   "longitudinal sway (dominant share of the deck's kinetic energy)"),
    "natural_frequency": ("Hz", "natural frequency", "frequency of the mode at zero wind"),
    "eigenvalue": ("s-1", "eigenvalue",
                   "complex eigenvalue lambda = sigma + i omega of the tracked mode"),
    "frequency": ("Hz", "frequency", "damped frequency Im(lambda) / (2 pi)"),
    "damping_ratio": ("1", "damping ratio", "-Re(lambda) / |lambda| (negative: unstable)"),
    "reduced_velocity": ("1", "reduced velocity", "U / (f B)"),
    "converged": ("1", "converged", "the solution of the point converged (1) or not (0)"),
    "n_iterations": ("1", "iterations", "eigen-solves or iterations spent on the point"),
    "correlation": ("1", "shape correlation",
                    "Eq. (15) correlation of the mode shape with the previous speed "
                    "(mass-weighted in physical coordinates)"),
    "energy_share": ("1", "deck energy share",
                     "share of the deck's modal kinetic energy by direction"),
    "critical_wind_speed": ("m s-1", "critical wind speed", "critical flutter wind speed"),
    "critical_frequency": ("Hz", "flutter frequency", "frequency at the critical point"),
    "critical_mode": ("1", "critical mode", "natural mode that flutters first (0: none)"),
    "critical_reduced_velocity": ("1", "critical reduced velocity", "U/(fB) at flutter"),
}


def _attrs(name):
    units, long_name, comment = _ATTRS[name]
    return {"units": units, "long_name": long_name, "comment": comment}


def make_result(*, solver, wind_speed, modes, labels, natural_frequency, eigenvalue,
                width, converged=None, n_iterations=None, correlation=None,
                energy_share=None, critical=None, options=None, model=None,
                extra_attrs=None) -> xr.Dataset:
    """Build a result Dataset.

    Parameters
    ----------
    solver : str
    wind_speed : array_like, shape (n,), m s-1
    modes : array_like of int, shape (m,)
        1-based mode numbers.
    labels : sequence of str, length m
    natural_frequency : array_like, shape (m,), Hz
    eigenvalue : complex array_like, shape (n, m), s-1
    width : float, m
        Deck width B for the reduced velocity.
    converged, n_iterations, correlation : array_like, shape (n, m), optional
    energy_share : array_like, shape (n, m, 4), optional
    critical : dict, optional
        ``wind_speed`` (m/s), ``frequency`` (Hz), ``mode`` (int), ``status``
        (``"flutter"`` / ``"no-flutter"``), ``reason`` (str).
    options : dict, optional
        Solver options, stored as JSON in the ``solver_options`` attribute.
    model : dict, optional
        Model attributes (``model_name``, ``model_description``,
        ``air_density``, ``derivatives``, ``assumptions``), as
        :meth:`flutterbench.problem.FlutterProblem.metadata` gives them.
    """
    U = np.asarray(wind_speed, float)
    lam = np.asarray(eigenvalue, complex)
    n, m = len(U), len(modes)
    if lam.shape != (n, m):
        raise ValueError(f"eigenvalue must have shape {(n, m)}, got {lam.shape}")
    freq = np.abs(lam.imag) / (2 * np.pi)
    mag = np.abs(lam)
    zeta = np.where(mag > 0, -lam.real / np.where(mag > 0, mag, 1), 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        ur = np.where(freq > 0, U[:, None] / (freq * width), np.nan)
    dims = ("wind_speed", "mode")
    data = {
        "eigenvalue": (dims, lam, _attrs("eigenvalue")),
        "frequency": (dims, freq, _attrs("frequency")),
        "damping_ratio": (dims, zeta, _attrs("damping_ratio")),
        "reduced_velocity": (dims, ur, _attrs("reduced_velocity")),
        "natural_frequency": (("mode",), np.asarray(natural_frequency, float),
                              _attrs("natural_frequency")),
    }
    ones = np.ones((n, m))
    data["converged"] = (dims, np.asarray(ones if converged is None else converged, bool),
                         _attrs("converged"))
    data["n_iterations"] = (dims, np.asarray(ones if n_iterations is None else n_iterations,
                                             np.int32), _attrs("n_iterations"))
    if correlation is not None:
        data["correlation"] = (dims, np.asarray(correlation, float), _attrs("correlation"))
    if energy_share is not None:
        data["energy_share"] = (dims + ("component",), np.asarray(energy_share, float),
                                _attrs("energy_share"))
    crit = dict(critical or {})
    status = crit.get("status", "no-flutter")
    ucr = float(crit.get("wind_speed", np.nan)) if status == "flutter" else np.nan
    fcr = float(crit.get("frequency", np.nan)) if status == "flutter" else np.nan
    data["critical_wind_speed"] = ((), ucr, _attrs("critical_wind_speed"))
    data["critical_frequency"] = ((), fcr, _attrs("critical_frequency"))
    data["critical_mode"] = ((), np.int32(crit.get("mode", 0) if status == "flutter" else 0),
                             _attrs("critical_mode"))
    data["critical_reduced_velocity"] = (
        (), ucr / (fcr * width) if status == "flutter" else np.nan,
        _attrs("critical_reduced_velocity"))
    coords = {
        "wind_speed": ("wind_speed", U, _attrs("wind_speed")),
        "mode": ("mode", np.asarray(modes, np.int32), _attrs("mode")),
        "mode_label": ("mode", np.asarray(labels, dtype=str), _attrs("mode_label")),
    }
    if energy_share is not None:
        coords["component"] = ("component", np.array(ENERGY_COMPONENTS),
                               {"long_name": "direction", "comment": "direction of deck motion"})
    attrs = {
        "Conventions": "CF-1.8",
        "title": f"flutter analysis ({solver})",
        "source": f"flutterbench {__version__}",
        "history": f"{_dt.datetime.now(_dt.timezone.utc).isoformat(timespec='seconds')} "
                   f"created by flutterbench {__version__}",
        "solver": solver,
        "solver_options": json.dumps(options or {}, sort_keys=True, default=str),
        "flutterbench_version": __version__,
        "status": status,
        "status_reason": str(crit.get("reason", "")),
        "deck_width": float(width),
    }
    attrs.update(model or {})
    attrs.update(extra_attrs or {})
    ds = xr.Dataset({k: xr.Variable(*v) for k, v in data.items()},
                    coords={k: xr.Variable(*v) for k, v in coords.items()}, attrs=attrs)
    validate(ds)
    return ds


REQUIRED = ("eigenvalue", "frequency", "damping_ratio", "reduced_velocity", "converged",
            "n_iterations", "critical_wind_speed", "critical_frequency", "critical_mode")


def validate(ds: xr.Dataset) -> None:
    """Raise ValueError if a Dataset does not follow the result schema."""
    for name in REQUIRED:
        if name not in ds:
            raise ValueError(f"result Dataset lacks variable {name!r}")
    for name in ("wind_speed", "mode"):
        if name not in ds.dims:
            raise ValueError(f"result Dataset lacks dimension {name!r}")
    for name, var in ds.variables.items():
        if name in ("component",):
            continue
        if "units" not in var.attrs or "long_name" not in var.attrs:
            raise ValueError(f"variable {name!r} lacks units or long_name")
    for key in ("solver", "status", "Conventions"):
        if key not in ds.attrs:
            raise ValueError(f"result Dataset lacks attribute {key!r}")
    if ds.attrs["status"] not in ("flutter", "no-flutter"):
        raise ValueError(f"status must be 'flutter' or 'no-flutter', got {ds.attrs['status']!r}")


def summary(ds: xr.Dataset) -> dict:
    """JSON-ready summary of a result."""
    flutter = ds.attrs["status"] == "flutter"
    out = {
        "case": ds.attrs.get("model_name"),
        "solver": ds.attrs["solver"],
        "critical_wind_speed": float(ds.critical_wind_speed) if flutter else None,
        "critical_frequency_hz": float(ds.critical_frequency) if flutter else None,
        "critical_mode": int(ds.critical_mode) if flutter else None,
        "status": ds.attrs["status"],
    }
    if flutter:
        k = int(ds.critical_mode)
        lab = ds.mode_label.sel(mode=k).item() if k in ds.mode.values else None
        out["critical_mode_label"] = lab
        out["critical_reduced_velocity"] = float(ds.critical_reduced_velocity)
    else:
        out["reason"] = ds.attrs.get("status_reason", "")
    out["status_reason"] = ds.attrs.get("status_reason", "")
    for key in ("modes_selected", "modes_rule", "certificate_status", "certificate_outcome"):
        if key in ds.attrs:
            out[key] = ds.attrs[key]
    out["converged"] = bool(ds.converged.all())
    out["wind_speed_range"] = [float(ds.wind_speed.min()), float(ds.wind_speed.max())]
    return out
