"""Mechanical (Rayleigh) damping: ``C = alpha M + beta K`` (Hua et al. 2007, Eq. 9).

A mass-normalised mode of circular frequency ``w`` then has the damping ratio

    xi(w) = alpha / (2 w) + beta w / 2,

so two target ratios fix ``alpha`` and ``beta`` (Eq. 10) and more than two
are fitted in least squares on ``2 w_i xi_i = alpha + beta w_i^2`` (Eq. 14).

The wind side enters only through :func:`system_damping`, a pure function of
matrices: the total damping term ``D`` of

    M x'' + D x' + (K - Kae) x = 0

either with the plain Rayleigh matrix (Eq. 7, ``D = C - Cae``) or with the
paper's modified damping (Eqs. 11-12), where the stiffness-proportional part
acts on the aeroelastic stiffness ``K - Kae`` as well.  Nothing here knows
about wind speeds or flutter derivatives.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import InputTypeError
from .assembly import AssembledSystem

METHODS = ("two-mode", "least-squares")
DAMPING_FORMS = ("rayleigh", "modified")


def _omegas(omegas, name):
    w = np.asarray(omegas, dtype=float)
    if w.ndim > 1 or np.any(~np.isfinite(w)) or np.any(~(w > 0)):
        raise ValueError(f"{name} must be finite positive circular frequencies (rad/s), "
                         f"got {omegas!r}")
    return w


def _ratios(ratios, n, name):
    x = np.asarray(ratios, dtype=float)
    if x.ndim == 0:
        x = np.full(n, float(x))
    if x.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have one value per frequency ({n}), "
                         f"got shape {x.shape}")
    if np.any(~np.isfinite(x)) or np.any(x < 0) or np.any(x >= 1):
        raise ValueError(f"{name} must be damping ratios in [0, 1), got {ratios!r}")
    return x


def rayleigh_coefficients(omega_m, omega_n, xi_m, xi_n):
    """Rayleigh coefficients from two modal damping ratios (Eq. 10).

    ``alpha = 2 w_m w_n (w_n xi_m - w_m xi_n) / (w_n^2 - w_m^2)`` and
    ``beta = 2 w_m w_n (xi_n / w_m - xi_m / w_n) / (w_n^2 - w_m^2)``, the
    solution of ``xi(w_m) = xi_m``, ``xi(w_n) = xi_n``.

    Parameters
    ----------
    omega_m, omega_n : float, rad/s
        Circular frequencies of the two modes (positive, distinct).
    xi_m, xi_n : float, 1
        Their damping ratios, in [0, 1).

    Returns
    -------
    alpha : float, s-1
    beta : float, s

    Examples
    --------
    >>> a, b = rayleigh_coefficients(1.0, 3.0, 0.02, 0.02)
    >>> print(f"{a:.3f} {b:.3f}")
    0.030 0.010
    """
    wm, wn = _omegas([omega_m, omega_n], "omega_m, omega_n")
    if wm == wn:
        raise ValueError(f"omega_m and omega_n must differ, both are {wm} rad/s")
    xm, xn = _ratios([xi_m, xi_n], 2, "xi_m, xi_n")
    f = 2 * wm * wn / (wn**2 - wm**2)
    return float(f * (wn * xm - wm * xn)), float(f * (xn / wm - xm / wn))


def rayleigh_least_squares(omegas, xis):
    """Rayleigh coefficients fitted to many modal ratios (Eq. 14).

    Minimises ``sum_i (alpha + beta w_i^2 - 2 w_i xi_i)^2``, the residual
    of Eq. (14) as the paper writes it (it weighs the higher modes more than
    a fit of the ratios themselves would).  Solved by the 2 x 2 normal
    equations in scaled variables.

    Parameters
    ----------
    omegas : array_like, shape (n,), rad/s
        At least two distinct positive circular frequencies.
    xis : float or array_like, shape (n,), 1
        Target damping ratios.

    Returns
    -------
    alpha : float, s-1
    beta : float, s

    Warns
    -----
    RuntimeWarning
        The fitted curve gives a negative damping ratio at one of the
        frequencies.

    Examples
    --------
    >>> a, b = rayleigh_least_squares([1.0, 3.0], 0.02)   # two modes: Eq. (10)
    >>> print(f"{a:.3f} {b:.3f}")
    0.030 0.010
    """
    w = _omegas(omegas, "omegas").ravel()
    x = _ratios(xis, len(w), "xis")
    if len(np.unique(w)) < 2:
        raise ValueError(f"omegas needs at least two distinct frequencies, got {omegas!r}")
    s = float(np.max(w))               # scale: u = (w / s)^2, unknowns alpha, beta s^2
    u = (w / s) ** 2
    y = 2 * w * x
    n, su, suu = len(w), u.sum(), (u * u).sum()
    sy, suy = y.sum(), (u * y).sum()
    det = n * suu - su * su
    alpha = (suu * sy - su * suy) / det
    beta = (n * suy - su * sy) / det / s**2
    fitted = alpha / (2 * w) + beta * w / 2
    if np.any(fitted < 0):
        warnings.warn(f"the least-squares Rayleigh fit gives negative damping ratios at "
                      f"{np.round(w[fitted < 0], 6).tolist()} rad/s", RuntimeWarning,
                      stacklevel=2)
    return float(alpha), float(beta)


def rayleigh_matrix(system, alpha, beta):
    """Rayleigh damping matrix ``C = alpha M + beta K`` (Eq. 9).

    Parameters
    ----------
    system : AssembledSystem
    alpha : float, s-1
    beta : float, s

    Returns
    -------
    scipy.sparse.csr_matrix, shape (nq, nq), N s/m (N m s/rad)
    """
    if not isinstance(system, AssembledSystem):
        raise InputTypeError("system must be an AssembledSystem (see structure.assemble), got "
                        f"{type(system).__name__}")
    a, b = float(alpha), float(beta)
    if not (np.isfinite(a) and np.isfinite(b)):
        raise ValueError(f"alpha and beta must be finite, got {alpha!r}, {beta!r}")
    return (a * system.M + b * system.K).tocsr()


@dataclass(frozen=True)
class RayleighDamping:
    """Rayleigh damping coefficients and how they were obtained.

    Attributes
    ----------
    alpha : float, s-1
        Mass-proportional coefficient.
    beta : float, s
        Stiffness-proportional coefficient.
    method : str
        ``'two-mode'`` (Eq. 10), ``'least-squares'`` (Eq. 14) or
        ``'given'``.
    ratios : tuple of float
        Target damping ratios of the fitted modes.
    omegas : tuple of float, rad/s
        Circular frequencies of the fitted modes.
    modes : tuple of int
        1-based numbers of the fitted modes (empty if not from modes).
    """

    alpha: float
    beta: float
    method: str = "given"
    ratios: tuple = ()
    omegas: tuple = ()
    modes: tuple = ()

    def modal_ratios(self, omegas):
        """Damping ratios ``alpha / (2 w) + beta w / 2`` at circular frequencies w (rad/s)."""
        w = _omegas(omegas, "omegas")
        return self.alpha / (2 * w) + self.beta * w / 2

    def matrix(self, system):
        """``C = alpha M + beta K`` of an :class:`AssembledSystem` (sparse)."""
        return rayleigh_matrix(system, self.alpha, self.beta)


def rayleigh_from_modes(modes, ratio, method: str = "two-mode", fit_modes=None):
    """Rayleigh damping fitted to target ratios of natural modes.

    Parameters
    ----------
    modes : Modes or array_like, shape (n,)
        Natural modes (their ``omega``) or the circular frequencies, rad/s.
    ratio : float or array_like, shape (n,), 1
        Target damping ratio, one for all modes or one per mode.
    method : {'two-mode', 'least-squares'}
        ``two-mode``: Eq. (10) through two modes, by default the first and
        the last (highest) given.  Between them the Rayleigh curve lies
        *below* the target (it is convex in w), so the intermediate modes,
        where flutter usually happens, get somewhat less damping than
        asked: the conservative side.  Modes above the last one get more.
        ``least-squares``: Eq. (14) over the fitted modes, by default all
        given, as the paper does for the Dongting Lake bridge (0.5 % on ten
        modes).
    fit_modes : sequence of int, optional
        1-based numbers of the modes to fit (exactly two for ``two-mode``).

    Returns
    -------
    RayleighDamping

    Examples
    --------
    >>> d = rayleigh_from_modes([1.0, 2.0, 3.0], 0.01)
    >>> [f"{r:.5f}" for r in d.modal_ratios([1.0, 2.0, 3.0])]
    ['0.01000', '0.00875', '0.01000']
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(map(repr, METHODS))}, "
                         f"got {method!r}")
    w = _omegas(getattr(modes, "omega", modes), "modes (circular frequencies)")
    w = np.atleast_1d(w)
    x = _ratios(ratio, len(w), "ratio")
    if fit_modes is None:
        idx = np.array([0, len(w) - 1]) if method == "two-mode" else np.arange(len(w))
    else:
        idx = np.asarray(fit_modes)
        if idx.ndim != 1 or not np.issubdtype(idx.dtype, np.integer) or np.any(idx < 1) \
                or np.any(idx > len(w)) or len(np.unique(idx)) != len(idx):
            raise ValueError(f"fit_modes must be distinct 1-based mode numbers in 1..{len(w)}, "
                             f"got {fit_modes!r}")
        idx = idx - 1
    if method == "two-mode":
        if len(idx) != 2:
            raise ValueError(f"method='two-mode' needs two modes to fit, got {len(idx)} "
                             "(give at least two modes, or fit_modes=(m, n))")
        alpha, beta = rayleigh_coefficients(w[idx[0]], w[idx[1]], x[idx[0]], x[idx[1]])
    else:
        alpha, beta = rayleigh_least_squares(w[idx], x[idx])
    return RayleighDamping(alpha, beta, method, tuple(float(v) for v in x[idx]),
                           tuple(float(v) for v in w[idx]), tuple(int(i) + 1 for i in idx))


def _add(*terms):
    """Sum of matrices (sparse, dense or None); sparse csr if any term is sparse."""
    terms = [t for t in terms if t is not None]
    if any(sp.issparse(t) for t in terms):
        out = sp.csr_matrix(terms[0].shape, dtype=np.result_type(*terms))
        for t in terms:
            out = out + (t if sp.issparse(t) else sp.csr_matrix(t))
        return out.tocsr()
    out = np.array(terms[0])
    for t in terms[1:]:
        out = out + np.asarray(t)
    return out


def system_damping(C, Kae, Cae, *, beta: float = 0.0, form: str = "rayleigh"):
    """Total damping term ``D`` of ``M x'' + D x' + (K - Kae) x = 0``.

    ``rayleigh`` (Eq. 7)
        ``D = C - Cae``.
    ``modified`` (Eqs. 11-12)
        ``D = alpha M + beta (K - Kae) - Cae = C - Cae - beta Kae``: the
        stiffness-proportional damping acts on the aeroelastic stiffness
        ``K - Kae``.  This is ``C_bar - Cae`` with the paper's
        ``C_bar = alpha M + beta (K - Kae)`` (12a), and equally
        ``C - C_bar_ae`` with ``C_bar_ae = Cae + beta Kae`` (12b); it is
        what ANSYS assembles, since its ``BETAD`` multiplies the whole
        stiffness matrix, Matrix27 elements (``-Kae``) included.  (12a) and
        (12b) are two groupings of the same shift ``-beta Kae``; taking
        both at once, ``C_bar - C_bar_ae``, would count it twice.

    Parameters
    ----------
    C : sparse or ndarray, shape (n, n), or None
        Mechanical damping ``alpha M + beta K`` (None: no mechanical
        damping; then both forms give ``-Cae``).
    Kae, Cae : sparse or ndarray, shape (n, n)
        Aeroelastic stiffness and damping (``F_se = Kae x + Cae x'``), in the
        same basis as ``C`` (physical or modal).
    beta : float, s
        Stiffness-proportional coefficient used in ``C`` (``modified`` only).
    form : {'rayleigh', 'modified'}

    Returns
    -------
    sparse csr_matrix if any input is sparse, else ndarray; shape (n, n)

    Examples
    --------
    >>> import numpy as np
    >>> D = system_damping(np.eye(2), 2 * np.eye(2), 0.5 * np.eye(2), beta=0.1,
    ...                    form="modified")
    >>> print(D[0, 0])
    0.3
    """
    if form not in DAMPING_FORMS:
        raise ValueError(f"form must be one of {', '.join(map(repr, DAMPING_FORMS))}, "
                         f"got {form!r}")
    b = float(beta)
    if not np.isfinite(b):
        raise ValueError(f"beta must be finite, got {beta!r}")
    shapes = {np.shape(t) for t in (C, Kae, Cae) if t is not None}
    if len(shapes) != 1:
        raise ValueError(f"C, Kae and Cae must have the same shape, got {sorted(shapes)}")
    terms = [C, -Cae]
    if form == "modified" and b != 0.0:
        terms.append(-b * Kae)
    return _add(*terms)
