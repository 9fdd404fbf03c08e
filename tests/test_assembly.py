"""Assembly: DOF bookkeeping, the mechanism check and its messages."""
import numpy as np
import pytest
from dataclasses import replace

from flutterbench.cases import case1, uniform_deck
from flutterbench.structure import Spring, Structure, Truss, assemble
from flutterbench.structure.assembly import MechanismError

DECK = case1().structure
ALL6 = ("ux", "uy", "uz", "rx", "ry", "rz")


@pytest.mark.parametrize("supports, free", [
    ({0: ("uz",), 30: ("uz",)}, "4 independent free motions, in uy, "),  # ux, rx: a tie
    ({0: ("ux", "uy", "uz"), 30: ("uy", "uz")}, "free to move in rx"),
    ({0: ("ux", "uy", "uz", "rx"), 30: ("uz",)}, "free to move in uy"),
    ({0: ("uy", "uz", "rx"), 30: ("uy", "uz", "rx")}, "free to move in ux"),
    ({}, "6 independent free motions"),
])
def test_mechanism_detected_and_named(supports, free):
    with pytest.raises(MechanismError, match="mechanism after supports are applied") as exc:
        assemble(replace(DECK, supports=supports))
    assert free in str(exc.value) and "'case1'" in str(exc.value)
    assert isinstance(exc.value, ValueError)
    assemble(replace(DECK, supports=supports), check=False)  # no check, no error


def test_dof_without_stiffness_is_named():
    """A slack cable (no tension): the inner node's transverse DOFs have no stiffness."""
    st = Structure(nodes=[[0, 0, 0], [1, 0, 0], [2, 0, 0]],
                   elements=(Truss(0, 1, 1e6, 1.0), Truss(1, 2, 1e6, 1.0)),
                   supports={0: ("ux", "uy", "uz"), 2: ("ux", "uy", "uz")}, name="slack")
    with pytest.raises(MechanismError, match="DOF uy of node 1 has no stiffness"):
        assemble(st)
    # a grounded spring on the node fixes it
    assemble(replace(st, springs=(Spring(1, (0, 1e3, 1e3, 0, 0, 0)),)))


@pytest.mark.parametrize("supports", ["simply-supported", "clamped"])
def test_fine_and_stiff_meshes_are_not_mechanisms(supports):
    """Ill-conditioning (EA/EI large, 1000 elements) is not mistaken for a mechanism."""
    sec = replace(DECK.elements[0].section, EA=2.1e18)
    assemble(uniform_deck(300.0, 1000, 40.0, sec, supports))


def test_reduce_expand_and_dofs():
    system = assemble(DECK)
    assert system.n_dofs == 6 * 31 - 7  # 4 + 3 support DOFs removed
    fixed = {DECK.dof(0, c) for c in ("ux", "uy", "uz", "rx")} | {
        DECK.dof(30, c) for c in ("uy", "uz", "rx")}
    assert not fixed & set(system.dofs.tolist())
    q = np.arange(system.n_dofs, dtype=float)
    u = system.expand(q)
    np.testing.assert_array_equal(u[system.dofs], q)
    assert not np.any(u[sorted(fixed)])
    Kfull = system.T @ system.K @ system.T.T  # reduce(expand-form) round trip
    np.testing.assert_allclose(system.reduce(Kfull).toarray(), system.K.toarray())
