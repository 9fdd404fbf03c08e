"""Building blocks shared by the bridge generators.

:mod:`~flutterbench.cases.cable_stayed` and :mod:`~flutterbench.cases.suspension`
build their structures node by node with a :class:`Builder`, split tower and
deck lines with :func:`levels`, make their beam sections with
:func:`beam_section` and keep their section values in frozen dataclasses
derived from :class:`GeneratorProperties`.
"""
from __future__ import annotations

from dataclasses import fields, replace

import numpy as np

from ..structure import RigidLink, Section


class Builder:
    """Nodes, elements, rigid links and dead-load axial forces of a structure
    under construction.

    Attributes
    ----------
    nodes : list of tuple of float, m
        ``(x, y, z)`` of every node, numbered from 0 in the order added.
    elements : list
        Beams and trusses in the order added.
    links : list of RigidLink
    forces : list of float, N
        Dead-load axial force of each element (tension positive; same order
        as ``elements``).
    """

    def __init__(self):
        self.nodes = []
        self.elements = []
        self.links = []
        self.forces = []

    def node(self, x, y, z) -> int:
        """Add a node at ``(x, y, z)`` (m); return its number."""
        self.nodes.append((float(x), float(y), float(z)))
        return len(self.nodes) - 1

    def arm(self, master, x, y, z) -> int:
        """Add a node at ``(x, y, z)`` rigidly linked to node ``master``."""
        s = self.node(x, y, z)
        self.links.append(RigidLink(master, s))
        return s

    def add(self, element, force=0.0) -> int:
        """Add an element with dead-load axial force ``force`` (N); return its index."""
        self.elements.append(element)
        self.forces.append(float(force))
        return len(self.elements) - 1


def levels(a, b, max_len) -> np.ndarray:
    """Equally spaced points from ``a`` to ``b`` (both included), at most
    ``max_len`` apart: the fewest elements of at most ``max_len`` over the
    line (at least one)."""
    n = max(1, int(np.ceil((b - a) / max_len - 1e-9)))
    return np.linspace(a, b, n + 1)


def beam_section(E, poisson, area, I_y, I_z, J, mass, mass_moment=0.0) -> Section:
    """A beam :class:`~flutterbench.structure.Section` of one material.

    ``E`` (Pa) and ``poisson`` give G = E / (2 (1 + poisson)); ``area``
    (m^2), ``I_y`` and ``I_z`` (m^4, about the local y' and z' axes), ``J``
    (m^4, torsion constant), ``mass`` (kg/m) and ``mass_moment`` (kg m^2/m).
    """
    return Section(EA=E * area, EI_y=E * I_y, EI_z=E * I_z,
                   GJ=E / (2 * (1 + poisson)) * J, mass=mass, mass_moment=mass_moment)


class GeneratorProperties:
    """Behaviour shared by the generators' frozen property dataclasses.

    A subclass is a frozen dataclass of float fields (SI units); it calls
    :meth:`_check_values` from ``__post_init__``.
    """

    def _check_values(self, may_be_zero=()):
        """Every field finite and positive (non-negative for ``may_be_zero``)."""
        for f in fields(self):
            v = getattr(self, f.name)
            zero_ok = f.name in may_be_zero
            if not (np.isfinite(v) and (v >= 0 if zero_ok else v > 0)):
                raise ValueError(f"{f.name} must be {'non-negative' if zero_ok else 'positive'}"
                                 f" and finite, got {v!r}")

    def updated(self, **values):
        """A copy with some values replaced (unknown names raise ValueError)."""
        names = {f.name for f in fields(self)}
        bad = sorted(set(values) - names)
        if bad:
            raise ValueError(f"unknown properties {bad}; valid: {', '.join(sorted(names))}")
        return replace(self, **{k: float(v) for k, v in values.items()})


__all__ = ["Builder", "GeneratorProperties", "beam_section", "levels"]
