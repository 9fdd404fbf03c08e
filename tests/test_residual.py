"""Issue 23, item 1: multimode with the static residual correction.

Reference: ``full-order --critical-only`` on the same problem (every DOF).
Where natural modes alone are more than 1e-6 off, ``residual='static'``
must be at least 4x closer; elsewhere never worse than max(their error,
1e-7).  Measured (critical speed, relative): humen 9.5e-6 -> 3.2e-8 (12
vectors), the ANSYS solid beam 7.7e-5 -> 2.6e-6 (6), dongting 1.1e-4 ->
1.1e-6 (19), case 1 6e-13 unchanged.
"""
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from flutterbench.cases import build_problem
from flutterbench.solvers import get_solver
from flutterbench.solvers.frequency.modal import ModalBasis
from flutterbench.solvers.frequency.residual import residual_vectors

from strategies import decks


def errors(problem, **kw):
    """Relative critical-speed errors of multimode without and with the
    correction against full-order, and the corrected result."""
    opts = dict(critical_only=True, certify=False, **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        Uf = float(get_solver("full-order").run(problem, **opts).critical_wind_speed)
        a = get_solver("multimode").run(problem, **opts)
        b = get_solver("multimode").run(problem, residual="static", **opts)
    return (abs(float(a.critical_wind_speed) / Uf - 1),
            abs(float(b.critical_wind_speed) / Uf - 1), b)


def check_acceptance(none, static):
    """The issue's rule: 4x closer where natural modes are > 1e-6 off, else
    never worse than max(their error, 1e-7)."""
    if none > 1e-6:
        assert static <= none / 4, (none, static)
    else:
        assert static <= max(none, 1e-7), (none, static)


@pytest.fixture(scope="module")
def humen():
    return build_problem("humen")


def test_humen_four_times_closer(humen):
    none, static, ds = errors(humen)
    assert none > 1e-6                          # the band's truncation: about 9.5e-6
    check_acceptance(none, static)
    assert 0 < ds.attrs["residual_vectors"] < 3 * humen.modes.n_modes
    assert ds.attrs["residual_estimate"] > ds.attrs["residual_estimate_after"] >= 0


def test_humen_result_keeps_natural_modes_labels_and_speeds(humen):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        a = get_solver("multimode").run(humen, certify=False)
        b = get_solver("multimode").run(humen, certify=False, residual="static")
    np.testing.assert_array_equal(a.wind_speed.values, b.wind_speed.values)
    assert list(a.mode_label.values) == list(b.mode_label.values)
    assert a.sizes["mode"] == b.sizes["mode"] == humen.modes.n_modes
    for k in ("estimate_selberg", "estimate_van_der_put", "modes_selected"):
        assert a.attrs[k] == b.attrs[k]
    assert "residual_vectors" not in a.attrs and b.attrs["residual_vectors"] > 0


def test_humen_table_nearer_full_order_than_many_more_natural_modes():
    """The per-speed (p-k) table of the 31-mode band with the correction is
    nearer the full-order table (every DOF, the same tracked modes) than the
    band alone, by more than 4x, and nearer than 100 natural modes (measured
    at 0, 70, 100, 120 m/s, summed absolute frequency errors: band 6.4e-3 Hz,
    corrected 1.5e-4 Hz, 100 natural modes 2.0e-3 Hz: natural modes converge
    slowly)."""
    U = np.array([0.0, 70.0, 100.0, 120.0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        p = build_problem("humen", n_modes=100)
        n = build_problem("humen").modes.n_modes         # the band: 31 modes
        opts = dict(certify=False, wind_speeds=U)
        a = get_solver("multimode").run(p, modes=n, **opts)
        b = get_solver("multimode").run(p, modes=n, residual="static", **opts)
        c = get_solver("multimode").run(p, modes=100, **opts)
        d = get_solver("full-order").run(p, modes=n, **opts)
    fa, fb, fd = a.frequency.values, b.frequency.values, d.frequency.values
    fc = c.frequency.values[:, :n]
    ok = np.isfinite(fa) & np.isfinite(fb) & np.isfinite(fc) & np.isfinite(fd)
    assert ok.mean() > 0.9
    ea, eb, ec = (np.abs(f - fd)[ok].sum() for f in (fa, fb, fc))
    assert eb < ea / 4, (ea, eb)
    assert eb < ec, (eb, ec)


def test_study_residual_dimension(tmp_path):
    """A study's [grid] residual: multimode solves each value, full-order
    (no residual option) once; the modes-convergence rows carry it."""
    import xarray as xr
    from flutterbench.cli import main
    from flutterbench.studies.builtin.modes_convergence import convergence_rows, summary
    f = tmp_path / "s.toml"
    f.write_text('name = "s"\nsolvers = ["multimode", "full-order"]\nspeeds = "0:200:20"\n'
                 'n_modes = 6\n[grid]\ncase = ["case1"]\nmodes = [2, 6]\n'
                 'residual = ["none", "static"]\n[options.multimode]\ncertify = false\n'
                 '[options.full-order]\nmodes = 2\n')
    assert main(["study", str(f), "-o", str(tmp_path / "s.nc"), "--no-progress"]) == 0
    ds = xr.load_dataset(tmp_path / "s.nc")
    assert list(ds["residual"].values) == ["none", "static"]
    assert ds.attrs["n_points"] == 5                  # 4 multimode + 1 full-order
    rows = convergence_rows(ds)
    assert {(r["residual"], r["modes"]) for r in rows} == {
        ("none", 2), ("none", 6), ("static", 2), ("static", 6)}
    assert all(abs(r["relative_error"]) < 1e-9 for r in rows)
    assert summary(ds)["case1"]["modes_needed_static"] == 2
    f.write_text(f.read_text().replace('"static"]', '"dynamic"]'))
    assert main(["study", str(f), "-o", str(tmp_path / "t.nc")]) == 2


def test_residual_vectors_orthogonal_to_the_natural_modes(humen):
    p = humen
    res = residual_vectors(p, p.modes.shapes, p.modes.omega, 150.0)
    R, Phi, M, K = res.shapes, p.modes.shapes, p.system.M, p.system.K
    scale = np.abs(R).max() * np.abs(Phi).max() * abs(M).max() * R.shape[0]
    assert np.abs(Phi.T @ (M @ R)).max() < 1e-10 * scale
    np.testing.assert_allclose(R.T @ (M @ R), np.eye(res.n_vectors), atol=1e-9)
    KR = R.T @ (K @ R)
    np.testing.assert_allclose(np.diag(KR), res.omega**2, rtol=1e-9)
    assert np.abs(KR - np.diag(np.diag(KR))).max() < 1e-8 * res.omega.max()**2
    assert res.omega.min() > p.modes.omega.max()       # above the band (left-out modes)
    b = ModalBasis(p, residual=res)
    assert b.m == p.modes.n_modes + res.n_vectors and b.n_natural == p.modes.n_modes


def test_ansys_solid_beam_four_times_closer(tmp_path):
    pytest.importorskip("ansys.mapdl.reader")
    from test_import_ansys import cantilever_toml
    p = build_problem(cantilever_toml(tmp_path), n_modes=10)
    none, static, _ = errors(p, wind_speeds=np.linspace(0.0, 9e4, 10), modes=10)
    assert none > 1e-6                          # about 7.7e-5
    check_acceptance(none, static)


def test_case1_not_worse():
    p = build_problem("case1")
    none, static, _ = errors(p)
    check_acceptance(none, static)


@pytest.mark.slow
def test_dongting_four_times_closer():
    p = build_problem("dongting")
    none, static, _ = errors(p)
    assert none > 1e-6                          # about 1.1e-4
    check_acceptance(none, static)


@given(spec=st.sampled_from(["clamped", "clamped-pinned"]).flatmap(
           lambda s: decks(supports=s)),
       elements=st.integers(40, 80), n=st.integers(3, 6))
def test_random_refined_decks(spec, elements, n):
    """Random uniform decks of 40-80 elements on a few (3-6) natural modes.
    Clamped ends couple the harmonics, so the truncation shows (measured
    1.8e-4 to 2.5e-3, corrected 2e-8 to 5e-7); on simply supported decks the
    harmonics decouple and both are exact to 1e-11."""
    p = build_problem(spec.case(elements), n_modes=n)
    U = spec.wind_speeds(n=5, top=3.0)
    try:
        none, static, _ = errors(p, wind_speeds=U)
    except ValueError:          # no flutter in the range for one of them: nothing to compare
        return
    if np.isfinite(none):
        check_acceptance(none, static)


def test_modal_model_says_the_correction_needs_the_matrices(tmp_path):
    from flutterbench.cases import get_case
    from flutterbench.cases.imported.export import export_case
    modal = get_case(export_case(get_case("case1"), tmp_path / "modal", "modal", 6))
    p = build_problem(modal, n_modes=6)
    assert not p.physical
    with pytest.raises(ValueError, match="residual='static' needs the physical stiffness"):
        get_solver("multimode").run(p, residual="static")


def test_bad_residual_option_names_the_choices():
    p = build_problem("case1", n_modes=4)
    with pytest.raises(ValueError, match="residual must be one of none, static"):
        get_solver("multimode").run(p, residual="dynamic")


def test_cli_residual(capsys):
    from flutterbench.cli import main
    assert main(["solve", "case1", "--solver", "multimode", "--residual", "static",
                 "--critical-only", "--no-certificate", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "residual correction:" in out and "static vectors added" in out
    assert main(["solve", "case1", "--residual", "static"]) == 2
    assert "--residual: solver 'full-order' has no residual option" in capsys.readouterr().err
