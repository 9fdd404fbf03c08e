"""Export a case as files another program (or flutterbench) can import.

``format='matrix-market'`` writes the stiffness and mass matrices on the
independent DOFs (``stiffness.mtx``, ``mass.mtx``, 17 significant digits:
an exact round trip), the DOF map (``dofs.csv``: node, dof per matrix
row), the node coordinates (``nodes.csv``), the aerodynamic stations
(``stations.csv``: station, node, tributary) and ``case.toml`` that imports
them.  ``format='modal'`` writes the lowest natural modes instead
(``modes.csv``, ``shapes.csv`` at the stations, ``stations.csv`` with
position, mass and mass moment per length).  A derivative table of the case
is copied beside them.
"""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import scipy.io as sio

from ...aero.stations import stations_of
from ...structure import AssembledSystem, ModalSystem, assemble, natural_modes
from ...structure.model import COMPONENTS

EXPORT_FORMATS = ("matrix-market", "modal")


def _g(x) -> str:
    """A float with 17 significant digits (exact round trip)."""
    return repr(float(x))


def _system(case):
    if case.system is not None:
        return case.system
    return assemble(case.structure, case.mass_kind)


def _dof_map(system):
    if isinstance(system, AssembledSystem):
        d = np.asarray(system.dofs)
        return d // 6, d % 6
    return system.dof_nodes, system.dof_components


def _nodes(system):
    if isinstance(system, AssembledSystem):
        X = system.structure.nodes
        return np.arange(len(X)), X
    return system.node_ids, system.coordinates


def _toml_str(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _head(case, note):
    desc = (case.description or "") + (" " if case.description else "") + note
    return [f"name = {_toml_str(case.name)}", f"description = {_toml_str(desc)}", ""]


def _tail(case, out: Path):
    lines = ["", "[aero]", f"air_density = {_g(case.air_density)}"]
    d = case.derivatives
    if isinstance(d, Path) or (isinstance(d, str) and Path(d).suffix.lower() == ".csv"):
        src = Path(d)
        shutil.copyfile(src, out / src.name)
        d = src.name
    lines.append(f"derivatives = {_toml_str(str(d))}")
    keys = {"convention": "derivative_convention", "layout": "derivative_layout",
            "out_of_range": "out_of_range"}
    for k, v in case.derivative_options.items():
        lines.append(f"{keys[k]} = {_toml_str(str(v))}")
    if case.damping_ratio is not None:
        lines += ["", "[damping]", f"ratio = {_g(case.damping_ratio)}"]
    return lines


def _deck_lines(system, sections):
    if system.deck_width is None:   # a modal model imported without [deck]
        return []
    lines = ["", "[deck]", f"width = {_g(system.deck_width)}"]
    if sections.symmetry is not None:
        lines.append(f"symmetry = {_g(sections.symmetry)}")
    return lines


def export_case(case, directory, fmt: str = "matrix-market", n_modes: int = 10) -> Path:
    """Write a case's model in an importable form; returns ``directory/case.toml``.

    Parameters
    ----------
    case : Case
    directory : str or Path
        Created if needed; existing files of the same names are replaced.
    fmt : {'matrix-market', 'modal'}
    n_modes : int
        Modes written by ``'modal'``.
    """
    if fmt not in EXPORT_FORMATS:
        raise ValueError(f"export format must be one of {', '.join(EXPORT_FORMATS)}, "
                         f"got {fmt!r}")
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    system = _system(case)
    if fmt == "modal":
        lines = _modal(case, system, out, n_modes)
    else:
        if isinstance(system, ModalSystem):
            raise ValueError(f"the case {case.name!r} is a modal model: it has no matrices to "
                             f"export (use format 'modal')")
        lines = _matrices(case, system, out)
    path = out / "case.toml"
    path.write_text("\n".join(lines + _tail(case, out)) + "\n", encoding="utf-8")
    return path


def _matrices(case, system, out):
    for name, A in (("stiffness", system.K), ("mass", system.M)):
        sio.mmwrite(str(out / f"{name}.mtx"), A.tocoo(), symmetry="symmetric", precision=17,
                    comment=f"{name} matrix of {case.name} (flutterbench export)")
    nodes, comps = _dof_map(system)
    (out / "dofs.csv").write_text("node,dof\n" + "".join(
        f"{int(n)},{COMPONENTS[int(c)]}\n" for n, c in zip(nodes, comps)), encoding="utf-8")
    ids, X = _nodes(system)
    lines = _head(case, "(exported by flutterbench: matrices)") + [
        "[model]", 'format = "matrix-market"', 'stiffness = "stiffness.mtx"',
        'mass = "mass.mtx"', 'dofs = "dofs.csv"']
    if X is not None:
        (out / "nodes.csv").write_text("node,x,y,z\n" + "".join(
            f"{int(i)},{_g(x)},{_g(y)},{_g(z)}\n" for i, (x, y, z) in zip(ids, X)),
            encoding="utf-8")
        lines.append('nodes = "nodes.csv"')
    try:
        sections = stations_of(system).sections
    except ValueError:
        return lines  # no deck stations: `flutterbench modes` only
    (out / "stations.csv").write_text("station,node,tributary\n" + "".join(
        f"{k + 1},{n},{_g(t)}\n" for k, (grp, t) in
        enumerate(zip(sections.nodes, sections.tributary)) for n in grp), encoding="utf-8")
    lines += _deck_lines(system, sections) + ['stations = "stations.csv"']
    yz = sections.reference[:, 1:]
    if np.all(yz == yz[0]):
        lines.append(f"reference = [{_g(yz[0, 0])}, {_g(yz[0, 1])}]")
    return lines


def _modal(case, system, out, n_modes):
    modes = natural_modes(system, int(n_modes))
    sections = stations_of(system).sections
    V = modes.shapes
    gm = np.einsum("ik,ik->k", V, system.M @ V)
    r = sections.motion(V)                                   # (n, 6, m)
    (out / "modes.csv").write_text("mode,frequency_hz,generalized_mass\n" + "".join(
        f"{k + 1},{_g(f)},{_g(g)}\n" for k, (f, g) in enumerate(zip(modes.frequencies, gm))),
        encoding="utf-8")
    (out / "shapes.csv").write_text("mode,station," + ",".join(COMPONENTS) + "\n" + "".join(
        f"{j + 1},{s + 1}," + ",".join(_g(v) for v in r[s, :, j]) + "\n"
        for j in range(r.shape[2]) for s in range(r.shape[0])), encoding="utf-8")
    t = sections.tributary
    per = lambda a: np.divide(a, t, out=np.zeros_like(a), where=t > 0)  # noqa: E731
    m, Im = per(sections.mass[:, 2]), per(sections.mass[:, 3])
    (out / "stations.csv").write_text("station,position,mass,mass_moment,tributary\n" + "".join(
        f"{s + 1},{_g(x)},{_g(a)},{_g(b)},{_g(c)}\n" for s, (x, a, b, c) in
        enumerate(zip(sections.positions, m, Im, t))), encoding="utf-8")
    return _head(case, f"(exported by flutterbench: {modes.n_modes} natural modes)") + [
        "[model]", 'format = "modal"', 'modes = "modes.csv"', 'shapes = "shapes.csv"',
        'stations = "stations.csv"'] + _deck_lines(system, sections)
