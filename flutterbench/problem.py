"""A flutter problem: what every solver receives.

:class:`FlutterProblem` bundles the assembled structure, its natural modes,
the aeroelastic model and the mechanical damping, with the metadata a result
records (model name, description, assumptions).  Building it is the costly
structural part (assembly, modes, aero patterns); solvers then only solve.

This module sits below the solvers and above the structure and aero layers;
it knows nothing of cases: :func:`flutterbench.cases.build_problem` turns a
case into a problem.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from .aero import AeroelasticModel
from .errors import InputTypeError
from .band import Band, first_torsion_mode, modes_up_to
from .structure import AssembledSystem, Modes
from .structure import damping as _damping

DAMPING_FORMS = ("rayleigh", "modified")
DAMPING_FITS = ("two-mode", "least-squares")
#: Modal damping ratios above this give a RuntimeWarning (bridges: 0.002-0.05).
PLAUSIBLE_DAMPING = 0.1


@dataclass(frozen=True)
class Damping:
    """Rayleigh damping ``C = alpha M + beta K`` and how it enters the equations.

    ``form='rayleigh'``: ``M x'' + (C - Cae) x' + (K - Kae) x = 0`` (Eq. 7
    with C of Eq. 9).  ``form='modified'``: the paper's Eq. (11)-(12), the
    stiffness-proportional part acting on ``K - Kae``:
    ``D = alpha M + beta (K - Kae) - Cae`` (what ANSYS assembles; see
    :func:`flutterbench.structure.damping.system_damping`).
    """

    alpha: float
    beta: float
    ratio: float
    form: str = "rayleigh"
    fit: str = "least-squares"
    fit_modes: tuple = ()

    def modal_ratios(self, omega):
        """Damping ratios ``alpha / (2 w) + beta w / 2`` at circular frequencies w."""
        w = np.asarray(omega, float)
        return self.alpha / (2 * w) + self.beta * w / 2

    def describe(self) -> dict:
        """Flat description (keys ``damping_*``) for a result's attributes."""
        return {"damping_ratio": self.ratio, "damping_form": self.form,
                "damping_fit": self.fit, "damping_alpha": self.alpha,
                "damping_beta": self.beta,
                "damping_fit_modes": ",".join(str(m) for m in self.fit_modes)}


#: what :meth:`FlutterProblem.describe` reports without mechanical damping
NO_DAMPING = {"damping_ratio": 0.0, "damping_form": "none", "damping_fit": "none",
              "damping_alpha": 0.0, "damping_beta": 0.0, "damping_fit_modes": ""}


@dataclass(frozen=True, eq=False)
class FlutterProblem:
    """Everything a solver needs.

    Attributes
    ----------
    system : AssembledSystem, MatrixSystem or ModalSystem
        The structure's matrices: a frame of our elements, an imported
        model's K and M, or a modal model (generalised coordinates).
    modes : Modes
        The natural modes computed for the problem (the multimode basis and
        the starting points of the full-order tracking).
    aero : AeroelasticModel
    damping : Damping or None
    formulation : {'lumped', 'consistent'}
        Aeroelastic matrix formulation of ``aero``.
    name, description : str
        Model name and description (recorded in every result).
    assumptions : tuple of str
        What was assumed or reconstructed rather than published.
    derivatives_source : str
        Where the flutter derivatives come from (a name or a file path).
    band : Band or None
        How ``modes`` was chosen (:func:`flutterbench.band.flutter_band`);
        None when the number of modes was set (``n_modes``).
    """

    system: AssembledSystem
    modes: Modes
    aero: AeroelasticModel
    damping: Damping | None = None
    formulation: str = "lumped"
    name: str = "model"
    description: str = ""
    assumptions: tuple = ()
    derivatives_source: str = ""
    band: Band | None = None
    options: dict = field(default_factory=dict)
    #: computed on demand (extended natural modes, certificate onsets); not
    #: an input: a transformed copy (``dataclasses.replace``) starts empty
    _cache: dict = field(default_factory=dict, repr=False, compare=False, init=False)

    @property
    def width(self) -> float:
        return self.system.deck_width

    @property
    def physical(self) -> bool:
        """True when ``system.K`` and ``system.M`` are physical matrices (a
        frame or imported FE model); False for a modal model, whose DOFs are
        generalised coordinates (full-order and time-domain need physical
        matrices)."""
        return bool(getattr(self.system, "physical", True))

    @property
    def stations(self):
        """The aerodynamic stations (:class:`~flutterbench.aero.Stations`)."""
        return self.aero.stations

    def require_physical(self, solver: str):
        """Raise ValueError if the problem is modal (for solvers that need K and M)."""
        if not self.physical:
            raise ValueError(f"solver {solver!r} needs the physical stiffness and mass "
                             f"matrices, but the problem {self.name!r} is a modal model "
                             f"(natural modes only); use multimode or two-mode, or import "
                             f"the matrices (format matrix-market, harwell-boeing or "
                             f"ansys-full)")

    @property
    def air_density(self) -> float:
        """Air density, kg/m^3 (of the aeroelastic model)."""
        return self.aero.air_density

    def structural_damping(self):
        """Sparse ``alpha M + beta K`` on the independent DOFs, or None."""
        if self.damping is None:
            return None
        d = self.damping
        return (d.alpha * self.system.M + d.beta * self.system.K).tocsr()

    @property
    def torsion_frequency(self) -> float:
        """Frequency (Hz) of the first torsion-dominated deck mode, NaN if none
        is known (from the band, else from the problem's modes)."""
        if self.band is not None and self.band.torsion_mode:
            return self.band.torsion_frequency
        t = first_torsion_mode(self.modes)
        return float("nan") if t is None else float(self.modes.frequencies[t])

    def extended_modes(self, f_max: float, at_least: int = 1) -> Modes:
        """Natural modes up to ``f_max`` (Hz), at least ``at_least`` of them
        (cached; the problem's own ``modes`` when they already reach that far)."""
        m = self.modes
        if m.n_modes >= at_least and m.frequencies[-1] >= f_max:
            return m
        key = ("modes", float(f_max), int(at_least))
        if key not in self._cache:
            self._cache[key] = modes_up_to(self.system, f_max, at_least)
        return self._cache[key]

    def metadata(self) -> dict:
        """Model attributes of a result: ``model_name``, ``model_description``,
        ``air_density``, ``derivatives``, ``assumptions``."""
        return {"model_name": self.name, "model_description": self.description,
                "air_density": float(self.air_density),
                "derivatives": str(self.derivatives_source or
                                   getattr(self.aero.derivatives, "name", "derivatives")),
                "assumptions": "; ".join(self.assumptions)}

    def describe(self) -> dict:
        """Options of the problem, for the result's attributes (as
        ``problem_<key>``): formulation, derivatives, mass, and the damping
        keys ``damping_ratio``, ``damping_form`` ('none' without damping),
        ``damping_fit``, ``damping_alpha`` (s-1), ``damping_beta`` (s),
        ``damping_fit_modes`` and ``damping_mode_ratios`` (the resulting ratio
        of each natural mode)."""
        out = {"formulation": self.formulation, "n_natural_modes": self.modes.n_modes,
               "natural_modes_rule": (self.band.rule if self.band is not None
                                      else f"the lowest {self.modes.n_modes} natural "
                                           f"modes (n_modes={self.modes.n_modes})"),
               "derivatives": getattr(self.aero.derivatives, "name", "derivatives"),
               "derivative_convention": self.aero.derivatives.convention.name,
               "mass_kind": self.system.mass_kind, "n_dofs": self.system.n_dofs}
        if self.damping is None:
            out.update(NO_DAMPING)
            out["damping_mode_ratios"] = ",".join("0" for _ in self.modes.omega)
        else:
            out.update(self.damping.describe())
            out["damping_mode_ratios"] = ",".join(
                f"{z:.6g}" for z in self.damping.modal_ratios(self.modes.omega))
        return out

    # ---- transformations: new problems, exact, without a new eigen-solve ----

    def _noted(self, note: str, **changes) -> "FlutterProblem":
        """A copy with ``changes``, the note added to the assumptions and the
        variant recorded in ``options``."""
        opts = dict(self.options)
        opts.update(changes.pop("options", {}))
        return replace(self, assumptions=tuple(self.assumptions) + (note,), options=opts,
                       **changes)

    def _refit_damping(self, modes):
        d = self.damping
        return None if d is None else make_damping(modes, d.ratio, d.fit, d.form, d.fit_modes)

    def scaled(self, stiffness: float = 1.0, mass: float = 1.0) -> "FlutterProblem":
        """The problem with ``K`` multiplied by ``stiffness`` and ``M`` by ``mass``.

        Every stiffness (elastic and geometric) and every mass scale
        together, so the modes follow exactly, with no new eigen-solve:
        ``omega -> omega sqrt(stiffness / mass)``, mass-normalised shapes
        ``-> shapes / sqrt(mass)``; labels and energy shares are unchanged.
        The mechanical damping keeps its modal ratio (Rayleigh coefficients
        re-fitted on the scaled modes, as a rebuilt model would have them).

        Parameters
        ----------
        stiffness, mass : float, > 0
            Factors (1: unchanged).

        Examples
        --------
        >>> from flutterbench.cases import build_problem
        >>> p = build_problem("case1", n_modes=2)
        >>> q = p.scaled(stiffness=4.0)
        >>> bool(abs(q.modes.frequencies[0] / p.modes.frequencies[0] - 2.0) < 1e-12)
        True
        """
        s, m = _factor("stiffness", stiffness), _factor("mass", mass)
        if s == 1.0 and m == 1.0:
            return self
        system = replace(self.system, K=(self.system.K * s).tocsr(),
                         M=(self.system.M * m).tocsr())
        modes = replace(self.modes, system=system,
                        omega=self.modes.omega * np.sqrt(s / m),
                        shapes=self.modes.shapes / np.sqrt(m))
        aero = AeroelasticModel(system, self.aero.derivatives, self.aero.air_density,
                                self.aero.formulation)
        band = self.band
        if band is not None:
            f = float(np.sqrt(s / m))
            band = replace(band, cutoff=band.cutoff * f,
                           torsion_frequency=band.torsion_frequency * f,
                           rule=f"{band.rule}; frequencies then scaled by {f:.6g}")
        out = replace(self, system=system, modes=modes, aero=aero, band=band)
        out = replace(out, damping=out._refit_damping(modes))
        scales = {"stiffness_scale": s * self.options.get("stiffness_scale", 1.0),
                  "mass_scale": m * self.options.get("mass_scale", 1.0)}
        return out._noted(f"stiffness x {s:.10g}, mass x {m:.10g} (every stiffness and "
                          f"mass of the model scaled)", options=scales)

    def with_air_density(self, air_density: float) -> "FlutterProblem":
        """The problem with another air density (kg/m^3), same derivatives."""
        rho = _factor("air_density", air_density)
        if rho == self.aero.air_density:
            return self
        aero = AeroelasticModel(self.system, self.aero.derivatives, rho, self.aero.formulation)
        return replace(self, aero=aero, options={**self.options, "air_density": rho})

    def with_derivatives(self, derivatives, source: str | None = None) -> "FlutterProblem":
        """The problem with another flutter-derivative set (a set, name or path).

        ``source`` is what results record as the derivatives' origin
        (default: the set's name).
        """
        aero = AeroelasticModel(self.system, derivatives, self.aero.air_density,
                                self.aero.formulation)
        return replace(self, aero=aero,
                       derivatives_source=str(source or getattr(aero.derivatives, "name",
                                                                 "derivatives")))

    def with_damping(self, ratio, fit: str | None = None, form: str | None = None,
                     modes=None) -> "FlutterProblem":
        """The problem with Rayleigh damping of modal ratio ``ratio`` (None: undamped).

        ``fit``, ``form`` and ``modes`` (1-based fitted modes) default to the
        problem's current damping settings, else least-squares Rayleigh over
        all natural modes -- what :func:`flutterbench.cases.build_problem`
        does with ``damping_ratio=ratio``.
        """
        if ratio is None:
            return replace(self, damping=None)
        d = self.damping
        fit = fit or (d.fit if d else "least-squares")
        form = form or (d.form if d else "rayleigh")
        if modes is None and d is not None and fit == d.fit:
            modes = d.fit_modes
        return replace(self, damping=make_damping(self.modes, float(ratio), fit, form, modes))


def _factor(name, value) -> float:
    """A positive finite float, or ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputTypeError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return v


def make_damping(modes: Modes, ratio: float, fit: str = "least-squares",
                 form: str = "rayleigh", fit_modes=None) -> Damping:
    """Rayleigh coefficients for one modal damping ratio on the chosen modes."""
    if fit not in DAMPING_FITS:
        raise ValueError(f"damping_fit must be one of {', '.join(DAMPING_FITS)}, got {fit!r}")
    if form not in DAMPING_FORMS:
        raise ValueError(f"damping_form must be one of {', '.join(DAMPING_FORMS)}, "
                         f"got {form!r}")
    if not 0 <= ratio < 1:
        raise ValueError(f"damping ratio must be in [0, 1), got {ratio!r}")
    if ratio > PLAUSIBLE_DAMPING:
        warnings.warn(f"damping ratio {ratio:g} ({100 * ratio:g} %) is far above the "
                      f"structural damping of bridges (0.2-5 %): a percentage given as a "
                      f"ratio? (0.5 % is 0.005)", RuntimeWarning, stacklevel=2)
    idx = (np.arange(1, modes.n_modes + 1) if fit_modes is None
           else np.asarray(sorted(set(int(m) for m in fit_modes))))
    if idx.size < 2 or idx.min() < 1 or idx.max() > modes.n_modes:
        raise ValueError(f"damping_modes must name at least two of modes 1..{modes.n_modes}")
    w = modes.omega[idx - 1]
    if fit == "two-mode":
        idx = idx[[0, -1]]
        alpha, beta = _damping.rayleigh_coefficients(w[0], w[-1], ratio, ratio)
    else:
        alpha, beta = _damping.rayleigh_least_squares(w, np.full(len(w), ratio))
    return Damping(float(alpha), float(beta), float(ratio), form, fit,
                   tuple(int(i) for i in idx))


def damping_operator(problem: FlutterProblem, C, Kae, Cae):
    """Total damping matrix D of ``M x'' + D x' + (K - Kae) x = 0``.

    ``C`` is the mechanical damping ``alpha M + beta K`` in the same basis
    (physical sparse or modal dense; None when undamped).  The modified form
    of Eq. (12) adds ``-beta Kae`` once (see
    :func:`flutterbench.structure.damping.system_damping`).
    """
    d = problem.damping
    if d is None:
        return -Cae
    return _damping.system_damping(C, Kae, Cae, beta=d.beta, form=d.form)
