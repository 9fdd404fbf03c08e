"""Pictures of results: ``fb.plot(ds)`` and ``flutterbench plot RESULT.nc``.

:func:`plot` tells the kind of a result and draws it:

- a flutter result (any solver; ``attrs["result_kind"]`` absent or
  ``"flutter"``): :func:`~flutterbench.plots.flutter.plot_flutter`, the
  in-wind frequency and damping ratio per branch against wind speed;
- a buffeting result (``attrs["result_kind"] == "buffeting"``):
  :func:`~flutterbench.plots.buffeting.plot_buffeting`, RMS against wind
  speed and spectra at one speed.

This package sits on top of the layers (beside harness and studies): it
reads result Datasets and imports only :mod:`flutterbench.results`.

>>> import flutterbench as fb
>>> ds = fb.solve("case1", "two-mode", wind_speeds=[0.0, 100.0, 150.0], certify=False)
>>> fig = fb.plot(ds)
>>> [ax.get_ylabel() for ax in fig.axes]
['in-wind frequency (Hz)', 'damping ratio (1)']
"""
from __future__ import annotations

from pathlib import Path

from ..errors import InputTypeError
from .buffeting import check_buffeting, is_buffeting, plot_buffeting
from .flutter import check_flutter, plot_flutter

__all__ = ["plot", "plot_buffeting", "plot_flutter", "read_result", "result_kind"]

KINDS = ("flutter", "buffeting")


def read_result(path):
    """A result Dataset from a netCDF file; ValueError (one line) if it is not one."""
    from ..results import load_result
    p = Path(path)
    if not p.exists():
        raise ValueError(f"{path}: no such file")
    if not p.is_file():
        raise ValueError(f"{path}: not a file (give a result .nc file)")
    try:
        ds = load_result(p)
    except (OSError, ValueError, RuntimeError) as exc:
        text = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        reason = " ".join(str(text).split())
        raise ValueError(f"{path}: not a netCDF result file ({reason})") from None
    result_kind(ds, source=str(path))
    return ds


def result_kind(ds, source="result") -> str:
    """``"flutter"`` or ``"buffeting"``; ValueError if ``ds`` is neither."""
    kind = ds.attrs.get("result_kind")
    if kind is not None and kind not in KINDS:
        raise ValueError(f"{source}: result_kind {kind!r} has no plot (plots exist for "
                         f"{', '.join(KINDS)} results)")
    if is_buffeting(ds):
        check_buffeting(ds, source)
        return "buffeting"
    if "frequency" not in ds or "damping_ratio" not in ds or "wind_speed" not in ds.dims:
        raise ValueError(f"{source}: not a flutterbench result (neither a flutter result "
                         f"with frequency and damping_ratio over wind_speed and mode, nor "
                         f"a buffeting result with result_kind = 'buffeting')")
    check_flutter(ds, source=source)
    return "flutter"


def plot(result, *, k_method=False, stations=None, speed=None, title=None):
    """Draw a flutter or buffeting result.

    Parameters
    ----------
    result : xarray.Dataset, str or Path
        A result of ``fb.solve`` / ``fb.buffet``, or the path of a saved one.
    k_method : bool
        Flutter results: add ``k_method_damping`` (the K-method's artificial
        damping g) dashed; ValueError if the result has none.
    stations : int or sequence of int, optional
        Buffeting results: station numbers to draw (default: nearest
        mid-span and quarter-span).
    speed : float, optional, m s-1
        Buffeting results: wind speed of the spectra (default: the highest
        stable speed).
    title : str, optional
        Replaces the default title.

    Returns
    -------
    matplotlib.figure.Figure
        Not shown (library code never calls ``plt.show()``); save it with
        ``fig.savefig("result.png")``.
    """
    import xarray as xr
    if isinstance(result, (str, Path)):
        result = read_result(result)
    if not isinstance(result, xr.Dataset):
        raise InputTypeError(f"result must be an xarray.Dataset or the path of a result "
                             f"file, got {type(result).__name__}")
    if not isinstance(k_method, bool):
        raise InputTypeError(f"k_method must be True or False, got {k_method!r}")
    kind = result_kind(result)
    if kind == "flutter":
        given = [n for n, v in (("stations", stations), ("speed", speed)) if v is not None]
        if given:
            raise ValueError(f"{', '.join(given)}: only for buffeting results; this is a "
                             f"flutter result (options: k_method, title)")
        return plot_flutter(result, k_method=k_method, title=title)
    if k_method:
        raise ValueError("k_method: only for flutter results; this is a buffeting result "
                         "(options: stations, speed, title)")
    return plot_buffeting(result, stations=stations, speed=speed, title=title)
