"""Issue 17, item 4: validation on an ANSYS file nobody here wrote.

ansys-mapdl-reader ships ``file.full`` (a solid cantilever of 20-node
bricks, 963 equations, 3 DOFs per node, its z = 0 face clamped) and the
matching archive ``HexBeam.cdb``.  Its first six natural frequencies,
computed independently (symmetric completion, constrained DOFs dropped,
shift-invert), are the issue's reference values.

The flutter run on that beam tests the mapping (stations fitted from the
cross-section nodes, forces back through T^T), not a bridge.  The model's
units are its own (its masses are about 3e-4 per unit length); the air
density is scaled to 2e-5 in those units, a mass ratio m / (pi rho b^2) of
about 21 as for a bridge deck, with the true width B = 1.
"""
import json
from dataclasses import replace

import numpy as np
import pytest

from flutterbench.cases import build_problem, get_case
from flutterbench.cli import main
from flutterbench.problem import FlutterProblem
from flutterbench.solvers import get_solver
from flutterbench.solvers.frequency.modal import ModalBasis
from flutterbench.solvers.frequency.physical import PhysicalBasis
from flutterbench.structure import natural_modes

from ansys.mapdl.reader import examples  # the [ansys] extra, part of [test]

#: the issue's independently computed values, Hz
REFERENCE_HZ = [1283.200369, 1283.200369, 5781.974862, 6919.398877, 6919.398877, 10172.614977]
#: air density in the model's units (see the module docstring)
AIR_DENSITY = 2e-5


def cantilever_toml(tmp_path, stations='"sections"', extra=""):
    p = tmp_path / "cantilever.toml"
    p.write_text(f"""
name = "cantilever"
description = "ansys-mapdl-reader example: solid cantilever"
[model]
format = "ansys-full"
file = "{examples.fullfile}"
nodes = "{examples.hexarchivefile}"
axes = ["z", "x", "y"]          # along the beam (z), lateral (x), vertical (y)
[deck]
width = 1.0
stations = {stations}
[aero]
air_density = {AIR_DENSITY}
{extra}""")
    return p


@pytest.fixture(scope="module")
def case_file(tmp_path_factory):
    return cantilever_toml(tmp_path_factory.mktemp("cantilever"))


@pytest.fixture(scope="module")
def problem(case_file):
    return build_problem(case_file, n_modes=10)


def test_modes_cli_matches_reference_frequencies(case_file, capsys):
    assert main(["modes", str(case_file), "-n", "6", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    f = np.array([m["frequency_hz"] for m in out["modes"]])
    np.testing.assert_allclose(f, REFERENCE_HZ, rtol=1e-6)
    assert out["mass_kind"] == "imported"


def test_constrained_dofs_dropped_and_labels(problem):
    sysm = problem.system
    assert sysm.n_dofs == 963 - 63          # the 21 clamped nodes' 63 equations
    assert np.all(sysm.K.diagonal() > 0)
    lab = problem.modes.labels
    assert lab[2] == "T" and lab[5] == "LS"  # torsion at 5782 Hz, axial at 10173 Hz
    assert {lab[0], lab[1]} == {"V", "L"}


def test_stations_are_cross_sections(problem):
    st = problem.aero.stations
    assert st.n_stations == 21               # one per level z = 0, 0.25, ..., 5
    np.testing.assert_allclose(st.positions, np.linspace(0, 5, 21))
    np.testing.assert_allclose(st.tributary.sum(), 5.0)
    # the clamped section does not move; the tip section twists with mode 3
    x = st.motion(problem.modes.shapes[:, 2])
    assert np.all(x[0] == 0.0)
    assert abs(x[-1, 2]) > 10 * max(abs(x[-1, 0]), abs(x[-1, 1]))


@pytest.fixture(scope="module")
def full_order(problem):
    U = np.linspace(0.0, 9e4, 10)
    return get_solver("full-order").run(problem, wind_speeds=U, modes=10, critical_only=True)


def test_flutter_full_order_vs_multimode(problem, full_order):
    """Multimode on 10 modes vs full-order on all 900 DOFs: they differ by the
    modal truncation (measured 8.3e-5 in speed, 1.1e-3 in frequency; the
    stations' forces on the solid excite local deformation that only the
    high modes carry, and 20 or 40 modes do no better), not by the mapping
    (next test)."""
    assert full_order.attrs["status"] == "flutter"
    Uc = float(full_order.critical_wind_speed)
    assert int(full_order.critical_mode) == 3                 # the torsional mode
    mm = get_solver("multimode").run(problem, wind_speeds=np.linspace(0, 9e4, 10), modes=10)
    assert abs(float(mm.critical_wind_speed) / Uc - 1) < 2e-4
    assert abs(float(mm.critical_frequency) / float(full_order.critical_frequency) - 1) < 2e-3


@pytest.mark.slow
def test_complete_modal_basis_reproduces_full_order_flutter_point(problem, full_order):
    """On all 900 natural modes the multimode (modal) operator has the
    full-order flutter eigenvalue i w at U_c: the two bases carry the same
    station map (1e-6 asked, about 1e-13 measured)."""
    U, w = float(full_order.critical_wind_speed), 2 * np.pi * float(full_order.critical_frequency)
    lam, X = PhysicalBasis(problem).eig_near(U, w, 1j * w, k=1)
    assert abs(lam[0] - 1j * w) < 1e-8 * w
    allm = natural_modes(problem.system, problem.system.n_dofs)
    basis = ModalBasis(FlutterProblem(problem.system, allm, problem.aero, name="all modes"))
    D, S = basis.operators(U, w)
    z = allm.shapes.T @ (problem.system.M @ X[:, 0])           # modal coordinates of x
    residual = (-w**2 * np.eye(basis.m) + 1j * w * D + S) @ z
    assert np.linalg.norm(residual) < 1e-6 * w**2 * np.linalg.norm(z)


def test_modes_with_static_correction_reproduce_full_order_flutter_point(problem, full_order):
    """Ten natural modes plus the static responses K^-1 T^T to unit station
    forces (a Ritz basis) give the full-order flutter eigenvalue: the
    truncation error of multimode on this solid is the missing static
    correction (measured 4e-10)."""
    import scipy.linalg as sla
    import scipy.sparse.linalg as spla
    from flutterbench.structure.modes import Modes
    U, w = float(full_order.critical_wind_speed), 2 * np.pi * float(full_order.critical_frequency)
    K, M = problem.system.K.tocsc(), problem.system.M.tocsc()
    V = np.hstack([problem.modes.shapes,
                   spla.splu(K).solve(problem.aero.stations.T.T.toarray())])
    V = sla.orth(V / np.linalg.norm(V, axis=0).clip(1e-300))     # the clamped station: 0
    lam, Y = sla.eigh(V.T @ (K @ V), V.T @ (M @ V))
    Phi = V @ Y
    n = len(lam)
    ritz = Modes(problem.system, np.sqrt(lam), Phi, ("ritz",) * n, np.zeros((n, 4)),
                 np.ones(n), np.full(n, np.nan))
    np.testing.assert_allclose(ritz.omega[:10], problem.modes.omega, rtol=1e-9)
    basis = ModalBasis(FlutterProblem(problem.system, ritz, problem.aero, name="ritz"))
    lam_r = basis.eig_near(U, w, 1j * w, k=1)[0][0]
    assert abs(lam_r - 1j * w) < 1e-6 * w


def test_reader_errors_on_truncated_and_corrupted_full(tmp_path, capsys):
    data = open(examples.fullfile, "rb").read()
    cases = {"truncated_header": data[:100], "truncated": data[:500000],
             "corrupted": data[:4000] + bytes((b + 91) % 256 for b in data[4000:8000])
             + data[8000:]}
    for name, blob in cases.items():
        f = tmp_path / f"{name}.full"
        f.write_bytes(blob)
        toml = cantilever_toml(tmp_path, extra="").read_text().replace(
            str(examples.fullfile), str(f))
        case = tmp_path / f"{name}.toml"
        case.write_text(toml)
        code = main(["modes", str(case)])
        out, err = capsys.readouterr()
        assert code == 2, (name, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in err, err
        assert str(f) in lines[0] and "cannot read the ANSYS .full file" in lines[0], lines[0]


def test_full_order_refuses_a_modal_export(case_file, tmp_path):
    from flutterbench.cases.imported.export import export_case
    case = replace(get_case(case_file), air_density=AIR_DENSITY)
    modal = get_case(export_case(case, tmp_path / "modal", "modal", 6))
    p = build_problem(modal, n_modes=6)
    assert not p.physical
    with pytest.raises(ValueError, match="needs the physical stiffness and mass"):
        get_solver("full-order").run(p, wind_speeds=[0.0, 1e4])
    with pytest.raises(ValueError, match="needs the physical stiffness and mass"):
        get_solver("time-domain").run(p, wind_speeds=[0.0, 1e4])
