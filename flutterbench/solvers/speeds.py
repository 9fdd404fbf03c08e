"""Wind-speed sweeps: validation and ``START:STOP:STEP`` ranges."""
from __future__ import annotations

import numpy as np


def check_wind_speeds(wind_speeds) -> np.ndarray:
    """Validate a sweep: finite, non-negative, strictly increasing, >= 2 values."""
    U = np.asarray(wind_speeds, dtype=float).ravel()
    if U.size < 2:
        raise ValueError("wind_speeds needs at least two values")
    if not np.all(np.isfinite(U)) or np.any(U < 0):
        raise ValueError("wind_speeds must be finite and non-negative")
    if np.any(np.diff(U) <= 0):
        raise ValueError("wind_speeds must be strictly increasing")
    return U


def speed_range(start: float, stop: float, step: float) -> np.ndarray:
    """``start, start+step, ..., stop`` (stop included when on the grid)."""
    if not step > 0:
        raise ValueError(f"the wind speed step must be positive, got {step!r}")
    if not stop > start or start < 0:
        raise ValueError(f"need 0 <= start < stop, got {start!r}:{stop!r}")
    n = int(np.floor((stop - start) / step + 1e-9)) + 1
    return start + step * np.arange(n)
