"""The mechanism check is independent of units, stiffness scale and mesh fineness.

A sound beam's lowest eigenvalue of the diagonally scaled stiffness falls like
(h/L)^4 and its smallest LDL^T pivot (relative to the diagonal) like (h/L)^3:
at 12 000 elements both are at round-off, where a mechanism's are, so the check
judges the kinematics (:mod:`flutterbench.structure.kinematics`).  The old check
(an eigenvalue threshold of 1e-15 x the norm) rejected the sound 3000 m deck of
0.25 m elements below ("6 independent free motions, in uz, uy").
"""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from flutterbench.cases import case1, get_case, uniform_deck
from flutterbench.structure import Structure, Truss, assemble
from flutterbench.structure import assembly
from flutterbench.structure.assembly import MechanismError
from flutterbench.structure.kinematics import (MECHANISM_SINGULAR_VALUE,
                                               deformation_operator, strain_free_motions)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SCALES = [(1.0, False), (1e9, False), (1e-6, False), (1.0, True), (1e9, True)]
TORSION_FREE = lambda n: {0: ("ux", "uy", "uz"), n: ("uy", "uz")}  # noqa: E731
CANTILEVER = lambda n: {0: ("ux", "uy", "uz", "rx", "ry", "rz")}  # noqa: E731


def _deck(n, stiffness=1.0, mm=False, supports=None, span=300.0):
    """Case 1's section on a ``span`` deck of n elements (its bending
    stiffnesses scaled by (span/300)^4 so that the deck keeps case 1's
    frequencies), stiffnesses times ``stiffness``, in N and m or N and mm;
    clamped ends unless ``supports`` (n -> supports) is given."""
    sec = case1().structure.elements[0].section
    u = 1e3 if mm else 1.0                       # mm per m
    s = (span / 300.0)
    sec = replace(sec, EA=sec.EA * stiffness * s**2, EI_y=sec.EI_y * stiffness * u**2 * s**4,
                  EI_z=sec.EI_z * stiffness * u**2 * s**4, GJ=sec.GJ * stiffness * u**2 * s**2,
                  mass=sec.mass / u, mass_moment=sec.mass_moment * u)
    st = uniform_deck(span * u, n, 40.0 * u, sec, "clamped")
    return st if supports is None else replace(st, supports=supports(n))


def _fine_deck(n):
    """benchmarks/families.py's ``fine`` family: a simply supported 3000 m deck."""
    st = _deck(n, span=3000.0)
    return replace(st, supports=uniform_deck(3000.0, n, 40.0, st.elements[0].section).supports)


@pytest.fixture
def kinematic_always(monkeypatch):
    """Judge every model kinematically (the pivot screen lets coarse sound
    models through without the test)."""
    monkeypatch.setattr(assembly, "PIVOT_SCREEN", np.inf)


@pytest.mark.parametrize("stiffness, mm", SCALES)
def test_mechanisms_caught_at_any_scale_and_size(stiffness, mm):
    for n in (20, 1000):
        with pytest.raises(MechanismError, match="it is free to move in rx"):
            assemble(_deck(n, stiffness, mm, TORSION_FREE))
        # held at one end against all but ry: the beam swings rigidly in uz
        with pytest.raises(MechanismError, match="it is free to move in uz "):
            assemble(_deck(n, stiffness, mm, lambda n: {0: ("ux", "uy", "uz", "rx", "rz")}))


@pytest.mark.parametrize("stiffness, mm", [(1.0, False), (1e-6, True)])
def test_mechanism_caught_at_12000_elements(stiffness, mm):
    """Here the scaled stiffness's lowest eigenvalues of the mechanism (1e-16)
    and of the sound deck below (2e-16) are both at round-off."""
    with pytest.raises(MechanismError, match="it is free to move in rx"):
        assemble(_deck(12000, stiffness, mm, TORSION_FREE))


@pytest.mark.parametrize("stiffness, mm", SCALES)
def test_sound_models_accepted_at_any_scale(stiffness, mm, kinematic_always):
    for n in (20, 1000):
        assemble(_deck(n, stiffness, mm))
        assemble(_deck(n, stiffness, mm, CANTILEVER))
    assemble(_deck(1000, stiffness, mm, lambda n: {0: ("ux", "uy", "uz", "rx"),
                                                   n: ("uy", "uz")}))


def test_fine_sound_meshes_accepted():
    """The 3000 m deck of 0.25 m elements (benchmarks' fine_case(0.25)) and a
    cantilever of 6000 elements; the old check rejected the first."""
    system = assemble(_fine_deck(12000))
    assert system.n_dofs == 6 * 12001 - 7
    assemble(_deck(6000, supports=CANTILEVER))


def test_finer_sound_mesh_accepted():
    """24 000 elements (0.125 m): about 4 s to assemble, 1 s of it the check."""
    assemble(_fine_deck(24000))


def test_fine_sound_singular_values_fall_like_h_squared():
    """The criterion's margin: a sound deck's smallest singular value of the
    deformation operator is ~(h/L)^2 (1000 times the threshold at 12 000
    elements), a mechanism's at round-off whatever the mesh."""
    s = {}
    for n in (250, 500):
        st = _fine_deck(n)
        sigma, _ = strain_free_motions(deformation_operator(st) @ assemble(st).T)
        s[n] = sigma[0]
    assert s[500] / s[250] == pytest.approx(0.25, rel=0.02)
    assert s[500] * (500 / 12000) ** 2 > 1e3 * MECHANISM_SINGULAR_VALUE
    st = _deck(500, supports=TORSION_FREE)
    sigma, _ = strain_free_motions(deformation_operator(st) @ assemble(st, check=False).T)
    assert sigma[0] < 1e-14 < 1e-6 < sigma[1]


def _cable(n, tension, EA=2e10):
    x = np.linspace(0.0, 200.0, n + 1)
    nodes = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    return Structure(nodes=nodes, elements=tuple(Truss(k, k + 1, EA, 120.0, tension)
                                                for k in range(n)),
                     supports={0: ("ux", "uy", "uz"), n: ("ux", "uy", "uz")}, name="cable")


def test_prestressed_cable_is_sound_and_a_slack_one_is_not(kinematic_always):
    """Transverse stiffness from the tension only (T/EA = 1e-8): sound."""
    for n in (20, 2000):
        assemble(_cable(n, 200.0))
    with pytest.raises(MechanismError, match="no stiffness"):
        assemble(_cable(20, 0.0))


def test_kinematic_free_motions_named(kinematic_always):
    """A deck held at one end only in translation: three rigid rotations."""
    st = _deck(200, supports=lambda n: {0: ("ux", "uy", "uz")})
    with pytest.raises(MechanismError, match="it has 3 independent free motions"):
        assemble(st)


@pytest.mark.parametrize("name", ["case1", "humen", "dongting"] +
                         sorted(p.name for p in EXAMPLES.glob("*.toml")
                                if not p.name.startswith("wind_")))  # wind tables only
def test_built_in_cases_assemble_under_the_kinematic_test(name, kinematic_always):
    case = get_case(name if "." not in name else EXAMPLES / name)
    assemble(case.structure)
