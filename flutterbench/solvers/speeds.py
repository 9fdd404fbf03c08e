"""Wind-speed sweeps: validation of a given sweep and ``START:STOP:STEP`` ranges.

A sweep is refused, with a message naming the argument and the rule, when
it is not a finite, non-negative, strictly increasing sequence of at least
two speeds, when it is larger than :data:`MAX_SPEEDS` (the message gives the
count and the memory it would need) or when a speed exceeds
:data:`MAX_WIND_SPEED` in a range typed by a user (no bridge deck sees such
winds; the usual cause is a unit error or a typo; a solver given a sweep
directly accepts up to :data:`MAX_SWEEP_SPEED`, for models in other units).  :func:`speed_range` refuses infinite, NaN and
non-positive steps before it allocates anything.

>>> speed_range(0.0, 100.0, 25.0)
array([  0.,  25.,  50.,  75., 100.])
>>> speed_range(0.0, 1000.0, 1e-4)
Traceback (most recent call last):
...
flutterbench.errors.ModelSizeError: the wind speed range 0 to 1000 m/s in steps of 0.0001 m/s has 10000001 speeds (at most 100000): the speeds alone would need 76.3 MiB and a result about 610 MiB per mode; use a larger step
"""
from __future__ import annotations

import math

import numpy as np

from .._memory import format_bytes
from ..errors import InputTypeError, ModelSizeError

__all__ = ["MAX_SPEEDS", "MAX_SWEEP_SPEED", "MAX_WIND_SPEED", "ROUND_STEPS",
           "check_wind_speeds", "round_grid", "round_step", "speed_range"]

#: Mantissas of a round step, times a power of ten (m/s).
ROUND_STEPS = (1.0, 2.0, 2.5, 5.0)

#: Largest number of speeds in one sweep (each costs eigen-solves per mode).
MAX_SPEEDS = 100_000
#: Largest wind speed of a range typed by a user (:func:`speed_range`, the
#: CLI's ``--speeds``), m/s: about 30 times the speed of sound, far outside
#: the incompressible aerodynamics of flutter derivatives (a unit error or a
#: typo).
MAX_WIND_SPEED = 1.0e4
#: Largest speed of a sweep given to a solver (:func:`check_wind_speeds`): a
#: model in other units than SI (e.g. an imported FE model in mm) may need
#: more than :data:`MAX_WIND_SPEED`; beyond this the arithmetic overflows.
MAX_SWEEP_SPEED = 1.0e8
#: Bytes per (speed, mode) of a result Dataset: complex eigenvalue, frequency,
#: damping ratio, reduced velocity, correlation, iterations, converged flag.
RESULT_BYTES_PER_POINT = 64


def _too_many(count: float, what: str) -> ModelSizeError:
    need = format_bytes(8.0 * count)
    per_mode = format_bytes(RESULT_BYTES_PER_POINT * count)
    shown = f"{count:.0f}" if count < 1e15 else f"{count:.3g}"
    return ModelSizeError(f"{what} has {shown} speeds (at most {MAX_SPEEDS}): the speeds alone "
                          f"would need {need} and a result about {per_mode} per mode; use a "
                          f"larger step")


def check_wind_speeds(wind_speeds, name: str = "wind_speeds",
                      max_speed: float = MAX_SWEEP_SPEED) -> np.ndarray:
    """Validate a sweep: finite, non-negative, strictly increasing, 2 to
    :data:`MAX_SPEEDS` values, none above ``max_speed``.

    Parameters
    ----------
    wind_speeds : array_like, shape (n,), m s-1
    name : str
        How the message names the argument.

    Returns
    -------
    ndarray, shape (n,), float

    Raises
    ------
    ValueError
        The rule broken, naming ``name`` (:class:`~flutterbench.errors.ModelSizeError`
        for too many speeds, :class:`~flutterbench.errors.InputTypeError` for
        values that are not numbers).
    """
    try:
        U = np.asarray(wind_speeds, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputTypeError(f"{name} must be a sequence of numbers (m/s), got "
                             f"{wind_speeds!r}") from None
    if U.size < 2:
        raise ValueError(f"{name} needs at least two values, got {U.size}")
    if U.size > MAX_SPEEDS:
        raise _too_many(U.size, name)
    if not np.all(np.isfinite(U)) or np.any(U < 0):
        bad = U[~(np.isfinite(U) & (U >= 0))][0]
        raise ValueError(f"{name} must be finite and non-negative, got {bad!r}")
    if U.max() > max_speed:
        raise ValueError(f"{name}: {U.max():g} m/s is above the largest wind speed accepted, "
                         f"{max_speed:g} m/s (check the units: speeds are in m/s)")
    if np.any(np.diff(U) <= 0):
        k = int(np.flatnonzero(np.diff(U) <= 0)[0])
        raise ValueError(f"{name} must be strictly increasing, but {U[k + 1]!r} follows "
                         f"{U[k]!r}")
    return U


def round_step(step: float) -> float:
    """The smallest round step (:data:`ROUND_STEPS` x 10^k) not below ``step`` > 0.

    >>> [round_step(s) for s in (3.9125, 0.3, 1.0, 12.0, 2.2)]
    [5.0, 0.5, 1.0, 20.0, 2.5]
    """
    if not (math.isfinite(step) and step > 0):
        raise ValueError(f"step must be positive and finite, got {step!r}")
    e = math.floor(math.log10(step))
    for k in (e, e + 1):
        for m in ROUND_STEPS:
            s = float(f"{m}e{k}")                     # exact decimal, no 2.5*10**-1 drift
            if s >= step * (1 - 1e-12):
                return s
    raise AssertionError("unreachable")  # pragma: no cover


def round_grid(top: float, n: int) -> np.ndarray:
    """Speeds 0, s, 2 s, ..., with the round step s = :func:`round_step`
    (top / (n - 1)), up to the first multiple of s at or above ``top``
    (m/s): at most ``n`` speeds.

    >>> round_grid(234.75, 61)
    array([  0.,   5.,  10.,  15.,  20.,  25.,  30.,  35.,  40.,  45.,  50.,
            55.,  60.,  65.,  70.,  75.,  80.,  85.,  90.,  95., 100., 105.,
           110., 115., 120., 125., 130., 135., 140., 145., 150., 155., 160.,
           165., 170., 175., 180., 185., 190., 195., 200., 205., 210., 215.,
           220., 225., 230., 235.])
    """
    s = round_step(top / (n - 1))
    k = math.ceil(top / s * (1 - 1e-12))
    return s * np.arange(k + 1)


def speed_range(start: float, stop: float, step: float) -> np.ndarray:
    """``start, start+step, ..., stop`` (stop included when on the grid), m/s.

    Raises
    ------
    ValueError
        Non-finite values, a step that is not positive, ``start < 0`` or
        ``stop <= start``, a speed above :data:`MAX_WIND_SPEED`, fewer than
        two speeds; :class:`~flutterbench.errors.ModelSizeError` for more
        than :data:`MAX_SPEEDS` (checked before anything is allocated).
    """
    vals = {}
    for key, v in (("start", start), ("stop", stop), ("step", step)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise InputTypeError(f"the wind speed {key} must be a number, got {v!r}")
        v = float(v)
        if not math.isfinite(v):
            raise ValueError(f"the wind speed {key} must be finite, got {v!r}")
        vals[key] = v
    start, stop, step = vals["start"], vals["stop"], vals["step"]
    if not step > 0:
        raise ValueError(f"the wind speed step must be positive, got {step!r}")
    if start < 0 or not stop > start:
        raise ValueError(f"need 0 <= start < stop, got start {start!r}, stop {stop!r}")
    what = f"the wind speed range {start:g} to {stop:g} m/s in steps of {step:g} m/s"
    count = math.floor((stop - start) / step + 1e-9) + 1.0   # a float: may be huge
    if count > MAX_SPEEDS:
        raise _too_many(count, what)
    if stop > MAX_WIND_SPEED:
        raise ValueError(f"the wind speed stop {stop:g} m/s is above the largest wind speed "
                         f"accepted, {MAX_WIND_SPEED:g} m/s (check the units: speeds are in "
                         f"m/s)")
    if count < 2:
        raise ValueError(f"{what} has only one speed: the step is larger than "
                         f"stop - start = {stop - start:g} m/s")
    U = start + step * np.arange(int(count))
    if np.any(np.diff(U) <= 0):  # a step below the resolution of the speeds
        raise ValueError(f"{what}: the step is below the floating-point resolution of "
                         f"speeds near {start:g} m/s")
    return U
