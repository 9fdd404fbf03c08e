"""Straight uniform decks: the geometry behind ``case1`` and TOML case files."""
from __future__ import annotations

import numpy as np

from ..structure import Beam, Section, Structure
from ..structure.assembly import check_model_size
from ..structure.model import MAX_COORDINATE

SUPPORTS = ("simply-supported", "clamped", "clamped-pinned")

# A support that stops the deck's vertical, lateral and torsional motion at the
# ends, with one end also fixed longitudinally (a fork bearing), as in the
# paper's macro: D,1,ux,uy,uz,rotx and D,31,uy,uz,rotx.
_PIN = ("uy", "uz", "rx")


def uniform_deck(span: float, elements: int, width: float, section: Section,
                 supports: str = "simply-supported", name: str = "deck",
                 description: str = "", assumptions=()) -> Structure:
    """A straight deck along x from 0 to ``span`` on two end supports.

    Parameters
    ----------
    span : float, m
    elements : int
        Number of beam elements (>= 2).
    width : float, m
        Deck width B.
    section : Section
        With ``EI_y`` the vertical and ``EI_z`` the lateral bending stiffness.
    supports : {'simply-supported', 'clamped', 'clamped-pinned'}
        ``simply-supported``: fork bearings at both ends (uy, uz, rx fixed),
        ux fixed at x = 0.  ``clamped``: all six DOFs fixed at both ends.
        ``clamped-pinned``: clamped at x = 0, fork bearing at x = span.

    Examples
    --------
    >>> s = Section(EA=1e12, EI_y=2.1e12, EI_z=1.8e13, GJ=4.1e11, mass=2e4, mass_moment=4.5e6)
    >>> uniform_deck(300.0, 30, 40.0, s).n_nodes
    31
    """
    if isinstance(elements, bool) or int(elements) != elements or elements < 2:
        raise ValueError(f"elements must be an integer >= 2, got {elements!r}")
    elements = int(elements)
    for key, v in (("span", span), ("width", width)):
        if not (np.isfinite(float(v)) and float(v) > 0):
            raise ValueError(f"{key} must be positive and finite, got {v!r}")
        if float(v) > MAX_COORDINATE:
            raise ValueError(f"{key} = {float(v):g} m is not a plausible bridge dimension (at "
                             f"most {MAX_COORDINATE:g} m): lengths are in metres")
    if float(span) / elements <= 1e-9 * max(float(span), 1.0):  # Structure's zero length
        raise ValueError(f"span = {float(span):g} m is too short for {elements} elements "
                         f"(of {float(span) / elements:.3g} m): lengths are in metres")
    check_model_size(elements + 1, elements, "the deck")
    if supports not in SUPPORTS:
        raise ValueError(f"supports must be one of {', '.join(SUPPORTS)}; got {supports!r}")
    x = np.linspace(0.0, float(span), elements + 1)
    nodes = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    beams = tuple(Beam(k, k + 1, section, (0.0, 0.0, 1.0), "deck") for k in range(elements))
    all6 = ("ux", "uy", "uz", "rx", "ry", "rz")
    first = all6 if supports in ("clamped", "clamped-pinned") else ("ux",) + _PIN
    last = all6 if supports == "clamped" else _PIN
    return Structure(
        nodes=nodes, elements=beams, supports={0: first, elements: last},
        deck_nodes=tuple(range(elements + 1)), deck_width=float(width),
        symmetry_x=float(span) / 2, name=name, description=description,
        assumptions=tuple(assumptions),
    )
