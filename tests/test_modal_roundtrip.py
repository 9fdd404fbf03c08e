"""Issue 21, item 3: a safe modal round trip.

``flutterbench export CASE --format modal`` writes by default every natural
mode the flutter band and the certificate need, and the first mode above the
certificate's limit where they stop below it; re-imported, the model gives the case's own critical
speed (multimode, default modes, on both) and the same certificate.  A model
whose modes stop short of what the certificate needs is "not certified"
with a warning, never "passed" (:mod:`flutterbench.solvers.coverage`).  The
re-imported modes' labels and energy shares equal the original's.
"""
import warnings

import numpy as np
import pytest

from flutterbench.band import CERTIFICATE_FACTOR
from flutterbench.cases import build_problem, get_case
from flutterbench.cases.imported.export import export_case
from flutterbench.cli import main
from flutterbench.solvers import coverage, get_solver
from flutterbench.solvers.certificate import certificate_modes

DECK = {"V", "L", "T", "LS"}
CASES = ["case1", "humen", pytest.param("dongting", marks=pytest.mark.slow)]


@pytest.fixture(scope="module", params=CASES)
def round_trip(request, tmp_path_factory):
    """(name, original problem, re-imported problem, case.toml path) of a default export."""
    name = request.param
    out = tmp_path_factory.mktemp(f"modal-{name}")
    assert main(["export", name, "--format", "modal", "-o", str(out)]) == 0
    return name, build_problem(name), build_problem(out / "case.toml"), out / "case.toml"


def _same_modes(a, b):
    """Labels, energy shares, deck fractions and symmetry of two mode sets, mode by mode
    (an imported model has no element groups: 'cable', 'tower' read 'other')."""
    assert b.n_modes == a.n_modes
    # the higher modes come from another eigen-solve than the band's (export and
    # certificate both): equal to the eigen-solver's accuracy, not to round-off
    np.testing.assert_allclose(b.frequencies, a.frequencies, rtol=1e-10)
    for k, (x, y) in enumerate(zip(a.labels, b.labels)):
        assert y == (x if x.split("-")[-1] in DECK else "other"), (k + 1, x, y)
    np.testing.assert_allclose(b.energy_share, a.energy_share, rtol=0, atol=1e-9)
    np.testing.assert_allclose(b.deck_fraction, a.deck_fraction, rtol=0, atol=1e-9)
    deck = a.deck_fraction > 1e-6                 # the sign of a deck mode's symmetry
    np.testing.assert_array_equal(np.sign(b.symmetry[deck]), np.sign(a.symmetry[deck]))


def test_labels_and_energy_shares_round_trip(round_trip):
    """Every mode of the band, and of the certificate's basis: the exported station
    masses are the model's (each component: a tower holds uz but not ux), and a
    mode that does not move the deck has no shares (not round-off's)."""
    _, original, imported, _ = round_trip
    _same_modes(original.modes, imported.modes)
    n = original.modes.n_modes
    _same_modes(certificate_modes(original, n)[0], certificate_modes(imported, n)[0])


def test_written_modes_and_their_rule(round_trip):
    """The band, the certificate's basis and (if that stops below its limit) the
    first mode above the limit are written, and case.toml says which and why."""
    name, original, imported, path = round_trip
    band = original.band
    assert imported.band.n_modes == band.n_modes
    assert imported.band.torsion_mode == band.torsion_mode
    basis = certificate_modes(original, band.n_modes)[0]
    f_cut = CERTIFICATE_FACTOR * band.torsion_frequency
    written = imported.system.n_dofs
    assert written == basis.n_modes + (basis.frequencies[-1] < f_cut)
    top = imported.system.omega[-1] / (2 * np.pi)
    assert top >= max(f_cut, basis.frequencies[-1]) * (1 - 1e-12)
    text = path.read_text()
    assert f"natural modes 1..{written}" in text
    assert band.rule in text and f"f_T1: mode {band.torsion_mode}" in text
    assert f"{CERTIFICATE_FACTOR:g} x f_T1" in text
    assert coverage.shortfall(imported, band.n_modes) is None


def test_critical_speed_and_certificate_round_trip(round_trip):
    """multimode with its default modes (the band) on the case and on its
    re-import: the same critical speed and frequency (1e-6), the same certificate."""
    _, original, imported, _ = round_trip
    mm = get_solver("multimode")
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)      # nothing to warn about
        a = mm.run(original, critical_only=True)
        b = mm.run(imported, critical_only=True)
    assert a.attrs["status"] == b.attrs["status"] == "flutter"
    for k in ("critical_wind_speed", "critical_frequency"):
        np.testing.assert_allclose(float(b[k]), float(a[k]), rtol=1e-6)
    assert b.attrs["modes_selected"] == a.attrs["modes_selected"]
    assert a.attrs["certificate_status"] == b.attrs["certificate_status"] == "passed"
    assert b.attrs["certificate_basis"] == a.attrs["certificate_basis"]
    np.testing.assert_allclose(b.attrs["certificate_lowest_wind_speed"],
                               a.attrs["certificate_lowest_wind_speed"], rtol=1e-6)


def _solve_warned(problem, **options):
    with pytest.warns(RuntimeWarning, match="certificate not certified") as rec:
        ds = get_solver("multimode").run(problem, **options)
    return ds, [str(w.message) for w in rec]


@pytest.mark.parametrize("n, need", [
    (5, "the check needs modes up to 2.01"),     # below 4 f_T1 = 2.011 Hz
    (9, "the check needs at least 14 modes"),    # past the limit, too few for 9 used
])
def test_truncated_export_is_not_certified(tmp_path, n, need):
    """case 1 (T1 is mode 2) exported with an explicit small mode count."""
    path = export_case(get_case("case1"), tmp_path, "modal", n)
    assert "given (n_modes)" in path.read_text()
    ds, msgs = _solve_warned(build_problem(path), critical_only=True)
    assert ds.attrs["status"] == "flutter"
    assert ds.attrs["certificate_status"] == "not certified"
    out = ds.attrs["certificate_outcome"]
    assert out.startswith(f"not certified: the model holds {n} modes up to ")
    assert need in out and "passed" not in out
    assert any(need in m for m in msgs)
    assert ds.attrs["certificate_basis"].startswith(f"{n} natural modes, every mode the model "
                                                    f"holds (the check needs: ")


def test_export_without_the_torsional_mode_is_not_certified(tmp_path):
    """humen's first torsional deck mode is mode 12: ten modes cannot be certified
    (the issue's 121.87 m/s "passed")."""
    assert main(["export", "humen", "--format", "modal", "-n", "10", "-o", str(tmp_path)]) == 0
    ds, _ = _solve_warned(build_problem(tmp_path / "case.toml"), critical_only=True)
    assert ds.attrs["certificate_status"] == "not certified"
    assert ds.attrs["certificate_outcome"].startswith(
        "not certified: the model holds 10 modes up to 0.3388")
    assert "none of the model's modes is one" in ds.attrs["certificate_outcome"]


def test_a_physical_model_clipped_at_the_mode_limit(monkeypatch):
    """A frame's certificate basis stopped by the largest number of modes
    computed (MAX_MODES, here as if it were 6) below the limit is not certified
    either."""
    import flutterbench.problem as fp
    from flutterbench.band import modes_up_to
    problem = build_problem("case1")
    assert coverage.shortfall(problem, problem.modes.n_modes) is None
    monkeypatch.setattr(coverage, "MAX_MODES", 6)
    monkeypatch.setattr(fp, "modes_up_to", lambda s, f, n: modes_up_to(s, f, n, limit=6))
    problem = build_problem("case1", n_modes=4)
    ds, _ = _solve_warned(problem, critical_only=True)
    assert ds.attrs["certificate_status"] == "not certified"
    assert "the modes computed stop at the limit of 6" in ds.attrs["certificate_outcome"]


def test_export_options_are_checked(tmp_path):
    with pytest.raises(ValueError, match="n_modes is for format 'modal'"):
        export_case(get_case("case1"), tmp_path, "matrix-market", 5)
    with pytest.raises(ValueError, match="n_modes must be a positive integer"):
        export_case(get_case("case1"), tmp_path, "modal", 0)
    assert main(["export", "case1", "-n", "5", "-o", str(tmp_path)]) == 2


def test_a_mode_that_does_not_move_the_deck_has_no_shares():
    """Humen's mode 8 (a main-cable mode) has 5e-27 of its kinetic energy in the
    deck: round-off, whose split into shares changed with the number of modes
    computed (0.15/0.68/0.17 with 10, 0.26/0.66/0.08 with 31); it has none, and
    two-mode does not take it for a vertical deck mode."""
    from flutterbench.structure import natural_modes
    problem = build_problem("humen")
    for modes in (problem.modes, natural_modes(problem.system, 10)):
        assert modes.deck_fraction[7] < 1e-12 and modes.labels[7] == "cable"
        np.testing.assert_array_equal(modes.energy_share[7], 0.0)
    assert problem.modes.deck_fraction[11] > 0.5 and problem.modes.energy_share[11, 2] > 0.99
    with pytest.raises(ValueError, match="mode 8 \\(cable\\) is not a vertical deck mode"):
        get_solver("two-mode").run(problem, modes=(8, 12), certify=False)
