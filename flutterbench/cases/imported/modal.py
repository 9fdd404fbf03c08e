"""Modal data: natural frequencies, generalised masses and mode shapes at stations.

Three CSV tables (comma- or white-space-separated, ``#`` comments):

- modes: ``mode, frequency_hz, generalized_mass`` (Hz; kg for shapes in m);
- stations: header ``station, position, mass, mass_moment[, tributary]
  [, mass_ux, mass_uy, mass_ry, mass_rz]``: position along the deck (m),
  deck mass (kg/m, the vertical ``uz`` one) and mass moment (kg m^2/m,
  about the deck axis, ``rx``) per length there (for the mode labels and
  the Selberg and Van der Put estimates), tributary length (m, default:
  half the distance to each neighbour), and optionally the rigid-section
  mass per length of the other components (kg/m for ``ux``, ``uy``,
  default ``mass``; kg m^2/m for ``ry``, ``rz``, default 0): where they
  differ (a support holds one direction and not another, masses on arms)
  the mode labels and energy shares need them to equal the source model's;
- shapes: header ``mode, station, ux, uy, uz, rx[, ry, rz]`` (any order;
  ``uz`` and ``rx`` required, others default to zero): the rigid motion of
  the deck section at each station in each mode, in the bridge axes (x
  along the deck, y lateral, z up), for the generalised masses given.
"""
from __future__ import annotations

import numpy as np

from ...structure.model import COMPONENTS
from .readers import ModelFileError, _float, _int, _rows


def _header(path, head, required, optional=()):
    if head is None:
        raise ModelFileError(f"{path}: needs a header line naming the columns "
                             f"({', '.join(required + optional)})")
    cols = [h.strip().lower() for h in head]
    for c in cols:
        if c not in required + optional:
            raise ModelFileError(f"{path}: unknown column {c!r} (valid: "
                                 f"{', '.join(required + optional)})")
    for c in required:
        if c not in cols:
            raise ModelFileError(f"{path}: missing column {c!r}")
    return {c: k for k, c in enumerate(cols)}


def read_modes(path):
    """Frequencies (Hz) and generalised masses of the modes, ordered by mode number."""
    rows, _ = _rows(path)
    if not rows:
        raise ModelFileError(f"{path}: no modes")
    num, f, m = [], [], []
    for line, tok in rows:
        if len(tok) != 3:
            raise ModelFileError(f"{path}:{line}: a mode line is 'mode, frequency_hz, "
                                 f"generalized_mass', got {len(tok)} fields")
        num.append(_int(path, line, tok[0], "the mode number"))
        f.append(_float(path, line, tok[1], "the frequency"))
        m.append(_float(path, line, tok[2], "the generalised mass"))
        if not f[-1] > 0 or not m[-1] > 0:
            raise ModelFileError(f"{path}:{line}: frequency and generalised mass must be "
                                 f"positive, got {tok[1]}, {tok[2]}")
    num = np.array(num)
    if sorted(num.tolist()) != list(range(1, len(num) + 1)):
        raise ModelFileError(f"{path}: the mode numbers must be 1..{len(num)}, each once")
    o = np.argsort(num)
    f = np.array(f)[o]
    down = np.flatnonzero(np.diff(f) < 0)
    if down.size:  # renumbering them by frequency would change what `modes = [..]` means
        k = int(down[0])
        raise ModelFileError(f"{path}: the modes must be numbered by increasing frequency: "
                             f"mode {k + 2} ({f[k + 1]:g} Hz) is below mode {k + 1} "
                             f"({f[k]:g} Hz)")
    return f, np.array(m)[o]


#: optional per-length mass columns of a stations table -> component (0-5)
MASS_COLUMNS = {"mass_ux": 0, "mass_uy": 1, "mass_ry": 4, "mass_rz": 5}


def read_modal_stations(path):
    """Station ids, positions (m), mass per length (n, 6; kg/m and kg m^2/m,
    components ux..rz) and tributary lengths (or None)."""
    rows, head = _rows(path)
    col = _header(path, head, ("station", "position", "mass", "mass_moment"),
                  ("tributary",) + tuple(MASS_COLUMNS))
    ids, pos, mass, trib = [], [], [], []
    for line, tok in rows:
        if len(tok) != len(col):
            raise ModelFileError(f"{path}:{line}: expected {len(col)} fields, got {len(tok)}")
        ids.append(tok[col["station"]])
        pos.append(_float(path, line, tok[col["position"]], "the position"))
        m = _float(path, line, tok[col["mass"]], "the mass")
        row = [m, m, m, _float(path, line, tok[col["mass_moment"]], "the mass moment"), 0.0, 0.0]
        for name, c in MASS_COLUMNS.items():
            if name in col:
                row[c] = _float(path, line, tok[col[name]], f"the {name}")
        if min(row) < 0:
            raise ModelFileError(f"{path}:{line}: masses and mass moments must be "
                                 f"non-negative")
        mass.append(row)
        if "tributary" in col:
            trib.append(_float(path, line, tok[col["tributary"]], "the tributary length"))
    if len(set(ids)) != len(ids):
        raise ModelFileError(f"{path}: a station is listed twice")
    if len(ids) < 2:
        raise ModelFileError(f"{path}: need at least two stations")
    return ids, np.array(pos), np.array(mass), (np.array(trib) if trib else None)


def read_modal(modes_path, shapes_path, stations_path):
    """All modal data.

    Returns
    -------
    omega : ndarray, shape (m,), rad/s
    generalized_mass : ndarray, shape (m,)
    shapes : ndarray, shape (n, 6, m)
    positions : ndarray, shape (n,), m
    mass : ndarray, shape (n, 6), kg and kg m^2 (per station: per length x tributary)
    tributary : ndarray, shape (n,), or None
    """
    freq, gm = read_modes(modes_path)
    ids, pos, per_length, trib = read_modal_stations(stations_path)
    station = {s: k for k, s in enumerate(ids)}
    rows, head = _rows(shapes_path)
    col = _header(shapes_path, head, ("mode", "station", "uz", "rx"),
                  ("ux", "uy", "ry", "rz"))
    n, m = len(ids), len(freq)
    shapes = np.zeros((n, 6, m))
    seen = np.zeros((n, m), bool)
    comps = [(c, COMPONENTS.index(c)) for c in COMPONENTS if c in col]
    for line, tok in rows:
        if len(tok) != len(col):
            raise ModelFileError(f"{shapes_path}:{line}: expected {len(col)} fields, "
                                 f"got {len(tok)}")
        j = _int(shapes_path, line, tok[col["mode"]], "the mode number") - 1
        s = tok[col["station"]]
        if not 0 <= j < m:
            raise ModelFileError(f"{shapes_path}:{line}: mode {j + 1} is not in {modes_path}")
        if s not in station:
            raise ModelFileError(f"{shapes_path}:{line}: station {s!r} is not in "
                                 f"{stations_path}")
        k = station[s]
        if seen[k, j]:
            raise ModelFileError(f"{shapes_path}:{line}: mode {j + 1} at station {s} given twice")
        seen[k, j] = True
        for name, c in comps:
            shapes[k, c, j] = _float(shapes_path, line, tok[col[name]], name)
    if not seen.all():
        k, j = np.argwhere(~seen)[0]
        raise ModelFileError(f"{shapes_path}: no shape of mode {j + 1} at station {ids[k]}")
    from ...structure.sections import _tributary
    try:
        t = _tributary(pos, trib, [f"station {s}" for s in ids])
    except ValueError as exc:
        raise ModelFileError(f"{stations_path}: {exc}") from None
    return 2 * np.pi * freq, gm, shapes, pos, per_length * t[:, None], t
