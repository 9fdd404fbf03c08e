"""Studies: parameter grids and Monte Carlo ensembles of flutter solves, on Dask.

A study file (TOML, see :mod:`.spec`) names a case, solvers, wind speeds, a
full-factorial ``[grid]`` and an optional ``[sample]``; :func:`run_study`
solves every point on a Dask cluster (:mod:`.engine`), checkpoints finished
points (:mod:`.checkpoint`) and returns one xarray Dataset (:mod:`.dataset`).
Built-in studies with figures: :mod:`.builtin`.

>>> spec = parse_study('case = "case1"\\nsolvers = ["two-mode"]\\n[grid]\\ndamping = [0.0, 0.01]')
>>> spec.dims, spec.shape
(('solver', 'damping'), (1, 2))
"""
from .engine import dask_client, run_study
from .spec import SampleSpec, StudyFileError, StudySpec, load_study, parse_study
from .worker import point_problem, solve_point

__all__ = ["SampleSpec", "StudyFileError", "StudySpec", "dask_client", "load_study",
           "parse_study", "point_problem", "run_study", "solve_point"]
