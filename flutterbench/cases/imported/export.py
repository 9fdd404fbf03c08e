"""Export a case as files another program (or flutterbench) can import.

``format='matrix-market'`` writes the stiffness and mass matrices on the
independent DOFs (``stiffness.mtx``, ``mass.mtx``, 17 significant digits:
an exact round trip), the DOF map (``dofs.csv``: node, dof per matrix
row), the node coordinates (``nodes.csv``), the aerodynamic stations
(``stations.csv``: station, node, tributary) and ``case.toml`` that imports
them.  ``format='modal'`` writes the lowest natural modes instead
(``modes.csv``, ``shapes.csv`` at the stations, ``stations.csv`` with
position and the rigid-section mass of every component per length).  A
derivative table of the case is copied beside them.

Which modes ``'modal'`` writes by default (:func:`modes_to_write`): every
mode the re-imported model needs for the same flutter answer and the same
certificate as the original, i.e. the case's flutter band
(:func:`flutterbench.band.flutter_band`, what every solver's default modes
choose from) and the certificate's basis for a solver using all of it
(natural modes up to :data:`~flutterbench.band.CERTIFICATE_FACTOR` x f_T1,
at least 1.5 x the band; :func:`~flutterbench.solvers.certificate.certificate_need`),
and, unless that basis reaches past its frequency limit already, the first
mode above the limit: a modal model cannot compute more modes, and only a
mode at or beyond the limit shows that none below it is missing
(:mod:`flutterbench.solvers.coverage`).  The band's modes are written as
the problem holds them (the same vectors), the others from one eigen-solve.
An explicit ``n_modes`` writes the lowest ``n_modes``; a model whose modes
do not reach what the certificate needs is then solved "not certified".
The written ``case.toml`` records the modes and the rule that chose them
(comments, and a note in its description).
"""
from __future__ import annotations

import shutil
from dataclasses import dataclass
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


def export_case(case, directory, fmt: str = "matrix-market", n_modes: int | None = None
                ) -> Path:
    """Write a case's model in an importable form; returns ``directory/case.toml``.

    Parameters
    ----------
    case : Case
    directory : str or Path
        Created if needed; existing files of the same names are replaced.
    fmt : {'matrix-market', 'modal'}
    n_modes : int, optional
        Modes written by ``'modal'`` (the lowest ones).  Default: every mode
        the flutter band and the certificate need, and the first above the
        certificate's limit (see the module docstring).  Refused with
        ``'matrix-market'``, which writes the matrices.
    """
    if fmt not in EXPORT_FORMATS:
        raise ValueError(f"export format must be one of {', '.join(EXPORT_FORMATS)}, "
                         f"got {fmt!r}")
    if n_modes is not None:
        if fmt != "modal":
            raise ValueError(f"n_modes is for format 'modal' (natural modes); format {fmt!r} "
                             f"writes the matrices, got n_modes={n_modes!r}")
        if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) \
                or n_modes < 1:
            raise ValueError(f"n_modes must be a positive integer, got {n_modes!r}")
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    if fmt == "modal":
        lines = _modal(case, out, n_modes)
    else:
        system = _system(case)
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


@dataclass(frozen=True)
class ModesToWrite:
    """The natural modes a modal export writes, and why.

    Attributes
    ----------
    frequencies : ndarray, shape (m,), Hz
    shapes : ndarray, shape (nq, m)
        Mass-normalised shapes on the model's independent DOFs.
    rule : str
        The rule that chose them, in words.
    notes : tuple of str
        The band, f_T1 and the certificate's limit they were chosen from.
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    rule: str
    notes: tuple = ()
    system: object = None       # the model the shapes belong to

    @property
    def n_modes(self) -> int:
        return len(self.frequencies)


def _lowest(problem, n):
    """The lowest ``n`` natural modes: the problem's own first, then one eigen-solve."""
    band = problem.modes
    if n <= band.n_modes:
        return band.frequencies[:n], band.shapes[:, :n]
    more = natural_modes(problem.system, int(n))
    return (np.concatenate([band.frequencies, more.frequencies[band.n_modes:]]),
            np.hstack([band.shapes, more.shapes[:, band.n_modes:]]))


def modes_to_write(case, n_modes=None) -> ModesToWrite:
    """The natural modes ``export_case(case, ..., 'modal', n_modes)`` writes.

    Parameters
    ----------
    case : Case
    n_modes : int, optional
        The lowest ``n_modes`` (default: see the module docstring).
    """
    from ...band import available_modes
    from ...solvers.certificate import certificate_need
    from ..build import build_problem
    problem = build_problem(case, damping_ratio=None)
    band = problem.band
    notes = [f"band: {band.rule} ({band.n_modes} modes)"]
    if band.torsion_mode:
        notes.append(f"first torsional deck mode f_T1: mode {band.torsion_mode}, "
                     f"{band.torsion_frequency:.6g} Hz")
    f_cut, at_least, rule = certificate_need(problem, problem.modes.n_modes)
    notes.append(f"certificate of a solver using the whole band: {rule}")
    if n_modes is not None:
        f, V = _lowest(problem, int(n_modes))
        return ModesToWrite(f, V, f"the lowest {len(f)} natural modes, given (n_modes)",
                            tuple(notes), problem.system)
    avail = available_modes(problem.system) if problem.physical else problem.system.n_dofs
    basis = problem.extended_modes(f_cut, at_least)
    need = basis.n_modes
    past = basis.frequencies[-1] >= f_cut          # its count took it past the limit
    n = need if past else min(need + 1, avail)
    f, V = _lowest(problem, n)
    what = f"every natural mode of the band and of the certificate's basis ({need})"
    if past:
        what += f", which reaches past its limit {f_cut:.6g} Hz"
    elif n > need:
        what += f", and the first above its limit {f_cut:.6g} Hz"
    else:
        what += ": the model has no more"
    return ModesToWrite(f, V, what, tuple(notes), problem.system)


def _modal(case, out, n_modes):
    chosen = modes_to_write(case, n_modes)
    V, system = chosen.shapes, chosen.system
    sections = stations_of(system).sections
    gm = np.einsum("ik,ik->k", V, system.M @ V)
    r = sections.motion(V)                                   # (n, 6, m)
    (out / "modes.csv").write_text("mode,frequency_hz,generalized_mass\n" + "".join(
        f"{k + 1},{_g(f)},{_g(g)}\n" for k, (f, g) in enumerate(zip(chosen.frequencies, gm))),
        encoding="utf-8")
    (out / "shapes.csv").write_text("mode,station," + ",".join(COMPONENTS) + "\n" + "".join(
        f"{j + 1},{s + 1}," + ",".join(_g(v) for v in r[s, :, j]) + "\n"
        for j in range(r.shape[2]) for s in range(r.shape[0])), encoding="utf-8")
    t = sections.tributary
    # every component's rigid-section mass per length (a support holds uz but not ux at
    # a tower, arms add rz inertia): the labels and energy shares need all of them
    per = np.divide(sections.mass, t[:, None], out=np.zeros_like(sections.mass),
                    where=t[:, None] > 0)
    cols = {"mass": 2, "mass_moment": 3, "mass_ux": 0, "mass_uy": 1, "mass_ry": 4,
            "mass_rz": 5}
    (out / "stations.csv").write_text(
        "station,position,tributary," + ",".join(cols) + "\n" + "".join(
            f"{s + 1},{_g(x)},{_g(c)}," + ",".join(_g(per[s, k]) for k in cols.values()) + "\n"
            for s, (x, c) in enumerate(zip(sections.positions, t))), encoding="utf-8")
    f = chosen.frequencies
    record = [f"# exported by flutterbench from {case.name!r}: natural modes 1..{len(f)} "
              f"({f[0]:.6g} to {f[-1]:.6g} Hz)", f"# modes written: {chosen.rule}"] + [
        f"# {n}" for n in chosen.notes]
    return record + _head(case, f"(exported by flutterbench: natural modes 1..{len(f)}, "
                                f"{chosen.rule})") + [
        "[model]", 'format = "modal"', 'modes = "modes.csv"', 'shapes = "shapes.csv"',
        'stations = "stations.csv"'] + _deck_lines(system, sections)
