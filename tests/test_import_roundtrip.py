"""Issue 17, item 5: export then import gives the same model.

``flutterbench export CASE --format matrix-market`` and ``--format modal``
write files and a case.toml that imports them (:mod:`flutterbench.cases.imported`).
The imported frame is a :class:`~flutterbench.structure.MatrixSystem` with one
6-DOF node per station (T = selection); the modal one a
:class:`~flutterbench.structure.ModalSystem` whose stations read the mode shapes.
"""
import numpy as np
import pytest

from flutterbench.cases import build_problem, get_case
from flutterbench.cli import main
from flutterbench.solvers import get_solver

RUNS = {"case1": (10, np.arange(0, 181, 10.0)), "dongting": (10, np.arange(0, 401, 20.0)),
        "humen": (15, np.arange(0, 121, 10.0))}


def _crit(ds):
    assert ds.attrs["status"] == "flutter"
    return np.array([float(ds.critical_wind_speed), float(ds.critical_frequency)])


@pytest.fixture(scope="module", params=sorted(RUNS))
def exported(request, tmp_path_factory):
    name = request.param
    n, U = RUNS[name]
    out = tmp_path_factory.mktemp(name)
    assert main(["export", name, "-o", str(out / "mm")]) == 0
    assert main(["export", name, "--format", "modal", "-n", str(n), "-o", str(out / "modal")]) == 0
    original = build_problem(name, n_modes=n)
    matrices = build_problem(out / "mm" / "case.toml", n_modes=n)
    modal = build_problem(out / "modal" / "case.toml", n_modes=n)
    return name, n, U, original, matrices, modal


def test_imported_models_are_imported(exported):
    _, _, _, original, matrices, modal = exported
    assert matrices.system.mass_kind == "imported" and matrices.physical
    assert modal.system.mass_kind == "modal" and not modal.physical
    assert matrices.system.n_dofs == original.system.n_dofs


def test_natural_frequencies_round_trip(exported):
    _, _, _, original, matrices, modal = exported
    f0 = original.modes.frequencies
    np.testing.assert_allclose(matrices.modes.frequencies, f0, rtol=1e-10, atol=0)
    np.testing.assert_allclose(modal.modes.frequencies, f0, rtol=1e-10, atol=0)


def test_full_order_and_multimode_round_trip(exported):
    _, n, U, original, matrices, modal = exported
    fo = get_solver("full-order")
    c0 = _crit(fo.run(original, wind_speeds=U, modes=n, critical_only=True))
    c1 = _crit(fo.run(matrices, wind_speeds=U, modes=n, critical_only=True))
    np.testing.assert_allclose(c1, c0, rtol=1e-8)
    mm = get_solver("multimode")
    m0 = _crit(mm.run(original, wind_speeds=U, modes=n))
    np.testing.assert_allclose(_crit(mm.run(matrices, wind_speeds=U, modes=n)), m0, rtol=1e-8)
    np.testing.assert_allclose(_crit(mm.run(modal, wind_speeds=U, modes=n)), m0, rtol=1e-8)


def test_two_mode_and_labels_round_trip(exported):
    """Deck labels survive (an imported model has no element groups: a mode
    mostly off the deck is 'other' instead of e.g. 'cable')."""
    _, _, U, original, matrices, modal = exported
    deck = {"V", "L", "T", "LS"}
    for p in (matrices, modal):
        for a, b in zip(original.modes.labels, p.modes.labels):
            assert a == b if a.split("-")[-1] in deck else b == "other", (a, b)
    tm = get_solver("two-mode")
    t0 = tm.run(original, wind_speeds=U)
    for p in (matrices, modal):
        t1 = tm.run(p, wind_speeds=U)
        assert t1.attrs["status"] == t0.attrs["status"]
        if t0.attrs["status"] == "flutter":
            np.testing.assert_allclose(_crit(t1), _crit(t0), rtol=1e-8)


def test_reexport_of_an_import(tmp_path):
    assert main(["export", "case1", "-o", str(tmp_path / "a")]) == 0
    assert main(["export", str(tmp_path / "a" / "case.toml"), "-o", str(tmp_path / "b")]) == 0
    a = get_case(tmp_path / "a" / "case.toml").system
    b = get_case(tmp_path / "b" / "case.toml").system
    assert (a.K != b.K).nnz == 0 and (a.M != b.M).nnz == 0
    np.testing.assert_array_equal(a.deck.tributary, b.deck.tributary)


def test_time_domain_on_an_imported_model(tmp_path):
    """The time-domain check reads its mid-span motion from the stations: the
    same result on case 1 and on its import."""
    assert main(["export", "case1", "-o", str(tmp_path)]) == 0
    td = get_solver("time-domain")
    U = np.arange(120.0, 150.0, 10.0)
    r0 = td.run(build_problem("case1"), wind_speeds=U, modes=[2])
    r1 = td.run(build_problem(tmp_path / "case.toml"), wind_speeds=U, modes=[2])
    np.testing.assert_allclose(_crit(r1), _crit(r0), rtol=1e-8)
    assert r1.attrs["midspan_node"] == r0.attrs["midspan_node"] == 15
