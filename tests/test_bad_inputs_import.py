"""Bad inputs of the newer features: imported models (``[model]``, stations,
modal data) and ``flutterbench study`` (its file and its options).

Like :mod:`test_bad_inputs`: each runs through the real command line and
must give one line naming the file, key or option (exit code 2), or a
flagged result (a one-line warning); never a traceback.  Every error here
comes before any computation (no Dask cluster is started).
"""
import socket

import numpy as np
import pytest

from flutterbench.cli import main

from helpers.casefiles import matrix_case
from helpers.cli import one_line

DOFS = [(n, c) for n in (1, 2, 3) for c in ("uy", "uz", "rx")]
K9 = (np.diag([2.0, 3.0, 4.0] * 3) - 0.5 * np.eye(9, k=3) - 0.5 * np.eye(9, k=-3))
M9 = np.eye(9)


def _model(tmp_path, K=K9, M=M9, deck="stations = [1, 2, 3]\n", model=""):
    """A 3-node matrix-market model in tmp_path; returns the case file path."""
    return str(matrix_case(tmp_path, K, M, DOFS, (1, 2, 3), deck, model, symmetry=None))


def test_the_small_model_is_valid(tmp_path, capsys):
    assert main(["modes", _model(tmp_path), "-n", "3"]) == 0
    capsys.readouterr()


def _nan_stiffness(tmp_path):
    K = K9.copy()
    K[0, 0] = np.nan
    return dict(K=K)


@pytest.mark.parametrize("name, kwargs, fragments", [
    ("stiffness_nan", _nan_stiffness, ["[model]: ", "k.mtx", "stiffness matrix has non-finite"]),
    ("mass_negative", lambda t: dict(M=np.diag([1.0] * 8 + [-1.0])),
     ["[model]: ", "negative mass -1 on the diagonal at node 3 rx"]),
    ("stiffness_asymmetric", lambda t: dict(K=K9 + 0.3 * np.eye(9, k=1)),
     ["[model]: ", "stiffness matrix is not symmetric"]),
    ("unknown_key_lists_the_formats_keys", lambda t: dict(model='units = "mm"\n'),
     ["unknown key [model] 'units' (valid: axes, dofs, format, mass, nodes, stiffness)"]),
    ("symmetry_outside_the_deck", lambda t: dict(deck="stations = [1, 2, 3]\nsymmetry = 1e6\n"),
     ["[deck] symmetry = 1e+06 m is outside the deck", "from x = 0 to 20 m"]),
    ("stations_Sections_typo", lambda t: dict(deck='stations = "Sections"\n'),
     ["[deck] stations: file", "not found (did you mean 'sections'?)"]),
])
def test_bad_imported_model(tmp_path, capsys, name, kwargs, fragments):
    """The matrix checks name the case file and [model] (they used not to),
    an unknown key lists the keys of the format only, a symmetry plane off
    the deck is refused (it silently dropped every S/A label)."""
    p = _model(tmp_path, **kwargs(tmp_path))
    msg = one_line(capsys, ["modes", p, "-n", "2"])
    assert msg.startswith(f"flutterbench: error: {p}: "), msg
    for frag in fragments:
        assert frag in msg, (frag, msg)


def test_matrix_path_is_a_directory(tmp_path, capsys):
    p = _model(tmp_path)
    (tmp_path / "kdir.mtx").mkdir()
    (tmp_path / "case.toml").write_text((tmp_path / "case.toml").read_text()
                                        .replace('"k.mtx"', '"kdir.mtx"'))
    msg = one_line(capsys, ["modes", p])
    assert "[model] stiffness: " in msg and "kdir.mtx is a directory, not a file" in msg


def test_station_table_negative_tributary(tmp_path, capsys):
    p = _model(tmp_path, deck='stations = "st.csv"\n')
    (tmp_path / "st.csv").write_text("station,node,tributary\n1,1,5\n2,2,-10\n3,3,5\n")
    msg = one_line(capsys, ["modes", p])
    assert "st.csv:3: the tributary length must be non-negative, got '-10'" in msg


@pytest.fixture(scope="module")
def modal_export(tmp_path_factory):
    out = tmp_path_factory.mktemp("modal")
    assert main(["export", "case1", "--format", "modal", "-n", "4", "-o", str(out)]) == 0
    return out


def test_modal_modes_out_of_frequency_order(modal_export, tmp_path, capsys):
    """Mode 1 above mode 2 used to be renumbered silently (then ``--modes 1``
    meant another mode than the file's mode 1)."""
    for name in ("case.toml", "modes.csv", "shapes.csv", "stations.csv"):
        (tmp_path / name).write_text((modal_export / name).read_text())
    lines = (tmp_path / "modes.csv").read_text().splitlines()
    lines[1] = "1,0.9,1.0"
    (tmp_path / "modes.csv").write_text("\n".join(lines) + "\n")
    msg = one_line(capsys, ["modes", str(tmp_path / "case.toml")])
    assert "modes.csv: the modes must be numbered by increasing frequency: mode 2" in msg
    assert "is below mode 1 (0.9 Hz)" in msg


# ------------------------------------------------------------------ studies

STUDY = 'case = "case1"\nsolvers = ["two-mode"]\nspeeds = "0:150:50"\n'


@pytest.fixture
def study(tmp_path):
    def write(extra=""):
        p = tmp_path / "s.toml"
        p.write_text(STUDY + extra)
        return str(p)
    return write


@pytest.fixture
def no_cluster(monkeypatch):
    """Fail if a Dask client is started: the errors must come before."""
    from flutterbench.studies import engine

    def boom(*a, **k):
        raise AssertionError("a Dask client was started")
    monkeypatch.setattr(engine, "dask_client", boom)


def test_huge_sample_refused_before_seeding(capsys, study, no_cluster, monkeypatch):
    """n = 1e9 used to spend minutes spawning seeds, then start a cluster."""
    from flutterbench.studies import points
    monkeypatch.setattr(points, "sample_seeds", None)    # would raise TypeError if called
    p = study("[sample]\nn = 1000000000\n[sample.scale]\nstiffness = 0.05\n")
    msg = one_line(capsys, ["study", p, "-o", p.replace(".toml", ".nc")])
    for frag in (p, "1000000000 points (1 solver x 1000000000 sample)", "more than this "
                 "machine's", "[sample] n"):
        assert frag in msg, (frag, msg)


@pytest.mark.parametrize("target, fragments", [
    ("missing/out.nc", ["-o {p}", "missing does not exist"]),     # was created silently
    ("out.txt", ["-o {p}", "netCDF"]),                             # was written as netCDF
    (".", ["-o {p}", "is a directory"]),                           # failed after computing
])
def test_study_output_checked_before_running(capsys, study, no_cluster, tmp_path, target,
                                             fragments):
    p = study()
    out = str(tmp_path / target)
    msg = one_line(capsys, ["study", p, "-o", out])
    for frag in fragments:
        assert frag.format(p=out) in msg, (frag, msg)
    assert not (tmp_path / "missing").exists()


def test_figures_without_builtin(capsys, study, no_cluster, tmp_path):
    msg = one_line(capsys, ["study", study(), "-o", str(tmp_path / "o.nc"), "--figures",
                            str(tmp_path / "figs")])
    assert "--figures applies to built-in studies only" in msg


def test_checkpoint_folder_is_a_file(capsys, study, no_cluster, tmp_path):
    (tmp_path / "o.nc.parts").write_text("x")
    msg = one_line(capsys, ["study", study(), "-o", str(tmp_path / "o.nc")])
    assert "o.nc.parts (the checkpoint folder of" in msg and "is not a folder" in msg


@pytest.mark.parametrize("manifest, fragment", [
    ('{"dig', "the checkpoint manifest {m} is unreadable"),
    ("[1, 2]", "{m} is not a flutterbench checkpoint manifest"),      # was an AttributeError
])
def test_damaged_checkpoint_manifest(capsys, study, no_cluster, tmp_path, manifest, fragment):
    parts = tmp_path / "o.nc.parts"
    parts.mkdir()
    (parts / "manifest.json").write_text(manifest)
    msg = one_line(capsys, ["study", study(), "-o", str(tmp_path / "o.nc"), "--resume"])
    assert fragment.format(m=parts / "manifest.json") in msg, msg
    assert f"delete {parts} to start again" in msg


def test_resume_without_a_checkpoint_is_flagged(tmp_path):
    from flutterbench.studies.checkpoint import Checkpoint
    with pytest.warns(RuntimeWarning, match="--resume: there is no checkpoint .*every point "
                                            "is computed"):
        assert Checkpoint(tmp_path / "o.nc", "d").start(resume=True) == {}


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_scheduler_refused_fails_fast(capsys, study, no_cluster, tmp_path, monkeypatch):
    """It used to retry for 20 s (Dask's client retries a refused connection):
    now one probe connection, with the probe's timeout, refuses the address
    before any Dask client exists (``no_cluster``).  How long that takes is
    measured in ``benchmarks/bench_scheduler_probe.py``, not asserted here."""
    from flutterbench.studies import engine
    attempts = []
    connect = socket.create_connection

    def counted(address, timeout=None, *args, **kwargs):
        attempts.append(timeout)
        return connect(address, timeout, *args, **kwargs)
    monkeypatch.setattr(socket, "create_connection", counted)
    addr = f"tcp://127.0.0.1:{_free_port()}"
    msg = one_line(capsys, ["study", study(), "-o", str(tmp_path / "o.nc"), "--scheduler",
                            addr])
    assert msg.startswith(f"flutterbench: error: --scheduler {addr}: cannot connect") and \
        "refused" in msg
    assert attempts == [engine.PROBE_TIMEOUT], attempts


@pytest.mark.parametrize("addr, fragment", [
    ("notanaddress", "is not a scheduler address such as tcp://"),
    ("tcp://127.0.0.1:99999", "port 99999 is not a TCP port"),
    ("tcp://no-such-host.invalid:8786", "unknown host 'no-such-host.invalid'"),
])
def test_bad_scheduler_address(capsys, study, no_cluster, tmp_path, addr, fragment):
    msg = one_line(capsys, ["study", study(), "-o", str(tmp_path / "o.nc"), "--scheduler",
                            addr])
    assert f"--scheduler {addr}: " in msg and fragment in msg, msg


@pytest.mark.parametrize("reply", [b"", b"HTTP/1.1 400 Bad Request\r\n\r\n"])
def test_scheduler_that_is_not_dask(capsys, study, no_cluster, tmp_path, monkeypatch, reply):
    """A server that accepts but does not speak Dask (e.g. the dashboard's web
    server): Dask read 'HTTP/1.1' as a frame length and failed with a
    MemoryError traceback (3 EiB), or waited in its handshake."""
    import threading
    from flutterbench.studies import engine
    monkeypatch.setattr(engine, "PROBE_TIMEOUT", 0.3)
    srv = socket.create_server(("127.0.0.1", 0))
    port = srv.getsockname()[1]

    def serve():
        conn, _ = srv.accept()
        with conn:
            if reply:
                conn.sendall(reply)
            try:
                conn.recv(1)
            except OSError:     # the probe closes the connection
                pass
    th = threading.Thread(target=serve, daemon=True)
    th.start()
    try:
        msg = one_line(capsys, ["study", study(), "-o", str(tmp_path / "o.nc"),
                                "--scheduler", f"tcp://127.0.0.1:{port}"])
    finally:
        srv.close()
    assert "accepts connections but is not a Dask scheduler" in msg, msg
