"""The wind layer against independent references.

- spectra: integral = sigma^2 (adaptive quadrature in log f), the -5/3
  high-frequency slope, S(0), and the IABSE TG3.1 step 11c values of the
  von Karman spectra (S_uu = 7.2139, S_ww = 5.2599 (m/s)^2/Hz at U = 45 m/s,
  f = 0.278 Hz, I_u = 0.1, I_w = 0.05, L_u = 200 m, L_w = 20 m; as quoted in
  wawi's ``tests/test_IABSE_step11c.py``);
- coherence factor: G G^T against R formed here, on random stations;
- admittance: limits (Davenport -> 1 as K -> 0, ~ 2/(7K) at large K; Sears
  -> 1 and -> 1/(2 pi k)), Sears against Liepmann's approximation;
- buffeting matrix: the DATA.md forms written out here, and the IABSE 11c
  load matrix (with Davenport's chi) of the same benchmark;
- quasi-steady derivatives against the buffeting forces through the
  project's self-excited force code (:class:`flutterbench.aero.AeroelasticModel`);
- synthetic turbulence: variance within its statistical error, Welch spectra
  and co-coherence against psd and R.
"""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.integrate import quad

from flutterbench.aero import AeroelasticModel, TheodorsenDerivatives
from flutterbench.cases import uniform_deck
from flutterbench.structure import Section, assemble
from flutterbench.wind import (Admittance, StaticCoefficients, TabulatedAdmittance, WindField,
                               get_admittance, quasi_steady_derivatives, simulate_turbulence)
from flutterbench.wind.admittance import sears_squared
from strategies import static_coefficients

IABSE_STATIC = StaticCoefficients(depth=4.0, drag=0.59675, drag_slope=2.0925, lift=0.067,
                                  lift_slope=4.37, moment=0.028, moment_slope=1.17)


def field(spectrum="von-karman", coherence=(10.0, 6.5), admittance="unity"):
    return WindField(spectrum, {"u": 0.1, "w": 0.05}, {"u": 200.0, "w": 20.0},
                     {"u": coherence[0], "w": coherence[1]}, admittance)


# ---------------------------------------------------------------- spectra

@pytest.mark.parametrize("kind", ["von-karman", "kaimal"])
@pytest.mark.parametrize("component", ["u", "w"])
def test_spectrum_integrates_to_variance(kind, component):
    w = field(kind)
    U = 37.0
    total = quad(lambda y: float(w.psd(component, U, np.exp(y))) * np.exp(y), -25.0, 25.0,
                 limit=400, epsabs=0, epsrel=1e-10)[0]
    assert abs(total / w.sigma(component, U) ** 2 - 1) < 1e-3


@pytest.mark.parametrize("kind", ["von-karman", "kaimal"])
@pytest.mark.parametrize("component", ["u", "w"])
def test_spectrum_slope_and_zero_frequency(kind, component):
    w = field(kind)
    U = 25.0
    f = np.array([1e4, 2e4])
    slope = np.diff(np.log(w.psd(component, U, f))) / np.diff(np.log(f))
    assert abs(slope[0] + 5 / 3) < 1e-4
    L, s2 = w.length_scale[component], w.sigma(component, U) ** 2
    factor = 4.0 if kind == "von-karman" else {"u": 6.8, "w": 9.4}[component]
    assert np.isclose(w.psd(component, U, 0.0), factor * s2 * L / U, rtol=1e-12)


def test_von_karman_iabse_11c():
    w = field()
    assert np.isclose(w.psd("u", 45.0, 0.278), 7.2139, rtol=1e-3)
    assert np.isclose(w.psd("w", 45.0, 0.278), 5.2599, rtol=1e-3)


def test_psd_shape_and_bad_input():
    w = field()
    assert w.psd("u", 30.0, np.ones((2, 3))).shape == (2, 3)
    with pytest.raises(ValueError, match="component must be one of u, w"):
        w.psd("v", 30.0, 1.0)
    with pytest.raises(ValueError, match="wind_speed"):
        w.psd("u", 0.0, 1.0)
    with pytest.raises(ValueError, match="non-negative"):
        w.psd("u", 30.0, -1.0)


# ---------------------------------------------------------------- coherence

@settings(max_examples=10)
@given(n=st.integers(2, 40), seed=st.integers(0, 2**32 - 1), f=st.floats(0.001, 2.0),
       U=st.floats(5.0, 80.0), rtol=st.sampled_from([1e-3, 1e-8]))
def test_coherence_factor_reproduces_R(n, seed, f, U, rtol):
    x = np.sort(np.random.default_rng(seed).uniform(0.0, 900.0, n))
    w = field()
    G = w.coherence_factor("w", U, f, x, rtol=rtol)
    R = np.exp(-6.5 * f * np.abs(x[:, None] - x[None, :]) / U)
    assert G.shape[0] == n and G.shape[1] <= n and np.isrealobj(G)
    assert np.linalg.norm(G @ G.T - R, 2) <= 1.01 * rtol * np.linalg.norm(R, 2) + 1e-13


def test_coherence_factor_rank_drops_at_low_frequency():
    """The exponential kernel's eigenvalues fall only like 1/k^2: the rank is small at low
    frequency and a loose rtol, full at high frequency (R -> identity)."""
    x = np.linspace(0.0, 300.0, 61)
    w = field()
    low, high = (w.coherence_factor("u", 30.0, f, x, rtol=1e-3).shape[1] for f in (1e-3, 1.0))
    assert low < 10 and high == 61


def test_full_coherence_is_rank_one():
    x = np.linspace(0.0, 500.0, 50)
    w = field(coherence=("full", None))
    G = w.coherence_factor("u", 30.0, 0.3, x)
    assert G.shape == (50, 1) and np.all(G == 1.0)
    assert w.coherence == {"u": None, "w": None}
    assert field(coherence=(0.0, 0.0)).coherence_factor("w", 30.0, 0.3, x).shape == (50, 1)


# ---------------------------------------------------------------- admittance

def test_admittance_limits():
    d = Admittance("davenport")
    assert np.isclose(d(1e-9), 1.0, rtol=1e-8) and float(d(0.0)) == 1.0
    # both sides of the small-K switch: 2 sum_{n>=2} (-x)^n / n! / x^2, and the closed form
    x = 7 * np.array([1e-5, 1e-4])
    series = sum(2 * (-x) ** (n - 2) / np.prod(np.arange(1.0, n + 1)) for n in range(2, 9))
    assert np.allclose(np.sqrt(d(x / 7)), series, rtol=1e-12)
    x = 7 * np.array([2e-3, 1e-2, 0.3])
    assert np.allclose(np.sqrt(d(x / 7)), 2 * (x - 1 + np.exp(-x)) / x**2, rtol=1e-9)
    assert np.isclose(np.sqrt(d(1e4)), 2 / 7e4, rtol=1e-3)
    s = Admittance("sears")
    assert np.isclose(s(1e-8), 1.0, rtol=1e-6) and float(s(0.0)) == 1.0
    k = np.pi * 1e3
    assert np.isclose(s(1e3), 1 / (2 * np.pi * k), rtol=1e-3)
    assert np.all(Admittance("unity")(np.array([0.0, 1.0, 100.0])) == 1.0)


def test_sears_against_liepmann():
    K = np.logspace(-3, 2, 200)
    liepmann = 1 / (1 + 2 * np.pi * (np.pi * K))
    ratio = sears_squared(K) / liepmann
    assert np.all((ratio > 0.99) & (ratio < 1.17))
    assert np.all(np.diff(sears_squared(K)) < 0)


def test_admittance_table(tmp_path):
    p = tmp_path / "chi.csv"
    p.write_text("K,chi2\n0.0,1.0\n0.5,0.5\n2.0,0.1\n")
    a = get_admittance("chi.csv", base_dir=tmp_path)
    assert isinstance(a, TabulatedAdmittance)
    assert np.allclose(a(np.array([0.25, 1.25])), [0.75, 0.3])
    with pytest.warns(RuntimeWarning, match="end values are held"):
        assert float(a(5.0)) == pytest.approx(0.1)
    assert list(a.outside(np.array([1.0, 3.0]))) == [False, True]
    assert a.describe()["admittance_out_of_range"] == "hold the end values"
    for text, match in (("K,chi2\n0.5,1\n0.2,0.5\n", "strictly increasing"),
                        ("K,chi2\n0.0,1\n0.2,-0.5\n", "non-negative"),
                        ("K,chi2\n0.0,1\n", "at least two rows"),
                        ("K,chi2\n0.0,1\n0.2,x\n", "not two numbers")):
        p.write_text(text)
        with pytest.raises(ValueError, match=match):
            get_admittance(p)
    with pytest.raises(ValueError, match="unity, sears, davenport"):
        get_admittance("davenprot")


# ---------------------------------------------------------------- static loads

@settings(max_examples=20)
@given(s=static_coefficients(), rho=st.floats(1.0, 1.4), U=st.floats(1.0, 90.0),
       B=st.floats(5.0, 60.0))
def test_buffeting_matrix_is_data_md(s, rho, U, B):
    """DATA.md "Buffeting", written out independently; rows h = -lift, p, alpha."""
    u, w = 0.7, -0.3
    drag = 0.5 * rho * U * B * (2 * (s.depth / B) * s.drag * u
                                + ((s.depth / B) * s.drag_slope - s.lift) * w)
    lift = 0.5 * rho * U * B * (2 * s.lift * u + (s.lift_slope + (s.depth / B) * s.drag) * w)
    moment = 0.5 * rho * U * B**2 * (2 * s.moment * u + s.moment_slope * w)
    f = s.buffeting_matrix(rho, U, B) @ [u, w]
    assert np.allclose(f, [-lift, drag, moment], rtol=1e-12, atol=1e-12 * abs(moment))
    q = 0.5 * rho * U**2
    assert np.allclose(s.mean_load(rho, U, B),
                       [-q * B * s.lift, q * s.depth * s.drag, q * B**2 * s.moment])


def test_buffeting_matrix_iabse_11c():
    """IABSE TG3.1 step 11c load matrix at U = 45 m/s, f = 0.278 Hz, Davenport's chi,
    rho = 1.22, B = 31 m (rows drag, lift, moment; 1e4 N/m per m/s; wawi's test)."""
    expected = np.array([[0.0088, 0.0116], [0.0076, 0.2536], [0.099, 2.0687]]) * 1e4
    U, f, B = 45.0, 0.278, 31.0
    chi = np.sqrt(field(admittance="davenport").admittance_squared(f * B / U))
    A = IABSE_STATIC.buffeting_matrix(1.22, U, B) * chi
    ours = np.array([A[1], -A[0], A[2]])  # drag, lift up, moment
    assert np.allclose(ours, expected, rtol=0.0, atol=0.5)  # half a unit of the last digit


def test_static_validation():
    with pytest.raises(ValueError, match="depth must be positive"):
        StaticCoefficients(0.0, 1, 1, 1, 1, 1, 1)
    with pytest.raises(ValueError, match="lift_slope must be finite"):
        StaticCoefficients(1.0, 1, 1, 1, float("nan"), 1, 1)
    with pytest.raises(ValueError, match="width must be positive"):
        IABSE_STATIC.buffeting_matrix(1.2, 30.0, -1.0)


# ---------------------------------------------------------------- quasi-steady consistency

def _station_forces(derivatives, rho, U, B, omega):
    """Per-unit-length (Kae, Cae) 3 x 3 at the middle station of a small deck, from the
    project's self-excited force code."""
    sec = Section(EA=1e12, EI_y=1e12, EI_z=1e13, GJ=1e11, mass=1e4, mass_moment=1e6)
    system = assemble(uniform_deck(120.0, 4, B, sec))
    aero = AeroelasticModel(system, derivatives, rho)
    Kn, Cn = aero.nodal_matrices(U, omega)
    trib = aero.stations.tributary[2]
    return Kn[2] / trib, Cn[2] / trib


@settings(max_examples=12)
@given(s=static_coefficients(), U=st.floats(5.0, 90.0), B=st.floats(5.0, 60.0),
       omega=st.floats(0.1, 10.0), v=st.floats(-2.0, 2.0), a=st.floats(-0.05, 0.05))
def test_quasi_steady_derivatives_equal_buffeting_forces(s, U, B, omega, v, a):
    """Heave velocity h' = v is a gust w = v; lateral velocity p' = v is u = -v; a pitch
    alpha is the gust w = U alpha without the turn of the wind axes (the mean drag and
    lift turned by the flow angle w / U), i.e. F(alpha) = A [0, U alpha] - alpha (-m_p,
    m_h, 0) with m the mean load."""
    rho = 1.25
    Kae, Cae = _station_forces(quasi_steady_derivatives(s, B), rho, U, B, omega)
    A = s.buffeting_matrix(rho, U, B)
    m = s.mean_load(rho, U, B)
    scale = np.abs(A).max() * 2.0 + np.abs(m).max() * 0.05
    tol = dict(rtol=1e-10, atol=1e-10 * scale)
    assert np.allclose(Cae @ [v, 0, 0], A @ [0, v], **tol)
    assert np.allclose(Cae @ [0, v, 0], A @ [-v, 0], **tol)
    assert np.allclose(Kae @ [0, 0, a], A @ [0, U * a] - a * np.array([-m[1], m[0], 0]), **tol)
    assert np.allclose(Kae[:, :2], 0) and np.allclose(Cae[:, 2], 0)


def test_quasi_steady_thin_airfoil_is_theodorsen_at_low_K():
    """C_L' = 2 pi, C_M' = pi/2 (mid-chord): the circulatory Theodorsen terms as K -> 0."""
    s = StaticCoefficients(1.0, 0.0, 0.0, 0.0, 2 * np.pi, 0.0, np.pi / 2)
    K = 1e-5
    qs, th = quasi_steady_derivatives(s, 40.0).as_dict(K), TheodorsenDerivatives().as_dict(K)
    for name, power in (("H1", 1), ("H3", 2), ("A1", 1), ("A3", 2)):
        assert np.isclose(K**power * th[name], K**power * qs[name], rtol=1e-3), name
    assert qs["H2"] == qs["A2"] == qs["H4"] == qs["A4"] == 0.0


# ---------------------------------------------------------------- synthetic turbulence

SIM_U, SIM_X, SIM_T, SIM_DT = 30.0, np.array([0.0, 20.0, 40.0]), 4096.0, 0.25


@pytest.fixture(scope="module")
def simulated():
    w = field()
    return w, simulate_turbulence(w, SIM_U, SIM_X, SIM_T, SIM_DT, seed=20261220)


def test_simulated_variance_within_statistical_error(simulated):
    """Over one period the variance at station j is sum_k S_k df |sum_m G_jm e^(i phi_mk)|^2:
    mean sum_k S_k df (R_jj = 1), variance sum_k (S_k df)^2 (1 - sum_m G_jm^4) for
    independent uniform phases."""
    w, (t, u, ww) = simulated
    n_t = len(t)
    df = 1 / (n_t * SIM_DT)
    f = df * np.arange(1, (n_t + 1) // 2)
    assert u.shape == ww.shape == (n_t, 3) and np.allclose(t[1] - t[0], SIM_DT)
    for c, series in (("u", u), ("w", ww)):
        S = w.psd(c, SIM_U, f) * df
        g4 = np.array([(w.coherence_factor(c, SIM_U, fk, SIM_X, rtol=1e-12) ** 4).sum(axis=1)
                       for fk in f[::64]])
        g4 = np.repeat(g4, 64, axis=0)[:f.size]   # smooth in f: sampled every 64th bin
        mean, std = S.sum(), np.sqrt((S[:, None] ** 2 * (1 - g4)).sum(axis=0))
        assert np.all(np.abs(series.var(axis=0) - mean) < 4 * std + 1e-3 * mean), c
        assert np.all(np.abs(series.mean(axis=0)) < 1e-12 * w.sigma(c, SIM_U))


def test_simulated_spectra_and_coherence(simulated):
    """Welch estimates (31 half-overlapping Hann segments), averaged over frequency bands,
    against psd and Davenport's coherence."""
    from scipy.signal import csd, welch
    w, (t, u, ww) = simulated
    fs = 1 / SIM_DT
    for c, s in (("u", u), ("w", ww)):
        fw, P0 = welch(s[:, 0], fs=fs, nperseg=1024)
        _, P1 = welch(s[:, 1], fs=fs, nperseg=1024)
        _, C01 = csd(s[:, 0], s[:, 1], fs=fs, nperseg=1024)
        for lo, hi in ((0.02, 0.1), (0.1, 0.3), (0.3, 1.0)):
            band = (fw >= lo) & (fw < hi)
            ratio = P0[band].mean() / w.psd(c, SIM_U, fw[band]).mean()
            assert abs(ratio - 1) < 0.15, (c, lo, ratio)
        for lo, hi in ((0.01, 0.1), (0.1, 0.3)):
            band = (fw >= lo) & (fw < hi)
            coh = (C01.real / np.sqrt(P0 * P1))[band].mean()
            R = np.exp(-w.coherence[c] * fw[band] * 20.0 / SIM_U).mean()
            assert abs(coh - R) < 0.08, (c, lo, coh, R)


def test_simulated_full_coherence_is_one_series():
    w = field(coherence=("full", "full"))
    t, u, ww = simulate_turbulence(w, 20.0, [0.0, 50.0, 500.0], 512.0, 0.5, seed=3)
    assert np.allclose(u, u[:, :1]) and np.allclose(ww, ww[:, :1])
    # one period of a rank-1 spectral representation holds exactly sum_k S_k df
    df = 1 / 512.0
    f = df * np.arange(1, 512)
    assert np.isclose(u[:, 0].var(), (w.psd("u", 20.0, f) * df).sum(), rtol=1e-10)
    t2, u2, _ = simulate_turbulence(w, 20.0, [0.0, 50.0, 500.0], 512.0, 0.5, seed=3)
    assert np.array_equal(u, u2)


@settings(max_examples=10)
@given(n=st.integers(1, 30), k=st.integers(1, 4), seed=st.integers(0, 2**32 - 1),
       f=st.floats(0.0, 2.0), full=st.booleans())
def test_coherence_product_is_R_times_X(n, k, seed, f, full):
    """Unsorted stations with a repeated position, complex X, against R formed here."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(-100.0, 400.0, n)
    if n > 2:
        x[1] = x[0]
    X = rng.normal(size=(n, k)) + 1j * rng.normal(size=(n, k))
    w = field(coherence=("full", "full") if full else (10.0, 6.5))
    C = 0.0 if full else 6.5
    R = np.exp(-C * f * np.abs(x[:, None] - x[None, :]) / 25.0)
    assert np.allclose(w.coherence_product("w", 25.0, f, x, X), R @ X, rtol=1e-12, atol=1e-12)
    assert np.allclose(w.coherence_product("w", 25.0, f, x, X[:, 0]), R @ X[:, 0])
