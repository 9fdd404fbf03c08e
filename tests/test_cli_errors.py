"""Bad input: one-line error naming the problem, exit code 2, no traceback."""
import subprocess
import sys

import pytest

from flutterbench.cli import main
from helpers.casefiles import CASE1, FRAME, ROOT, edit  # noqa: F401
from helpers.cli import run_error

def write(tmp_path, text, name="case.toml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_unknown_case_lists_builtins(capsys):
    msg = run_error(capsys, ["modes", "no-such-case"])
    assert "unknown case 'no-such-case'" in msg and "case1" in msg


def test_missing_file(capsys, tmp_path):
    p = str(tmp_path / "nope.toml")
    msg = run_error(capsys, ["modes", p])
    assert "cannot read case file" in msg and p in msg and "No such file" in msg


def test_unreadable_file(capsys, tmp_path):
    d = tmp_path / "dir.toml"
    d.mkdir()
    msg = run_error(capsys, ["modes", str(d)])
    assert "cannot read case file" in msg and str(d) in msg


@pytest.mark.parametrize("text, fragment", [
    ("[deck\nspan = 1", "invalid TOML"),
    ("name = 'x'\nname = 'y'\n", "invalid TOML"),
])
def test_invalid_toml(capsys, tmp_path, text, fragment):
    p = write(tmp_path, text)
    msg = run_error(capsys, ["modes", p])
    assert fragment in msg and p in msg


def test_not_utf8(capsys, tmp_path):
    p = tmp_path / "bin.toml"
    p.write_bytes(b"name = '\xff\xfe'\n")
    msg = run_error(capsys, ["modes", str(p)])
    assert "invalid TOML" in msg and str(p) in msg


@pytest.mark.parametrize("old, new, fragments", [
    # unknown keys, at every level
    ("name = \"case1\"", "name = \"case1\"\ncolour = \"red\"", ["unknown key 'colour'"]),
    ("span = 300.0", "span = 300.0\nlength = 300.0", ["unknown key [deck] 'length'"]),
    ("EA = 2.1e12", "EA = 2.1e12\nEI_warping = 1.0", ["unknown key [deck.section] 'EI_warping'"]),
    ("air_density = 1.248", "air_density = 1.248\nrho = 1.2", ["unknown key [aero] 'rho'"]),
    # missing required keys
    ("span = 300.0", "", ["missing required key [deck] 'span'"]),
    ("GJ = 4.1e11", "", ["missing required key [deck.section] 'GJ'"]),
    ("[deck]", "[dock]", ["unknown key 'dock'"]),
    # negative, zero and mistyped values
    ("GJ = 4.1e11", "GJ = -4.1e11", ["[deck.section] GJ must be positive", "-4.1e+11"]),
    ("mass = 2.0e4", "mass = 0", ["[deck.section] mass must be positive, got 0"]),
    ("span = 300.0", "span = 0.0", ["[deck] span must be positive"]),
    ("width = 40.0", "width = -40.0", ["[deck] width must be positive"]),
    ("elements = 30", "elements = 1", ["[deck] elements must be an integer >= 2, got 1"]),
    ("elements = 30", "elements = 'thirty'", ["[deck] elements must be an integer"]),
    ("EI_vertical = 2.1e12", "EI_vertical = 'stiff'", ["EI_vertical must be a number"]),
    ("EI_vertical = 2.1e12", "EI_vertical = nan", ["EI_vertical must be finite"]),
    ("air_density = 1.248", "air_density = -1.0", ["[aero] air_density must be positive"]),
    ("supports = \"simply-supported\"", "supports = \"hinged\"",
     ["[deck] supports must be one of", "'hinged'"]),
    ("mass_kind = \"lumped\"", "mass_kind = \"diagonal\"", ["mass_kind must be one of"]),
    ("derivatives = \"theodorsen\"", "derivatives = \"nope.csv\"",
     ["[aero] derivatives file", "nope.csv", "not found"]),
    ("# no [damping]", "[damping]\nratio = 1.5\n#", ["[damping] ratio must be in [0, 1)"]),
    ("# no [damping]", "[damping]\nratio = -0.1\n#", ["[damping] ratio must be non-negative"]),
    ("# no [damping]", "[damping]\n#", ["missing required key [damping] 'ratio'"]),
])
def test_invalid_deck_file(capsys, tmp_path, old, new, fragments):
    p = write(tmp_path, edit(old, new))
    msg = run_error(capsys, ["modes", p])
    assert p in msg
    for frag in fragments:
        assert frag in msg, (frag, msg)


def test_deck_and_frame_both_or_neither(capsys, tmp_path):
    msg = run_error(capsys, ["modes", write(tmp_path, "name = 'x'\n")])
    assert "missing required key 'deck' or 'frame'" in msg
    msg = run_error(capsys, ["modes", write(tmp_path, CASE1 + FRAME)])
    assert "exactly one of the tables [deck] or [frame]" in msg


@pytest.mark.parametrize("old, new, fragments", [
    ("[10.0, 0.0, 0.0], [20.0", "[0.0, 0.0, 0.0], [20.0",
     ["[frame.beams[0]] nodes: zero-length element between nodes 0 and 1"]),
    ("nodes = [0, 1, 2]", "nodes = [0, 1, 5]", ["[frame.beams[0]] nodes must be a node index"]),
    ("section = \"s\"", "section = \"t\"", ["[frame.beams[0]] section must be one of s", "'t'"]),
    ("section = \"s\"", "section = \"s\"\norientation = [1, 0, 0]",
     ["orientation (1.0, 0.0, 0.0) is parallel to the element axis"]),
    ("section = \"s\"", "section = \"s\"\nlength = 3", ["unknown key [frame.beams[0]] 'length'"]),
    ("section = \"s\"", "", ["missing required key [frame.beams[0]] 'section'"]),
    ("GJ = 1e9", "GJ = 0", ["[frame.sections.s] GJ must be positive, got 0"]),
    ("mass = 100.0", "mass = -100.0", ["[frame.sections.s] mass must be non-negative"]),
    ("[frame]", "[frame]\nnodez = 1", ["unknown key [frame] 'nodez'"]),
    ("0 = \"all\"", "0 = [\"ux\", \"uw\"]", ["[frame.supports] 0 must be"]),
    ("0 = \"all\"", "9 = \"all\"", ["[frame.supports] key '9' must be a node index"]),
])
def test_invalid_frame_file(capsys, tmp_path, old, new, fragments):
    p = write(tmp_path, edit(old, new, FRAME))
    msg = run_error(capsys, ["modes", p])
    assert p in msg
    for frag in fragments:
        assert frag in msg, (frag, msg)


def test_frame_negative_truss_and_point_mass(capsys, tmp_path):
    p = write(tmp_path, FRAME + "[[frame.trusses]]\nnodes = [0, 2]\nEA = -1.0\n")
    assert "[frame.trusses[0]] EA must be positive" in run_error(capsys, ["modes", p])
    p = write(tmp_path, FRAME + "[[frame.point_masses]]\nnode = 1\nmass = -5.0\n")
    assert "[frame.point_masses[0]] mass must be non-negative" in run_error(capsys, ["modes", p])
    p = write(tmp_path, FRAME + "[[frame.springs]]\nnode = 1\nstiffness = [1, 2]\n")
    assert "[frame.springs[0]] stiffness must be 6 numbers" in run_error(capsys, ["modes", p])


@pytest.mark.parametrize("supports, fragment", [
    ("", "6 independent free motions"),  # no supports at all
    ("0 = [\"ux\", \"uy\", \"uz\", \"ry\", \"rz\"]", "free to move in rx"),  # twist
    ("0 = [\"ux\", \"uy\", \"uz\"]", "3 independent free motions"),  # rotations about 0
])
def test_mechanism(capsys, tmp_path, supports, fragment):
    p = write(tmp_path, edit("0 = \"all\"", supports, FRAME), "loose.toml")
    msg = run_error(capsys, ["modes", p])
    assert "'loose' is a mechanism after supports are applied" in msg and fragment in msg


def test_too_many_modes(capsys, tmp_path):
    msg = run_error(capsys, ["modes", write(tmp_path, FRAME), "-n", "50"])
    assert "-n 50" in msg and "at most 12 natural modes" in msg


def test_bad_option_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["modes", "case1", "-n", "0"])
    assert exc.value.code == 2
    assert "expected a positive integer" in capsys.readouterr().err


def test_real_process_has_no_traceback(tmp_path):
    """The installed entry point path: python -m flutterbench, in a subprocess."""
    p = write(tmp_path, edit("GJ = 4.1e11", "GJ = -1"))
    r = subprocess.run([sys.executable, "-m", "flutterbench", "modes", p],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.strip().count("\n") == 0 and "Traceback" not in r.stderr
    assert "GJ must be positive" in r.stderr and p in r.stderr


def test_output_into_closed_pipe_is_quiet():
    """`flutterbench modes case1 | head -1`: no error about the closed pipe."""
    p = subprocess.Popen([sys.executable, "-m", "flutterbench", "modes", "case1"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT)
    p.stdout.close()  # the reader goes away before the first line is written
    err = p.stderr.read().decode()
    p.wait()
    assert err == "", err
