"""Case-file texts and small models written to a folder."""
import importlib
from pathlib import Path

import scipy.io as sio
import scipy.sparse as sp

from flutterbench.cases import Case, uniform_deck
from flutterbench.structure import Section

# the module (the package's attribute case1 is the function)
c1 = importlib.import_module("flutterbench.cases.case1")

ROOT = Path(__file__).resolve().parents[2]
#: the example case file of case 1 (``examples/case1.toml``)
CASE1 = (ROOT / "examples" / "case1.toml").read_text()

#: a three-node cantilever frame in the case-file format
FRAME = """
[frame]
nodes = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [20.0, 0.0, 0.0]]
[frame.sections.s]
EA = 1e10
EI_y = 1e9
EI_z = 1e9
GJ = 1e9
mass = 100.0
mass_moment = 10.0
[[frame.beams]]
nodes = [0, 1, 2]
section = "s"
[frame.supports]
0 = "all"
"""


def edit(old, new, text=CASE1):
    """``text`` with ``old`` replaced by ``new`` (``old`` must be there)."""
    assert old in text, old
    return text.replace(old, new)


def write_mtx(path, A, symmetry="general"):
    """A matrix in Matrix Market format."""
    sio.mmwrite(str(path), sp.coo_matrix(A), symmetry=symmetry)


def matrix_case(tmp_path, K, M, dofs, nodes, deck, model="", name="case.toml",
                symmetry="general"):
    """A matrix-market model in tmp_path: k.mtx, m.mtx, dofs.csv (``dofs``:
    (node, component) per row), nodes.csv (``nodes``: node ids along x, 10 m
    apart) and the case file ``name`` (extra ``model`` keys, ``deck`` lines);
    returns the case file's path."""
    write_mtx(tmp_path / "k.mtx", K, symmetry)
    write_mtx(tmp_path / "m.mtx", M, symmetry)
    (tmp_path / "dofs.csv").write_text("".join(f"{n},{c}\n" for n, c in dofs))
    (tmp_path / "nodes.csv").write_text("".join(f"{n},{10 * i},0,0\n"
                                                for i, n in enumerate(nodes)))
    p = tmp_path / name
    p.write_text(f'[model]\nformat = "matrix-market"\nstiffness = "k.mtx"\nmass = "m.mtx"\n'
                 f'dofs = "dofs.csv"\nnodes = "nodes.csv"\n{model}'
                 f'[deck]\nwidth = 1.0\n{deck}')
    return p


def scaled_case1(stiffness=1.0, mass=1.0):
    """case1 rebuilt with every section stiffness x stiffness, masses x mass."""
    sec = Section(EA=c1.EA * stiffness, EI_y=c1.EI_VERTICAL * stiffness,
                  EI_z=c1.EI_LATERAL * stiffness, GJ=c1.GJ * stiffness, mass=c1.MASS * mass,
                  mass_moment=c1.MASS_MOMENT * mass)
    st = uniform_deck(c1.SPAN, 30, c1.WIDTH, sec, "simply-supported", name="case1")
    return Case(name="case1", structure=st, air_density=c1.AIR_DENSITY)
