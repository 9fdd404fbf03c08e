"""A battery of bad inputs (issue 14, item 7, and beyond): each one gives a
one-line error naming the file, key or option (exit code 2) before any
computation, or a flagged result (a one-line warning).

Every entry is run through the real command line (``flutterbench.cli.main``)
and the message is checked for the fragments that name the input and the
rule.  Plain ``TypeError``s are not user errors: they give a traceback.
"""
import warnings
from pathlib import Path

import numpy as np
import pytest

import flutterbench.cases as cases_pkg
from flutterbench.cli import main

from helpers.casefiles import CASE1, FRAME, ROOT, edit
from helpers.cli import one_line

CABLE = (ROOT / "examples" / "taut_cable.toml").read_text()

TABLE = "U/fB,H1,A2\n1.0,-1.0,-0.05\n4.0,-4.0,0.1\n8.0,-8.0,0.3\n"
QUICK = ["--solver", "two-mode", "--speeds", "0:150:50", "--no-progress"]


@pytest.fixture
def files(tmp_path):
    """Write ``{name: text or bytes}`` into tmp_path; paths as strings."""
    def write(**named):
        out = {}
        for name, text in named.items():
            p = tmp_path / name.replace("_", ".", 1) if "_" in name else tmp_path / name
            if isinstance(text, bytes):
                p.write_bytes(text)
            else:
                p.write_text(text)
            out[name] = str(p)
        return out
    write.dir = tmp_path
    return write


def test_files_fixture_names(files):
    f = files(case_toml="x = 1\n")
    assert f["case_toml"].endswith("case.toml")


# --------------------------------------------------------------------- --speeds

@pytest.mark.parametrize("speeds, fragments", [
    ("0:inf:10", ["--speeds 0:inf:10", "stop must be finite"]),
    ("0:nan:10", ["--speeds 0:nan:10", "stop must be finite"]),
    ("0:1e6:1e-3", ["--speeds 0:1e6:1e-3", "1000000001 speeds", "at most 100000",
                    "7.45 GiB"]),
    ("0:100:1e-300", ["--speeds 0:100:1e-300", "1e+302 speeds", "at most 100000"]),
    ("1e300:1e301:1e300", ["--speeds 1e300:1e301:1e300", "above the largest wind speed",
                           "m/s"]),
    ("0:100:inf", ["--speeds 0:100:inf", "step must be finite"]),
    ("0:100:0", ["step must be positive"]),
    ("0:100:-5", ["step must be positive"]),
    ("100:0:5", ["need 0 <= start < stop"]),
    ("-10:100:10", ["need 0 <= start < stop"]),     # a value starting with '-'
    ("0:100:200", ["has only one speed"]),
    ("0:100", ["--speeds must be START:STOP:STEP"]),
    ("a:b:c", ["--speeds must be three numbers"]),
    ("0:20000:100", ["above the largest wind speed"]),
])
def test_bad_speeds(capsys, speeds, fragments):
    msg = one_line(capsys, ["solve", "case1", "--solver", "two-mode", "--speeds", speeds])
    for frag in fragments:
        assert frag in msg, (frag, msg)


def test_speeds_refused_before_any_allocation(monkeypatch):
    """The count is refused from START:STOP:STEP, before an array is made."""
    from flutterbench.solvers import speeds
    monkeypatch.setattr(speeds.np, "arange", None)  # would raise TypeError if called
    with pytest.raises(ValueError, match="1000000001 speeds"):
        speeds.speed_range(0.0, 1e6, 1e-3)


def test_check_wind_speeds_rules():
    from flutterbench.solvers import check_wind_speeds
    from flutterbench.solvers.base import check_wind_speeds as from_base
    assert from_base is check_wind_speeds                  # re-exported for old imports
    for bad, frag in (([0.0], "at least two"), ([0.0, np.inf], "finite"),
                      ([0.0, -1.0], "non-negative"), ([0.0, 2.0, 1.0], "strictly increasing"),
                      ([0.0, 1e9], "above the largest"), (["a", "b"], "numbers"),
                      (np.arange(100_001.0) * 0.01, "at most 100000")):
        with pytest.raises(ValueError, match=frag):
            check_wind_speeds(bad)
    np.testing.assert_array_equal(check_wind_speeds([0, 10.0]), [0.0, 10.0])
    # a model in other units (an imported FE model in mm) may sweep beyond 1e4 m/s;
    # a typed range (--speeds) may not
    np.testing.assert_array_equal(check_wind_speeds([0, 9e4]), [0.0, 9e4])
    with pytest.raises(ValueError, match="above the largest"):
        check_wind_speeds([0.0, 1e5], max_speed=1e4)


# ------------------------------------------------------------ model size, memory

@pytest.fixture
def small_machine(monkeypatch):
    """A machine with 1 GiB of memory (the tests must not depend on this one's)."""
    import flutterbench.structure.assembly as assembly
    monkeypatch.setattr(assembly, "physical_memory", lambda: 2**30)


def test_huge_deck_refused_before_allocation(capsys, files, monkeypatch, small_machine):
    import flutterbench.cases.deck as deck
    monkeypatch.setattr(deck, "Beam", None)        # building one element would fail
    f = files(case_toml=edit("elements = 30", "elements = 10000000"))
    msg = one_line(capsys, ["modes", f["case_toml"]])
    for frag in (f["case_toml"], "[deck]", "10000000 elements", "GiB", "use fewer elements"):
        assert frag in msg, (frag, msg)


def test_huge_frame_refused(capsys, files, small_machine):
    many = ", ".join(["0, 1"] * 50_000)
    f = files(case_toml=edit("nodes = [0, 1, 2]", f"nodes = [{many}]", FRAME))
    msg = one_line(capsys, ["modes", f["case_toml"]])
    for frag in ("[frame] the frame has 99999 elements", "GiB", "more than this machine's "
                 "1 GiB"):
        assert frag in msg, (frag, msg)


def test_model_memory_estimate(small_machine):
    from flutterbench.structure import assembly
    assert assembly.model_memory(31, 30) < 1e6 < assembly.model_memory(10**5, 10**5)
    assembly.check_model_size(31, 30)
    with pytest.raises(ValueError, match="more than this machine"):
        assembly.check_model_size(10**5, 10**5)
    structure = cases_pkg.get_case("case1").structure
    assembly.assemble(structure)                      # fits
    assert assembly.physical_memory() == 2**30


# ----------------------------------------------------------- case-file values

BAD_CASES = {
    "air_density_1e300": (edit("air_density = 1.248", "air_density = 1e300"),
                          ["[aero] air_density", "1e+300", "not the density of a fluid"]),
    "span_1e300": (edit("span = 300.0", "span = 1e300"),
                   ["[deck] span", "1e+300 m", "not a plausible"]),
    "width_1e300": (edit("width = 40.0", "width = 1e300"), ["[deck] width", "not a plausible"]),
    "span_tiny": (edit("span = 300.0", "span = 1e-12"), ["[deck] span", "too short"]),
    "convention_beside_theodorsen": (
        edit('derivatives = "theodorsen"', 'derivatives = "theodorsen"\n'
             'derivative_convention = "half-width"'),
        ["[aero] derivative_convention applies to derivative tables only", "theodorsen"]),
    "out_of_range_beside_theodorsen": (
        edit('derivatives = "theodorsen"', 'derivatives = "theodorsen"\nout_of_range = "clamp"'),
        ["[aero] out_of_range applies to derivative tables only"]),
    "both_beside_theodorsen": (
        edit('derivatives = "theodorsen"', 'derivatives = "theodorsen"\nout_of_range = "clamp"'
             '\nderivative_layout = "named"'),
        ["derivative_layout, out_of_range apply to derivative tables only"]),
    "convention_misspelt": (
        edit('derivatives = "theodorsen"', 'derivatives = "t.csv"\n'
             'derivative_convention = "halfwidth"'),
        ["[aero] derivative_convention must be one of full-width, half-width, paper"]),
    "derivatives_not_a_string": (edit('derivatives = "theodorsen"', "derivatives = 3"),
                                 ["[aero] derivatives must be one of", "got 3"]),
    "derivatives_a_directory": (edit('derivatives = "theodorsen"', 'derivatives = "."'),
                                ["[aero] derivatives file", "is a directory"]),
    "empty_file": ("", ["missing required key 'deck' or 'frame'"]),
    "elements_negative": (edit("elements = 30", "elements = -3"),
                          ["[deck] elements must be an integer >= 2, got -3"]),
    "elements_float": (edit("elements = 30", "elements = 30.5"),
                       ["[deck] elements must be an integer"]),
    "damping_percent_over_1": (CASE1 + "\n[damping]\nratio = 5\n", ["[damping] ratio must be in"]),
}


@pytest.mark.parametrize("name", list(BAD_CASES))
def test_bad_case_file(capsys, files, name):
    text, fragments = BAD_CASES[name]
    f = files(case_toml=text, t_csv=TABLE)
    msg = one_line(capsys, ["modes", f["case_toml"], "-n", "2"])
    assert msg.count(f["case_toml"]) == 1, msg         # the path once, not twice
    for frag in fragments:
        assert frag in msg, (frag, msg)


BAD_FRAMES = {
    "inertia_negative": (FRAME + "[[frame.point_masses]]\nnode = 1\nmass = 5.0\n"
                                 "inertia = [1, -2, 3]\n",
                         ["[frame.point_masses[0]] inertia must be non-negative",
                          "[1, -2, 3]", "entry 1 is -2"]),
    "spring_negative": (FRAME + "[[frame.springs]]\nnode = 2\nstiffness = [1, 1, -1, 1, 1, 1]\n",
                        ["[frame.springs[0]] stiffness must be non-negative", "entry 2 is -1"]),
    "support_node_out_of_range": (edit('0 = "all"', '9 = "all"', FRAME),
                                  ["[frame.supports] key '9' must be a node index"]),
    "rigid_link_to_itself": (FRAME + "[[frame.rigid_links]]\nmaster = 1\nslave = 1\n",
                             ["[frame.rigid_links[0]] slave 1 is its own master"]),
    "rigid_link_twice": (FRAME + "[[frame.rigid_links]]\nmaster = 1\nslave = 2\n"
                                 "[[frame.rigid_links]]\nmaster = 0\nslave = 2\n",
                         ["[frame.rigid_links[1]] node 2 is already the slave of node 1"]),
    "rigid_link_cycle": (FRAME.replace('0 = "all"', '2 = "all"') +
                         "[[frame.rigid_links]]\nmaster = 1\nslave = 0\n"
                         "[[frame.rigid_links]]\nmaster = 0\nslave = 1\n",
                         ["rigid links form a cycle"]),
    "rigid_slave_supported": (FRAME + "[[frame.rigid_links]]\nmaster = 1\nslave = 0\n",
                              ["slave node 0 also has supports"]),
    "coordinates_1e300": (edit("[20.0, 0.0, 0.0]", "[1e300, 0.0, 0.0]", FRAME),
                          ["[frame]", "node 2", "beyond 1e+06 m"]),
    "deck_width_zero": (edit("[frame]", "[frame]\ndeck_width = 0.0", FRAME),
                        ["[frame] deck_width must be positive"]),
    "orientation_zero": (edit('section = "s"', 'section = "s"\norientation = [0, 0, 0]', FRAME),
                         ["[frame.beams[0]] orientation must be a non-zero vector"]),
    "orientation_parallel": (edit('section = "s"', 'section = "s"\norientation = [2, 0, 0]',
                                  FRAME), ["[frame.beams[0]] orientation (2.0, 0.0, 0.0) is "
                                           "parallel to the element axis from node 0 to node 1"]),
    "deck_nodes_empty": (edit("[frame]", "[frame]\ndeck_nodes = []", FRAME),
                         ["[frame] deck_nodes must name at least two deck nodes"]),
    "deck_nodes_reversed": (edit("[frame]", "[frame]\ndeck_nodes = [2, 1, 0]", FRAME),
                            ["[frame] deck_nodes: the deck nodes must follow one another along "
                             "+x", "list deck_nodes in order"]),
    "default_deck_not_straight": (edit("[20.0, 0.0, 0.0]", "[20.0, 0.0, 5.0]", FRAME),
                                  ["[frame] nodes (the deck by default): the deck nodes must"]),
    "no_elements": ("[frame]\nnodes = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]\n",
                    ["[frame] has no [[frame.beams]]", "nothing to analyse"]),
    "truss_tension_text": (FRAME + "[[frame.trusses]]\nnodes = [0, 2]\nEA = 1.0\n"
                                   "tension = 'high'\n",
                           ["[frame.trusses[0]] tension must be a number"]),
}


@pytest.mark.parametrize("name", list(BAD_FRAMES))
def test_bad_frame_file(capsys, files, name):
    text, fragments = BAD_FRAMES[name]
    f = files(case_toml=text)
    msg = one_line(capsys, ["modes", f["case_toml"], "-n", "2"])
    assert msg.count(f["case_toml"]) == 1, msg
    for frag in fragments:
        assert frag in msg, (frag, msg)


@pytest.mark.parametrize("command", [["modes"], ["solve", "--solver", "multimode"]])
def test_buckled_cable(capsys, files, command):
    """tension = -5e9: the stiffness is indefinite; the message says so and
    names the compressed group (it used to list modes at 0.0000 Hz)."""
    f = files(case_toml=edit("tension = 5.0e6", "tension = -5.0e9", CABLE))
    msg = one_line(capsys, command[:1] + [f["case_toml"]] + command[1:])
    for frag in ("'taut-cable' is unstable under its prestress", "negative eigenvalue",
                 "group 'truss'", "20 elements", "-5e+09 N"):
        assert frag in msg, (frag, msg)


def test_one_compressed_stay_on_a_deck(capsys, files):
    """A single buckled member of a deck frame is found too (the negative
    eigenvalue is not among the lowest modes by magnitude)."""
    text = (FRAME.replace("[frame.supports]", "[[frame.trusses]]\nnodes = [0, 2]\nEA = 1e10\n"
                                              "tension = -5e9\ngroup = 'stay'\n[frame.supports]"))
    f = files(case_toml=text)
    msg = one_line(capsys, ["modes", f["case_toml"]])
    assert "unstable under its prestress" in msg and "group 'stay' (1 element" in msg


def test_unstable_detected_in_the_modes_layer():
    from flutterbench.structure import assemble, natural_modes
    from flutterbench.structure.assembly import UnstableStructureError
    case = cases_pkg.load_case_file(ROOT / "examples" / "taut_cable.toml")
    st = case.structure
    from dataclasses import replace
    st = replace(st, elements=tuple(replace(e, tension=-5e9) for e in st.elements))
    with pytest.raises(UnstableStructureError, match="unstable"):
        natural_modes(assemble(st, check=False), 4)
    with pytest.raises(UnstableStructureError):
        assemble(st)


# ------------------------------------------------------- derivative tables, CLI

@pytest.mark.parametrize("table, fragments", [
    ("U/fB,H1\n1,1e300\n2,1e300\n", ["H1 = 1e+300 is not a plausible flutter derivative"]),
    ("U/fB,H1\n2,1\n1,2\n", ["strictly increasing", "line 3"]),
    ("", ["no data"]),
    ("U/fB,H1\n1,nan\n2,1\n", ["H1 is not finite"]),
    ("U/fb,H1\n1,1\n2,1\n", ["half-width reduced velocity", "declare"]),
])
def test_bad_table_via_cli(capsys, files, table, fragments):
    f = files(t_csv=table)
    msg = one_line(capsys, ["solve", "case1", *QUICK, "--derivatives", f["t_csv"]])
    assert msg.count(f["t_csv"]) == 1, msg
    for frag in fragments:
        assert frag in msg, (frag, msg)


def test_bad_table_named_in_a_case_file(capsys, files):
    f = files(t_csv="U/fB,H1\n2,1\n1,2\n",
              case_toml=edit('derivatives = "theodorsen"', 'derivatives = "t.csv"'))
    msg = one_line(capsys, ["modes", f["case_toml"]])
    assert msg.startswith(f"flutterbench: error: {f['case_toml']}: [aero] derivatives: ")
    assert "strictly increasing" in msg


def test_not_utf8_table(capsys, files):
    f = files(t_csv=b"U/fB,H1\n1,\xff\n")
    msg = one_line(capsys, ["solve", "case1", *QUICK, "--derivatives", f["t_csv"]])
    assert "not a text file" in msg


@pytest.mark.parametrize("extra, fragments", [
    (["--derivative-convention", "paper"], ["--derivative-convention", "apply to a derivative "
                                            "table", "'theodorsen'"]),
    (["--derivatives-layout", "paper-macro"], ["--derivatives-layout"]),
    (["--out-of-range", "error"], ["--out-of-range"]),
    (["--derivatives", "nope.csv"], ["--derivatives nope.csv", "does not exist"]),
    (["--derivatives", "."], ["--derivatives .", "is a directory"]),
    (["--derivative-convention", "halfwidth"], ["--derivative-convention", "invalid choice"]),
])
def test_table_options_without_a_table(capsys, extra, fragments):
    msg = one_line(capsys, ["solve", "case1", *QUICK, *extra])
    for frag in fragments:
        assert frag in msg, (frag, msg)


def test_convention_option_contradicting_the_file(capsys, files):
    f = files(t_csv="# convention: paper\n" + TABLE)
    msg = one_line(capsys, ["solve", "case1", *QUICK, "--derivatives", f["t_csv"],
                            "--derivative-convention", "half-width"])
    assert "declares convention 'paper'" in msg


def test_paper_macro_table_needs_the_layout_option(capsys, files):
    rows = "1 0.1 -0.02 0.05 0.01 -0.5 -0.1 -0.4 0.2\n8 1.2 -0.6 3.5 -0.03 -4.2 -2.5 -24 0.4\n"
    f = files(drv_txt=rows)
    msg = one_line(capsys, ["solve", "case1", *QUICK, "--derivatives", f["drv_txt"]])
    assert "layout='paper-macro'" in msg
    assert main(["solve", "case1", *QUICK, "--derivatives", f["drv_txt"],
                 "--derivatives-layout", "paper-macro", "--out-of-range", "clamp",
                 "--json"]) == 0


# ------------------------------------------------------------- other options

@pytest.mark.parametrize("extra, fragments", [
    (["--modes", "0", "--solver", "multimode"], ["--modes must be a positive integer, "
                                                 "got '0'"]),
    (["--modes", "-2", "--solver", "full-order"], ["--modes must be a positive integer"]),
    (["--modes", "x"], ["--modes must be an integer"]),
    (["--modes", "0"], ["for two-mode, --modes takes the pair V,T"]),
    (["--modes", "2,2"], ["--modes V,T must be two different mode numbers"]),
    (["--modes", "0,1"], ["--modes V,T must be two different mode numbers >= 1"]),
    (["--modes", "1,2,3"], ["the pair V,T"]),
    (["--damping", "1.5"], ["--damping is a modal damping ratio in [0, 1)", "1.5"]),
    (["--damping", "-0.1"], ["--damping is a modal damping ratio"]),
    (["--damping", "nan"], ["--damping is a modal damping ratio"]),
    (["--damping", "x"], ["--damping", "invalid float value"]),
    (["--damping-modes", "3"], ["--damping-modes must name at least two different modes"]),
    (["--damping-modes", "0,2"], ["--damping-modes must name at least two different modes"]),
    (["--damping-modes", "a,b"], ["--damping-modes must be comma-separated"]),
    (["--damping-modes", "1,2"], ["--damping-modes: there is no damping to shape"]),
    (["--damping-form", "modified"], ["--damping-form: there is no damping to shape"]),
    (["--damping", "0", "--damping-fit", "two-mode"], ["--damping-fit: there is no damping"]),
    (["--tol", "1e-6"], ["flutterbench solve: error: unrecognized arguments: --tol 1e-6"]),
    (["--solver", "nope"], ["unknown solver 'nope'", "full-order"]),
    (["--critical-only", "--solver", "time-domain"], ["--critical-only", "no critical-only"]),
    (["--modes", "3,0", "--solver", "full-order"], ["--modes must list different mode numbers"]),
])
def test_bad_solve_options(capsys, extra, fragments):
    argv = ["solve", "case1", "--speeds", "0:150:50", "--no-progress"]
    if "--solver" not in extra:
        argv += ["--solver", "two-mode"]
    msg = one_line(capsys, argv + extra)
    for frag in fragments:
        assert frag in msg, (frag, msg)


def test_damping_modes_beyond_the_model(capsys, files):
    f = files(case_toml=FRAME)
    msg = one_line(capsys, ["solve", f["case_toml"], "--solver", "multimode", "--damping",
                            "0.01", "--damping-modes", "1,500"])
    assert "--damping-modes 1,500" in msg and "at most" in msg, msg


@pytest.mark.parametrize("argv, option", [
    (["modes", "case1", "-n", "100000"], "-n 100000"),
    (["solve", "case1", "--modes", "500"], "--modes 500"),
    (["solve", "case1", "--modes", "2,400"], "--modes 2,400"),
    (["solve", "case1", "--natural-modes", "100000"], "--natural-modes 100000"),
])
def test_more_modes_than_the_model_names_the_option(capsys, argv, option):
    """The limit is found deep in the model code; the message names the
    command line's option (not the library's n_modes) and the case."""
    msg = one_line(capsys, argv + (["--no-progress"] if argv[0] == "solve" else []))
    assert option in msg and "case1" in msg and "at most" in msg and "n_modes" not in msg, msg


# ----------------------------------------------------------------- -o checks

@pytest.fixture
def no_computation(monkeypatch):
    """Fail if the problem is built: errors must come before the computation."""
    def boom(*a, **k):
        raise AssertionError("the computation started")
    monkeypatch.setattr(cases_pkg, "build_problem", boom)


@pytest.mark.parametrize("target, fragments", [
    ("result.txt", ["-o {p}", "netCDF", ".nc"]),
    ("result", ["-o {p}", "netCDF"]),
    ("missing/result.nc", ["-o {p}", "missing does not exist"]),
    ("adir", ["-o {p}", "is a directory"]),
    ("afile/result.nc", ["-o {p}", "is not a directory"]),
])
def test_bad_output_path_before_computing(capsys, files, no_computation, target, fragments):
    (files.dir / "adir").mkdir()
    (files.dir / "afile").write_text("x")
    p = str(files.dir / target)
    msg = one_line(capsys, ["solve", "case1", *QUICK, "-o", p])
    assert ".part" not in msg
    for frag in fragments:
        assert frag.format(p=p) in msg, (frag, msg)


def test_unwritable_output_folder(capsys, no_computation):
    """/proc refuses new files even to root (where chmod would not)."""
    if not Path("/proc").is_dir():
        pytest.skip("no /proc")
    msg = one_line(capsys, ["solve", "case1", *QUICK, "-o", "/proc/result.nc"])
    assert "-o /proc/result.nc: cannot write in the folder /proc" in msg
    assert ".part" not in msg


def test_save_result_errors_name_the_path(tmp_path):
    import flutterbench as fb
    ds = fb.solve("case1", "two-mode", wind_speeds=[0.0, 150.0])
    (tmp_path / "d").mkdir()
    with pytest.raises(OSError) as exc:
        fb.save_result(ds, tmp_path / "d")
    assert str(tmp_path / "d") in str(exc.value) and ".part" not in str(exc.value)
    assert not list(tmp_path.glob(".*part"))


# ------------------------------------------------------------- reproduce

@pytest.fixture
def no_parts(monkeypatch):
    """Fail if a reproduction part runs."""
    from flutterbench.harness import reproduce as rep
    rep._load_parts()
    for name in list(rep.PARTS):
        monkeypatch.setitem(rep.PARTS, name, lambda cfg, o: pytest.fail("a part ran"))


@pytest.mark.parametrize("item, fragments", [
    ("dongtin={ok}", ["--derivatives dongtin=", "unknown case key 'dongtin'",
                      "valid: dongting, humen, humen@0, humen@3"]),
    ("humen@5={ok}", ["unknown case key 'humen@5'"]),
    ("humen={unsorted}", ["--derivatives humen=", "strictly increasing"]),
    ("dongting={missing}", ["--derivatives dongting=", "does not exist"]),
    ("humen@0={dir}", ["is a directory"]),
    ("humen", ["--derivatives takes CASE=FILE.csv"]),
])
def test_reproduce_overrides_checked_before_any_part(capsys, files, no_parts, item,
                                                     fragments):
    f = files(ok_csv=TABLE, unsorted_csv="U/fB,H1\n2,1\n1,2\n")
    paths = {"ok": f["ok_csv"], "unsorted": f["unsorted_csv"],
             "missing": str(files.dir / "missing.csv"), "dir": str(files.dir)}
    msg = one_line(capsys, ["reproduce", "--out", str(files.dir / "out"), "--no-progress",
                            "--derivatives", item.format(**paths)])
    for frag in fragments:
        assert frag in msg, (frag, msg)
    assert not (files.dir / "out").exists()


def test_reproduce_unused_override_is_flagged(capsys, files):
    f = files(ok_csv=TABLE)
    msg = one_line(capsys, ["reproduce", "--only", "table1", "--quick", "--out",
                            str(files.dir / "out"), "--no-progress", "--derivatives",
                            f"humen={f['ok_csv']}"], kind="warning")
    assert "humen=" in msg and "is not used" in msg and "table4" in msg


def test_reproduce_unwritable_out(capsys, no_parts):
    if not Path("/proc").is_dir():
        pytest.skip("no /proc")
    msg = one_line(capsys, ["reproduce", "--out", "/proc/out", "--no-progress"])
    assert "cannot write the output folder /proc/out" in msg


# ----------------------------------------------------- flagged, not refused

@pytest.mark.parametrize("text, fragments, solver", [
    (edit("air_density = 1.248", "air_density = 1248.0"),
     ["case.toml: [aero] air_density = 1248 kg/m^3 is outside the range of air"], "multimode"),
    (edit("mass_moment = 4.5e6", "mass_moment = 2.0e4").replace("mass = 2.0e4", "mass = 4.5e6"),
     ["radius of gyration", "swapped"], "two-mode"),
    (CASE1 + "\n[damping]\nratio = 0.5\n", ["damping ratio 0.5 (50 %)", "percentage"],
     "multimode"),
    (edit("span = 300.0", "span = 300000.0"), ["[deck] span = 300000 m is longer than any"],
     "multimode"),
])
def test_implausible_values_are_flagged(capsys, files, text, fragments, solver):
    """The case file's reader flags the value; the solve still runs (exit 0).
    On the 300 km deck (60 modes in the band) multimode's K-search used to run
    for more than ten minutes: the round-off sign changes of its neutral
    lateral branches each went to Brent's method
    (:func:`~flutterbench.solvers.frequency.onsets.neutral_within_roundoff`).
    The swapped mass and mass moment solve with two-mode: their band holds 75
    modes (up to 18.9 Hz), whose K-search takes seconds, not what this tests."""
    f = files(case_toml=text)
    msg = one_line(capsys, ["solve", f["case_toml"], "--solver", solver, "--speeds",
                            "0:150:50", "--no-certificate", "--no-progress"], kind="warning")
    for frag in fragments:
        assert frag in msg, (frag, msg)


def _two_dof_flutter_speed(w_h, w_a, G, rho, B, K_hi=10.0, K_lo=1e-3, n=400):
    """Lowest flutter speed (m/s) of a mass-normalised vertical-torsional pair
    with DATA.md's Theodorsen derivatives: where a root X = w^2 of
    ``det(diag(w_h^2, w_a^2) - X (I + Q(K))) = 0`` becomes real (Im X from > 0,
    decaying, to < 0), by a scan of K (each root followed by nearness) and
    Brent's method; U = B sqrt(X) / K.  No code of the package but the
    coupling integrals G."""
    from scipy.optimize import brentq
    from test_pk import _theodorsen
    Ghh, Gha, Gaa = G
    q = 0.5 * rho * B**2

    def roots(K):
        (H1, H2, H3, H4), (A1, A2, A3, A4) = _theodorsen(K)
        Q = q * np.array([[(H4 + 1j * H1) * Ghh, B * (H3 + 1j * H2) * Gha],
                          [B * (A4 + 1j * A1) * Gha, B**2 * (A3 + 1j * A2) * Gaa]])
        return np.linalg.eigvals(np.linalg.solve(np.eye(2) + Q, np.diag([w_h**2, w_a**2])))

    Ks = np.geomspace(K_hi, K_lo, n)
    prev = np.sort_complex(roots(Ks[0]))
    for Ka, Kb in zip(Ks[:-1], Ks[1:]):
        now = roots(Kb)
        now = now[[int(np.argmin(np.abs(now - p))) for p in prev]]
        for j in range(2):
            if prev[j].imag > 0 > now[j].imag:
                def im(K, ref=prev[j]):
                    r = roots(K)
                    return r[np.argmin(np.abs(r - ref))].imag
                Kc = brentq(im, Kb, Ka, xtol=1e-14, rtol=1e-13)
                r = roots(Kc)
                X = r[np.argmin(np.abs(r - prev[j]))]
                return B * np.sqrt(X.real) / Kc
        prev = now
    return float("nan")


def test_a_300_km_deck_flutters_where_the_two_dof_determinant_says(files):
    """The tired user's 300 km deck (lengths in metres, meant as mm) flutters at
    0.147 m/s, far below the first speed asked for (50 m/s).  The K-search's
    grid started at speeds of order 0.02 x 150 m/s, where the branch was
    already growing: two-mode said "no flutter between 0 and 150 m/s" and
    multimode ran for minutes.  The grid is now extended until every branch
    starts stable; both solvers find the onset of the two-DOF determinant."""
    import flutterbench as fb
    from flutterbench.solvers.frequency.two_mode import coupling_integrals
    f = files(case_toml=edit("span = 300.0", "span = 300000.0"))
    with pytest.warns(RuntimeWarning):
        problem = fb.build_problem(f["case_toml"])
    U = np.arange(0.0, 151.0, 50.0)
    two = fb.solve(problem, "two-mode", wind_speeds=U, certify=False)
    v, t = (int(m) - 1 for m in two.mode.values)
    ref = _two_dof_flutter_speed(problem.modes.omega[v], problem.modes.omega[t],
                                 coupling_integrals(problem, v, t), problem.air_density,
                                 problem.width)
    assert 0.1 < ref < 0.2
    assert two.attrs["status"] == "flutter"
    assert float(two.critical_wind_speed) == pytest.approx(ref, rel=1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        multi = fb.solve(problem, "multimode", wind_speeds=U, certify=False,
                         modes=sorted({1, 4, v + 1, t + 1, 60}))
    assert multi.attrs["status"] == "flutter"
    assert float(multi.critical_wind_speed) == pytest.approx(ref, rel=1e-3)
    # the result says that the grid was extended, and how far
    grid = multi.attrs["ksearch_k_grid"]
    assert "added above K" in grid and "still growing" in grid
    n_total, n_added = int(grid.split()[0]), int(grid.split("; ")[1].split()[0])
    assert 0 < n_added < n_total
    plain = fb.solve("case1", "multimode", wind_speeds=np.arange(0.0, 181.0, 30.0),
                     certify=False)
    assert "added" not in plain.attrs["ksearch_k_grid"]
    assert plain.attrs["ksearch_k_grid"].startswith("300 reduced frequencies")


# ------------------------------------------------ TypeError: bugs stay bugs

def test_a_genuine_type_error_gives_a_traceback(monkeypatch):
    def bug(*a, **k):
        return None + 1
    monkeypatch.setattr(cases_pkg, "get_case", bug)
    with pytest.raises(TypeError):
        main(["solve", "case1", *QUICK])


def test_user_type_errors_are_value_errors():
    from flutterbench.errors import InputTypeError
    from flutterbench.structure import Beam, PointMass
    with pytest.raises(InputTypeError):
        Beam(0, 1, "not a section")
    with pytest.raises(ValueError, match="PointMass.mass must be a number"):
        PointMass(0, "heavy")
    import flutterbench as fb
    with pytest.raises(ValueError, match="has no option 'tol2'"):
        fb.solve("case1", "two-mode", tol2=1)
    from flutterbench.aero import get_derivatives
    with pytest.raises(ValueError, match="unknown derivative option"):
        get_derivatives("theodorsen", aproximation="jones")
    with pytest.raises(ValueError, match="apply to derivative tables only"):
        get_derivatives("theodorsen", convention="paper")
    with pytest.raises(ValueError, match="cannot be applied to an existing derivative set"):
        get_derivatives(get_derivatives("theodorsen"), out_of_range="clamp")


def test_air_density_checked_in_the_aero_layer():
    from flutterbench.aero import AeroelasticModel
    from flutterbench.structure import assemble
    system = assemble(cases_pkg.get_case("case1").structure)
    for bad in (1e300, -1.0, float("nan")):
        with pytest.raises(ValueError, match="air_density"):
            AeroelasticModel(system, "theodorsen", bad)
    with pytest.raises(ValueError, match="air_density"):
        cases_pkg.Case("x", cases_pkg.get_case("case1").structure, air_density=1e300)


def test_case_file_as_table_and_table_as_case(capsys, files):
    f = files(t_csv=TABLE)
    msg = one_line(capsys, ["modes", f["t_csv"]])
    assert "a derivative table? give it with --derivatives" in msg


def test_structure_without_free_dofs():
    from flutterbench.structure import PointMass, Structure, assemble
    from flutterbench.structure.assembly import MechanismError
    st = Structure(nodes=[[0.0, 0.0, 0.0]], point_masses=(PointMass(0, 1.0),),
                   supports={0: ("ux", "uy", "uz", "rx", "ry", "rz")}, name="fixed")
    with pytest.raises(MechanismError, match="'fixed' has no free DOF"):
        assemble(st)


def test_round_off_sign_changes_of_a_neutral_branch_are_not_onsets(monkeypatch):
    """A neutral branch (a lateral mode without lateral aerodynamics) whose
    computed Im w flips sign from one K to the next by round-off (the 300 km
    deck's 60-mode basis: up to 32 flips per branch, each sent to Brent's
    method on dense solves) is not searched for an onset; a true crossing is."""
    from flutterbench.solvers.frequency import onsets
    from flutterbench.solvers.frequency.branches import Branch
    from flutterbench.solvers.frequency.generalized_model import GeneralizedModel

    def aero(K):        # torsion (coordinate 1) only, Theodorsen-like growth at small K
        Ks = np.zeros((2, 2))
        Cs = np.zeros((2, 2))
        Ks[1, 1], Cs[1, 1] = 1e6 / K**2, -1e3 / K
        return Ks, Cs

    model = GeneralizedModel(Mg=np.eye(2), Kg=np.diag([4.0, 25.0]), aero=aero, width=40.0)
    K = np.geomspace(1.0, 0.1, 6)
    noise = 1e-6 * np.array([1, -1, 1, -1, 1, -1])
    lateral = Branch(K, 2.0 * (1 + 3e-15 + 1j * noise), [np.array([1.0, 0.0j])] * 6, 0)
    monkeypatch.setattr(onsets, "root_on_branch",
                        lambda *a, **k: pytest.fail("Brent's method on round-off"))
    monkeypatch.setattr(onsets, "_onset_newton",
                        lambda *a, **k: pytest.fail("Newton's method on round-off"))
    assert all(onsets.neutral_within_roundoff(model, lateral, i) for i in range(6))
    assert onsets.branch_onset_state(model, lateral) is None
    # the same sign changes on a branch that is not an eigenvalue there are searched
    damped = Branch(K, 1.9 * (1 + 1j * noise), [np.array([1.0, 0.0j])] * 6, 0)
    assert not onsets.neutral_within_roundoff(model, damped, 0)
    with pytest.raises(pytest.fail.Exception, match="round-off"):
        onsets.branch_onset_state(model, damped)
