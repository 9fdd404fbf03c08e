"""Model families of the scaling study (benchmark models, not bridges of the paper).

- ``fine``: one long span refined.  A uniform simply supported 3000 m deck
  with case 1's section, its stiffnesses scaled (EI by 10^4, GJ and EA by
  10^2) so that its natural frequencies are those of case 1 (300 m), meshed
  with elements of 10 m down to 0.5 m.  K's condition number grows like
  (L/h)^4: the hard case for the full-order Newton path.
- ``humen``, ``dongting``: the two bridge generators with their elements
  split into ``n`` equal elements (:func:`subdivide`).  Humen: every element
  (deck, main cables, hangers, back-stays, towers), so cables and back-stays
  become strings whose local modes sit among the deck's (its S-T mode is the
  16th); Dongting: deck, towers and bearings, the stays kept whole
  (:data:`SKIP`).
- ``multispan``: case 1's section on a continuous deck (a 300 m main span
  and ``n`` approach spans of 24 m per side, 2 m elements;
  :func:`flutterbench.cases.continuous.continuous_case`), up to 10^6 DOFs.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from flutterbench.structure import Beam, Section, Structure, Truss

#: family -> {nominal size label: parameter}
FAMILIES = {
    "fine": {"h10": 10.0, "h5": 5.0, "h3": 3.0, "h2": 2.0, "h1": 1.0, "h0.5": 0.5},
    "humen": {"x1": 1, "x4": 4, "x16": 16, "x64": 64},
    "dongting": {"x1": 1, "x4": 4, "x16": 16, "x64": 64},
    "multispan": {"2k": 8, "20k": 140, "200k": 1464, "1M": 7380},
}
#: element groups kept whole: Dongting's 224 stays, split, would each add their
#: string modes below the deck's torsion (hundreds of local modes that no
#: 20-mode basis holds), and its bearings (short pin-ended links: split, their inner
#: nodes would be mechanisms); Humen's cables, hangers and back-stays are split
SKIP = {"humen": (), "dongting": ("cable", "bearing")}
#: shortest piece (m): Dongting's towers have 2 m elements, whose 3 cm pieces
#: the mechanism check reads as free motions
MIN_LENGTH = {"humen": 0.0, "dongting": 0.25}
#: a small "quick" selection of each family
QUICK = {"fine": ("h10", "h1"), "humen": ("x1", "x4"), "dongting": ("x1", "x4"),
         "multispan": ("2k", "20k")}


def fine_case(element_length: float, span: float = 3000.0):
    """The ``fine`` family: case 1's section, scaled to a ``span`` deck."""
    from flutterbench.cases import case1 as _unused  # noqa: F401  (package import order)
    from flutterbench.cases.case import Case
    from flutterbench.cases.deck import uniform_deck
    import importlib
    c1 = importlib.import_module("flutterbench.cases.case1")
    s = span / c1.SPAN
    sec = Section(EA=c1.EA * s**2, EI_y=c1.EI_VERTICAL * s**4, EI_z=c1.EI_LATERAL * s**4,
                  GJ=c1.GJ * s**2, mass=c1.MASS, mass_moment=c1.MASS_MOMENT)
    n = int(round(span / float(element_length)))
    st = uniform_deck(span, n, c1.WIDTH, sec, name=f"fine-{element_length:g}m",
                      description=f"uniform simply supported {span:g} m deck, case 1's "
                                  f"section scaled to case 1's frequencies, {n} elements")
    return Case(name=st.name, structure=st, air_density=c1.AIR_DENSITY,
                derivatives="theodorsen", description=st.description)


def subdivide(structure: Structure, n: int, name: str | None = None,
              skip=(), min_length: float = 0.0) -> Structure:
    """Every element split into ``n`` equal elements (same section, EA, mass
    per length, orientation and axial force); new deck nodes join the deck.
    Elements of the groups in ``skip`` stay whole, and none is split into
    pieces shorter than ``min_length`` (m).

    Supports, rigid links, point masses and springs stay on their nodes.
    ``n = 1`` returns the structure unchanged.
    """
    n = int(n)
    if n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    if n == 1:
        return structure
    X = [np.asarray(structure.nodes, float)]
    count = len(X[0])
    elements = []
    deck = set(structure.deck_nodes)
    for e in structure.elements:
        if not isinstance(e, (Beam, Truss)) or getattr(e, "group", "") in skip:
            elements.append(e)
            continue
        a, b = X[0][e.i], X[0][e.j]
        k_n = n
        if min_length > 0:
            k_n = max(1, min(n, int(np.linalg.norm(b - a) // min_length)))
        if k_n == 1:
            elements.append(e)
            continue
        tt = np.arange(1, k_n)[:, None] / k_n
        inner = list(range(count, count + k_n - 1))
        X.append(a + tt * (b - a))
        count += k_n - 1
        chain = [e.i] + inner + [e.j]
        for k in range(k_n):
            elements.append(replace(e, i=chain[k], j=chain[k + 1]))
        if e.i in deck and e.j in deck and getattr(e, "group", "") == "deck":
            deck.update(inner)
    nodes = np.vstack(X)
    order = sorted(deck, key=lambda k: (nodes[k, 0], nodes[k, 1], nodes[k, 2]))
    return replace(structure, nodes=nodes, elements=tuple(elements), deck_nodes=tuple(order),
                   name=name or f"{structure.name}-x{n}")


def family_case(family: str, param):
    """The Case of one member of a family."""
    from flutterbench.cases import get_case
    from flutterbench.cases.continuous import continuous_case
    if family == "fine":
        return fine_case(param)
    if family in ("humen", "dongting"):
        case = get_case(family)
        return case.with_structure(subdivide(case.structure, param, skip=SKIP[family],
                                             min_length=MIN_LENGTH[family]))
    if family == "multispan":
        return continuous_case(param)
    raise ValueError(f"unknown family {family!r}; valid: {', '.join(FAMILIES)}")
