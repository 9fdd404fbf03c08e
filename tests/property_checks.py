"""The solver-agreement properties as plain functions.

Each ``check_*`` runs the solvers it needs and raises ``AssertionError`` when
the property does not hold.  :mod:`test_properties` feeds them random
examples from :mod:`strategies`; :mod:`test_properties_catch_breaks` feeds
them fixed examples with a deliberately broken piece of the framework
(monkeypatched) and asserts that they fail, which is the evidence that every
property can fail.
"""
from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import scipy.sparse as sp

from flutterbench.aero import CONVENTIONS, AeroelasticModel, conventions
from flutterbench import solve
from flutterbench.cases import build_problem
from flutterbench.solvers.frequency.modal import ModalBasis
from flutterbench.solvers.frequency.physical import PhysicalBasis
from flutterbench.solvers.estimates import fundamental_pair
from flutterbench.solvers.frequency.two_mode import uniform_beam_closed_form
from flutterbench.structure import AssembledSystem, assemble, natural_modes

#: relative agreement of two solvers on the same discrete model: the
#: frequency iteration (tol 1e-8), Brent's method on the speed (xtol 1e-6 U)
#: and the K-search (xtol 1e-12 K) all converge well inside it
SOLVER_RTOL = 1e-6


def _rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def critical(ds):
    """(status, U_cr m/s, f_cr Hz, mode) of a result Dataset."""
    return (ds.attrs["status"], float(ds.critical_wind_speed), float(ds.critical_frequency),
            int(ds.critical_mode))


def assert_same_critical(a, b, rtol=SOLVER_RTOL, what=""):
    """Two results agree on the status and, if they flutter, U_cr and f_cr."""
    sa, ua, fa, _ = critical(a)
    sb, ub, fb, _ = critical(b)
    assert sa == sb, f"{what}: status {sa!r} ({a.attrs['solver']}) vs {sb!r} ({b.attrs['solver']})"
    if sa == "flutter":
        assert _rel(ua, ub) <= rtol, f"{what}: U_cr {ua!r} vs {ub!r} (rtol {rtol:g})"
        assert _rel(fa, fb) <= rtol, f"{what}: f_cr {fa!r} vs {fb!r} (rtol {rtol:g})"


def full_order_on(problem, speeds, modes, **options):
    """``full-order`` tracking the listed 1-based natural modes."""
    return solve(problem, "full-order", wind_speeds=speeds,
                 modes=sorted(set(int(m) for m in modes)), **options)


def bracketed(speeds, ds, width=1e-4):
    """The sweep plus two speeds ``(1 -/+ width) U_cr`` around the critical
    speed of result ``ds`` (if it flutters)."""
    status, U, _, _ = critical(ds)
    if status != "flutter":
        return np.asarray(speeds, float)
    return np.unique(np.concatenate([speeds, [(1 - width) * U, (1 + width) * U]]))


def full_order_like(problem, speeds, modes, reference):
    """``full-order`` on the sweep; if it misses an onset that ``reference``
    (a K-search result) found, again on a sweep that brackets that onset.

    A sweep-based solver sees only instabilities that some sweep speed falls
    into; a "hump" mode, unstable over a narrow speed window only (it
    happens with coupled lateral-torsional derivatives), can lie between two
    sweep speeds where the K-search of ``multimode`` sees it.  The plain
    sweep comes first so that the onset is located by the solver itself
    between sweep speeds, as in normal use.
    """
    fo = full_order_on(problem, speeds, modes)
    if critical(reference)[0] == "flutter" and critical(fo)[0] != "flutter":
        fo = full_order_on(problem, bracketed(speeds, reference), modes)
    return fo


# ---------------------------------------------------------------------------
# 1. zero wind speed


def check_zero_wind(problem, ds, rtol=1e-8):
    """At U = 0 a solver returns the natural modes: ``|lambda| / 2 pi`` is the
    natural frequency of the mode it reports, and the damping ratio is zero
    (undamped) or the Rayleigh value ``alpha / 2w + beta w / 2``.

    ``ds`` is the solver's result for ``problem`` on a sweep starting at 0.
    """
    assert float(ds.wind_speed[0]) == 0.0, "the sweep must start at U = 0"
    modes = np.asarray(ds.mode.values, int)
    f_nat = problem.modes.frequencies[modes - 1]
    np.testing.assert_allclose(ds.natural_frequency.values, f_nat, rtol=1e-12,
                               err_msg=f"{ds.attrs['solver']}: natural_frequency variable")
    lam = ds.eigenvalue.isel(wind_speed=0).values
    np.testing.assert_allclose(np.abs(lam) / (2 * np.pi), f_nat, rtol=rtol,
                               err_msg=f"{ds.attrs['solver']}: |lambda|/2pi at U = 0")
    w = 2 * np.pi * f_nat
    d = problem.damping
    zeta = np.zeros_like(w) if d is None else d.alpha / (2 * w) + d.beta * w / 2
    np.testing.assert_allclose(ds.damping_ratio.isel(wind_speed=0).values, zeta,
                               rtol=max(rtol, 1e-9), atol=max(rtol, 1e-9),
                               err_msg=f"{ds.attrs['solver']}: damping ratio at U = 0")


# ---------------------------------------------------------------------------
# 2. multimode on all modes == full-order


def mass_dofs(case):
    """Number of DOFs that carry mass (= number of finite natural modes)."""
    return int((assemble(case.structure, case.mass_kind).M.diagonal() > 0).sum())


def check_all_modes(case, speeds, *, damping_form="rayleigh", track=6, n_k=100,
                    rtol=SOLVER_RTOL):
    """``multimode`` on every natural mode of a lumped-mass model equals
    ``full-order``.

    With a lumped mass matrix and lumped aerodynamics the DOFs without mass
    (bending rotations) carry no inertia, aerodynamic force or (Rayleigh)
    damping that is not proportional to their stiffness terms, so they follow
    the others statically and the span of all finite natural modes is
    exactly the space of the full-order eigenvectors.  Checked:

    - status, critical speed and frequency of the K-search (default
      ``multimode``) against ``full-order`` tracking the first ``track`` modes
      and the mode that the K-search finds critical (see :func:`full_order_like`);
    - every converged full-order eigenvalue of the sweep is an eigenvalue of
      the multimode (all-modes) basis at the same speed and frequency.
    """
    m = mass_dofs(case)
    problem = build_problem(case, n_modes=m, damping_form=damping_form)
    mm = solve(problem, "multimode", wind_speeds=speeds, modes=m, n_k=n_k)
    status, _, _, cmode = critical(mm)
    tracked = list(range(1, min(track, m) + 1)) + ([cmode] if status == "flutter" else [])
    fo = full_order_like(problem, speeds, tracked, mm)
    assert_same_critical(mm, fo, rtol, "multimode (all modes, k-search) vs full-order")
    basis = ModalBasis(problem, m)
    ok = fo.converged.values
    assert ok[0].all() and ok.mean() > 0.5, "too few converged full-order points to compare"
    worst = 0.0
    for i, u in enumerate(fo.wind_speed.values):
        for j in np.flatnonzero(ok[i]):
            lam = complex(fo.eigenvalue.values[i, j])
            near, _ = basis.eig_near(float(u), lam.imag, lam, k=1)
            worst = max(worst, abs(near[0] - lam) / abs(lam))
    assert worst <= rtol, (f"full-order eigenvalues are not eigenvalues of the all-modes "
                           f"multimode basis: max relative distance {worst:.3g}")
    return mm, fo


# ---------------------------------------------------------------------------
# 3. agreement and convergence on simply supported Theodorsen decks


def check_refinement(spec, meshes=(8, 16), order=2.0, slack=1.5):
    """``two-mode``, ``multimode`` and ``full-order`` on a simply supported
    uniform Theodorsen deck agree with each other far inside the
    discretisation error, and their distance to the continuum closed form
    (:func:`uniform_beam_closed_form`) shrinks at least like ``h^order / slack``
    under refinement.

    Returns
    -------
    errors : dict solver -> list of relative errors in U_cr, one per mesh
    """
    assert spec.supports == "simply-supported" and spec.damping_ratio is None
    exact = uniform_beam_closed_form(spec.span, spec.width, spec.EI_vertical, spec.GJ,
                                     spec.mass, spec.mass_moment, spec.air_density,
                                     wind_speeds=spec.wind_speeds(2, 4.0))
    U_ex, f_ex = exact["wind_speed"], exact["frequency"]
    assert np.isfinite(U_ex), "the closed form finds no flutter"
    speeds = np.array([0.0, 0.5, 0.9, 1.1, 1.5]) * U_ex
    errors, ferrors = {}, {}
    for n in meshes:
        problem = build_problem(spec.case(n))
        pair = fundamental_pair(problem.modes)
        assert pair is not None, problem.modes.labels
        res = {"full-order": full_order_on(problem, speeds, [pair[1] + 1]),
               "multimode": solve(problem, "multimode", wind_speeds=speeds),
               "two-mode": solve(problem, "two-mode", wind_speeds=speeds)}
        e = {}
        for name, ds in res.items():
            status, u, f, _ = critical(ds)
            assert status == "flutter", f"{name} with {n} elements: {ds.attrs['status_reason']}"
            e[name] = (u / U_ex - 1, f / f_ex - 1)
            errors.setdefault(name, []).append(abs(u / U_ex - 1))
            ferrors.setdefault(name, []).append(abs(f / f_ex - 1))
        eu = np.array([v[0] for v in e.values()])
        ef = np.array([v[1] for v in e.values()])
        # agreement between the solvers: 1/100 of the discretisation error
        assert np.ptp(eu) <= 0.01 * np.abs(eu).max() + SOLVER_RTOL, (n, e)
        assert np.ptp(ef) <= 0.01 * np.abs(ef).max() + SOLVER_RTOL, (n, e)
    ratio = (meshes[0] / meshes[-1]) ** order * slack
    for name in errors:
        for what, err in (("U_cr", errors[name]), ("f_cr", ferrors[name])):
            assert err[-1] <= ratio * err[0], (
                f"{name}: {what} error {err} with {meshes} elements does not shrink "
                f"like h^{order:g} (closed form {U_ex:.6g} m/s, {f_ex:.6g} Hz)")
    return errors


# ---------------------------------------------------------------------------
# 4. renumbering


def permuted_problem(problem, permutation):
    """The same problem with the independent DOFs of the assembled system
    reordered: DOF ``permutation[k]`` of the old system becomes DOF ``k``."""
    s = problem.system
    p = np.asarray(permutation, int)
    P = sp.identity(s.n_dofs, format="csr")[p]
    system = AssembledSystem(s.structure, (P @ s.K @ P.T).tocsr(), (P @ s.M @ P.T).tocsr(),
                             (s.T @ P.T).tocsr(), s.mass_kind, s.dofs[p])
    modes = natural_modes(system, problem.modes.n_modes)
    aero = AeroelasticModel(system, problem.aero.derivatives, problem.aero.air_density,
                            problem.formulation)
    return dataclasses.replace(problem, system=system, modes=modes, aero=aero)


def check_renumbering(case, speeds, node_permutation=None, dof_permutation=None,
                      solvers=("full-order", "multimode", "two-mode"), n_modes=10,
                      rtol=SOLVER_RTOL):
    """Renumbering the nodes (:meth:`Structure.renumbered`) and reordering the
    assembled DOFs change neither the natural frequencies nor any solver's
    eigenvalues, status, critical speed or frequency."""
    base = build_problem(case, n_modes=n_modes)
    variants = {}
    if node_permutation is not None:
        variants["nodes renumbered"] = build_problem(
            case.with_structure(case.structure.renumbered(node_permutation)), n_modes=n_modes)
    if dof_permutation is not None:
        variants["DOFs reordered"] = permuted_problem(base, dof_permutation)
    kw = {"full-order": {"modes": min(3, n_modes)}}
    ref = {s: solve(base, s, wind_speeds=speeds, **kw.get(s, {})) for s in solvers}
    for what, prob in variants.items():
        np.testing.assert_allclose(prob.modes.frequencies, base.modes.frequencies,
                                   rtol=1e-10, err_msg=f"{what}: natural frequencies")
        assert prob.modes.labels == base.modes.labels, (what, prob.modes.labels)
        for s in solvers:
            ds = solve(prob, s, wind_speeds=speeds, **kw.get(s, {}))
            assert_same_critical(ds, ref[s], rtol, f"{s}, {what}")
            ok = ds.converged.values & ref[s].converged.values
            a, b = ds.eigenvalue.values[ok], ref[s].eigenvalue.values[ok]
            err = np.abs(a - b) / np.abs(b)
            assert err.max() <= rtol, f"{s}, {what}: eigenvalues differ by {err.max():.3g}"
    return ref


# ---------------------------------------------------------------------------
# 5. dimensional similarity


def check_similarity(spec, length, frequency, elements=8, derivatives="theodorsen",
                     rtol=SOLVER_RTOL):
    """Scaling a deck by :meth:`DeckSpec.scaled` (lengths x s, natural
    frequencies x phi, air density fixed, mass ratio, radius of gyration and
    frequency ratios kept) scales the flutter solution as dimensional
    analysis predicts.

    The flutter derivatives depend only on K = B w / U, and the equations
    made dimensionless with B and 1/w_a depend only on the kept groups, so
    the reduced velocity U / (f B) and the ratio f_cr / f_a are invariant:
    f_cr -> phi f_cr and U_cr -> s phi U_cr (and every natural frequency x phi).
    """
    big = spec.scaled(length, frequency)
    speeds = spec.wind_speeds(9, 2.5)
    p0 = build_problem(spec.case(elements, derivatives))
    p1 = build_problem(big.case(elements, derivatives))
    np.testing.assert_allclose(p1.modes.frequencies, frequency * p0.modes.frequencies,
                               rtol=1e-9, err_msg="natural frequencies x phi")
    m0 = solve(p0, "multimode", wind_speeds=speeds, n_k=150)
    m1 = solve(p1, "multimode", wind_speeds=speeds * length * frequency, n_k=150)
    _assert_scaled("multimode", m0, m1, length, frequency, rtol)
    status, _, _, cmode = critical(m0)
    track = [cmode] if status == "flutter" else [1, 2]
    f0 = full_order_like(p0, speeds, track, m0)
    f1 = full_order_like(p1, speeds * length * frequency, track, m1)
    _assert_scaled("full-order", f0, f1, length, frequency, rtol)
    return (p0, m0, f0), (p1, m1, f1)


def _assert_scaled(name, a, b, length, frequency, rtol):
    sa, ua, fa, ka = critical(a)
    sb, ub, fb, kb = critical(b)
    assert sa == sb, f"{name}: status {sa} -> {sb} after scaling"
    if sa == "flutter":
        assert ka == kb, f"{name}: critical mode {ka} -> {kb}"
        assert _rel(ub, length * frequency * ua) <= rtol, (
            f"{name}: U_cr {ua!r} -> {ub!r}, expected x {length * frequency:.6g}")
        assert _rel(fb, frequency * fa) <= rtol, (
            f"{name}: f_cr {fa!r} -> {fb!r}, expected x {frequency:.6g}")


def check_unit_free_tracking(spec, derivatives, length, frequency, elements=8, mode=3):
    """full-order's Eq. (15) correlations of natural mode ``mode`` (1-based)
    and its critical speed are the same (correlations to 1e-6) and scaled
    (U_cr x s phi to 1e-6) when lengths are scaled by ``length`` and
    frequencies by ``frequency``: the mass-weighted correlation compares
    kinetic energies and does not depend on the units."""
    speeds = spec.wind_speeds(9, 2.5)
    corr, crit = [], []
    for sp_, U in ((spec, speeds), (spec.scaled(length, frequency),
                                    speeds * length * frequency)):
        problem = build_problem(sp_.case(elements, derivatives))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            ds = solve(problem, "full-order", wind_speeds=U, modes=[mode])
        corr.append(ds.correlation.values[:3, 0])
        crit.append(float(ds.critical_wind_speed))
    np.testing.assert_allclose(corr[1], corr[0], rtol=1e-6)
    assert np.isfinite(crit[0]) and abs(crit[1] / (crit[0] * length * frequency) - 1) < 1e-6


# ---------------------------------------------------------------------------
# 6. flutter-derivative conventions


def scanlan_forces(values, convention, motion, K, U, B, rho):
    """Complex amplitudes (L, D, M) of the self-excited forces per length for
    harmonic motion ``(h, p, alpha)`` e^{i w t}, written out in a convention
    (l = B / r, c: see :mod:`flutterbench.aero.conventions`) with its own
    values of the 18 derivatives; w = K U / B."""
    c = conventions.get_convention(convention)
    l, f = B / c.length_ratio, c.force_factor
    Kl = l / B * K
    w = K * U / B
    h, p, a = motion
    H, A, P = (dict(zip(range(1, 7), values[6 * i:6 * i + 6])) for i in range(3))
    q = 0.5 * rho * U**2 * f * l

    def row(d, own, other):
        """One force: ``own`` is h for L and M, p for D; ``other`` the third motion."""
        return (Kl * d[1] * 1j * w * own / U + Kl * d[2] * l * 1j * w * a / U
                + Kl**2 * d[3] * a + Kl**2 * d[4] * own / l
                + Kl * d[5] * 1j * w * other / U + Kl**2 * d[6] * other / l)

    L = q * row(H, h, p)
    D = q * row(P, p, h)
    M = q * l * row(A, h, p)
    return np.array([L, D, M])


def check_conventions(values, source, target, motion, K, U, B, rho):
    """Conversions round-trip exactly, and the physical self-excited forces
    computed in any convention with that convention's values are the same.

    ``values`` (18,) are given in convention ``source``."""
    convert = conventions.convert
    back = convert(convert(values, source, target), target, source)
    np.testing.assert_allclose(back, values, rtol=1e-12, atol=1e-300,
                               err_msg=f"{source} -> {target} -> {source}")
    ref = scanlan_forces(convert(values, source, "full-width"), "full-width", motion,
                         K, U, B, rho)
    scale = np.abs(ref).max() + 1e-300
    for name in CONVENTIONS:
        F = scanlan_forces(convert(values, source, name), name, motion, K, U, B, rho)
        np.testing.assert_allclose(F / scale, ref / scale, rtol=1e-10, atol=1e-10,
                                   err_msg=f"forces in {name!r} vs full-width")


#: value in a convention = full-width value x factor, written out from the
#: literature (DATA.md: half width b = B/2 with 1/2 rho U^2 (2b) and k = b w / U
#: makes H1, H4 2x, H2, H3, A1, A4 4x and A2, A3 8x; the paper's 1/2 rho U^2 (2B)
#: halves everything) and extended to H5, H6, A5, A6, P1-P6 by the same rule
#: (velocity terms like H1/A1, displacement terms like H4/A4; P like H)
LITERATURE_FACTORS = {
    "full-width": np.ones(18),
    "half-width": np.array([2, 4, 4, 2, 2, 2,       # H1-H6
                            4, 8, 8, 4, 4, 4,       # A1-A6
                            2, 4, 4, 2, 2, 2.0]),   # P1-P6
    "paper": np.full(18, 0.5),
}


def check_table_convention(case, base, reduced_velocity, convention, speeds, modes=6,
                           rtol=1e-9):
    """A derivative table written in ``convention`` (values converted with the
    literature factors, independently of the framework) and the same table
    written in the full-width convention read to the same canonical values and
    give the same flutter solution."""
    from strategies import TabulatedDerivatives
    ur = np.asarray(reduced_velocity, float)
    canonical = base(2 * np.pi / ur)
    table = TabulatedDerivatives(ur, canonical * LITERATURE_FACTORS[convention][:, None],
                                 convention)
    reference = TabulatedDerivatives(ur, canonical, "full-width")
    K = 2 * np.pi / ur
    np.testing.assert_allclose(table(K), reference(K), rtol=1e-12, atol=1e-14,
                               err_msg=f"table in {convention!r} read back")
    res = []
    for d in (table, reference):
        problem = build_problem(case, n_modes=modes, derivatives=d)
        res.append(solve(problem, "multimode", wind_speeds=speeds, modes=modes, n_k=100))
    assert_same_critical(*res, rtol=rtol, what=f"table in {convention}")
    np.testing.assert_allclose(res[0].eigenvalue.values, res[1].eigenvalue.values,
                               rtol=rtol, err_msg="eigenvalues")
    return res


# ---------------------------------------------------------------------------
# 7. aerodynamic work per cycle


def aerodynamic_work(problem, U, lam):
    """Normalised aerodynamic work per cycle on the full-order eigenvector.

    At wind speed U the eigenpair of the full model nearest ``lam`` is
    recomputed with the aeroelastic matrices at w = Im(lam); for the harmonic
    motion ``x(t) = Re(x e^{i w t})`` the self-excited forces
    ``F = Kae x + Cae x'`` do the work per cycle::

        W = int_0^{2 pi / w} F . x' dt = pi Im(x^H (Kae + i w Cae) x)

    returned divided by ``pi x^H K x`` (twice the peak strain energy).

    Returns
    -------
    W_n : float
    lam : complex
        The eigenvalue recomputed at (U, w).
    balance : float
        Residual of the energy balance of the undamped eigenpair
        ``lambda = sigma + i w``: ``Im z = sigma (2 w x^H M x - Im(x^H Cae x))``
        with ``z = x^H (Kae + i w Cae) x`` (from ``x^H`` times the equation of
        motion), normalised like ``W_n``.  Zero to round-off when ``W`` is the
        work the solver's equations of motion imply.
    """
    w = lam.imag
    vals, X = PhysicalBasis(problem).eig_near(U, w, lam, k=3)
    i = int(np.argmin(np.abs(vals - lam)))
    x, lam_x = X[:, i], complex(vals[i])
    Kae, Cae = problem.aero.matrices(U, w)
    z = np.vdot(x, (Kae + 1j * w * Cae) @ x)
    k = np.vdot(x, problem.system.K @ x).real
    m = np.vdot(x, problem.system.M @ x).real
    c = np.vdot(x, Cae @ x)
    balance = (z.imag - lam_x.real * (2 * lam_x.imag * m - c.imag)) / k
    return float(z.imag / k), lam_x, float(balance)




def check_work(problem, speeds, *, rtol=1e-3, away=(0.97, 1.03)):
    """At the critical speed of ``full-order`` (undamped structure) the
    aerodynamic work per cycle on the critical mode is zero; below it the air
    takes energy out of the mode (W < 0), above it puts energy in (W > 0),
    and the energy balance of the eigenpair holds everywhere.

    "Zero" is relative to the work at ``away`` x U_cr: ``|W(U_cr)| <= rtol
    max |W(away U_cr)|`` (the onset is located to 1e-6 U_cr, so the work there
    is ~3e-5 of the work 3 % away; "away" stays close because some modes are
    unstable over a narrow speed window only).  The critical mode is the one
    ``multimode`` finds critical.

    Returns
    -------
    (U_cr, W_n at U_cr, {factor: W_n}) or None when nothing flutters.
    """
    assert problem.damping is None, "the zero-work property needs an undamped structure"
    mm = solve(problem, "multimode", wind_speeds=speeds, n_k=150)
    status, _, _, cmode = critical(mm)
    if status != "flutter":
        return None
    fo = full_order_like(problem, speeds, [cmode], mm)
    status, U, f, _ = critical(fo)
    assert status == "flutter", "full-order finds no flutter where multimode does"
    wc = 2 * np.pi * f
    W0, lam0, bal = aerodynamic_work(problem, U, 1j * wc)
    assert abs(lam0 - 1j * wc) <= 1e-5 * wc, (
        f"full-order's critical point is not an eigenvalue i w_cr: {lam0} vs {1j * wc}")
    assert abs(bal) <= 1e-9, f"energy balance at U_cr: residual {bal:.3g}"
    near = full_order_on(problem, np.array([0.0, away[0] * U, away[1] * U]), [cmode])
    out = {}
    for fac, u in zip(away, near.wind_speed.values[1:]):
        lam = complex(near.eigenvalue.sel(wind_speed=u, mode=cmode))
        Wn, _, bal = aerodynamic_work(problem, float(u), lam)
        out[fac] = Wn
        assert abs(bal) <= 1e-9, f"energy balance at {fac:g} U_cr: residual {bal:.3g}"
        expected_sign = -1 if fac < 1 else 1
        assert np.sign(Wn) == expected_sign, (
            f"work per cycle at {fac:g} U_cr = {u:.6g} m/s: {Wn:.3g} (lambda {lam:.6g})")
    scale = max(abs(v) for v in out.values())
    assert abs(W0) <= rtol * scale, (
        f"aerodynamic work per cycle at U_cr = {U:.6g} m/s: {W0:.3g}, vs {scale:.3g} at "
        f"{away} U_cr")
    return U, W0, out


# --------------------------------------------------------------------------
# the lowest flutter with default options


def solve_with_defaults(case, solver, **options):
    """``solver`` on ``case`` with the framework's defaults (the problem's
    natural modes, the solver's modes and speeds, the certificate); a
    ``" --critical-only"`` suffix selects ``critical_only=True``."""
    name, _, flag = solver.partition(" --")
    if flag:
        options["critical_only"] = True
    options = {k: v for k, v in options.items() if v is not None}
    return solve(build_problem(case), name, **options)


def check_lowest(ds, U, f, rtol, what=""):
    """The result reports the flutter at (U m/s, f Hz) to ``rtol``."""
    what = what or ds.attrs["solver"]
    assert ds.attrs["status"] == "flutter", f"{what}: no flutter ({ds.attrs['status_reason']})"
    u, fr = float(ds.critical_wind_speed), float(ds.critical_frequency)
    assert _rel(u, U) <= rtol, f"{what}: critical speed {u:.6g} m/s, lowest flutter {U:.6g}"
    assert _rel(fr, f) <= 10 * rtol, f"{what}: flutter frequency {fr:.6g} Hz, expected {f:.6g}"
