"""The solver options a result records, and the work it counted.

:func:`~flutterbench.results.schema.make_result` stores a solver's options
(every option, defaults included) as JSON in the ``solver_options``
attribute, since netCDF attributes hold no dicts; :func:`solver_options`
reads them back.  The work a solver did (eigen-solves, factorisations) is
recorded as ``count_<name>`` attributes; :func:`work_count` reads one.
"""
from __future__ import annotations

import json


def solver_options(ds, name=None, default=None):
    """The solver options recorded in a result, or one of them.

    Parameters
    ----------
    ds : xarray.Dataset
        A result Dataset (from a solver or :func:`~flutterbench.results.load_result`).
    name : str, optional
        One option; without it, the dict of all.
    default : optional
        Returned for ``name`` when the result does not record it.

    Returns
    -------
    dict, or the value of ``name``

    Raises
    ------
    ValueError
        If the ``solver_options`` attribute is not a JSON object.

    Examples
    --------
    >>> import xarray as xr
    >>> ds = xr.Dataset(attrs={"solver_options": '{"max_iter": 50, "tol": 1e-08}'})
    >>> solver_options(ds)
    {'max_iter': 50, 'tol': 1e-08}
    >>> solver_options(ds, "tol"), solver_options(ds, "n_k", default=0)
    (1e-08, 0)
    """
    text = ds.attrs.get("solver_options", "{}")
    try:
        opts = json.loads(text)
    except ValueError as exc:
        raise ValueError(f"result attribute solver_options is not JSON: {text!r}") from exc
    if not isinstance(opts, dict):
        raise ValueError(f"result attribute solver_options is not a JSON object: {text!r}")
    return opts if name is None else opts.get(name, default)


def work_count(ds, name, default=0):
    """A solver's counter (attribute ``count_<name>``, e.g. ``eigen_solves``,
    ``factorizations``), or ``default`` when the result has none.

    >>> import xarray as xr
    >>> work_count(xr.Dataset(attrs={"count_eigen_solves": 7}), "eigen_solves")
    7
    """
    return ds.attrs.get(f"count_{name}", default)


__all__ = ["solver_options", "work_count"]
