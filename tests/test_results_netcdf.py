"""netCDF round trip of a result's flag variables (booleans).

The full round trip of every solver's result is in
:mod:`test_solver_interface`; this is the encoding detail that the
property suite found: boolean variables came back from netCDF with the
encoding marker ``flutterbench_dtype`` still among their attributes.
"""
from flutterbench import solve
from flutterbench.cases import build_problem, case1
from flutterbench.results import load_result, save_result


def test_netcdf_round_trip_restores_flag_attributes(tmp_path):
    ds = solve(build_problem(case1(8)), "two-mode", wind_speeds=[0.0, 150.0])
    back = load_result(save_result(ds, tmp_path / "r.nc"))
    assert back.converged.dtype == bool
    assert back.converged.attrs == ds.converged.attrs
