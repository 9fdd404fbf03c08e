"""Aeroelastic stiffness and damping matrices (the paper's Matrix27 layer).

The self-excited forces on the deck are ``F_se = Kae x + Cae x'``.  With
``K = B w / U`` every term scales with the frequency::

    Kae(U, w) = w^2 Ks(K),      Cae(U, w) = w Cs(K)

and ``Ks``, ``Cs`` are linear in the 18 derivatives: ``Ks(K) = sum_j d_j(K)
P_j`` over the displacement derivatives, ``Cs`` over the velocity ones,
with constant sparse patterns ``P_j``.  :class:`AeroelasticModel` builds the
patterns once per structure and formulation:

- ``lumped`` (the paper's Eq. 4): each deck node carries the forces of its
  tributary length (half of each adjacent deck element), on its own DOFs;
- ``consistent``: the work-equivalent nodal forces of the distributed forces
  with the beam's shape functions (Hermite cubics for h and p, linear for
  alpha), so that bending rotations are coupled too.

Per unit length (canonical full-width derivatives, rows L, D, M, columns
h, p, alpha)::

    Ks = 1/2 rho [[B^2 H4, B^2 H6, B^3 H3],     Cs = 1/2 rho [[B^2 H1, B^2 H5, B^3 H2],
                  [B^2 P6, B^2 P4, B^3 P3],                   [B^2 P5, B^2 P1, B^3 P2],
                  [B^3 A4, B^3 A6, B^4 A3]]                   [B^3 A1, B^3 A5, B^4 A2]]

At U = 0 there is no flow and the self-excited forces are zero by
definition (the still-air added mass of Theodorsen's noncirculatory terms
belongs to the structure's mass, which the paper's model does not add).
"""
from __future__ import annotations

import warnings

import numpy as np
import scipy.sparse as sp

from ..errors import InputTypeError
from ..structure import AssembledSystem
from ..structure.sections import tributary_lengths
from .conventions import AERO_DOFS, DERIVATIVE_NAMES
from .derivatives import FlutterDerivatives
from .tables import get_derivatives
from .stations import Stations, deck_geometry, stations_of

__all__ = ["AeroelasticModel", "FORMULATIONS", "derivative_layout", "deck_tributary",
           "station_patterns", "tributary_lengths"]

FORMULATIONS = ("lumped", "consistent")
#: Sea-level air at 15 C, kg/m^3 (the default of case files).
DEFAULT_AIR_DENSITY = 1.225
#: Largest fluid density accepted, kg/m^3 (denser than any liquid at ambient
#: conditions: a larger value is a unit error, e.g. g/m^3 for kg/m^3).
MAX_AIR_DENSITY = 2.0e4
#: Densities of air at the sites and altitudes of bridges, kg/m^3; a density
#: outside gives a RuntimeWarning (:func:`check_air_density` with ``warn``).
AIR_DENSITY_RANGE = (0.3, 2.0)


def check_air_density(value, name: str = "air_density", warn: bool = True) -> float:
    """A plausible fluid density, kg/m^3.

    Parameters
    ----------
    value : float
    name : str
        How messages name the value (e.g. ``"[aero] air_density"``).
    warn : bool
        Warn (RuntimeWarning) outside :data:`AIR_DENSITY_RANGE`.

    Raises
    ------
    ValueError
        Not a finite number in ``(0, MAX_AIR_DENSITY]``.

    Examples
    --------
    >>> check_air_density(1.248)
    1.248
    """
    try:
        rho = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number (kg/m^3), got {value!r}") from None
    if not np.isfinite(rho) or not rho > 0:
        raise ValueError(f"{name} must be positive and finite (kg/m^3), got {value!r}")
    if rho > MAX_AIR_DENSITY:
        raise ValueError(f"{name} = {rho:g} kg/m^3 is not the density of a fluid (at most "
                         f"{MAX_AIR_DENSITY:g}; air at sea level is {DEFAULT_AIR_DENSITY} "
                         f"kg/m^3): check the units")
    lo, hi = AIR_DENSITY_RANGE
    if warn and not lo <= rho <= hi:
        warnings.warn(f"{name} = {rho:g} kg/m^3 is outside the range of air at bridge sites "
                      f"({lo:g}-{hi:g} kg/m^3; sea level {DEFAULT_AIR_DENSITY}): check the "
                      f"units if this is not intended", RuntimeWarning, stacklevel=2)
    return rho
_ROW = {"H": 0, "P": 1, "A": 2}        # L, D, M
_AXES = ("h", "p", "alpha")
# derivative -> (column motion, 'K' displacement or 'C' velocity)
_COLUMN = {1: ("h", "C"), 2: ("alpha", "C"), 3: ("alpha", "K"), 4: ("h", "K"),
           5: ("p", "C"), 6: ("p", "K")}
_COLUMN_P = {1: ("p", "C"), 2: ("alpha", "C"), 3: ("alpha", "K"), 4: ("p", "K"),
             5: ("h", "C"), 6: ("h", "K")}


def derivative_layout(name):
    """(row 0-2 of L/D/M, column 0-2 of h/p/alpha, kind 'K' or 'C', power of B)."""
    fam, idx = name[0], int(name[1])
    col, kind = (_COLUMN_P if fam == "P" else _COLUMN)[idx]
    row = _ROW[fam]
    power = 2 + (row == 2) + (col == "alpha")
    return row, _AXES.index(col), kind, power


def deck_tributary(structure):
    """Deck nodes (in order) and their tributary lengths (m) of a frame."""
    deck, seg = deck_geometry(structure)
    return deck, tributary_lengths(seg)


def _hermite(xi, L):
    return np.array([1 - 3 * xi**2 + 2 * xi**3, L * (xi - 2 * xi**2 + xi**3),
                     3 * xi**2 - 2 * xi**3, L * (-xi**2 + xi**3)])


def _element_shape(xi, L):
    """3 x 12 map from element DOFs (ux..rz at a, then b) to (h, p, alpha)."""
    N = np.zeros((3, 12))
    H = _hermite(xi, L)
    # h = -uz, with duz/dx = -ry: uz = H0 uz_a - H1 ry_a + H2 uz_b - H3 ry_b
    N[0, [2, 4, 8, 10]] = [-H[0], H[1], -H[2], H[3]]
    # p = uy, with duy/dx = rz
    N[1, [1, 5, 7, 11]] = [H[0], H[1], H[2], H[3]]
    # alpha = -rx, linear
    N[2, [3, 9]] = [-(1 - xi), -xi]
    return N


def _element_shapes(xi, L):
    """:func:`_element_shape` at points ``xi`` (n_q,) of elements of lengths
    ``L`` (n_el,): shape (n_el, n_q, 3, 12)."""
    x, Le = np.asarray(xi, float)[None, :], np.asarray(L, float)[:, None]
    H0, H2 = 1 - 3 * x**2 + 2 * x**3, 3 * x**2 - 2 * x**3
    H1, H3 = Le * (x - 2 * x**2 + x**3), Le * (-x**2 + x**3)
    N = np.zeros(np.broadcast_shapes(x.shape, Le.shape) + (3, 12))
    for col, v in zip((2, 4, 8, 10), (-H0, H1, -H2, H3)):
        N[..., 0, col] = v
    for col, v in zip((1, 5, 7, 11), (H0, H1, H2, H3)):
        N[..., 1, col] = v
    N[..., 2, 3], N[..., 2, 9] = -(1 - x), -x
    return N


def station_patterns(stations: Stations, width):
    """Lumped Eq. (4) blocks on the stations' (h, p, alpha), one per derivative
    (unit rho): ``1/2 B^power L_s`` at (row, column) of each station; sparse,
    shape (3 n, 3 n)."""
    n = stations.n_stations
    out = {}
    for name in DERIVATIVE_NAMES:
        r, c, _, pw = derivative_layout(name)
        vals = 0.5 * width**pw * stations.tributary
        out[name] = sp.coo_matrix((vals, (3 * np.arange(n) + r, 3 * np.arange(n) + c)),
                                  shape=(3 * n, 3 * n)).tocsr()
    return out


def _patterns(structure, formulation):
    """Full-DOF sparse pattern matrices, one per derivative (unit rho)."""
    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {', '.join(FORMULATIONS)}, "
                         f"got {formulation!r}")
    deck, seg = deck_geometry(structure)
    B = structure.deck_width
    n = structure.n_dofs
    out = {}
    if formulation == "lumped":
        trib = tributary_lengths(seg)
        for name in DERIVATIVE_NAMES:
            r, c, _, pw = derivative_layout(name)
            (cr, sr), (cc, sc) = AERO_DOFS[_AXES[r]], AERO_DOFS[_AXES[c]]
            vals = 0.5 * B**pw * sr * sc * trib
            out[name] = sp.coo_matrix((vals, (6 * deck + cr, 6 * deck + cc)),
                                      shape=(n, n)).tocsr()
        return out
    # work-equivalent nodal forces: integrals of N_r^T N_c over each element,
    # 4-point Gauss (exact for the cubic x cubic products), all elements at once
    gx, gw = np.polynomial.legendre.leggauss(4)
    xi, wq = (gx + 1) / 2, gw / 2
    N = _element_shapes(xi, seg)                              # (n_el, n_q, 3, 12)
    E = np.einsum("eq,eqri,eqcj->ercij", wq[None, :] * seg[:, None], N, N)
    idx = np.hstack([6 * deck[:-1, None] + np.arange(6), 6 * deck[1:, None] + np.arange(6)])
    rows = np.broadcast_to(idx[:, :, None], E.shape[:1] + (12, 12)).ravel()
    cols = np.broadcast_to(idx[:, None, :], E.shape[:1] + (12, 12)).ravel()
    for name in DERIVATIVE_NAMES:
        r, c, _, pw = derivative_layout(name)
        M = sp.coo_matrix((0.5 * B**pw * E[:, r, c].ravel(), (rows, cols)),
                          shape=(n, n)).tocsr()
        M.eliminate_zeros()
        out[name] = M
    return out


class AeroelasticModel:
    """Self-excited force matrices of a structure's deck.

    The ``lumped`` patterns are ``T^T P_station T`` with the stations' map
    T (:mod:`.stations`), for any model; ``consistent`` needs a frame of
    our beam elements (its shape functions).

    Parameters
    ----------
    system : AssembledSystem, MatrixSystem or ModalSystem
        The constrained structure, an imported model or a modal model;
        matrices are returned on its independent DOFs (use
        :attr:`full_patterns` for all 6 n DOFs of a frame).
    derivatives : FlutterDerivatives or str
        A derivative set, ``'theodorsen'``, or the path of a CSV table.
    air_density : float, kg/m^3
    formulation : {'lumped', 'consistent'}

    Examples
    --------
    >>> from flutterbench.cases import get_case
    >>> from flutterbench.structure import assemble
    >>> case = get_case("case1")
    >>> aero = AeroelasticModel(assemble(case.structure), "theodorsen", case.air_density)
    >>> Kae, Cae = aero.matrices(100.0, 2.5)
    >>> Kae.shape == aero.system.K.shape
    True
    """

    def __init__(self, system: AssembledSystem, derivatives, air_density: float,
                 formulation: str = "lumped"):
        if not all(hasattr(system, a) for a in ("K", "M", "n_dofs", "deck_width")):
            raise InputTypeError("system must be an AssembledSystem (see structure.assemble), a "
                                 "MatrixSystem or a ModalSystem")
        rho = check_air_density(air_density, warn=False)
        if formulation not in FORMULATIONS:
            raise ValueError(f"formulation must be one of {', '.join(FORMULATIONS)}, "
                             f"got {formulation!r}")
        frame = isinstance(system, AssembledSystem)
        if formulation == "consistent" and not frame:
            raise ValueError("formulation='consistent' needs a frame model of beam elements "
                             "(its shape functions); an imported or modal model uses "
                             "formulation='lumped'")
        self.system = system
        self.derivatives: FlutterDerivatives = get_derivatives(derivatives)
        self.air_density = rho
        self.formulation = formulation
        self.stations = stations_of(system)
        self.width = system.deck_width
        if self.width is None:
            raise ValueError(f"the model {getattr(system, 'name', '')!r} has no deck width for "
                             f"the aerodynamic forces (for a case file: [deck] width)")
        if formulation == "lumped":
            T = self.stations.T
            self.patterns = {k: (T.T @ v @ T).tocsr() * rho
                             for k, v in station_patterns(self.stations, self.width).items()}
        else:
            full = _patterns(system.structure, formulation)
            self.patterns = {k: system.reduce(v) * rho for k, v in full.items()}
        for k, v in self.patterns.items():
            if not np.all(np.isfinite(v.data)):
                raise ValueError(f"the aeroelastic matrices overflow (derivative {k}: rho B^n "
                                 f"x tributary length is not finite): check air_density "
                                 f"({rho:g} kg/m^3) and the deck width ({self.width:g} m)")
        self._kinds = {k: derivative_layout(k)[2] for k in DERIVATIVE_NAMES}

    @property
    def full_patterns(self):
        """The patterns on all 6 n DOFs of a frame model (before constraints)."""
        if not isinstance(self.system, AssembledSystem):
            raise ValueError("full_patterns exist only for frame models; an imported model's "
                             "patterns are on its DOFs (patterns)")
        rho = self.air_density
        return {k: v * rho for k, v in _patterns(self.system.structure,
                                                 self.formulation).items()}

    def reduced_frequency(self, U, omega):
        """K = B w / U."""
        return self.width * omega / U

    def unit_matrices(self, K):
        """``(Ks, Cs)`` at reduced frequency K: ``Kae = w^2 Ks``, ``Cae = w Cs``."""
        d = self.derivatives(float(K))
        Ks = sp.csr_matrix(self.system.K.shape)
        Cs = sp.csr_matrix(self.system.K.shape)
        for j, name in enumerate(DERIVATIVE_NAMES):
            if d[j] == 0.0:
                continue
            if self._kinds[name] == "K":
                Ks = Ks + d[j] * self.patterns[name]
            else:
                Cs = Cs + d[j] * self.patterns[name]
        return Ks.tocsr(), Cs.tocsr()

    def matrices(self, U, omega):
        """Aeroelastic ``(Kae, Cae)`` at wind speed U (m/s) and frequency w (rad/s).

        Zero at U = 0 (no flow)."""
        U, omega = float(U), float(omega)
        if U < 0 or omega <= 0:
            raise ValueError(f"need U >= 0 and omega > 0, got U={U}, omega={omega}")
        if U == 0.0:
            z = sp.csr_matrix(self.system.K.shape)
            return z, z.copy()
        Ks, Cs = self.unit_matrices(self.reduced_frequency(U, omega))
        return (omega**2 * Ks).tocsr(), (omega * Cs).tocsr()

    def projected_patterns(self, Phi):
        """Modal projections ``Phi^T P_j Phi`` of every pattern, shape (18, m, m).

        Only the rows of ``Phi`` at the DOFs the patterns touch enter (the
        deck's, :meth:`_stacked_patterns`): one sparse product with the
        stacked patterns, then 18 small dense ones.

        Parameters
        ----------
        Phi : ndarray, shape (nq, m) or (nq,)
            Mode shapes on the independent DOFs (one mode may be 1-D).
        """
        Phi = np.asarray(Phi)
        if Phi.ndim == 1:
            Phi = Phi[:, None]
        if Phi.ndim != 2 or Phi.shape[0] != self.system.n_dofs:
            raise ValueError(f"Phi must have shape ({self.system.n_dofs}, m) (independent "
                             f"DOFs x modes), got {Phi.shape}")
        touched, S = self._stacked_patterns()
        Pt = Phi[touched]                                   # (t, m): the rest meets zeros
        Y = (S @ Pt).reshape(len(DERIVATIVE_NAMES), len(touched), Pt.shape[1])
        return np.matmul(Pt.T[None], Y)

    def _stacked_patterns(self):
        """The DOFs the patterns touch (union of their rows and columns with a
        stored entry, shape (t,)) and the 18 patterns restricted to them,
        stacked (sparse, shape (18 t, t)); built once per set of patterns."""
        key = tuple(id(self.patterns[k]) for k in DERIVATIVE_NAMES)
        cached = getattr(self, "_stack", None)
        if cached is None or cached[0] != key:
            mats = [sp.csr_matrix(self.patterns[k]) for k in DERIVATIVE_NAMES]
            touched = np.unique(np.concatenate(
                [np.concatenate([m.indices, np.repeat(np.arange(m.shape[0]), np.diff(m.indptr))])
                 for m in mats]))
            S = sp.vstack([m[touched][:, touched] for m in mats]).tocsr()
            cached = self._stack = (key, touched, S)
        return cached[1], cached[2]

    def kinds(self):
        """Boolean mask over the 18 derivatives: True for displacement (stiffness) terms."""
        return np.array([self._kinds[k] == "K" for k in DERIVATIVE_NAMES])

    def nodal_matrices(self, U, omega):
        """Per-station (deck node) 3 x 3 aeroelastic stiffness and damping (lumped only).

        What the two Matrix27 elements of a deck node hold (Eq. 5), in the
        aerodynamic axes (h, p, alpha) and the forces (L, D, M).

        Returns
        -------
        Kn, Cn : ndarray, shape (n_stations, 3, 3)
        """
        if self.formulation != "lumped":
            raise ValueError("nodal matrices exist only for the lumped formulation")
        trib = self.stations.tributary
        Kn = np.zeros((len(trib), 3, 3))
        Cn = np.zeros((len(trib), 3, 3))
        if U == 0:
            return Kn, Cn
        d = self.derivatives(self.reduced_frequency(U, omega))
        B, rho = self.width, self.air_density
        for j, name in enumerate(DERIVATIVE_NAMES):
            r, c, kind, pw = derivative_layout(name)
            if kind == "K":
                Kn[:, r, c] += omega**2 * 0.5 * rho * B**pw * d[j] * trib
            else:
                Cn[:, r, c] += omega * 0.5 * rho * B**pw * d[j] * trib
        return Kn, Cn
