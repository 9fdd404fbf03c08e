"""Issue 17, items 1, 2 and 6: the readers, the stations and bad files.

The matrices of case 1 are exported (Matrix Market) and rewritten here in
the other layouts (Harwell-Boeing RSA as ANSYS HBMAT writes it, RUA,
Abaqus MATRIX INPUT, rotated axes); each import must give case 1's
frequencies.  Bad files give one line on stderr and exit code 2.
"""
import numpy as np
import pytest
import scipy.io as sio
import scipy.sparse as sp

from flutterbench.cases import build_problem
from flutterbench.cases.imported.readers import (read_dof_map, read_harwell_boeing,
                                                  read_matrix_market)
from flutterbench.cli import main
from flutterbench.solvers import get_solver
from flutterbench.structure.model import COMPONENTS
from flutterbench.structure.sections import build_sections
from helpers.casefiles import matrix_case
from helpers.cli import run_error

F_CASE1 = build_problem("case1", n_modes=6).modes.frequencies


@pytest.fixture(scope="module")
def export(tmp_path_factory):
    out = tmp_path_factory.mktemp("case1")
    assert main(["export", "case1", "-o", str(out)]) == 0
    return out


def _modes(path, n=6):
    return build_problem(path, n_modes=n).modes.frequencies


def _write_rsa(path, A):
    """A symmetric matrix in Harwell-Boeing RSA (lower triangle), ANSYS HBMAT style."""
    L = sp.tril(sp.csc_matrix(A)).tocsc()
    L.sort_indices()
    n, nnz = L.shape[0], L.nnz
    ptr, ind, val = L.indptr + 1, L.indices + 1, L.data

    def block(v, per, fmt):
        return [" ".join(fmt.format(x) for x in v[k:k + per]) for k in range(0, len(v), per)]
    p = block(ptr, 8, "{:9d}")
    i = block(ind, 8, "{:9d}")
    # fixed width 25, no separating blank for negative numbers (Fortran E25.16)
    v = ["".join(f"{x:25.16E}" for x in val[k:k + 3]) for k in range(0, nnz, 3)]
    lines = [f"{'flutterbench test':<72}{'K':<8}",
             f"{len(p) + len(i) + len(v):14d}{len(p):14d}{len(i):14d}{len(v):14d}{0:14d}",
             f"RSA{'':11}{n:14d}{n:14d}{nnz:14d}{0:14d}",
             f"{'(8I10)':<16}{'(8I10)':<16}{'(3E25.16)':<20}{'':<20}"]
    p = ["".join(f"{x:10d}" for x in ptr[k:k + 8]) for k in range(0, len(ptr), 8)]
    i = ["".join(f"{x:10d}" for x in ind[k:k + 8]) for k in range(0, nnz, 8)]
    path.write_text("\n".join(lines + p + i + v) + "\n")


def _model_toml(export, body, deck=True):
    text = f'name = "t"\n[model]\n{body}\nnodes = "{export / "nodes.csv"}"\n'
    if deck:
        text += f'[deck]\nwidth = 40.0\nstations = "{export / "stations.csv"}"\n'
    text += "[aero]\nair_density = 1.248\n"
    return text


def test_harwell_boeing_rsa_and_rua(export, tmp_path):
    K = read_matrix_market(export / "stiffness.mtx")
    _write_rsa(tmp_path / "k.rsa", K)
    np.testing.assert_array_equal(read_harwell_boeing(tmp_path / "k.rsa").toarray(), K.toarray())
    sio.hb_write(str(tmp_path / "k.rua"), K.tocsc())
    np.testing.assert_array_equal(read_harwell_boeing(tmp_path / "k.rua").toarray(), K.toarray())


def test_harwell_boeing_model(export, tmp_path):
    for name in ("stiffness", "mass"):
        _write_rsa(tmp_path / f"{name}.hb", read_matrix_market(export / f"{name}.mtx"))
    p = tmp_path / "hb.toml"
    p.write_text(_model_toml(export, f'format = "harwell-boeing"\nstiffness = '
                 f'"{tmp_path / "stiffness.hb"}"\nmass = "{tmp_path / "mass.hb"}"\n'
                 f'dofs = "{export / "dofs.csv"}"'))
    np.testing.assert_allclose(_modes(p), F_CASE1, rtol=1e-12)


def test_abaqus_model_and_ansys_mapping_dof_map(export, tmp_path):
    nodes, comps = read_dof_map(export / "dofs.csv")
    for name in ("stiffness", "mass"):
        A = sp.tril(read_matrix_market(export / f"{name}.mtx")).tocoo()
        # Abaqus numbers nodes from 1 and DOFs 1-6
        (tmp_path / f"{name}.mtx").write_text("".join(
            f"{nodes[r] + 1},{comps[r] + 1}, {nodes[c] + 1},{comps[c] + 1}, {float(v)!r}\n"
            for r, c, v in zip(A.row, A.col, A.data)))
    # the stations and node table renumbered from 1 as well
    (tmp_path / "nodes.csv").write_text("node x y z\n" + "".join(
        f"{int(a) + 1} {b} {c} {d}\n" for a, b, c, d in
        (ln.split(",") for ln in (export / "nodes.csv").read_text().splitlines()[1:])))
    (tmp_path / "stations.csv").write_text("station,node\n" + "".join(
        f"{s},{int(n) + 1}\n" for s, n, _ in
        (ln.split(",") for ln in (export / "stations.csv").read_text().splitlines()[1:])))
    p = tmp_path / "abaqus.toml"
    p.write_text('[model]\nformat = "abaqus"\nstiffness = "stiffness.mtx"\nmass = "mass.mtx"\n'
                 'nodes = "nodes.csv"\n[deck]\nwidth = 40.0\nstations = "stations.csv"\n'
                 'symmetry = 150.0\n[aero]\nair_density = 1.248\n')
    np.testing.assert_allclose(_modes(p), F_CASE1, rtol=1e-12)
    c0 = get_solver("two-mode").run(build_problem("case1"), wind_speeds=[0.0, 150.0])
    c1 = get_solver("two-mode").run(build_problem(p), wind_speeds=[0.0, 150.0])
    assert abs(float(c1.critical_wind_speed) / float(c0.critical_wind_speed) - 1) < 1e-8
    # an ANSYS HBMAT .mapping-like DOF map (equation, node, DOF), rows shuffled
    order = np.random.default_rng(1).permutation(len(nodes))
    names = {0: "UX", 1: "UY", 2: "UZ", 3: "ROTX", 4: "ROTY", 5: "ROTZ"}
    (tmp_path / "x.mapping").write_text("Matrix Eqn   Node   DOF\n" + "".join(
        f"{k + 1:8d} {nodes[k]:8d}   {names[comps[k]]}\n" for k in order))
    n2, c2 = read_dof_map(tmp_path / "x.mapping")
    np.testing.assert_array_equal(n2, nodes)
    np.testing.assert_array_equal(c2, comps)


def test_rotated_axes(export, tmp_path):
    """The model in axes where the deck runs along -y... (model x = bridge z,
    model y = -bridge x, model z = -bridge y): axes = ['-y', '-z', 'x']."""
    nodes, comps = read_dof_map(export / "dofs.csv")
    # bridge component b -> model component, sign: bridge x = -model y, y = -model z, z = model x
    to_model = {0: (1, -1.0), 1: (2, -1.0), 2: (0, 1.0)}
    mc = np.array([to_model[c % 3][0] + 3 * (c // 3) for c in comps])
    sign = np.array([to_model[c % 3][1] for c in comps])
    S = sp.diags(sign)
    for name in ("stiffness", "mass"):
        A = read_matrix_market(export / f"{name}.mtx")
        sio.mmwrite(str(tmp_path / f"{name}.mtx"), (S @ A @ S).tocoo(), symmetry="symmetric",
                    precision=17)
    (tmp_path / "dofs.csv").write_text("".join(f"{n},{COMPONENTS[c]}\n"
                                               for n, c in zip(nodes, mc)))
    X = np.loadtxt(export / "nodes.csv", delimiter=",", skiprows=1)
    Xm = np.column_stack([X[:, 0], X[:, 3], -X[:, 1], -X[:, 2]])   # node, model x, y, z
    (tmp_path / "nodes.csv").write_text("".join(
        f"{int(r[0])},{float(r[1])!r},{float(r[2])!r},{float(r[3])!r}\n" for r in Xm))
    (tmp_path / "stations.csv").write_text((export / "stations.csv").read_text())
    p = tmp_path / "rot.toml"
    p.write_text('[model]\nformat = "matrix-market"\nstiffness = "stiffness.mtx"\n'
                 'mass = "mass.mtx"\ndofs = "dofs.csv"\nnodes = "nodes.csv"\n'
                 'axes = ["-y", "-z", "x"]\n[deck]\nwidth = 40.0\nstations = "stations.csv"\n'
                 'symmetry = 150.0\n[aero]\nair_density = 1.248\n')
    prob = build_problem(p, n_modes=6)
    np.testing.assert_allclose(prob.modes.frequencies, F_CASE1, rtol=1e-12)
    assert prob.modes.labels == build_problem("case1", n_modes=6).modes.labels
    c0 = get_solver("two-mode").run(build_problem("case1"), wind_speeds=[0.0, 150.0])
    c1 = get_solver("two-mode").run(build_problem(p), wind_speeds=[0.0, 150.0])
    assert abs(float(c1.critical_wind_speed) / float(c0.critical_wind_speed) - 1) < 1e-8


def test_rigid_section_fit_is_exact_for_rigid_motion():
    """Several nodes of a section moving rigidly: the fit returns the motion;
    a single 6-DOF node: a selection of its DOFs."""
    rng = np.random.default_rng(3)
    xyz = {1: (0.0, -1.0, 0.0), 2: (0.0, 1.0, 0.0), 3: (0.0, 0.0, 0.5), 4: (10.0, 0.0, 0.0)}
    dofs = {(1, c): c for c in range(3)} | {(2, c): 3 + c for c in range(3)}
    dofs |= {(3, c): 6 + c for c in range(3)} | {(4, c): 9 + c for c in range(6)}
    M = sp.identity(15, format="csr")
    sec = build_sections(M, dofs, [[1, 2, 3], [4]], xyz, rotations=True)
    r = rng.standard_normal(6)
    c = np.mean([xyz[k] for k in (1, 2, 3)], axis=0)
    q = np.zeros(15)
    for k in (1, 2, 3):
        d = np.array(xyz[k]) - c
        q[3 * (k - 1):3 * k] = r[:3] + np.cross(r[3:], d)
    q[9:] = rng.standard_normal(6)
    motion = sec.motion(q)
    np.testing.assert_allclose(motion[0], r, atol=1e-14)
    assert np.array_equal(motion[1], q[9:])                      # exactly the node's DOFs
    np.testing.assert_allclose(sec.tributary, [5.0, 5.0])
    with pytest.raises(ValueError, match="cannot give the section's"):
        build_sections(M, dofs, [[1, 2], [4]], xyz | {2: (0.0, -1.0, 0.0)}, rotations=True)
    with pytest.raises(ValueError, match="without rotational DOFs"):
        build_sections(M, dofs, [[1], [4]], xyz, rotations=False)


# --- bad files: one line, exit 2 ---------------------------------------------

def _bad(tmp_path, K, M, dofs, stations="[1, 2]", extra_model=""):
    return matrix_case(tmp_path, K, M, dofs, (1, 2), f"stations = {stations}\n", extra_model,
                       "bad.toml")


GOOD_DOFS = [(n, c) for n in (1, 2) for c in ("uy", "uz", "rx")]
K6 = np.diag([2.0, 3.0, 4.0, 2.0, 3.0, 4.0]) - 0.5 * np.eye(6, k=3) - 0.5 * np.eye(6, k=-3)
M6 = np.eye(6)


def test_good_small_model_runs(tmp_path, capsys):
    p = _bad(tmp_path, K6, M6, GOOD_DOFS)
    assert main(["modes", str(p), "-n", "3"]) == 0
    capsys.readouterr()


@pytest.mark.parametrize("what, kwargs, message", [
    ("wrong format", dict(extra_model=""), "format must be one of"),
    ("asymmetric", dict(K=K6 + 0.3 * np.eye(6, k=1)), "stiffness matrix is not symmetric"),
    ("non-square", dict(K=np.ones((6, 5))), "not square"),
    ("dof map size", dict(dofs=GOOD_DOFS[:5]), "the DOF map has 5 rows but the stiffness"),
    ("missing station node", dict(stations="[1, 7]"), "node 7 is not in the node table"),
    ("mass-less DOF", dict(M=np.diag([1.0, 1, 1, 1, 1, 0]), K=np.diag([2.0, 3, 4, 2, 3, 4])),
     "mass-less DOF"),
    ("zero mass", dict(M=np.zeros((6, 6))), "the mass matrix is zero"),
    ("unknown DOF", dict(dofs=GOOD_DOFS[:5] + [(2, "wz")]), "unknown DOF 'wz'"),
])
def test_bad_files(tmp_path, capsys, what, kwargs, message):
    args = dict(K=K6, M=M6, dofs=GOOD_DOFS) | kwargs
    p = _bad(tmp_path, **args)
    if what == "wrong format":
        p.write_text(p.read_text().replace('"matrix-market"', '"nastran-op2"'))
    line = run_error(capsys, ["modes", str(p)])
    assert message in line, line
    assert str(tmp_path) in line


def test_truncated_and_garbled_text_files(tmp_path, capsys, export):
    for name, text in (("truncated", (export / "stiffness.mtx").read_text()[:2000]),
                       ("garbled", "%%MatrixMarket matrix coordinate real general\n3 3 x\n")):
        p = _bad(tmp_path, K6, M6, GOOD_DOFS)
        (tmp_path / "k.mtx").write_text(text)
        line = run_error(capsys, ["modes", str(p)])
        assert "k.mtx" in line, line
    # a binary file given as a Harwell-Boeing matrix
    p = _bad(tmp_path, K6, M6, GOOD_DOFS)
    p.write_text(p.read_text().replace("matrix-market", "harwell-boeing"))
    (tmp_path / "k.mtx").write_bytes(bytes(range(256)) * 4)
    assert "k.mtx" in run_error(capsys, ["modes", str(p)])


def test_solve_without_stations_and_modal_errors(tmp_path, capsys, export):
    p = tmp_path / "nodeck.toml"
    p.write_text(_model_toml(export, f'format = "matrix-market"\nstiffness = '
                 f'"{export / "stiffness.mtx"}"\nmass = "{export / "mass.mtx"}"\n'
                 f'dofs = "{export / "dofs.csv"}"', deck=False))
    assert main(["modes", str(p), "-n", "2"]) == 0            # modes need only [model]
    capsys.readouterr()
    assert "has no deck stations" in run_error(capsys, ["solve", str(p), "--solver",
                                                         "two-mode"])
    out = tmp_path / "modal"
    assert main(["export", "case1", "--format", "modal", "-n", "4", "-o", str(out)]) == 0
    capsys.readouterr()
    line = run_error(capsys, ["solve", str(out / "case.toml"), "--solver", "full-order",
                              "--modes", "4"])
    assert "needs the physical stiffness and mass matrices" in line
    shapes = (out / "shapes.csv").read_text().splitlines()
    (out / "shapes.csv").write_text("\n".join(shapes[:-1]) + "\n")
    assert "no shape of mode 4 at station" in run_error(capsys, ["modes", str(out / "case.toml")])
    (out / "shapes.csv").write_text(shapes[0].replace(",rx", ",wx") + "\n")
    assert "unknown column 'wx'" in run_error(capsys, ["modes", str(out / "case.toml")])


def test_ansys_reader_errors(tmp_path, capsys):
    p = tmp_path / "a.toml"
    (tmp_path / "model.full").write_text("not a binary file\n" * 40)
    p.write_text('[model]\nformat = "ansys-full"\nfile = "model.full"\n')
    assert "cannot read the ANSYS .full file" in run_error(capsys, ["modes", str(p)])
    p.write_text('[model]\nformat = "ansys-full"\nfile = "missing.full"\n')
    assert "not found" in run_error(capsys, ["modes", str(p)])
    p.write_text('mass_kind = "lumped"\n[model]\nformat = "ansys-full"\nfile = "model.full"\n')
    assert "mass_kind applies to" in run_error(capsys, ["modes", str(p)])


def test_modal_model_without_deck_width(tmp_path, capsys):
    assert main(["export", "case1", "--format", "modal", "-n", "4", "-o", str(tmp_path)]) == 0
    capsys.readouterr()
    p = tmp_path / "case.toml"
    text = p.read_text()
    p.write_text(text[:text.index("[deck]")] + text[text.index("[aero]"):])
    assert main(["modes", str(p), "-n", "4"]) == 0
    capsys.readouterr()
    assert "has no deck width" in run_error(capsys, ["solve", str(p), "--solver", "multimode"])


def test_ansys_reader_is_optional(tmp_path, capsys, monkeypatch, export):
    """Plain use never imports ansys-mapdl-reader; without it an ansys-full
    case names the extra to install."""
    import subprocess
    import sys
    code = ("import sys, flutterbench.cases as c; "
            f"c.build_problem({str(export / 'case.toml')!r}, n_modes=2); "
            "print('ansys' in sys.modules, 'vtk' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.split() == ["False", "False"], out.stderr
    from flutterbench.cases.imported import ansys
    monkeypatch.setattr(ansys, "reader_available", lambda: False)
    (tmp_path / "m.full").write_bytes(b"\0" * 1000)
    p = tmp_path / "a.toml"
    p.write_text('[model]\nformat = "ansys-full"\nfile = "m.full"\n')
    assert "pip install 'flutterbench[ansys]'" in run_error(capsys, ["modes", str(p)])
