"""Dongting Lake Bridge: the calibrated reconstruction against Table 3."""
import json

import numpy as np
import pytest

from flutterbench.cases import get_case
from flutterbench.cases import dongting as dt
from flutterbench.cli import main
from flutterbench.structure import natural_modes
from flutterbench.structure.calibration import match_modes


@pytest.fixture(scope="module")
def case():
    return get_case("dongting")


@pytest.fixture(scope="module")
def modes(case):
    return natural_modes(case.structure, 15, mass_kind=case.mass_kind)


def paired(modes):
    idx = match_modes(modes.frequencies, modes.labels, dt.TABLE3, pairing="ordered")
    assert np.all(idx >= 0), "a Table 3 mode has no partner among the lowest 15"
    return idx


def test_geometry_matches_the_paper(case):
    st = case.structure
    assert dt.LAYOUT.spans == (130.0, 310.0, 310.0, 130.0)
    assert [t.height for t in dt.LAYOUT.towers] == [98.3, 123.48, 98.3]
    assert dt.LAYOUT.n_cables == 112 and st.deck_width == 23.4
    assert sum(e.group == "cable" for e in st.elements) == 224
    assert st.symmetry_x == pytest.approx(440.0)
    main_span = sorted(st.nodes[[e.i for e in st.elements if e.group == "cable"], 0])
    gaps = np.diff(np.unique(np.round([x for x in main_span if 130 < x < 440], 6)))
    np.testing.assert_allclose(gaps, 8.0)             # anchorages 8 m apart


def test_table3_frequencies_within_5_percent_rms_2_5(modes):
    idx = paired(modes)
    f = modes.frequencies[idx]
    ref = np.array([t.frequency for t in dt.TABLE3])
    err = f / ref - 1
    assert np.abs(err).max() < 0.05
    assert np.sqrt(np.mean(err ** 2)) <= 0.025
    assert [modes.labels[i] for i in idx] == [t.label for t in dt.TABLE3]


def test_table3_order_up_to_close_neighbours(modes):
    idx = paired(modes)
    ref = np.array([t.frequency for t in dt.TABLE3])
    order = np.argsort(modes.frequencies[idx], kind="stable")   # targets in model order
    for a in range(len(order)):
        for b in range(a + 1, len(order)):
            i, j = order[a], order[b]
            if i > j:                                           # an inversion
                assert abs(ref[i] / ref[j] - 1) <= 0.05, (dt.TABLE3[i], dt.TABLE3[j])


def test_calibrated_parameters_are_few_and_inside_their_bounds():
    assert len(dt.PARAMETERS) <= 10
    assert set(dt.CALIBRATED) == {p.name for p in dt.PARAMETERS}
    for p in dt.PARAMETERS:
        assert p.lower <= dt.CALIBRATED[p.name] <= p.upper, p.name
        assert p.note and p.unit


def test_assumptions_are_stated(case):
    text = " ".join(case.assumptions)
    for word in ("given by the paper", "assumed", "calibrated", "dead load", "STAND-IN"):
        assert word in text
    assert case.structure.assumptions == case.assumptions


def test_dead_load_state():
    m = dt.dongting_model()
    d = m.dead_load
    assert d.equilibrium_residual < 1e-8
    assert np.abs(d.control_displacement).max() < 1e-8               # m
    assert d.vertical_reaction == pytest.approx(d.weight, rel=1e-9)
    datum = [v for n, v in d.support_reactions().items() if n in m.structure.deck_nodes
             and abs(m.structure.nodes[n, 0] - 440.0) < 1e-6]
    assert abs(datum[0][0]) < 1e-6 * d.weight                        # symmetric: no push
    stress = m.cable_tensions / m.cable_areas
    assert m.cable_tensions.min() > 0
    np.testing.assert_allclose(stress, dt.CALIBRATED["cable_stress"], rtol=0.02)
    st = m.structure
    forces = d.axial_forces
    g = np.array([e.group for e in st.elements])
    assert forces[g == "tower"].max() < 0 and forces[g == "deck"].min() < 0
    u = d.displacement.reshape(-1, 6)
    for x in (130.0, 440.0, 750.0):   # tower tops do not sway under dead load
        top = max((n for n in range(st.n_nodes) if np.isclose(st.nodes[n, 0], x)
                   and st.nodes[n, 1] == 0 and st.nodes[n, 2] > 0),
                  key=lambda n: st.nodes[n, 2])
        assert abs(u[top, 0]) < 1e-6


@pytest.mark.slow
def test_reduced_recalibration_reproduces_the_constants():
    """Two of the eight parameters from a perturbed start, the others fixed at
    their calibrated values: the fit must return to the stored constants."""
    names = ("deck_mass", "tower_I_long")
    params = []
    for p in dt.PARAMETERS:
        if p.name in names:
            start = dt.CALIBRATED[p.name] * (1.1 if p.name == "deck_mass" else 0.85)
            params.append(type(p)(p.name, start, p.lower, p.upper, p.scale, p.unit))
    fixed = {k: v for k, v in dt.CALIBRATED.items() if k not in names}
    res = dt.recalibrate(params, fixed=fixed, max_nfev=12, xtol=1e-6, ftol=1e-8)
    for k in names:
        assert res.values[k] == pytest.approx(dt.CALIBRATED[k], rel=2e-3), k
    assert res.rms_error == pytest.approx(dt.compare().rms_error, abs=2e-4)


def test_modes_json_schema(capsys):
    assert main(["modes", "dongting", "-n", "15", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["case"] == "dongting"
    assert [r["mode"] for r in out["modes"]] == list(range(1, 16))
    for r in out["modes"]:
        assert {"mode", "frequency_hz", "label", "energy_share"} <= set(r)
        assert isinstance(r["frequency_hz"], float) and isinstance(r["label"], str)
        assert set(r["energy_share"]) == {"vertical", "lateral", "torsional", "longitudinal"}
    f = [r["frequency_hz"] for r in out["modes"]]
    assert f == sorted(f)
    assert [r["label"] for r in out["modes"][:10]] == [t.label for t in dt.TABLE3]


def test_modes_text_output(capsys):
    assert main(["modes", "dongting", "-n", "10"]) == 0
    out = capsys.readouterr().out
    assert "A-LS" in out and "S-T" in out and "Assumptions" in out
