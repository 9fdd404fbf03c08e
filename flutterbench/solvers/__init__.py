"""Flutter solvers behind one interface.

Layout: :mod:`.base` (the :class:`Solver` template and its contract),
:mod:`.registry` is in :mod:`.base` for now; :mod:`.frequency` holds the
frequency-domain solvers (``full-order``, ``multimode``, ``two-mode``) and
their numerics, :mod:`.time` the ``time-domain`` solver.
"""
from ..problem import Damping, FlutterProblem
from .base import (ENTRY_POINT_GROUP, Solver, available_solvers, check_wind_speeds,
                   get_solver, register, speed_range)

__all__ = ["ENTRY_POINT_GROUP", "Damping", "FlutterProblem", "Solver",
           "available_solvers", "check_wind_speeds", "get_solver", "register",
           "speed_range"]
