"""flutterbench: coupled flutter analysis of long-span bridges.

Layers (each imports only from the ones before it)::

    structure -> aero -> problem -> results -> solvers -> cases -> harness, cli

``structure`` (elements, assembly, modes) knows nothing of wind; ``aero``
(flutter derivatives, aeroelastic matrices) builds on a structure;
``problem`` bundles them for a solver; ``results`` is the result schema;
``solvers`` solve a problem; ``cases`` are the bridges and the case-file
loader, and build problems; ``harness`` and the command line sit on top.
The top-level functions (:mod:`.api`) are the short way in::

    import flutterbench as fb
    ds = fb.solve("case1", "multimode")
    print(float(ds.critical_wind_speed))
"""
__version__ = "0.1.0"

from .api import (build_problem, list_cases, list_solvers, load_case,  # noqa: E402
                  load_result, save_result, solve)

__all__ = ["__version__", "build_problem", "list_cases", "list_solvers", "load_case",
           "load_result", "save_result", "solve"]
