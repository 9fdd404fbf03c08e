"""Harness parts of the two cable-supported bridges, in quick mode."""
import csv

import numpy as np
import pytest

from flutterbench.aero import TabulatedDerivatives, write_derivative_table
from flutterbench.harness.reproduce import PARTS, reproduce
from flutterbench.harness.table import STATUSES
from flutterbench.results import load_result

PARTS_HERE = ["table3", "dongting_text", "humen_text", "table4"]
UR = np.geomspace(0.2, 300.0, 400)          # U/(fB) samples of the stand-in tables


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("bridges")
    tables, failures = reproduce(out, only=PARTS_HERE, quick=True, progress=False,
                                 stream=None)
    return out, {t.key: t for t in tables}, failures


def _csv_rows(out, key):
    return list(csv.DictReader(open(out / "tables" / f"{key}.csv")))


def test_parts_are_registered():
    from flutterbench.harness import reproduce as rp
    rp._load_parts()
    assert set(PARTS_HERE) <= set(PARTS)


@pytest.mark.slow
def test_files_and_statuses(run):
    out, tables, failures = run
    assert not failures
    assert set(tables) == set(PARTS_HERE)
    for key, t in tables.items():
        rows = _csv_rows(out, key)
        assert [r["status"] for r in rows] == [r.status for r in t.rows]
        assert all(r["status"] in STATUSES for r in rows)
        assert (out / "tables" / f"{key}.md").read_text().count("\n|") >= len(t.rows)
    for fig in ("fig18_dongting_eigenvalues", "fig19_dongting_rayleigh_fit",
                "fig22_humen_eigenvalues_theodorsen", "fig23_humen_eigenvalues_0deg",
                "fig24_humen_eigenvalues_3deg"):
        assert (out / "figures" / f"{fig}.png").stat().st_size > 10_000, fig
    report = (out / "REPORT.md").read_text()
    assert "Table 3" in report and "Table 4" in report
    assert not list(out.rglob("*.part*"))


#: saved result -> (table, row item, solver, modal damping ratio of its problem)
SAVED = {
    "humen_theodorsen_undamped_full-order":
        ("humen_text", "Present procedure (full-order), no damping", "full-order", 0.0),
    "humen_theodorsen_damped_multimode":
        ("humen_text", "M-S method (multimode), 0.5 % damping", "multimode", 0.005),
    "humen_table4_3deg_full-order": ("table4", "Present procedure, 3 deg", "full-order", 0.005),
    "dongting_undamped_full-order":
        ("dongting_text", "Present procedure (full-order), no damping", "full-order", 0.0),
    "dongting_damped_multimode":
        ("dongting_text", "M-S method (multimode), 0.5 % damping", "multimode", 0.005),
}


@pytest.mark.slow
def test_saved_results_are_the_ones_the_tables_report(run):
    """Each file in results/ is the result its table row was computed from:
    the solver and damping its name says, the row's critical speed and
    frequency, and the solver's own content (full-order: the Eq. (15)
    correlation of its tracked mode; multimode: every mode of its modal
    basis, 1 to n, at every speed)."""
    out, tables, _ = run
    for name, (key, item, solver, ratio) in SAVED.items():
        ds = load_result(out / "results" / f"{name}.nc")
        assert ds.attrs["solver"] == solver, name
        assert ds.attrs["problem_damping_ratio"] == ratio, name
        row = {r.quantity: r.ours for r in tables[key].rows if r.item == item}
        assert float(ds.critical_wind_speed) == pytest.approx(row["flutter speed"], rel=1e-12)
        assert float(ds.critical_frequency) == pytest.approx(row["flutter frequency"], rel=1e-12)
        if solver == "full-order":
            assert np.isfinite(ds.correlation.values).all(), name
        else:
            n = ds.sizes["mode"]
            assert n >= 10 and list(ds.mode.values) == list(range(1, n + 1)), name
            # the per-speed table is the p-k one: finite wherever a point converged,
            # NaN with its reason elsewhere (a quick run's coarse grid leaves a few)
            ok = ds.point_status.values == "ok"
            assert ok.mean() > 0.9, (name, ok.mean())
            assert np.isfinite(ds.eigenvalue.values[ok]).all(), name
            assert np.isnan(ds.frequency.values[~ok]).all(), name


@pytest.mark.slow
def test_table3_reproduced_mode_by_mode(run):
    t = run[1]["table3"]
    assert len(t.rows) == 20 and t.statuses() == {"reproduced"}


@pytest.mark.slow
def test_stand_in_rows_name_the_stand_in(run):
    _, tables, _ = run
    dt = tables["dongting_text"]
    assert dt.statuses() == {"stand-in data"}
    assert all("Theodorsen" in r.stand_in for r in dt.rows)
    t4 = tables["table4"]
    for r in t4.rows:
        if r.item.startswith("Wind tunnel"):
            assert r.status == "not run" and r.ours is None
        else:
            assert r.status == "stand-in data" and "Theodorsen" in r.stand_in
            assert np.isfinite(r.ours)
    speeds = {r.item: r.ours for r in t4.rows if r.quantity == "flutter speed"}
    assert speeds["Present procedure, 0 deg"] == speeds["Present procedure, 3 deg"]


@pytest.mark.slow
def test_humen_text_rows_compare_with_a_tolerance(run):
    t = run[1]["humen_text"]
    assert t.statuses() <= {"reproduced", "differs"}
    for r in t.rows:
        assert r.tolerance == 0.05 and np.isfinite(r.ours)
        if r.status == "differs":
            assert "differs:" in r.cells()[-1]
    assert any("correlation" in n for n in t.notes)


def _theodorsen_table(path, names):
    return write_derivative_table(path, TabulatedDerivatives.sample("theodorsen", UR), UR,
                                  names=names)


@pytest.mark.slow
def test_humen_measured_derivatives_override_one_angle(run, tmp_path):
    """A table with A2*, A3*, H1* only (here: Theodorsen's, sampled) for 0 deg:
    those rows leave the stand-in status and match the stand-in's numbers; the
    +3 deg rows keep the stand-in."""
    _, tables, _ = run
    path = _theodorsen_table(tmp_path / "humen_0deg.csv", ["A2", "A3", "H1"])
    got, failures = reproduce(tmp_path / "out", only=["table4"], quick=True, progress=False,
                              stream=None, derivative_overrides={"humen@0": str(path)})
    assert not failures
    t = got[0]
    before = {(r.item, r.quantity): r.ours for r in tables["table4"].rows}
    for r in t.rows:
        if r.item.startswith("Wind tunnel"):
            continue
        if "0 deg" in r.item:
            assert r.status in ("reproduced", "differs") and not r.stand_in
            assert r.ours == pytest.approx(before[(r.item, r.quantity)], rel=2e-3)
        else:
            assert r.status == "stand-in data"
    assert any("H1, A2, A3 from" in n for n in t.notes)


@pytest.mark.slow
def test_dongting_measured_derivatives_override(run, tmp_path):
    _, tables, _ = run
    path = _theodorsen_table(tmp_path / "dongting.csv",
                             ["H1", "H2", "H3", "H4", "A1", "A2", "A3", "A4"])
    got, failures = reproduce(tmp_path / "out", only=["dongting_text"], quick=True,
                              progress=False, stream=None,
                              derivative_overrides={"dongting": str(path)})
    assert not failures
    t = got[0]
    assert "stand-in data" not in t.statuses()
    before = {(r.item, r.quantity): r.ours for r in tables["dongting_text"].rows}
    for r in t.rows:
        assert r.ours == pytest.approx(before[(r.item, r.quantity)], rel=2e-3, nan_ok=True)
