"""netCDF round-trip of result Datasets.

netCDF has neither complex numbers nor booleans: a complex variable ``x`` is
stored as ``x_real`` and ``x_imag`` with the attribute ``complex_part`` and
restored on reading; a boolean variable is stored as int8 with
``flutterbench_dtype = "bool"``.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

_PART = "complex_part"
_BOOL = "flutterbench_dtype"


def encode(ds: xr.Dataset) -> xr.Dataset:
    """A netCDF-safe copy of a Dataset (complex split, bools as int8)."""
    out = ds.copy()
    for name in list(out.variables):
        var = out[name]
        if np.iscomplexobj(var.values):
            attrs = dict(var.attrs)
            out = out.drop_vars(name)
            for part, fn in (("real", np.real), ("imag", np.imag)):
                out[f"{name}_{part}"] = var.copy(data=fn(var.values)).assign_attrs(
                    {**attrs, _PART: f"{name}:{part}"})
        elif var.dtype == bool:
            out[name] = var.astype(np.int8).assign_attrs({**var.attrs, _BOOL: "bool"})
    return out


def decode(ds: xr.Dataset) -> xr.Dataset:
    """Inverse of :func:`encode`."""
    out = ds.copy()
    parts = {}
    for name in list(out.variables):
        tag = out[name].attrs.get(_PART)
        if tag:
            base, part = tag.split(":")
            parts.setdefault(base, {})[part] = name
    for base, p in parts.items():
        re, im = out[p["real"]], out[p["imag"]]
        attrs = {k: v for k, v in re.attrs.items() if k != _PART}
        out[base] = (re.dims, re.values + 1j * im.values, attrs)
        out = out.drop_vars([p["real"], p["imag"]])
    for name in list(out.variables):
        if out[name].attrs.get(_BOOL) == "bool":
            attrs = {k: v for k, v in out[name].attrs.items() if k != _BOOL}
            var = out[name].astype(bool)
            var.attrs = attrs   # (assign_attrs would keep the encoding marker)
            out[name] = var
    return out


def save_result(ds: xr.Dataset, path) -> Path:
    """Write a result to netCDF atomically (temporary file, then rename)."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    except OSError as exc:  # name the user's path, not the temporary file
        raise OSError(exc.errno, f"cannot write the result {path}: {exc.strerror}") from None
    os.close(fd)
    try:
        encode(ds).to_netcdf(tmp, engine="netcdf4")
        os.replace(tmp, path)
    except OSError as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise OSError(exc.errno, f"cannot write the result {path}: {exc.strerror}") from None
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def load_result(path) -> xr.Dataset:
    """Read a result written by :func:`save_result`."""
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return decode(ds.load())
