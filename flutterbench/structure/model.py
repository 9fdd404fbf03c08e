"""Structural model as immutable dataclasses.

A :class:`Structure` holds nodes, elements, point masses, springs, rigid links
and supports.  It knows which nodes form the deck (for aerodynamic forces and
mode labels) and where its symmetry plane is, but nothing about wind.
Transformations return new objects (:meth:`Structure.renumbered`, ...).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np

from ..errors import InputTypeError

COMPONENTS = ("ux", "uy", "uz", "rx", "ry", "rz")
#: Largest node coordinate and deck width accepted, m (1000 km): larger values
#: are unit errors, and squared lengths of 1e154 m and more overflow.
MAX_COORDINATE = 1.0e6
_COMP_INDEX = {c: i for i, c in enumerate(COMPONENTS)}


def component_index(name: str) -> int:
    """Index 0-5 of a DOF component name (``ux`` ... ``rz``)."""
    try:
        return _COMP_INDEX[name]
    except KeyError:
        raise ValueError(
            f"unknown DOF component {name!r}; valid: {', '.join(COMPONENTS)}"
        ) from None


def _finite(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputTypeError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not np.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def _vector(name, value, size, allow_negative=False):
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputTypeError(f"{name} must be {size} numbers, got {value!r}") from None
    if v.shape != (size,):
        raise ValueError(f"{name} must have {size} components, got {value!r}")
    if not np.all(np.isfinite(v)) or (not allow_negative and np.any(v < 0)):
        req = "finite" if allow_negative else "non-negative and finite"
        raise ValueError(f"{name} must be {req}, got {value!r}")
    return tuple(float(x) for x in v)


def _node_index(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InputTypeError(f"{name} must be an integer node index, got {value!r}")
    return int(value)


def _positive(name, value, allow_zero=False):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputTypeError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not np.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        req = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name} must be {req} and finite, got {value!r}")
    return v


@dataclass(frozen=True)
class Section:
    """Beam cross-section properties.

    Parameters
    ----------
    EA : float, N
    EI_y : float, N m^2
        Bending about local y' (displacement along z'; vertical for a deck).
    EI_z : float, N m^2
        Bending about local z' (displacement along y'; lateral for a deck).
    GJ : float, N m^2
    mass : float, kg/m
    mass_moment : float, kg m^2/m
        Polar mass moment of inertia per length about the beam axis.
    """

    EA: float
    EI_y: float
    EI_z: float
    GJ: float
    mass: float = 0.0
    mass_moment: float = 0.0

    def __post_init__(self):
        for n in ("EA", "EI_y", "EI_z", "GJ"):
            object.__setattr__(self, n, _positive(n, getattr(self, n)))
        for n in ("mass", "mass_moment"):
            object.__setattr__(self, n, _positive(n, getattr(self, n), allow_zero=True))


@dataclass(frozen=True)
class Beam:
    """12-DOF Euler-Bernoulli beam between nodes ``i`` and ``j``.

    ``axial_force`` (N, positive in tension, default 0) is a pre-stress, e.g.
    from the dead load, that adds the beam's geometric stiffness.
    """

    i: int
    j: int
    section: Section
    orientation: tuple = (0.0, 0.0, 1.0)
    group: str = "beam"
    axial_force: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "i", _node_index("Beam.i", self.i))
        object.__setattr__(self, "j", _node_index("Beam.j", self.j))
        if not isinstance(self.section, Section):
            raise InputTypeError(
                f"Beam.section must be a Section, got {type(self.section).__name__}")
        v = _vector("Beam.orientation", self.orientation, 3, allow_negative=True)
        if not any(v):
            raise ValueError("Beam.orientation must be a non-zero vector")
        object.__setattr__(self, "orientation", v)


@dataclass(frozen=True)
class Truss:
    """Two-node truss / cable with elastic and geometric (tension) stiffness.

    ``EA`` in N (use the sag-corrected equivalent modulus for cables),
    ``mass`` in kg/m, ``tension`` in N (positive in tension).
    """

    i: int
    j: int
    EA: float
    mass: float = 0.0
    tension: float = 0.0
    group: str = "truss"

    def __post_init__(self):
        object.__setattr__(self, "i", _node_index("Truss.i", self.i))
        object.__setattr__(self, "j", _node_index("Truss.j", self.j))
        object.__setattr__(self, "EA", _positive("Truss.EA", self.EA))
        object.__setattr__(self, "mass", _positive("Truss.mass", self.mass, allow_zero=True))
        object.__setattr__(self, "tension", _finite("Truss.tension", self.tension))


@dataclass(frozen=True)
class PointMass:
    """Lumped mass (kg) with rotary inertias (kg m^2) about global axes."""

    node: int
    mass: float = 0.0
    inertia: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "node", _node_index("PointMass.node", self.node))
        object.__setattr__(self, "mass", _positive("PointMass.mass", self.mass, allow_zero=True))
        object.__setattr__(self, "inertia", _vector("PointMass.inertia", self.inertia, 3))


@dataclass(frozen=True)
class Spring:
    """Grounded spring at a node: stiffness per component (N/m or N m/rad)."""

    node: int
    stiffness: tuple = (0.0,) * 6

    def __post_init__(self):
        object.__setattr__(self, "node", _node_index("Spring.node", self.node))
        object.__setattr__(self, "stiffness", _vector("Spring.stiffness", self.stiffness, 6))


@dataclass(frozen=True)
class RigidLink:
    """Rigid arm: the slave node follows the master's rigid-body motion.

    ``u_s = u_m + theta_m x (x_s - x_m)`` and ``theta_s = theta_m``.
    """

    master: int
    slave: int

    def __post_init__(self):
        object.__setattr__(self, "master", _node_index("RigidLink.master", self.master))
        object.__setattr__(self, "slave", _node_index("RigidLink.slave", self.slave))


@dataclass(frozen=True)
class Structure:
    """A 3D frame model.

    Parameters
    ----------
    nodes : ndarray, shape (n, 3), m
        Coordinates; x along the deck, y lateral (the wind blows towards +y),
        z vertical up.
    elements : tuple of Beam or Truss
    supports : mapping node -> tuple of component names fixed to zero
    deck_nodes : tuple of int
        Deck (spine) nodes in order along the deck; the aerodynamic forces act
        there and mode labels are computed from their kinetic energy.
    deck_width : float, m
        Deck width B.
    symmetry_x : float or None, m
        x of the symmetry plane used for S/A labels (None: no labels S/A).
    """

    nodes: np.ndarray
    elements: tuple = ()
    supports: Mapping[int, tuple] = field(default_factory=dict)
    point_masses: tuple = ()
    springs: tuple = ()
    rigid_links: tuple = ()
    deck_nodes: tuple = ()
    deck_width: float = 1.0
    symmetry_x: float | None = None
    name: str = "structure"
    description: str = ""
    assumptions: tuple = ()

    def __post_init__(self):
        nodes = np.array(self.nodes, dtype=float)  # a copy: frozen below
        if nodes.ndim != 2 or nodes.shape[1] != 3 or len(nodes) == 0:
            raise ValueError(f"nodes must have shape (n, 3), got {nodes.shape}")
        if not np.all(np.isfinite(nodes)):
            raise ValueError("nodes contain non-finite coordinates")
        if np.abs(nodes).max() > MAX_COORDINATE:
            k = int(np.argmax(np.abs(nodes).max(axis=1)))
            raise ValueError(f"node {k} at {', '.join(f'{c:g}' for c in nodes[k])} m is beyond "
                             f"{MAX_COORDINATE:g} m of the origin: coordinates are in metres")
        nodes.setflags(write=False)
        object.__setattr__(self, "nodes", nodes)
        n = len(nodes)
        # lengths below this are zero to working precision of the coordinates
        tiny = 1e-9 * max(float(np.abs(nodes).max()), 1.0)

        def check(idx, what):
            if isinstance(idx, bool) or not isinstance(idx, (int, np.integer)):
                raise InputTypeError(f"{what} node index must be an integer, got {idx!r}")
            if not 0 <= int(idx) < n:
                raise ValueError(f"{what} refers to node {idx}, but there are {n} nodes")

        object.__setattr__(self, "elements", tuple(self.elements))
        for k, e in enumerate(self.elements):
            what = f"element {k} ({type(e).__name__})"
            if not isinstance(e, (Beam, Truss)):
                raise InputTypeError(
                    f"element {k} must be a Beam or Truss, got {type(e).__name__}")
            check(e.i, what)
            check(e.j, what)
            d = nodes[e.j] - nodes[e.i]
            length = float(np.linalg.norm(d))
            if length <= tiny:
                raise ValueError(
                    f"zero-length {what} between nodes {e.i} and {e.j} "
                    f"(both at {', '.join(f'{c:g}' for c in nodes[e.i])} m)")
            if isinstance(e, Beam):
                v = np.asarray(e.orientation)
                if np.linalg.norm(np.cross(v, d / length)) < 1e-8 * np.linalg.norm(v):
                    raise ValueError(
                        f"{what}: orientation {e.orientation} is parallel to the element "
                        f"axis from node {e.i} to node {e.j}")
        for attr, kind, fields in (("point_masses", PointMass, ("node",)),
                                   ("springs", Spring, ("node",)),
                                   ("rigid_links", RigidLink, ("master", "slave"))):
            items = tuple(getattr(self, attr))
            object.__setattr__(self, attr, items)
            for k, item in enumerate(items):
                if not isinstance(item, kind):
                    raise InputTypeError(
                        f"{attr}[{k}] must be a {kind.__name__}, got {type(item).__name__}")
                for f in fields:
                    check(getattr(item, f), f"{attr}[{k}] ({kind.__name__}.{f})")
        sup = {}
        for node, comps in dict(self.supports).items():
            check(node, "support")
            comps = (comps,) if isinstance(comps, str) else tuple(comps)
            for c in comps:
                component_index(c)
            sup[int(node)] = comps
        object.__setattr__(self, "supports", sup)
        for d in self.deck_nodes:
            check(d, "deck_nodes")
        object.__setattr__(self, "deck_nodes", tuple(int(d) for d in self.deck_nodes))
        object.__setattr__(self, "deck_width", _positive("deck_width", self.deck_width))
        if self.deck_width > MAX_COORDINATE:
            raise ValueError(f"deck_width = {self.deck_width:g} m is not a plausible deck width "
                             f"(at most {MAX_COORDINATE:g} m): lengths are in metres")
        if self.symmetry_x is not None:
            object.__setattr__(self, "symmetry_x", _finite("symmetry_x", self.symmetry_x))

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_dofs(self) -> int:
        """Number of DOFs before constraints (6 per node)."""
        return 6 * len(self.nodes)

    def dof(self, node: int, component: str) -> int:
        """Global index of a DOF of the unconstrained model."""
        return 6 * int(node) + component_index(component)

    def renumbered(self, permutation) -> "Structure":
        """A copy with node ``k`` moved to position ``permutation[k]``."""
        p = np.asarray(permutation, int)
        if sorted(p.tolist()) != list(range(self.n_nodes)):
            raise ValueError("permutation must be a permutation of range(n_nodes)")
        nodes = np.empty_like(self.nodes)
        nodes[p] = self.nodes
        f = lambda k: int(p[k])  # noqa: E731
        elements = tuple(replace(e, i=f(e.i), j=f(e.j)) for e in self.elements)
        return replace(
            self,
            nodes=nodes,
            elements=elements,
            supports={f(k): v for k, v in self.supports.items()},
            point_masses=tuple(replace(q, node=f(q.node)) for q in self.point_masses),
            springs=tuple(replace(q, node=f(q.node)) for q in self.springs),
            rigid_links=tuple(RigidLink(f(r.master), f(r.slave)) for r in self.rigid_links),
            deck_nodes=tuple(f(d) for d in self.deck_nodes),
        )
