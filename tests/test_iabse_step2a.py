"""The IABSE TG3.1 benchmark, step 2a: flutter and buffeting of the full Great Belt
East suspension bridge (12 natural modes at the 71 girder nodes, BB3 flutter
derivatives, von Karman turbulence, Davenport coherence and admittance) against
the published values.

Source of every input and of the published values: wawi (K. A. Kvale, MIT licence),
github.com/knutankv/wawi at commit 395f0fd8e2196194a5fa56490890e93446e9a65d,
``tests/test_IABSE_step2a.py`` and ``tests/models/model_2a/``; the model is
``examples/iabse_step2a/`` (its README.md: how the table was made, every sign).
wawi's test quotes, as "reference value from paper" (the IABSE report):

- the flutter speed 69.8 m/s (``test_flutter``, rel_tol 0.01);
- mode 9's (the first symmetric torsion, 0.278 Hz) in-wind frequency and damping
  ratio at 15, 30, 45, 60, 68 m/s (``test_in_wind_frequencies_and_damping``,
  rel_tol 0.1, 0.15 at 68 m/s);
- the RMS of the lateral, vertical and torsional (x B/2) response at midspan
  (node 36) and quarter span (node 26) at 15-60 m/s (``test_RMS_response``,
  rel_tol 0.15, 0.20 for the quarter-span torsion).

- the one-sided PSD of the vertical and torsional (x (B/2)^2) response at midspan
  and quarter span at 45 m/s (``test_RS_spectra``: 7, 13, 7 and 14 values, the
  first ones of its 14-frequency axis; rtol 0.1, 0.2, 0.1, 0.35).

The benchmark's damping is 0.3 % in every mode; flutterbench's is Rayleigh, fitted
on modes 1 and 9 (the first lateral and torsional modes exact, the others 0.22-0.39 %).
"""
from pathlib import Path

import numpy as np
import pytest

import flutterbench as fb
from flutterbench.cases import build_problem, get_case, require_wind_tables
from flutterbench.response import ModalOperator, StationLoads
from flutterbench.solvers.frequency.modal import ModalBasis
from flutterbench.wind import quasi_steady_derivatives

HERE = Path(__file__).resolve().parent.parent / "examples" / "iabse_step2a"
CASE = HERE / "case.toml"
DAMPING = {"damping_fit": "two-mode", "damping_modes": [1, 9]}
RMS_SPEEDS = [15.0, 30.0, 45.0, 60.0]
HALF_B = 31.0 / 2
MIDSPAN, QUARTER = 36, 26
#: the 12 modes stop at 0.40 Hz, below the certificate's 4 x f_T1: "not certified", warned
pytestmark = pytest.mark.filterwarnings("ignore:multimode. certificate not certified:RuntimeWarning")

QUOTED_FLUTTER = 69.8        # m/s, test_flutter, rel_tol 0.01
#: wawi's flutter speed on the same model with its test's signs, run here
#: (itflutter_cont_naive, dV = 5 m/s, its default tolerances), m/s
WAWI_FLUTTER = 69.8549
# test_in_wind_frequencies_and_damping: U -> (f9 Hz, zeta9, rel_tol)
QUOTED_MODE9 = {15.0: (0.274, 0.008, 0.1), 30.0: (0.267, 0.014, 0.1),
                45.0: (0.254, 0.019, 0.1), 60.0: (0.234, 0.015, 0.1),
                68.0: (0.220, 0.004, 0.15)}
#: wawi's own mode 9 (run_eig, freq_kind=True) on the same model, run here
WAWI_MODE9 = {15.0: (0.2742, 0.00815), 30.0: (0.2671, 0.01345), 45.0: (0.2548, 0.01919),
              60.0: (0.2347, 0.01576), 68.0: (0.2210, 0.00460)}

# test_RMS_response: (lateral, vertical, torsion x B/2) at midspan, then quarter span (m)
PUBLISHED_RMS = {15.0: (0.019, 0.058, 0.009, 0.015, 0.078, 0.006),
                 30.0: (0.128, 0.238, 0.051, 0.091, 0.296, 0.035),
                 45.0: (0.316, 0.508, 0.150, 0.225, 0.563, 0.103),
                 60.0: (0.557, 0.879, 0.417, 0.413, 0.880, 0.273)}
#: wawi's tolerances: 15 %, the quarter-span torsion 20 %
PUBLISHED_RTOL = np.array([0.15, 0.15, 0.15, 0.15, 0.15, 0.20])
#: wawi run here on the same model (its test_RMS_response with the Davenport admittance
#: assigned to the attribute wawi reads, AeroSection.admittance: the test's
#: ``Admittance`` is ignored, i.e. unity admittance); 3000 frequencies, 0.0001-4 rad/s
WAWI_RMS = {15.0: (0.022217, 0.061628, 0.010024, 0.016814, 0.082558, 0.007186),
            30.0: (0.120292, 0.248096, 0.054579, 0.089292, 0.305438, 0.039589),
            45.0: (0.303497, 0.508282, 0.153947, 0.224845, 0.590646, 0.111558),
            60.0: (0.546954, 0.893268, 0.420890, 0.415600, 0.943357, 0.285218)}
#: wawi's element matrices are consistent (its el_mat_generic), flutterbench's station
#: forces lumped on the same 71 nodes; wawi's load spectra are computed at 50 frequencies
#: and interpolated (the differences are at most 1.1 %, the quarter-span lateral RMS at 15 m/s)
WAWI_RTOL = 0.02
#: the one published value outside wawi's tolerance for both codes: the midspan lateral
#: RMS at 15 m/s (ours and wawi's 17 % above 0.019): held against wawi's only
KNOWN_APART = {(15.0, 0)}


@pytest.fixture(scope="module")
def buffeting():
    return fb.buffet(CASE, wind_speeds=RMS_SPEEDS + [75.0], **DAMPING)


@pytest.fixture(scope="module")
def flutter():
    return fb.solve(CASE, "multimode", wind_speeds=[15.0, 30.0, 45.0, 60.0, 68.0, 72.0],
                    **DAMPING)


def _rms(ds, U):
    out = []
    for st in (MIDSPAN, QUARTER):
        r = ds.rms_displacement.sel(wind_speed=U, station=st)
        out += list(r.sel(component=["lateral", "vertical", "torsional"]).values
                    * np.array([1.0, 1.0, HALF_B]))
    return np.array(out)


def _mode9(ds, U):
    return (float(ds.frequency.sel(wind_speed=U, mode=9)),
            float(ds.damping_ratio.sel(wind_speed=U, mode=9)))


def test_flutter_speed_against_the_published_and_wawi(flutter, buffeting):
    ucr = float(flutter.critical_wind_speed)
    assert int(flutter.critical_mode) == 9
    assert ucr == pytest.approx(QUOTED_FLUTTER, rel=0.01)
    assert ucr == pytest.approx(WAWI_FLUTTER, rel=1e-3)
    # the buffeting call's own flutter search on the same basis, and the speed above it
    assert float(buffeting.flutter_wind_speed) == pytest.approx(ucr, rel=1e-6)
    above = buffeting.sel(wind_speed=75.0)
    assert not bool(above.stable) and np.isnan(above.rms_displacement).all()


def test_full_order_needs_the_matrices():
    """A modal case has no K and M: full-order is refused, not approximated."""
    with pytest.raises(ValueError, match="stiffness and mass matrices"):
        fb.solve(CASE, "full-order", wind_speeds=[60.0])


@pytest.mark.parametrize("U", sorted(QUOTED_MODE9))
def test_mode9_in_wind_against_the_published(flutter, U):
    f, zeta, rtol = QUOTED_MODE9[U]
    got_f, got_zeta = _mode9(flutter, U)
    assert got_f == pytest.approx(f, rel=rtol)
    assert got_zeta == pytest.approx(zeta, rel=rtol)


@pytest.mark.parametrize("U", sorted(WAWI_MODE9))
def test_mode9_in_wind_against_wawi(flutter, U):
    """wawi's values printed to 4 digits; the damping ratio to 3e-4 (the Rayleigh fit's
    0.3 % of mode 9 is exact, but the lateral parts of mode 9 see other ratios)."""
    f, zeta = WAWI_MODE9[U]
    got_f, got_zeta = _mode9(flutter, U)
    assert got_f == pytest.approx(f, abs=1.5e-4)
    assert got_zeta == pytest.approx(zeta, abs=3e-4)


@pytest.mark.parametrize("U", RMS_SPEEDS)
def test_rms_against_the_published_benchmark(buffeting, U):
    got, want = _rms(buffeting, U), np.array(PUBLISHED_RMS[U])
    for j in range(6):
        if (U, j) in KNOWN_APART:
            assert got[j] / want[j] - 1 > PUBLISHED_RTOL[j]   # recorded, not hidden
            continue
        assert got[j] == pytest.approx(want[j], rel=PUBLISHED_RTOL[j]), (j, got, want)
    assert bool(buffeting.grid_converged.sel(wind_speed=U))


@pytest.mark.parametrize("U", RMS_SPEEDS)
def test_rms_against_wawi(buffeting, U):
    np.testing.assert_allclose(_rms(buffeting, U), WAWI_RMS[U], rtol=WAWI_RTOL)


def test_table_against_the_quasi_steady_limit_of_the_static_coefficients():
    """The derivative table and [static] in the same axes: the terms the BB3 set builds
    from the static coefficients (P1, P3, P5, H5, A5) equal flutterbench's quasi-steady
    ones at the top measured U/(fB) = 17, and the measured H1, H3, A1, A3 have their
    signs and are within 15 %.  A sign left unflipped in either file fails here."""
    case = get_case(CASE)
    static, _ = require_wind_tables(case)
    table = build_problem(case).aero.derivatives.as_dict(np.array(2 * np.pi / 17))
    qs = quasi_steady_derivatives(static, 31.0).as_dict(np.array(2 * np.pi / 17))
    for name in ("P1", "P3", "P5", "H5", "A5"):
        assert float(table[name]) == pytest.approx(float(qs[name]), rel=2e-3), name
    for name in ("H1", "H3", "A1", "A3"):
        assert float(table[name]) == pytest.approx(float(qs[name]), rel=0.15), name


# test_RS_spectra, 45 m/s: frequencies (Hz) and one-sided PSD per Hz (m^2/Hz)
SPECTRUM_F = np.array([0.086, 0.1, 0.123, 0.142, 0.151, 0.179, 0.2, 0.236, 0.247, 0.262,
                       0.278, 0.283, 0.3, 0.379])
PUBLISHED_PSD = {  # (station, component): (values at the first len() frequencies, rtol)
    (MIDSPAN, "vertical"): ([2.5816, 3.9291, 1.2792, 0.83683, 0.36548, 0.061153, 0.025616], 0.1),
    (MIDSPAN, "torsional"): ([9.7440e-03, 4.1529e-03, 1.1582e-02, 1.2131e-02, 1.2402e-02,
                              1.4801e-02, 2.0026e-02, 9.3995e-02, 3.5115e-01, 2.9514e-01,
                              3.1238e-02, 2.0048e-02, 6.3728e-03], 0.2),
    (QUARTER, "vertical"): ([5.7483, 2.3605, 0.70894, 0.49097, 0.21767, 0.039699, 0.017792], 0.1),
    (QUARTER, "torsional"): ([4.0150e-03, 3.5677e-03, 4.8657e-03, 5.4711e-03, 5.5522e-03,
                              6.1715e-03, 7.8843e-03, 3.2631e-02, 1.1894e-01, 1.0044e-01,
                              1.1859e-02, 8.1749e-03, 3.9972e-03, 1.5413e-02], 0.35)}


def test_response_spectra_at_45_m_s_against_the_published():
    """The PSD at exactly the published frequencies, from the response layer's pieces
    (station k of the file is row block k of T: h, p, alpha)."""
    case = get_case(CASE)
    problem = build_problem(case, **DAMPING)
    basis = ModalBasis(problem, None)
    static, wind = require_wind_tables(case)
    loads = StationLoads(problem.stations, static, wind, problem.air_density, problem.width)
    TPhi = np.asarray(problem.stations.T @ basis.Phi)
    H = np.linalg.inv(ModalOperator(basis).dynamic_stiffness(45.0, 2 * np.pi * SPECTRUM_F))
    Sqq = H @ loads.modal_spectra(45.0, SPECTRUM_F, TPhi) @ np.conj(np.swapaxes(H, 1, 2))
    S = ((TPhi[None] @ Sqq) * TPhi[None]).sum(-1).real
    for (station, comp), (want, rtol) in PUBLISHED_PSD.items():
        row = 3 * (station - 1) + (0 if comp == "vertical" else 2)
        got = S[:len(want), row] * (1.0 if comp == "vertical" else HALF_B**2)
        np.testing.assert_allclose(got, want, rtol=rtol, err_msg=f"{comp} PSD at {station}")


def _variant(where, negate=(), replace=None):
    """The case copied to ``where`` with some table columns negated and some lines of
    the case file replaced (``{old: new}``)."""
    where.mkdir()
    lines = (HERE / "bb3_derivatives.csv").read_text().splitlines()
    head = next(k for k, line in enumerate(lines) if line.startswith("U/fB"))
    names = lines[head].split(",")
    cols = [names.index(n) for n in negate]
    for k in range(head + 1, len(lines)):
        v = lines[k].split(",")
        for c in cols:
            v[c] = repr(-float(v[c]))
        lines[k] = ",".join(v)
    (where / "bb3_derivatives.csv").write_text("\n".join(lines) + "\n")
    text = CASE.read_text()
    for old, new in (replace or {}).items():
        assert old in text
        text = text.replace(old, new)
    for f in ("modes.csv", "shapes.csv", "stations.csv"):
        (where / f).write_text((HERE / f).read_text())
    (where / "case.toml").write_text(text)
    return where / "case.toml"


def test_planted_errors_are_caught(tmp_path):
    """(1) the pickle's signs left as they are (the pitch-coupled A1, A4, A5, A6, H2, H3,
    P2, P3 not negated): mode 9's damping falls out of the published tolerance (its
    lateral parts couple to the pitch through P2, P3, A5, A6); (2) the Davenport
    admittance dropped (unity): the RMS leaves the published tolerance."""
    raw = _variant(tmp_path / "raw", negate=("A1", "A4", "A5", "A6", "H2", "H3", "P2", "P3"))
    ds = fb.solve(raw, "multimode", wind_speeds=[45.0, 60.0], **DAMPING)
    misses = [abs(_mode9(ds, U)[1] / QUOTED_MODE9[U][1] - 1) > QUOTED_MODE9[U][2]
              for U in (45.0, 60.0)]
    assert all(misses)
    unity = _variant(tmp_path / "unity",
                     replace={'admittance = "davenport"': 'admittance = "unity"'})
    ds = fb.buffet(unity, wind_speeds=[45.0], **DAMPING)
    rel = _rms(ds, 45.0) / np.array(PUBLISHED_RMS[45.0]) - 1
    assert np.any(np.abs(rel) > PUBLISHED_RTOL)
