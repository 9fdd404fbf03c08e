"""ANSYS files through ansys-mapdl-reader: the ``.full`` matrices, ``.cdb`` nodes.

``ansys.mapdl.reader`` (the optional extra ``flutterbench[ansys]``) reads the
binary ``.full`` file: the stiffness and mass matrices (upper triangle), the
node and DOF of each equation and the constrained DOFs, whose rows it leaves
empty.  Its compiled record reader does not survive every damaged file (a
truncated ``.full`` can abort the interpreter with ``std::bad_alloc``), so it
runs in a child Python process: whatever happens there, the caller gets a
one-line :class:`~.readers.ModelFileError`.  The file is checked to be
complete first (its header's end-of-data pointer within the file).

ANSYS DOF keys: 1 UX, 2 UY, 3 UZ, 4 ROTX, 5 ROTY, 6 ROTZ; a model with other
DOFs (WARP, pressures, temperatures) cannot be imported.
"""
from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from .readers import ModelFileError, complete_triangle

INSTALL_HINT = "pip install 'flutterbench[ansys]' (ansys-mapdl-reader, about 620 MB with VTK)"
#: seconds a child reader may take
TIMEOUT = 600

_CHILD = r"""
import os, sys
import numpy as np
from ansys.mapdl import reader as pr
from ansys.mapdl.reader.common import read_standard_header, read_table


def fail(path, msg):
    sys.stderr.write("FLUTTERBENCH-ERROR: " + msg + "\n")
    sys.exit(3)


def archive(path, out):
    a = pr.Archive(path, read_parameters=False, parse_vtk=False)
    nnum, nodes = np.asarray(a.nnum), np.asarray(a.nodes, float)
    if nnum.size == 0:
        fail(path, "the archive has no nodes (no NBLOCK)")
    np.savez(out, nnum=nnum, nodes=nodes[:, :3])


def full(path, out):
    size = os.path.getsize(path)
    if size < 400:
        fail(path, f"only {size} bytes: not an ANSYS binary file (truncated?)")
    head = read_standard_header(path)
    if int(head.get("file format", -1)) != 4:
        fail(path, f"not a .full file (ANSYS binary file format {head.get('file format')}; "
                   f"a .full file has 4)")
    f = pr.read_binary(path)
    h = f._header
    end = int(h.get("ptrEND", 0))
    if end <= 0 or 4 * end > size:
        fail(path, f"truncated: the header puts the end of the data at byte {4 * end}, "
                   f"the file has {size}")
    if int(h.get("neqn", 0)) <= 0:
        fail(path, "the file holds no equations")
    with open(path, "rb") as fh:
        read_table(fh, skip=True)
        read_table(fh, skip=True)
        keys = np.asarray(read_table(fh), int)
    dof_ref, k, m = f.load_km(sort=False)
    if k is None or m is None:
        fail(path, "the file lacks the " + ("stiffness" if k is None else "mass") +
             " matrix (write it from a modal analysis)")
    k, m = k.tocoo(), m.tocoo()
    np.savez(out, keys=keys, dof_ref=np.asarray(dof_ref, int), const=np.asarray(f.const, int),
             kr=k.row, kc=k.col, kv=k.data, mr=m.row, mc=m.col, mv=m.data, n=k.shape[0])


args = sys.argv[1:]
for kind, path, out in zip(args[0::3], args[1::3], args[2::3]):
    sys.stderr.write("FLUTTERBENCH-FILE: " + path + "\n")
    (archive if kind == "archive" else full)(path, out)
"""

#: ANSYS DOF keys -> component 0-5
ANSYS_KEYS = {1: 0, 2: 1, 3: 2, 4: 3, 5: 4, 6: 5}
_KEY_NAMES = {1: "UX", 2: "UY", 3: "UZ", 4: "ROTX", 5: "ROTY", 6: "ROTZ", 7: "AX", 8: "AY",
              9: "AZ", 10: "VX", 11: "VY", 12: "VZ", 19: "PRES", 20: "TEMP", 32: "WARP"}


def reader_available() -> bool:
    """Whether ``ansys.mapdl.reader`` is installed."""
    try:
        return importlib.util.find_spec("ansys.mapdl.reader") is not None
    except (ImportError, ValueError):
        return False


def _run(jobs):
    """Run the child reader on ``[(kind, path), ...]``; one dict of arrays per job."""
    what = {"full": "ANSYS .full file", "archive": "ANSYS archive"}
    for kind, path in jobs:
        if not Path(path).is_file():
            raise ModelFileError(f"{what[kind]} {path} not found")
    if not reader_available():
        kind, path = jobs[0]
        raise ModelFileError(f"reading the {what[kind]} {path} needs ansys-mapdl-reader: "
                             f"{INSTALL_HINT}")
    with tempfile.TemporaryDirectory(prefix="flutterbench-") as tmp:
        outs = [os.path.join(tmp, f"{k}.npz") for k in range(len(jobs))]
        argv = [a for (kind, path), out in zip(jobs, outs) for a in (kind, str(path), out)]
        try:
            proc = subprocess.run([sys.executable, "-c", _CHILD, *argv],
                                  capture_output=True, text=True, timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            raise ModelFileError(f"{jobs[0][1]}: reading took more than {TIMEOUT} s") from None
        if proc.returncode != 0 or not all(os.path.exists(o) for o in outs):
            files = [ln[len("FLUTTERBENCH-FILE: "):] for ln in (proc.stderr or "").splitlines()
                     if ln.startswith("FLUTTERBENCH-FILE: ")]
            path = files[-1] if files else str(jobs[0][1])
            kind = next((k for k, p in jobs if str(p) == path), jobs[0][0])
            raise ModelFileError(f"{path}: cannot read the {what[kind]}: {_reason(proc)}")
        out = []
        for o in outs:
            with np.load(o) as z:
                out.append({k: z[k] for k in z.files})
        return out


def _reason(proc) -> str:
    lines = [ln.strip() for ln in (proc.stderr or "").splitlines() if ln.strip()]
    mine = [ln for ln in lines if ln.startswith("FLUTTERBENCH-ERROR: ")]
    if mine:
        return mine[-1][len("FLUTTERBENCH-ERROR: "):]
    if proc.returncode < 0 or proc.returncode in (134, 139):
        return (f"ansys-mapdl-reader crashed (exit {proc.returncode}); the file is "
                f"probably truncated or corrupted")
    last = next((ln for ln in reversed(lines) if not ln.startswith(("File ", "Traceback"))),
                "no message")
    return f"{last[:200]} (truncated or corrupted file?)"


def read_full(path):
    """Stiffness, mass and DOF map of an ANSYS ``.full`` file.

    Returns
    -------
    K, M : scipy.sparse.csr_matrix, shape (neqn, neqn)
        Completed from the stored upper triangle; constrained DOFs are zero
        rows (dropped later by :func:`~flutterbench.structure.imported.check_matrices`).
    nodes, components : ndarray of int, shape (neqn,)
        ANSYS node number and component 0-5 of each equation.
    n_constrained : int
        Number of constrained DOFs listed in the file.
    """
    return _full_arrays(path, _run([("full", path)])[0])


def _full_arrays(path, d):
    keys = d["keys"]
    ref = d["dof_ref"]
    n = int(d["n"])
    if ref.shape != (n, 2) or np.any(ref[:, 1] < 0) or np.any(ref[:, 1] >= len(keys)):
        raise ModelFileError(f"{path}: inconsistent DOF table in the .full file (corrupted?)")
    bad = sorted({int(k) for k in keys if int(k) not in ANSYS_KEYS})
    if bad:
        names = ", ".join(_KEY_NAMES.get(k, f"key {k}") for k in bad)
        raise ModelFileError(f"{path}: the model has DOFs {names}; flutterbench imports only "
                             f"structural UX, UY, UZ, ROTX, ROTY, ROTZ")
    comps = np.array([ANSYS_KEYS[int(keys[j])] for j in ref[:, 1]], int)
    mats = []
    for p in "km":
        r, c = d[p + "r"], d[p + "c"]
        if len(r) and (r.min() < 0 or c.min() < 0 or r.max() >= n or c.max() >= n):
            raise ModelFileError(f"{path}: matrix indices out of range (corrupted file?)")
        A = sp.coo_matrix((d[p + "v"], (r, c)), shape=(n, n)).tocsr()
        mats.append(A)
    return (complete_triangle(mats[0]), complete_triangle(mats[1]), ref[:, 0].astype(int),
            comps, int(len(d["const"])))


def read_archive(path):
    """Node numbers (n,) and coordinates (n, 3) of an ANSYS archive (``.cdb``)."""
    return _archive_arrays(path, _run([("archive", path)])[0])


def _archive_arrays(path, d):
    ids, X = d["nnum"].astype(int), d["nodes"].astype(float)
    if (ids.ndim != 1 or X.shape != (len(ids), 3) or np.any(ids <= 0)
            or len(np.unique(ids)) != len(ids) or not np.all(np.isfinite(X))):
        raise ModelFileError(f"{path}: cannot read the ANSYS archive: invalid node numbers or "
                             f"coordinates in its NBLOCK (truncated or corrupted file?)")
    return ids, X


def read_full_and_archive(full, archive):
    """:func:`read_full` and :func:`read_archive` in one child process."""
    d_full, d_arch = _run([("full", full), ("archive", archive)])
    return _full_arrays(full, d_full), _archive_arrays(archive, d_arch)
