"""The reproduction harness on a reduced configuration."""
import csv

import pytest

from flutterbench.cli import main
from flutterbench.harness.reference import load_reference
from flutterbench.harness.reproduce import reproduce
from flutterbench.harness.table import STATUSES, Row
from flutterbench.results import load_result


def test_reference_results_have_sources():
    ref = load_reference()
    for key in ("table1", "table2", "table3", "table4"):
        assert ref[key]["where"] and ref[key]["units"]
    assert {r["id"] for r in ref["text"]["result"]} >= {
        "dongting-undamped", "dongting-damped", "humen-theodorsen-undamped",
        "humen-theodorsen-damped"}


def test_row_status():
    assert Row("a", "f", "Hz", 1.0, 1.0004, 5e-4).status == "reproduced"
    assert Row("a", "f", "Hz", 1.0, 1.01, 5e-4).status == "differs"
    assert Row("a", "s", "", "S-V", "S-V").status == "reproduced"
    assert Row("a", "s", "", "S-V", "A-V").status == "differs"
    assert Row("a", "f", "Hz", 1.0, 1.0, 0.1, stand_in="Theodorsen").status == "stand-in data"
    with pytest.raises(ValueError):
        Row("a", "f", "Hz", 1.0, 1.0, status="bogus")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep")
    tables, failures = reproduce(out, only=["table1", "table2"], quick=True, progress=False,
                                 stream=None)
    return out, tables, failures


@pytest.mark.slow
def test_reproduce_writes_tables_results_figures(run):
    out, tables, failures = run
    assert not failures
    assert {t.key for t in tables} == {"table1", "table2"}
    for t in tables:
        rows = list(csv.DictReader(open(out / "tables" / f"{t.key}.csv")))
        assert len(rows) == len(t.rows)
        assert all(r["status"] in STATUSES for r in rows)
        assert [r["status"] for r in rows] == [r.status for r in t.rows]
        assert (out / "tables" / f"{t.key}.md").read_text().count("\n|") >= len(t.rows)
    t1 = next(t for t in tables if t.key == "table1")
    assert all(r.status == "reproduced" for r in t1.rows)
    ds = load_result(out / "results" / "case1_full-order.nc")
    assert ds.attrs["status"] == "flutter"
    for name in ("fig07_case1_eigenvalues", "fig09_time_history_critical",
                 "fig11_time_history_140"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 10_000
    assert "Table 2" in (out / "REPORT.md").read_text()
    assert not list(out.rglob("*.part*"))


@pytest.mark.slow
def test_table2_rows_present(run):
    _, tables, _ = run
    t2 = next(t for t in tables if t.key == "table2")
    methods = {r.item for r in t2.rows}
    ref = load_reference()["table2"]["method"]
    assert set(ref) <= methods
    assert all(r.status != "not run" for r in t2.rows)  # the time-domain row ran
    speeds = [float(r.ours) for r in t2.rows if r.quantity == "flutter speed"]
    assert max(speeds) / min(speeds) - 1 < 1e-3  # our methods agree


def test_cli_reproduce_unknown_part(capsys, tmp_path):
    assert main(["reproduce", "--out", str(tmp_path), "--only", "table9"]) == 2
    assert "unknown part" in capsys.readouterr().err
