"""TOML case files: the examples, the [frame] format, equivalence with built-ins."""
from pathlib import Path

import numpy as np
import pytest

from flutterbench.cases import get_case, load_case_file
from flutterbench.structure import assemble, natural_modes

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_case1_toml_identical_to_builtin():
    builtin, toml = get_case("case1"), get_case(EXAMPLES / "case1.toml")
    a, b = natural_modes(builtin.structure, 10), natural_modes(toml.structure, 10)
    np.testing.assert_array_equal(a.frequencies, b.frequencies)
    assert a.labels == b.labels
    sa, sb = assemble(builtin.structure), assemble(toml.structure)
    assert (sa.K != sb.K).nnz == 0 and (sa.M != sb.M).nnz == 0
    for attr in ("name", "air_density", "derivatives", "damping_ratio", "mass_kind",
                 "description"):
        assert getattr(builtin, attr) == getattr(toml, attr), attr
    assert builtin.structure.elements == toml.structure.elements
    assert builtin.structure.supports == toml.structure.supports


def test_clamped_damped_example():
    case = get_case(str(EXAMPLES / "clamped_deck_damped.toml"))
    assert case.damping_ratio == 0.005
    assert case.mass_kind == "consistent"
    st = case.structure
    assert st.supports[0] == st.supports[st.n_nodes - 1] == ("ux", "uy", "uz", "rx", "ry", "rz")
    m = natural_modes(st, 1, mass_kind="consistent")
    # clamped-clamped beam, (4.73004 / L)^2 sqrt(EI/m) / 2 pi
    f1 = 4.730040744862704**2 / (2 * np.pi * 500.0**2) * np.sqrt(4.0e11 / 1.8e4)
    assert m.frequencies[0] == pytest.approx(f1, rel=1e-6)


def test_taut_cable_frame_example():
    case = load_case_file(EXAMPLES / "taut_cable.toml")
    m = natural_modes(case.structure, 6)
    # lumped string of 20 segments, exactly: f_n = (2/h) c sin(n pi h / 2L) / 2 pi
    c, h, n = np.sqrt(5.0e6 / 120.0), 10.0, np.repeat(np.arange(1, 4), 2)
    f = 2 / h * c * np.sin(n * np.pi * h / 400.0) / (2 * np.pi)
    np.testing.assert_allclose(m.frequencies, f, rtol=1e-10)
    assert assemble(case.structure).n_dofs == 3 * 19


FRAME = """
name = "arm"
[frame]
nodes = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [20.0, 0.0, 0.0], [20.0, 4.0, 0.0], [20.0, -4.0, 0.0]]
deck_nodes = [0, 1, 2]
deck_width = 8.0
[frame.sections.shaft]
EA = 1e12
EI_y = 1e12
EI_z = 1e12
GJ = 3e9
[[frame.beams]]
nodes = [0, 1, 2]
section = "shaft"
orientation = [0, 0, 1]
[[frame.point_masses]]
node = 3
mass = 4000.0
[[frame.point_masses]]
node = 4
mass = 4000.0
[[frame.rigid_links]]
master = 2
slave = [3, 4]
[[frame.springs]]
node = 1
stiffness = [0, 0, 1e6, 0, 0, 0]
[frame.supports]
0 = "all"
"""


def test_frame_with_arms_links_and_springs(tmp_path):
    p = tmp_path / "arm.toml"
    p.write_text(FRAME)
    case = load_case_file(p)
    st = case.structure
    assert st.name == "arm" and len(st.elements) == 2 and len(st.rigid_links) == 2
    assert st.deck_width == 8.0 and st.symmetry_x is None
    m = natural_modes(st, 5)
    tors = [k for k, lab in enumerate(m.labels) if lab == "T"]
    f = np.sqrt(3e9 / 20.0 / (2 * 4000.0 * 16.0)) / (2 * np.pi)
    assert m.frequencies[tors[0]] == pytest.approx(f, rel=1e-10)


def test_default_ea_is_recorded_as_an_assumption(tmp_path):
    text = (EXAMPLES / "case1.toml").read_text().replace("EA = 2.1e12", "# EA")
    p = tmp_path / "noea.toml"
    p.write_text(text)
    case = load_case_file(p)
    assert case.structure.elements[0].section.EA == 1.8e16
    assert any("EA not given" in a for a in case.assumptions)
