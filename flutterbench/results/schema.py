"""The result Dataset every solver returns.

Dimensions ``wind_speed`` and ``mode`` (and ``component`` for energy shares);
scalars ``critical_wind_speed``, ``critical_frequency``, ``critical_mode``
(NaN / 0 and a ``status`` of ``"no-flutter"`` when nothing flutters in the
range).  Every variable carries ``units`` and ``long_name``.

``frequency`` and ``damping_ratio`` are the physical in-wind values of the
eigenvalue the solver computed at each point, NaN wherever it has none (a
branch that lost its oscillation, did not converge, or does not reach the
speed); ``point_status`` says which (:data:`POINT_STATUS`), and the
``damping_kind`` attribute of ``damping_ratio`` what kind of damping the
solver computes.
"""
from __future__ import annotations

import datetime as _dt
import json

import numpy as np
import xarray as xr

from .._version import __version__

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
    "point_status": ("1", "point status",
                     "why a point has (ok) or has no converged oscillatory eigenvalue; "
                     "frequency and damping_ratio are NaN wherever it is not ok"),
}

#: values of ``point_status`` and what they mean
POINT_STATUS = {
    "ok": "a converged oscillatory eigenvalue",
    "overdamped": "the branch lost its oscillation (Im lambda -> 0) at or below this speed; "
                  "not tracked further",
    "not converged": "the solution of the point did not converge",
    "not reached": "the branch has no solution at this speed (a K-search branch that does "
                   "not reach it, a point the sweep did not compute)",
}


def _attrs(name):
    units, long_name, comment = _ATTRS[name]
    return {"units": units, "long_name": long_name, "comment": comment}


def make_result(*, solver, wind_speed, modes, labels, natural_frequency, eigenvalue,
                width, converged=None, n_iterations=None, correlation=None,
                energy_share=None, critical=None, options=None, model=None,
                extra_attrs=None, point_status=None, damping_kind=None) -> xr.Dataset:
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
    point_status : array_like of str, shape (n, m), optional
        Per-point status, one of :data:`POINT_STATUS` (default: ``"ok"``
        where the point converged to an eigenvalue with Im > 0,
        ``"overdamped"`` where it converged to one with Im <= 0, ``"not
        converged"`` and ``"not reached"`` (NaN eigenvalue) elsewhere).
        ``frequency``, ``damping_ratio`` and ``reduced_velocity`` are NaN
        wherever it is not ``"ok"`` (the eigenvalue keeps what was computed).
    damping_kind : str, optional
        What ``damping_ratio`` is (its ``damping_kind`` attribute).
    """
    U = np.asarray(wind_speed, float)
    lam = np.array(eigenvalue, complex)
    # a missing eigenvalue is missing in both parts (NaN + 0j would plot as a
    # zero imaginary part, i.e. as a zero frequency)
    lam[~np.isfinite(lam)] = complex(np.nan, np.nan)
    n, m = len(U), len(modes)
    if lam.shape != (n, m):
        raise ValueError(f"eigenvalue must have shape {(n, m)}, got {lam.shape}")
    conv = np.asarray(np.ones((n, m)) if converged is None else converged, bool)
    status = _point_status(lam, conv) if point_status is None else \
        np.asarray(point_status, dtype=object)
    if status.shape != (n, m) or not set(status.ravel()) <= set(POINT_STATUS):
        raise ValueError(f"point_status must have shape {(n, m)} and values in "
                         f"{', '.join(POINT_STATUS)}")
    good = status == "ok"
    freq = np.where(good, np.abs(lam.imag) / (2 * np.pi), np.nan)
    mag = np.abs(lam)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(good & (mag > 0), -lam.real / np.where(mag > 0, mag, 1), np.nan)
        ur = np.where(good & (freq > 0), U[:, None] / (freq * width), np.nan)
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
    data["converged"] = (dims, conv, _attrs("converged"))
    data["point_status"] = (dims, status.astype(str), {
        **_attrs("point_status"), "valid_values": " | ".join(POINT_STATUS),
        "meanings": "; ".join(f"{k}: {v}" for k, v in POINT_STATUS.items())})
    if damping_kind:
        data["damping_ratio"][2]["damping_kind"] = str(damping_kind)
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


def _point_status(lam, converged):
    """The default ``point_status`` (see :func:`make_result`)."""
    out = np.full(lam.shape, "not reached", dtype=object)
    finite = np.isfinite(lam)
    out[finite & ~converged] = "not converged"
    out[finite & converged & (lam.imag > 0)] = "ok"
    out[finite & converged & ~(lam.imag > 0)] = "overdamped"
    return out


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
    if "point_status" in ds:
        bad = set(np.asarray(ds["point_status"].values, dtype=str).ravel()) - set(POINT_STATUS)
        if bad:
            raise ValueError(f"point_status values must be in {', '.join(POINT_STATUS)}, "
                             f"got {', '.join(sorted(bad))}")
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
    out["points_not_ok"] = points_not_ok(ds)
    out["wind_speed_range"] = [float(ds.wind_speed.min()), float(ds.wind_speed.max())]
    return out


def points_not_ok(ds: xr.Dataset) -> list:
    """The points without a converged oscillatory eigenvalue, grouped by
    ``point_status`` and mode: ``[{"status", "mode", "label", "count",
    "from_speed", "to_speed"}, ...]`` (speeds in m/s), in mode order."""
    if "point_status" not in ds:
        return []
    st = np.asarray(ds.point_status.values, dtype=str)
    U = np.asarray(ds.wind_speed.values, float)
    out = []
    for j, k in enumerate(ds.mode.values):
        for status in POINT_STATUS:
            if status == "ok":
                continue
            at = np.flatnonzero(st[:, j] == status)
            if len(at):
                lab = ds.mode_label.values[j] if "mode_label" in ds else ""
                out.append({"status": status, "mode": int(k), "label": str(lab),
                            "count": int(len(at)), "from_speed": float(U[at[0]]),
                            "to_speed": float(U[at[-1]])})
    return out
