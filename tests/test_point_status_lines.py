"""The points without a converged oscillatory eigenvalue, as the summary and
``solve`` report them: grouped by status and mode, an overdamped branch (a
physical outcome) a note, a point that did not converge a warning.

Reference: the result's own ``point_status`` table (planted statuses on a
small result; case 1's first vertical mode, which loses its oscillation above
its coupled flutter)."""
import numpy as np

from flutterbench.cli import main
from flutterbench.results.schema import make_result, summary


def planted():
    U = np.array([0.0, 10.0, 20.0, 30.0])
    lam = np.full((4, 2), -0.01 + 1.0j)
    st = np.array([["ok", "ok"], ["ok", "not converged"], ["overdamped", "ok"],
                   ["overdamped", "not converged"]], dtype=object)
    return make_result(solver="test", wind_speed=U, modes=[1, 2], labels=["S-V", "S-T"],
                       natural_frequency=[0.2, 0.5], eigenvalue=lam, width=20.0,
                       converged=st != "not converged", point_status=st)


def test_summary_groups_the_points_by_status_and_mode():
    rows = summary(planted())["points_not_ok"]
    assert rows == [
        {"status": "overdamped", "mode": 1, "label": "S-V", "count": 2, "from_speed": 20.0,
         "to_speed": 30.0},
        {"status": "not converged", "mode": 2, "label": "S-T", "count": 2, "from_speed": 10.0,
         "to_speed": 30.0}]


def test_solve_reports_an_overdamped_branch_as_a_note(capsys, tmp_path):
    out = tmp_path / "r.nc"
    assert main(["solve", "case1", "--solver", "full-order", "--speeds", "0:200:20",
                 "--no-progress", "--no-certificate", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    import xarray as xr
    with xr.open_dataset(out) as ds:
        st = np.asarray(ds.point_status.values, dtype=str)
        U = ds.wind_speed.values
        j = int(np.flatnonzero((st == "overdamped").any(axis=0))[0])
        at = np.flatnonzero(st[:, j] == "overdamped")
        k = int(ds.mode.values[j])
    assert f"note: {len(at)} (speed, mode) points overdamped" in text
    assert f"mode {k} (S-V) at {len(at)} speeds from {U[at[0]]:g} to {U[at[-1]]:g} m/s" in text
    assert "no converged solution" not in text
