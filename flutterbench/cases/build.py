"""From a case to a :class:`~flutterbench.problem.FlutterProblem`.

Cases build problems, not the other way round: the problem layer (and the
solvers below it) never import this package.
"""
from __future__ import annotations

import numpy as np

from ..aero import AeroelasticModel, get_derivatives
from ..band import flutter_band
from ..errors import NoMassError, TooManyModesError
from ..problem import FlutterProblem, make_damping
from ..structure import ModalSystem, assemble, natural_modes
from ..structure.assembly import MechanismError, UnstableStructureError
from .case import Case

#: errors about the state of a model (not about an argument): a message of one
#: names the case file it came from (:func:`naming_case_file`)
MODEL_ERRORS = (MechanismError, UnstableStructureError, NoMassError)


def naming_case_file(exc, case) -> Exception:
    """``exc`` (one of :data:`MODEL_ERRORS`) with the case file ``case`` (a
    path) in front of its message, or ``exc`` itself when ``case`` is not a
    file (a built-in name, a Case) or the message names it already."""
    from pathlib import Path
    if not isinstance(exc, MODEL_ERRORS) or not isinstance(case, (str, Path)) or \
            not Path(case).is_file() or str(case) in str(exc):
        return exc
    out = type(exc)(f"{case}: {exc}")
    out.__cause__ = None
    return out


def build_problem(case, *, n_modes: int | None = None, formulation: str = "lumped",
                  derivatives=None, damping_ratio="case", damping_fit: str = "least-squares",
                  damping_form: str = "rayleigh", damping_modes=None,
                  derivative_options=None) -> FlutterProblem:
    """Assemble a flutter problem from a case (a :class:`Case`, a name or a TOML path).

    Parameters
    ----------
    case : Case, str or Path
    n_modes : int, optional
        Number of natural modes computed (the lowest ones; the multimode
        basis and the modes full-order tracks choose from them).  Default:
        the flutter band, every mode up to 2.5 times the frequency of the
        first torsional deck mode, at least 10 (:func:`flutterbench.band.flutter_band`).
    formulation : {'lumped', 'consistent'}
        Aeroelastic matrix formulation.
    derivatives : FlutterDerivatives or str, optional
        Overrides the case's derivative set (and its table options).
    derivative_options : dict, optional
        Table options (``convention``, ``layout``, ``out_of_range``) for
        ``derivatives``, or, without ``derivatives``, over the case's own
        table options.  Refused for a named set such as ``'theodorsen'``.
    damping_ratio : float, None or 'case'
        Modal damping ratio for every fitted mode; ``'case'`` takes the
        case's own (``[damping] ratio``), None means undamped.
    damping_fit : {'least-squares', 'two-mode'}
        Eq. (14) over the fitted modes, or Eq. (10) on the first and last.
    damping_form : {'rayleigh', 'modified'}
        Plain Rayleigh damping or the paper's Eq. (12).
    damping_modes : sequence of int, optional
        1-based modes the Rayleigh fit uses (default: all natural modes
        computed).

    Examples
    --------
    >>> p = build_problem("case1", n_modes=3)
    >>> p.name, p.modes.labels
    ('case1', ('S-V', 'S-T', 'S-L'))
    >>> build_problem("case1").band.rule
    'natural modes up to 2.5 x the first torsional deck mode (mode 2, S-T, 0.5028 Hz) = 1.257 Hz, at least 10'
    """
    from . import get_case  # noqa: PLC0415 (the package imports this module)
    if not isinstance(case, Case):
        try:
            return build_problem(get_case(case), n_modes=n_modes, formulation=formulation,
                                 derivatives=derivatives, damping_ratio=damping_ratio,
                                 damping_fit=damping_fit, damping_form=damping_form,
                                 damping_modes=damping_modes,
                                 derivative_options=derivative_options)
        except MODEL_ERRORS as exc:
            raise naming_case_file(exc, case) from None
    if n_modes is not None and (isinstance(n_modes, bool) or not isinstance(
            n_modes, (int, np.integer)) or n_modes < 1):
        raise ValueError(f"n_modes must be a positive integer, got {n_modes!r}")
    if derivatives is not None or derivative_options:
        spec = case.derivatives if derivatives is None else derivatives
        opts = dict(case.derivative_options) if derivatives is None else {}
        opts.update(derivative_options or {})
        case = case.with_derivatives(spec, **opts)
    # the derivative set first: a bad table is reported before the costly modes
    derivative_set = get_derivatives(case.derivatives, **case.derivative_options)
    system = case.system if case.system is not None else assemble(case.structure,
                                                                  case.mass_kind)
    band = None
    if n_modes is None:
        modes, band = flutter_band(system)
    else:
        limit = system.n_dofs if isinstance(system, ModalSystem) else system.n_dofs - 2
        if n_modes > limit:
            raise TooManyModesError(
                n_modes, limit, f"what the model's {system.n_dofs} "
                f"{'modes' if isinstance(system, ModalSystem) else 'DOFs'} allow ({limit})")
        modes = natural_modes(system, int(n_modes))
    aero = AeroelasticModel(system, derivative_set, case.air_density, formulation)
    ratio = case.damping_ratio if damping_ratio == "case" else damping_ratio
    damping = None
    if ratio is not None:
        damping = make_damping(modes, float(ratio), damping_fit, damping_form, damping_modes)
    return FlutterProblem(system, modes, aero, damping, formulation, name=case.name,
                          description=case.description, assumptions=tuple(case.assumptions),
                          derivatives_source=str(case.derivatives), band=band)
