"""From a case to a :class:`~flutterbench.problem.FlutterProblem`.

Cases build problems, not the other way round: the problem layer (and the
solvers below it) never import this package.
"""
from __future__ import annotations

import numpy as np

from ..aero import AeroelasticModel, get_derivatives
from ..problem import FlutterProblem, make_damping
from ..structure import ModalSystem, assemble, natural_modes
from .case import Case


def build_problem(case, *, n_modes: int = 10, formulation: str = "lumped",
                  derivatives=None, damping_ratio="case", damping_fit: str = "least-squares",
                  damping_form: str = "rayleigh", damping_modes=None) -> FlutterProblem:
    """Assemble a flutter problem from a case (a :class:`Case`, a name or a TOML path).

    Parameters
    ----------
    case : Case, str or Path
    n_modes : int
        Natural modes computed (basis of ``multimode``, modes tracked).
    formulation : {'lumped', 'consistent'}
        Aeroelastic matrix formulation.
    derivatives : FlutterDerivatives or str, optional
        Overrides the case's derivative set.
    damping_ratio : float, None or 'case'
        Modal damping ratio for every fitted mode; ``'case'`` takes the
        case's own (``[damping] ratio``), None means undamped.
    damping_fit : {'least-squares', 'two-mode'}
        Eq. (14) over the fitted modes, or Eq. (10) on the first and last.
    damping_form : {'rayleigh', 'modified'}
        Plain Rayleigh damping or the paper's Eq. (12).
    damping_modes : sequence of int, optional
        1-based modes the Rayleigh fit uses (default: all ``n_modes``).

    Examples
    --------
    >>> p = build_problem("case1", n_modes=3)
    >>> p.name, p.modes.labels
    ('case1', ('S-V', 'S-T', 'S-L'))
    """
    from . import get_case  # noqa: PLC0415 (the package imports this module)
    if not isinstance(case, Case):
        case = get_case(case)
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
        raise ValueError(f"n_modes must be a positive integer, got {n_modes!r}")
    system = case.system if case.system is not None else assemble(case.structure,
                                                                  case.mass_kind)
    if isinstance(system, ModalSystem):
        if n_modes > system.n_dofs:
            raise ValueError(f"n_modes={n_modes} exceeds the {system.n_dofs} modes of the "
                             f"modal model")
    elif n_modes > system.n_dofs - 2:
        raise ValueError(f"n_modes={n_modes} exceeds what the model's "
                         f"{system.n_dofs} DOFs allow")
    modes = natural_modes(system, int(n_modes))
    if derivatives is not None:
        case = case.with_derivatives(derivatives)
    aero = AeroelasticModel(system, get_derivatives(case.derivatives,
                                                    **case.derivative_options),
                            case.air_density, formulation)
    ratio = case.damping_ratio if damping_ratio == "case" else damping_ratio
    damping = None
    if ratio is not None:
        damping = make_damping(modes, float(ratio), damping_fit, damping_form, damping_modes)
    return FlutterProblem(system, modes, aero, damping, formulation, name=case.name,
                          description=case.description, assumptions=tuple(case.assumptions),
                          derivatives_source=str(case.derivatives))
