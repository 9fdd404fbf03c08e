"""The [static] and [wind] case-file tables, wind files and the missing-table message."""
import re
from pathlib import Path

import numpy as np
import pytest

from flutterbench.cases import (CaseFileError, get_case, load_case_file, load_wind_tables,
                                require_wind_tables)
from flutterbench.wind import StaticCoefficients, TabulatedAdmittance, WindField

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

STATIC = """
[static]
depth = 4.0
drag = 0.6
drag_slope = 2.1
lift = 0.07
lift_slope = 4.4
moment = 0.03
moment_slope = 1.2
"""
WIND = """
[wind]
spectrum = "von-karman"
intensity = { u = 0.1, w = 0.05 }
length_scale = { u = 200.0, w = 20.0 }
coherence = { u = 10.0, w = 6.5 }
admittance = "davenport"
"""
DECK = """
name = "d"
[deck]
span = 240.0
elements = 8
width = 30.0
[deck.section]
EI_vertical = 2.0e12
EI_lateral = 2.0e13
GJ = 4.0e11
mass = 2.0e4
mass_moment = 2.0e6
"""


def write(tmp_path, text, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_case_file_reads_both_tables(tmp_path):
    case = load_case_file(write(tmp_path, DECK + STATIC + WIND))
    assert case.static == StaticCoefficients(4.0, 0.6, 2.1, 0.07, 4.4, 0.03, 1.2)
    assert case.wind == WindField("von-karman", {"u": 0.1, "w": 0.05},
                                  {"u": 200.0, "w": 20.0}, {"u": 10.0, "w": 6.5}, "davenport")
    plain = load_case_file(write(tmp_path, DECK))
    assert plain.static is None and plain.wind is None
    with pytest.raises(ValueError, match=r"case 'd' has no \[static\] and no \[wind\] table"):
        require_wind_tables(plain)
    assert require_wind_tables(case) == (case.static, case.wind)


def test_wind_file_adds_tables_to_a_builtin_case(tmp_path):
    static, wind = load_wind_tables(write(tmp_path, STATIC + WIND, "w.toml"))
    case = get_case("case1").with_wind(static, wind)
    assert case.static is static and case.wind is wind and case.name == "case1"
    only_static, none = load_wind_tables(write(tmp_path, STATIC, "s.toml"))
    assert none is None
    with pytest.raises(ValueError, match=r"no \[wind\] table \(nor in the wind file s.toml\)"):
        require_wind_tables(get_case("case1").with_wind(only_static), "s.toml")


def test_examples_load():
    case = load_case_file(EXAMPLES / "buffeting_case1.toml")
    assert np.isclose(case.static.lift_slope, 2 * np.pi)
    assert np.isclose(case.static.moment_slope, np.pi / 2)
    assert case.wind.admittance.kind == "sears"
    static, wind = load_wind_tables(EXAMPLES / "wind_humen.toml")
    assert static.depth == 3.0 and wind.admittance.kind == "davenport"


def test_admittance_csv_relative_to_the_case_file(tmp_path):
    sub = tmp_path / "tables"
    sub.mkdir()
    (sub / "chi.csv").write_text("K,chi2\n0.0,1.0\n1.0,0.2\n")
    text = DECK + STATIC + WIND.replace('"davenport"', '"tables/chi.csv"')
    case = load_case_file(write(tmp_path, text))
    assert isinstance(case.wind.admittance, TabulatedAdmittance)
    assert case.wind.admittance.path == (sub / "chi.csv").resolve()
    (sub / "chi.csv").write_text("K,chi2\n1.0,1.0\n0.5,0.2\n")
    with pytest.raises(CaseFileError, match=r"c.toml: \[wind\] admittance: .*strictly "
                                            r"increasing"):
        load_case_file(write(tmp_path, text))


BAD = [
    # (replace this, by this, message)
    ("drag_slope = 2.1", "drag_slop = 2.1", r"unknown key \[static\] 'drag_slop'; did you "
                                            r"mean 'drag_slope'\?"),
    ("lift = 0.07\n", "", r"\[static\] missing required key 'lift'"),
    ("depth = 4.0", "depth = -4.0", r"\[static\] depth must be positive"),
    ("moment = 0.03", 'moment = "0.03"', r"\[static\] moment must be a number"),
    ('"von-karman"', '"von karman"', r"\[wind\] spectrum must be one of von-karman, kaimal, "
                                     r"got 'von karman' \(did you mean 'von-karman'\?\)"),
    ("u = 0.1, w = 0.05", "u = 0.1, v = 0.05", r"unknown component \[wind\] intensity.v"),
    ("u = 0.1, w = 0.05", "u = 0.1", r"\[wind\] intensity is missing component w"),
    ("u = 0.1, w = 0.05", "u = 1.5, w = 0.05", r"\[wind\] intensity.u must be in \[0, 1\)"),
    ("u = 200.0, w = 20.0", "u = 0.0, w = 20.0", r"\[wind\] length_scale.u must be positive"),
    ("u = 10.0, w = 6.5", "u = -1.0, w = 6.5", r"\[wind\] coherence.u must be non-negative"),
    ("u = 10.0, w = 6.5", 'u = "none", w = 6.5', r"\[wind\] coherence.u must be a finite "
                                                 r"number or \"full\""),
    ('"davenport"', '"davenprot"', r"\[wind\] admittance: .*unity, sears, davenport"),
    ('"davenport"', "1.0", r"\[wind\] admittance must be one of unity, sears, davenport"),
    ("admittance", "admitance", r"did you mean 'admittance'\?"),
    ('spectrum = "von-karman"\n', "", r"\[wind\] missing required key 'spectrum'"),
]


@pytest.mark.parametrize("old, new, message", BAD)
def test_bad_tables_name_file_key_and_choices(tmp_path, old, new, message):
    text = DECK + STATIC + WIND
    assert old in text
    p = write(tmp_path, text.replace(old, new, 1))
    with pytest.raises(CaseFileError, match=re.escape(str(p)) + ": " + ".*" + message):
        load_case_file(p)


def test_full_coherence_string(tmp_path):
    case = load_case_file(write(tmp_path, DECK + STATIC + WIND.replace(
        "{ u = 10.0, w = 6.5 }", '"full"')))
    assert case.wind.coherence == {"u": None, "w": None}
    case = load_case_file(write(tmp_path, DECK + STATIC + WIND.replace(
        "{ u = 10.0, w = 6.5 }", '{ u = "full", w = 6.5 }')))
    assert case.wind.coherence == {"u": None, "w": 6.5}


def test_wind_file_refuses_other_tables(tmp_path):
    with pytest.raises(CaseFileError, match=r"unknown table or key 'statics'; did you mean "
                                            r"\[static\]\?"):
        load_wind_tables(write(tmp_path, STATIC.replace("[static]", "[statics]"), "w.toml"))
    with pytest.raises(CaseFileError, match="holds only the tables"):
        load_wind_tables(write(tmp_path, DECK, "w.toml"))
    with pytest.raises(CaseFileError, match="needs a \\[static\\] or a \\[wind\\] table"):
        load_wind_tables(write(tmp_path, "", "w.toml"))


def test_misspelt_table_name_has_a_hint(tmp_path):
    with pytest.raises(CaseFileError, match=r"unknown key 'statc' \(valid: .*static, wind\); "
                                            r"did you mean 'static'\?"):
        load_case_file(write(tmp_path, DECK + STATIC.replace("[static]", "[statc]")))
