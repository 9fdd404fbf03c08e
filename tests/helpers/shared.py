"""Expensive objects built once per test session and shared by the modules
that use the same one.

Everything here is cached (:func:`functools.lru_cache`) and must be treated
as read-only by the tests: a test that needs to change a problem or a
result makes a copy (``ds.copy()``, ``problem.with_...``).  Each test module
still names what it runs on in its own fixture (``problem``, ``results``),
so that a reader sees it without looking here.
"""
import functools

import numpy as np

from flutterbench import solve
from flutterbench.cases import build_problem, case1

#: the wind speeds of case 1's shared sweeps, m/s: flutter (137.83 m/s) inside
CASE1_SPEEDS = np.arange(0.0, 181.0, 20.0)


@functools.lru_cache(maxsize=None)
def case1_problem(elements: int = 30):
    """Case 1 with ``elements`` deck elements, default options (the flutter band)."""
    return build_problem(case1(elements))


@functools.lru_cache(maxsize=None)
def case1_sweep(solver: str):
    """``solver`` with its defaults on :func:`case1_problem` over :data:`CASE1_SPEEDS`."""
    return solve(case1_problem(), solver, wind_speeds=CASE1_SPEEDS)
