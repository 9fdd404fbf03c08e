"""The :class:`Case`: a structure plus what the wind side needs to know."""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from ..aero.matrices import check_air_density
from ..errors import InputTypeError
from ..structure import Structure
from ..wind import StaticCoefficients, WindField


@dataclass(frozen=True)
class Case:
    """A bridge case: structure, air density, flutter-derivative source, damping.

    Parameters
    ----------
    name : str
    structure : Structure or None
        A frame of our elements (assembled by :func:`build_problem`); None
        when ``system`` is given.
    air_density : float, kg/m^3
    derivatives : str or Path
        ``"theodorsen"`` (closed form) or the path of a derivative CSV table.
    damping_ratio : float or None
        Modal damping ratio turned into Rayleigh damping by the solvers
        (None: no mechanical damping).  Damping lives on the case, not on
        the structure: the same structure can be analysed with any damping.
    description : str
    assumptions : tuple of str
        Everything that was assumed or reconstructed rather than published.
    mass_kind : {'lumped', 'consistent'}
        Mass formulation of the structural model (an imported system's own:
        ``'imported'`` or ``'modal'``).
    derivative_options : dict
        Passed to :func:`flutterbench.aero.get_derivatives` with
        ``derivatives`` (e.g. ``convention``, ``layout``, ``out_of_range``).
    system : MatrixSystem or ModalSystem, optional
        An imported model (the ``[model]`` table of a case file) instead of
        a structure.
    static : StaticCoefficients, optional
        Mean-wind coefficients of the deck section (the ``[static]`` table;
        None: not given).  Needed by the buffeting response only.
    wind : WindField, optional
        Turbulence of the wind (the ``[wind]`` table; None: not given).
    """

    name: str
    structure: Structure | None
    air_density: float = 1.225
    derivatives: str | Path = "theodorsen"
    damping_ratio: float | None = None
    description: str = ""
    assumptions: tuple = ()
    mass_kind: str = "lumped"
    derivative_options: dict = field(default_factory=dict)
    system: object = None
    static: StaticCoefficients | None = None
    wind: WindField | None = None

    def __post_init__(self):
        if (self.structure is None) == (self.system is None):
            raise ValueError("a case needs exactly one of structure and system")
        check_air_density(self.air_density, warn=False)
        if self.damping_ratio is not None and not 0 <= float(self.damping_ratio) < 1:
            raise ValueError(
                f"damping ratio must be in [0, 1), got {self.damping_ratio!r}")
        if self.system is None and self.mass_kind not in ("lumped", "consistent"):
            raise ValueError(
                f"mass_kind must be 'lumped' or 'consistent', got {self.mass_kind!r}")
        if self.static is not None and not isinstance(self.static, StaticCoefficients):
            raise InputTypeError(f"static must be a StaticCoefficients or None, got "
                                 f"{type(self.static).__name__}")
        if self.wind is not None and not isinstance(self.wind, WindField):
            raise InputTypeError(f"wind must be a WindField or None, got "
                                 f"{type(self.wind).__name__}")

    def model(self):
        """What :func:`~flutterbench.structure.natural_modes` takes: the
        structure, or the imported system."""
        return self.structure if self.system is None else self.system

    def with_damping(self, ratio: float | None) -> "Case":
        """A copy with another modal damping ratio (None: undamped)."""
        return replace(self, damping_ratio=ratio)

    def with_structure(self, structure: Structure) -> "Case":
        return replace(self, structure=structure)

    def with_wind(self, static=None, wind=None) -> "Case":
        """A copy with the given ``[static]`` and ``[wind]`` tables (None keeps
        the case's own)."""
        return replace(self, static=self.static if static is None else static,
                       wind=self.wind if wind is None else wind)

    def with_derivatives(self, derivatives, **options) -> "Case":
        """A copy with another derivative set (name, path or set) and options."""
        return replace(self, derivatives=derivatives, derivative_options=dict(options))
