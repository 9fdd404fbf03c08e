"""two-mode honours its inputs or refuses them.

- With Theodorsen's derivatives it is the closed form (Theodorsen's physical
  lift and moment); through the derivative layer the same two modes give the
  same model (the full-width H1*-H4*, A1*-A4* of Theodorsen's function).
- With a derivative table (a bluff section whose A2* turns positive) it uses
  the table: it agrees with an independent two-degree-of-freedom p-k on the
  same two modes (the example plugin's p-k iteration on the projected
  Matrix27 patterns), and not with Theodorsen's answer.
- The pair must be (vertical, torsional): swapped or lateral modes are
  refused with a message that names them.
"""
import warnings

import numpy as np
import pytest

from flutterbench import solve
from flutterbench.aero import (DERIVATIVE_NAMES, FlutterDerivatives, TabulatedDerivatives,
                               TheodorsenDerivatives)
from flutterbench.cases import build_problem, case1
from flutterbench.solvers import available_solvers
from flutterbench.solvers.frequency.two_mode import derivative_model, theodorsen_model

SPEEDS = np.arange(0.0, 181.0, 10.0)


class _Opaque(FlutterDerivatives):
    """Theodorsen's values behind a set that is not a TheodorsenDerivatives
    (so that two-mode must take the derivative path)."""

    name = "theodorsen-values"

    def __init__(self):
        super().__init__("full-width")
        self._t = TheodorsenDerivatives()

    def _canonical(self, K):
        return self._t._canonical(K)


def test_derivative_path_equals_the_closed_form_for_theodorsen():
    p = build_problem(case1(30), n_modes=4)
    closed = theodorsen_model(p, 0, 1)
    table = derivative_model(p.with_derivatives(_Opaque()), 0, 1)
    for K in (0.1, 0.5, 1.0, 3.0):
        for a, b in zip(closed.aero(K), table.aero(K)):
            np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.abs(a).max())
    a = solve(p, "two-mode", wind_speeds=SPEEDS)
    b = solve(p.with_derivatives(_Opaque()), "two-mode", wind_speeds=SPEEDS)
    assert abs(float(b.critical_wind_speed) / float(a.critical_wind_speed) - 1) < 1e-10
    assert a.attrs["two_mode_aerodynamics"].startswith("Theodorsen closed form")
    assert b.attrs["two_mode_aerodynamics"].startswith("derivative set")


@pytest.fixture(scope="module")
def bluff():
    """case 1 with a bluff-section table: A2* of Theodorsen's set raised so
    that it turns positive at high reduced velocity (torsional damping lost):
    flutter at 113.7 m/s instead of Theodorsen's 137.8."""
    ur = np.geomspace(0.5, 60.0, 60)
    values = TheodorsenDerivatives()(2 * np.pi / ur)
    # A2* raised smoothly above U/(fB) = 5 (a softplus), positive near flutter
    values[DERIVATIVE_NAMES.index("A2")] += 0.05 * np.log1p(np.exp(2 * (ur - 5.0)))
    table = TabulatedDerivatives(ur, values, "full-width", out_of_range="clamp", name="bluff")
    return build_problem(case1(30).with_derivatives(table), n_modes=4)


@pytest.mark.skipif("modal-pk" not in available_solvers(),
                    reason="the example plugin (the independent p-k) is not installed")
def test_table_is_used_and_agrees_with_an_independent_two_dof_pk(bluff):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        two = solve(bluff, "two-mode", wind_speeds=SPEEDS)
        pk = solve(bluff, "modal-pk", wind_speeds=SPEEDS, modes=[1, 2], certify=False)
        theo = solve(build_problem(case1(30), n_modes=4), "two-mode", wind_speeds=SPEEDS)
    u2, upk, ut = (float(d.critical_wind_speed) for d in (two, pk, theo))
    assert abs(u2 / upk - 1) < 0.01, (u2, upk)
    assert abs(u2 / ut - 1) > 0.05, "the table must change the answer"
    assert two.attrs["two_mode_aerodynamics"].startswith("derivative set")
    assert two.attrs["derivatives"] != "theodorsen"


@pytest.mark.parametrize("pair, words", [
    ((2, 1), ["mode 2 (S-T) is not a vertical", "modes=(1, 2)"]),
    ((3, 2), ["mode 3 (S-L) is not a vertical"]),
    ((1, 3), ["mode 3 (S-L) is not a torsional"]),
])
def test_pair_must_be_vertical_then_torsional(pair, words):
    with pytest.raises(ValueError) as err:
        solve(build_problem(case1(30), n_modes=4), "two-mode", wind_speeds=SPEEDS, modes=pair)
    for w in words:
        assert w in str(err.value)


def test_an_eight_mode_frame_is_solved(tmp_path):
    """A frame with 8 DOFs that carry mass (9 natural modes with the axial
    one): the defaults use the modes it has (the CLI used to ask for 10)."""
    from flutterbench.cli import main
    path = tmp_path / "frame8.toml"
    path.write_text("""
name = "frame8"
[frame]
nodes = [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [200.0, 0.0, 0.0], [300.0, 0.0, 0.0]]
deck_width = 40.0
symmetry_x = 150.0
[frame.sections.deck]
EA = 2.1e12
EI_y = 2.1e12
EI_z = 1.8e13
GJ = 4.1e11
mass = 2.0e4
mass_moment = 4.5e6
[[frame.beams]]
nodes = [0, 1, 2, 3]
section = "deck"
[frame.supports]
0 = ["ux", "uy", "uz", "rx"]
3 = ["uy", "uz", "rx"]
[aero]
air_density = 1.248
""")
    for solver in ("full-order", "multimode", "two-mode"):
        assert main(["solve", str(path), "--solver", solver, "--no-progress", "--json"]) == 0
    assert main(["modes", str(path)]) == 0
    ds = solve(str(path), "multimode")
    assert ds.attrs["status"] == "flutter" and ds.sizes["mode"] == 9
    assert "the model has no more" in ds.attrs["modes_rule"]
