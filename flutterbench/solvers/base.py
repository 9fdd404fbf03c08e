"""The solver interface and registry.

A solver is a subclass of :class:`Solver`: metadata as class attributes and
one method, ``solve(problem, *, wind_speeds, **options)``, returning a
result Dataset (see :mod:`flutterbench.results`).  Options are keyword-only;
:meth:`Solver.run` checks the names against the signature of ``solve``.

Built-in solvers live in :data:`BUILTIN`; third-party packages register
classes under the entry-point group ``flutterbench.solvers``::

    [project.entry-points."flutterbench.solvers"]
    my-solver = "my_package.module:MySolver"

Discovery is cached; a plugin that fails to load gives a RuntimeWarning.
"""
from __future__ import annotations

import functools
import inspect
import warnings
from importlib.metadata import entry_points
from typing import ClassVar

from ..errors import InputTypeError
from .speeds import check_wind_speeds, speed_range  # noqa: F401  (re-exported)

ENTRY_POINT_GROUP = "flutterbench.solvers"


class Solver:
    """Base class of flutter solvers.

    Class attributes
    ----------------
    name : str
        Registry name (e.g. ``"full-order"``).
    description : str
    basis : {'physical', 'modal'}
    max_modes : int or None
        Largest number of modes the solver can use (None: no limit).
    rtol_frequency : float
        Relative accuracy promised for the frequencies at zero wind speed.
    rtol_critical : float
        Relative accuracy promised for case 1 (30 elements) against the
        continuum closed form, critical speed and frequency (the model's
        discretisation error, 5e-4, included).

    The two tolerances are what the parametrised harness
    (``tests/test_solver_interface.py``) holds every registered solver to.
    """

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    basis: ClassVar[str] = "physical"
    max_modes: ClassVar[int | None] = None
    rtol_frequency: ClassVar[float] = 1e-8
    rtol_critical: ClassVar[float] = 2e-3
    #: BLAS threads while solving.  The solvers' kernels are many small dense
    #: operations (ARPACK's Hessenberg work, 2m x 2m eigen-solves) and sparse
    #: triangular solves; on a 2-core machine OpenBLAS threading made one
    #: shift-invert solve of case 1 ten times slower (145 ms vs 14 ms).
    blas_threads: ClassVar[int | None] = 1

    def solve(self, problem, *, wind_speeds=None):  # pragma: no cover - abstract
        raise NotImplementedError

    @classmethod
    def option_names(cls):
        sig = inspect.signature(cls.solve)
        return [p.name for p in sig.parameters.values() if p.kind is p.KEYWORD_ONLY]

    def run(self, problem, **options):
        """Validate option names and call :meth:`solve` with
        :attr:`blas_threads` BLAS threads."""
        valid = self.option_names()
        for k in options:
            if k not in valid:
                raise InputTypeError(f"solver {self.name!r} has no option {k!r}; "
                                     f"valid options: {', '.join(valid)}")
        from threadpoolctl import threadpool_limits
        with threadpool_limits(limits=self.blas_threads, user_api="blas"):
            return self.solve(problem, **options)

    def __repr__(self):
        return f"<{type(self).__name__} {self.name!r}>"


BUILTIN: dict[str, type[Solver]] = {}


def register(cls: type[Solver]) -> type[Solver]:
    """Class decorator adding a built-in solver."""
    if not cls.name:
        raise ValueError(f"solver class {cls.__name__} has no name")
    BUILTIN[cls.name] = cls
    return cls


@functools.lru_cache(maxsize=None)
def _plugins() -> dict:
    found = {}
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        try:
            cls = ep.load()
            if not (isinstance(cls, type) and issubclass(cls, Solver)):
                raise TypeError(f"{ep.value} is not a Solver subclass")
        except Exception as exc:  # noqa: BLE001 - a broken plugin must not crash us
            warnings.warn(f"flutterbench solver plugin {ep.name!r} failed to load: {exc}",
                          RuntimeWarning, stacklevel=2)
            continue
        found[ep.name] = cls
    return found


def available_solvers() -> dict[str, type[Solver]]:
    """All solvers: built-ins first, then plugins (a plugin never shadows a built-in)."""
    _load_builtins()
    out = dict(BUILTIN)
    for k, v in _plugins().items():
        out.setdefault(k, v)
    return out


def get_solver(name) -> Solver:
    """A solver instance by name.

    Raises
    ------
    ValueError
        Unknown name; the message lists the valid ones.
    """
    if isinstance(name, Solver):
        return name
    if isinstance(name, type) and issubclass(name, Solver):
        return name()
    solvers = available_solvers()
    try:
        return solvers[name]()
    except KeyError:
        raise ValueError(f"unknown solver {name!r}; valid solvers: "
                         f"{', '.join(sorted(solvers))}") from None


def _load_builtins():
    from .frequency import full_order, multimode, two_mode  # noqa: F401  (register)
    from .time import time_domain  # noqa: F401
