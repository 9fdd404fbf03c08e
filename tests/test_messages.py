"""Issue 21, item 4: words that say what happened.

A message or attribute says "given" only for what the user gave; absent
derivatives are listed; an unknown option names every valid one with a close
match; the default speed grid has round steps; progress bars only on a
terminal's stderr; ``flutterbench modes`` prints no empty heading.
"""
import io
import sys
import warnings

import numpy as np
import pytest

import flutterbench as fb
from flutterbench.aero import (MergedDerivatives, ScaledDerivatives, TabulatedDerivatives,
                               TheodorsenDerivatives,
                               load_derivative_table, write_derivative_table)
from flutterbench.cli import main
from flutterbench.solvers import get_solver
from helpers.casefiles import FRAME

UR = np.linspace(0.5, 40.0, 80)
SPEEDS = np.arange(0.0, 241.0, 20.0)


def _modes_line(out):
    return [s for s in out.splitlines() if s.startswith("modes:")][0]


@pytest.fixture(scope="module")
def modal_case1(tmp_path_factory):
    out = tmp_path_factory.mktemp("modal")
    assert main(["export", "case1", "--format", "modal", "-o", str(out)]) == 0
    return out / "case.toml"


def test_solve_says_given_only_for_given_modes(modal_case1, capsys):
    """A modal model solved without --modes printed "(given (modes option))"."""
    capsys.readouterr()
    assert main(["solve", str(modal_case1), "--solver", "multimode", "--speeds", "0:180:20",
                 "--no-progress", "--no-certificate"]) == 0
    line = _modes_line(capsys.readouterr().out)
    assert "given" not in line, line
    assert "every natural mode of the problem" in line
    assert main(["solve", str(modal_case1), "--solver", "multimode", "--speeds", "0:180:20",
                 "--no-progress", "--no-certificate", "--modes", "4"]) == 0
    line = _modes_line(capsys.readouterr().out)
    assert line.startswith("modes: 1,2,3,4 (given: modes=4"), line


def test_rules_of_chosen_counts_do_not_say_given():
    p = fb.build_problem("case1", n_modes=6)
    assert p.describe()["natural_modes_rule"] == "the lowest 6 natural modes (n_modes=6)"
    ds = fb.solve(p, "multimode", wind_speeds=SPEEDS, certify=False)
    assert "given" not in ds.attrs["modes_rule"] and "n_modes=6" in ds.attrs["modes_rule"]
    ds = fb.solve(p, "multimode", wind_speeds=SPEEDS, certify=False, modes=[1, 2])
    assert ds.attrs["modes_rule"] == "given: modes=[1, 2]"


# ----------------------------------------------------------------- absent derivatives

def _tables(tmp_path):
    full = write_derivative_table(tmp_path / "full.csv", "theodorsen", UR)
    no_a3 = write_derivative_table(tmp_path / "no_a3.csv", "theodorsen", UR,
                                   names=["H1", "H2", "H3", "H4", "A1", "A2", "A4"])
    return full, no_a3


def test_absent_derivatives_are_named():
    t = TabulatedDerivatives([2.0, 20.0], {"A2": [-0.1, -1.0], "h1*": [-1.0, -9.0]})
    assert t.columns == ("H1", "A2")
    assert "A3" in t.absent() and "H1" not in t.absent() and len(t.absent()) == 16
    z = TabulatedDerivatives([2.0, 20.0], {"A2": [0.0, 0.0]})
    assert "A2" not in z.absent()                     # a column of zeros is data
    assert TabulatedDerivatives([2.0, 20.0], np.ones((18, 2))).absent() == ()
    assert TheodorsenDerivatives().absent() == ()
    m = MergedDerivatives(t, "theodorsen")
    assert m.absent() == ()                           # the others from Theodorsen
    assert MergedDerivatives(t, "theodorsen", names=["A2", "A3"]).absent() == ("A3",)
    assert ScaledDerivatives(t, {"A2": 2.0}).absent() == t.absent()


def test_solve_warns_and_records_absent_derivatives(tmp_path):
    """A table without A3 was accepted silently, A3 taken as zero."""
    full, no_a3 = _tables(tmp_path)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        ds = fb.solve("case1", "two-mode", derivatives=str(no_a3), wind_speeds=SPEEDS,
                      derivative_options={"out_of_range": "clamp"})
    msgs = [str(x.message) for x in w if issubclass(x.category, RuntimeWarning)]
    assert any("A3 absent from the table, taken as zero" in m for m in msgs), msgs
    assert "A3" in ds.attrs["derivatives_absent"].split(",")
    assert "P1" in ds.attrs["derivatives_absent"].split(",")
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        ds = fb.solve("case1", "two-mode", derivatives=str(full), wind_speeds=SPEEDS,
                      derivative_options={"out_of_range": "clamp"})
    assert not [x for x in w if "absent" in str(x.message)]
    assert ds.attrs["derivatives_absent"].split(",")[:2] == ["H5", "H6"]
    ds = fb.solve("case1", "two-mode", wind_speeds=SPEEDS)
    assert ds.attrs["derivatives_absent"] == ""
    assert load_derivative_table(no_a3).absent()[:3] == ("H5", "H6", "A3")


# ----------------------------------------------------------------- unknown options

@pytest.mark.parametrize("name, close", [("n_mode", "n_modes"), ("wind_speed", "wind_speeds"),
                                         ("damping_ration", "damping_ratio"),
                                         ("xyz", None)])
def test_unknown_solve_option_names_every_valid_one(name, close):
    with pytest.raises(TypeError) as exc:
        fb.solve("case1", "two-mode", **{name: 3})
    msg = str(exc.value)
    assert f"solver 'two-mode' has no option {name!r}, nor has the problem" in msg
    assert (f"did you mean {close!r}?" in msg) if close else "did you mean" not in msg
    for valid in ("n_modes", "damping_ratio", "derivatives", "wind_speeds", "modes", "n_k"):
        assert valid in msg, valid
    p = fb.build_problem("case1", n_modes=4)
    with pytest.raises(TypeError, match="did you mean 'certify'"):
        get_solver("two-mode").run(p, certfy=False)


# ----------------------------------------------------------------- default speeds

@pytest.mark.parametrize("top, n", [(234.75, 61), (147.1, 61), (577.2, 61), (50.0, 61),
                                    (12.3, 11), (0.7, 61)])
def test_round_grid_has_round_steps(top, n):
    from flutterbench.solvers.speeds import round_grid
    U = round_grid(top, n)
    step = U[1] - U[0]
    mant = step / 10.0 ** np.floor(np.log10(step))
    assert any(np.isclose(mant, m, rtol=1e-12) for m in (1.0, 2.0, 2.5, 5.0)), step
    np.testing.assert_allclose(np.diff(U), step, rtol=1e-12)
    assert U[0] == 0 and U[-1] >= top * (1 - 1e-12) and U[-2] < top
    assert len(U) <= n


def test_default_speeds_are_round_and_recorded():
    p = fb.build_problem("case1", n_modes=4)
    ds = fb.solve(p, "two-mode")
    U = ds.wind_speed.values
    assert U[1] - U[0] == 5.0 and U[-1] % 5.0 == 0   # 1.5 x 156.5 m/s -> 0:235:5
    assert ds.attrs["wind_speeds_rule"].startswith("default: 0 to 235 m/s in steps of 5 m/s")
    ds = fb.solve(p, "two-mode", wind_speeds=SPEEDS)
    assert ds.attrs["wind_speeds_rule"] == "the wind_speeds option: 13 speeds, 0 to 240 m/s"


# ----------------------------------------------------------------- progress bars

class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bars_only_on_a_terminals_stderr(monkeypatch):
    from flutterbench.solvers.progress import make_bar, progress_bar
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    assert make_bar(3, "x", True) is None
    with progress_bar(3, "x", True) as advance:
        assert advance is None
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    assert make_bar(3, "x", False) is None
    with progress_bar(3, "sweep", True) as advance:
        advance(3)
    assert "sweep" in term.getvalue()


def test_redirected_solve_log_has_no_progress_frames(capsys):
    """The sweep's bar used to be drawn into a redirected stderr."""
    assert main(["solve", "case1", "--solver", "full-order", "--speeds", "0:160:20",
                 "--modes", "2", "--no-certificate", "--natural-modes", "4"]) == 0
    out, err = capsys.readouterr()
    assert "\r" not in err and "speed/s" not in err and "sweep" not in err, err
    assert "critical wind speed" in out


# ----------------------------------------------------------------- flutterbench modes



def _headings_have_content(text):
    lines = text.splitlines()
    for k, s in enumerate(lines):
        assert s.strip() not in ("-", "") and not s.rstrip().endswith("()"), (k, s)
        if s.endswith(":"):
            assert k + 1 < len(lines) and lines[k + 1].startswith("  - ") and \
                lines[k + 1][4:].strip(), (s, lines[k + 1:k + 2])


def test_modes_prints_no_empty_headings(tmp_path, capsys, monkeypatch):
    """A model without description, symmetry labels or assumptions (only
    blank ones) printed '(no description)', a legend of labels it does not
    have and an 'Assumptions and sources:' heading over a blank item."""
    from dataclasses import replace

    import flutterbench.cases as cases
    path = tmp_path / "frame.toml"
    path.write_text(FRAME)
    real = cases.get_case
    monkeypatch.setattr(cases, "get_case",
                        lambda name: replace(real(name), assumptions=("", "  ")))
    assert main(["modes", str(path)]) == 0
    out = capsys.readouterr().out
    _headings_have_content(out)
    assert "no description" not in out and "Assumptions" not in out
    assert "symmetric" not in out          # no S/A label among the modes
    monkeypatch.setattr(cases, "get_case", real)
    assert main(["modes", "case1"]) == 0
    out = capsys.readouterr().out
    _headings_have_content(out)
    assert "S symmetric, A antisymmetric" in out and "Assumptions and sources:" in out


def test_redirected_reproduce_log_has_no_progress_frames(tmp_path, capsys):
    assert main(["reproduce", "--only", "table1", "--quick", "--out", str(tmp_path)]) == 0
    out, err = capsys.readouterr()
    assert "\r" not in err and "part/s" not in err, err
    assert "Table 1" in out or "table1" in out.lower()
