"""The ``[frame]`` table of a case file: a general 3D frame model.

::

    [frame]
    nodes = [[0.0, 0.0, 0.0], [50.0, 0.0, 0.0], [100.0, 0.0, 0.0]]  # m, numbered from 0
    deck_nodes = [0, 1, 2]     # optional (default: every node); aero forces, mode labels
    deck_width = 40.0          # optional, m (default 1)
    symmetry_x = 50.0          # optional, m: plane x = symmetry_x for S/A labels

    [frame.sections.deck]      # any number of named sections
    EA = 2.1e12                # N
    EI_y = 2.1e12              # N m^2, bending about local y' (vertical for v = z)
    EI_z = 1.8e13              # N m^2, bending about local z'
    GJ = 4.1e11                # N m^2
    mass = 2.0e4               # kg/m, optional (default 0)
    mass_moment = 4.5e6        # kg m^2/m, optional (default 0)

    [[frame.beams]]
    nodes = [0, 1, 2]          # a chain of beam elements through these nodes
    section = "deck"
    orientation = [0, 0, 1]    # optional, a vector in the local x'-z' plane

    [[frame.trusses]]          # cables, hangers: nodes, EA (N); mass (kg/m), tension (N)
    [[frame.point_masses]]     # node; mass (kg), inertia = [Ix, Iy, Iz] (kg m^2)
    [[frame.springs]]          # node; stiffness = six values (N/m, N m/rad)
    [[frame.rigid_links]]      # master; slave (a node or a list of nodes)

    [frame.supports]           # node = fixed components, "all" or "pinned" (ux, uy, uz)
    0 = ["ux", "uy", "uz", "rx"]
    2 = ["uy", "uz", "rx"]
"""
from __future__ import annotations

import numpy as np

from ..structure import (
    COMPONENTS, Beam, PointMass, RigidLink, Section, Spring, Structure, Truss,
)
from ..structure.assembly import check_model_size
from ..structure.model import MAX_COORDINATE
from ._fields import Fields

KEYS = ("nodes", "sections", "beams", "trusses", "point_masses", "springs", "rigid_links",
        "supports", "deck_nodes", "deck_width", "symmetry_x")
_SUPPORT_WORDS = {"all": COMPONENTS, "pinned": ("ux", "uy", "uz")}


def _entries(f: Fields, frame, key):
    items = frame.get(key, [])
    if not isinstance(items, list) or not all(isinstance(t, dict) for t in items):
        raise f.error(f"[frame] {key} must be an array of tables ([[frame.{key}]])")
    return [(t, f"frame.{key}[{k}]") for k, t in enumerate(items)]


def _node(f: Fields, value, where, key, n):
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < n:
        raise f.error(f"[{where}] {key} must be a node index in 0..{n - 1}, got {value!r}")
    return value


def _chain(f: Fields, t, where, X):
    nodes = t["nodes"]
    if not isinstance(nodes, list) or len(nodes) < 2:
        raise f.error(f"[{where}] nodes must be a list of at least two node indices")
    nodes = [_node(f, v, where, "nodes", len(X)) for v in nodes]
    tiny = 1e-9 * max(float(np.abs(X).max()), 1.0)  # as Structure's zero-length check
    for i, j in zip(nodes[:-1], nodes[1:]):
        if np.linalg.norm(X[j] - X[i]) <= tiny:
            raise f.error(f"[{where}] nodes: zero-length element between nodes {i} and {j}")
    return list(zip(nodes[:-1], nodes[1:]))


def _sections(f: Fields, frame):
    tables = f.table(frame.get("sections", {}), "frame.sections")
    out = {}
    for name, t in tables.items():
        where = f"frame.sections.{name}"
        f.keys(t, where, ("EA", "EI_y", "EI_z", "GJ"), ("mass", "mass_moment"))
        v = {k: f.number(t, k, where) for k in ("EA", "EI_y", "EI_z", "GJ")}
        for k in ("mass", "mass_moment"):
            v[k] = f.number(t, k, where, "non-negative", default=0.0)
        out[name] = Section(**v)
    return out


def _supports(f: Fields, frame, n):
    table = f.table(frame.get("supports", {}), "frame.supports")
    out = {}
    for key, comps in table.items():
        if not key.isdigit() or not int(key) < n:
            raise f.error(f"[frame.supports] key {key!r} must be a node index in 0..{n - 1}")
        if isinstance(comps, str) and comps in _SUPPORT_WORDS:
            comps = _SUPPORT_WORDS[comps]
        if not isinstance(comps, (list, tuple)) or not all(c in COMPONENTS for c in comps):
            raise f.error(f"[frame.supports] {key} must be 'all', 'pinned' or a list of "
                          f"components ({', '.join(COMPONENTS)}), got {comps!r}")
        out[int(key)] = tuple(comps)
    return out


def _check_size(f: Fields, frame, n_nodes):
    """Refuse, before building them, more elements than memory can assemble."""
    count = 0
    for key in ("beams", "trusses"):
        for t, _ in _entries(f, frame, key):
            nodes = t.get("nodes")
            count += max(len(nodes) - 1, 0) if isinstance(nodes, list) else 0
    try:
        check_model_size(n_nodes, count, "the frame")
    except ValueError as exc:
        raise f.error(f"[frame] {exc}") from None


def build_frame(f: Fields, frame, name, description, assumptions=()) -> Structure:
    """A :class:`Structure` from the ``[frame]`` table (see the module docstring)."""
    f.keys(frame, "frame", ("nodes",), KEYS[1:])
    raw = frame["nodes"]
    if not isinstance(raw, list) or not raw or not all(
            isinstance(p, list) and len(p) == 3 and all(
                isinstance(c, (int, float)) and not isinstance(c, bool) for c in p)
            for p in raw):
        raise f.error("[frame] nodes must be a non-empty list of [x, y, z] coordinates (m)")
    X = np.array(raw, float)
    if not np.all(np.isfinite(X)):
        raise f.error("[frame] nodes must have finite coordinates")
    if np.abs(X).max() > MAX_COORDINATE:
        k = int(np.argmax(np.abs(X).max(axis=1)))
        raise f.error(f"[frame] nodes: node {k} at {', '.join(f'{c:g}' for c in X[k])} m is "
                      f"beyond {MAX_COORDINATE:g} m of the origin: coordinates are in metres")
    n = len(X)
    _check_size(f, frame, n)
    sections = _sections(f, frame)
    elements = []
    for t, where in _entries(f, frame, "beams"):
        f.keys(t, where, ("nodes", "section"), ("orientation", "group"))
        sec = f.string(t, "section", where, choices=sorted(sections) or ["(none defined)"])
        v = f.numbers(t, "orientation", where, size=3, default=(0.0, 0.0, 1.0))
        if not any(v):
            raise f.error(f"[{where}] orientation must be a non-zero vector, got {list(v)}")
        group = f.string(t, "group", where, default="beam")
        for i, j in _chain(f, t, where, X):
            d = (X[j] - X[i]) / np.linalg.norm(X[j] - X[i])
            if np.linalg.norm(np.cross(v, d)) < 1e-8 * np.linalg.norm(v):
                raise f.error(f"[{where}] orientation {v} is parallel to the element axis "
                              f"from node {i} to node {j}: give a vector in the element's "
                              f"local x'-z' plane")
            elements.append(Beam(i, j, sections[sec], v, group))
    for t, where in _entries(f, frame, "trusses"):
        f.keys(t, where, ("nodes", "EA"), ("mass", "tension", "group"))
        ea = f.number(t, "EA", where)
        mass = f.number(t, "mass", where, "non-negative", default=0.0)
        tension = f.number(t, "tension", where, None, default=0.0)
        group = f.string(t, "group", where, default="truss")
        elements += [Truss(i, j, ea, mass, tension, group) for i, j in _chain(f, t, where, X)]
    masses = []
    for t, where in _entries(f, frame, "point_masses"):
        f.keys(t, where, ("node",), ("mass", "inertia"))
        masses.append(PointMass(
            _node(f, t["node"], where, "node", n),
            f.number(t, "mass", where, "non-negative", default=0.0),
            f.numbers(t, "inertia", where, 3, "non-negative", default=(0.0, 0.0, 0.0))))
    springs = []
    for t, where in _entries(f, frame, "springs"):
        f.keys(t, where, ("node", "stiffness"))
        springs.append(Spring(_node(f, t["node"], where, "node", n),
                              f.numbers(t, "stiffness", where, 6, "non-negative")))
    if not (elements or springs or masses):
        raise f.error("[frame] has no [[frame.beams]], [[frame.trusses]], [[frame.springs]] or "
                      "[[frame.point_masses]]: nothing to analyse")
    supports = _supports(f, frame, n)
    links = _rigid_links(f, frame, n, supports)
    deck = frame.get("deck_nodes", list(range(n)))
    if not isinstance(deck, list):
        raise f.error("[frame] deck_nodes must be a list of node indices")
    deck = tuple(_node(f, d, "frame", "deck_nodes", n) for d in deck)
    _check_deck(f, X, deck, "deck_nodes" in frame)
    symmetry = (f.number(frame, "symmetry_x", "frame", None)
                if "symmetry_x" in frame else None)
    width = f.number(frame, "deck_width", "frame", default=1.0)
    try:
        return Structure(
            nodes=X, elements=tuple(elements), supports=supports,
            point_masses=tuple(masses), springs=tuple(springs), rigid_links=tuple(links),
            deck_nodes=deck, deck_width=width, symmetry_x=symmetry, name=name,
            description=description, assumptions=tuple(assumptions))
    except ValueError as exc:  # (InputTypeError too; a plain TypeError is a bug)
        raise f.error(f"[frame] {exc}") from None


def _check_deck(f: Fields, X, deck, given):
    """The deck carries the wind: at least two nodes, in order along +x on a
    straight line (what the aeroelastic matrices need)."""
    what = "[frame] deck_nodes" if given else "[frame] nodes (the deck by default)"
    if len(deck) < 2:
        raise f.error(f"{what} must name at least two deck nodes (the wind acts on the deck "
                      f"between them), got {list(deck)}")
    P = X[list(deck)]
    d = np.diff(P, axis=0)
    seg = np.linalg.norm(d, axis=1)
    if np.any(d[:, 0] <= 0) or np.any(np.abs(d[:, 1:]).max(axis=1) > 1e-6 * seg):
        k = int(np.flatnonzero((d[:, 0] <= 0) | (np.abs(d[:, 1:]).max(axis=1) > 1e-6 * seg))[0])
        raise f.error(f"{what}: the deck nodes must follow one another along +x on a straight "
                      f"line (y and z constant), but node {deck[k + 1]} at "
                      f"{', '.join(f'{c:g}' for c in P[k + 1])} m follows node {deck[k]} at "
                      f"{', '.join(f'{c:g}' for c in P[k])} m; list deck_nodes in order")


def _rigid_links(f: Fields, frame, n, supports):
    """The ``[[frame.rigid_links]]``, checked here so that errors name the entry."""
    links, master_of = [], {}
    for t, where in _entries(f, frame, "rigid_links"):
        f.keys(t, where, ("master", "slave"))
        master = _node(f, t["master"], where, "master", n)
        slaves = t["slave"] if isinstance(t["slave"], list) else [t["slave"]]
        for s in slaves:
            s = _node(f, s, where, "slave", n)
            if s == master:
                raise f.error(f"[{where}] slave {s} is its own master")
            if s in master_of:
                raise f.error(f"[{where}] node {s} is already the slave of node "
                              f"{master_of[s][0]} ([{master_of[s][1]}])")
            if s in supports:
                raise f.error(f"[{where}] slave node {s} also has supports ([frame.supports] "
                              f"{s}): support its master instead")
            master_of[s] = (master, where)
            links.append(RigidLink(master, s))
    for s, (m, where) in master_of.items():
        seen = {s}
        while m in master_of:
            if m in seen:
                raise f.error(f"[{where}] rigid links form a cycle through node {s}")
            seen.add(m)
            m = master_of[m][0]
    return links
