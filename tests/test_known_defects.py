"""Issue 21, item 5: known defects, each with a test that failed before the fix.

(The ScaledDerivatives defect is tested in ``test_problem_variants.py``.)
"""
import warnings
from pathlib import Path

import numpy as np
import pytest

from flutterbench.aero import write_derivative_table
from flutterbench.cli import main
from flutterbench.studies import parse_study
from flutterbench.studies.checkpoint import Checkpoint
from flutterbench.studies.points import tasks
from helpers.casefiles import FRAME

ROOT_CASE = (Path(__file__).resolve().parents[1] / "examples" / "case1.toml").read_text()


# ----------------------------------------------------------------- study digests

def _study(folder, case="case.toml", extra=""):
    text = f'case = "{case}"\nsolvers = ["two-mode"]\nspeeds = "0:200:50"\n{extra}'
    return parse_study(text, folder / "study.toml")


def _edit(path, old, new):
    text = path.read_text()
    assert old in text, (old, path)
    path.write_text(text.replace(old, new, 1))


def test_study_digest_follows_the_case_file_and_its_table(tmp_path):
    """The digest hashed the paths only: an edited derivative table (or case)
    was resumed from stale results."""
    write_derivative_table(tmp_path / "fd.csv", "theodorsen", np.linspace(1.0, 30.0, 30))
    (tmp_path / "case.toml").write_text(ROOT_CASE.replace('derivatives = "theodorsen"',
                                                          'derivatives = "fd.csv"'))
    spec = _study(tmp_path)
    d0, t0 = spec.digest(), next(tasks(spec))["case_digest"]
    assert _study(tmp_path).digest() == d0                      # nothing edited: same
    ckpt = Checkpoint(tmp_path / "out.nc", d0)
    assert ckpt.start(False) == {}
    write_derivative_table(tmp_path / "fd.csv", "theodorsen", np.linspace(1.0, 31.0, 30))
    spec = _study(tmp_path)
    d1, t1 = spec.digest(), next(tasks(spec))["case_digest"]
    assert d1 != d0 and t1 != t0
    with pytest.raises(ValueError, match="belongs to another study"):
        Checkpoint(tmp_path / "out.nc", d1).start(True)
    _edit(tmp_path / "case.toml", "mass = 2.0e4", "mass = 2.1e4")
    assert _study(tmp_path).digest() not in (d0, d1)


def test_study_digest_follows_imported_model_files_and_the_studys_table(tmp_path):
    assert main(["export", "case1", "-o", str(tmp_path / "mm")]) == 0
    spec = _study(tmp_path, "mm/case.toml")
    d0, t0 = spec.digest(), next(tasks(spec))["case_digest"]
    mass = tmp_path / "mm" / "mass.mtx"
    lines = mass.read_text().splitlines()
    k = next(i for i, s in enumerate(lines) if s and s[0] != "%" and len(s.split()) == 3
             and i > 2)
    a, b, v = lines[k].split()
    lines[k] = f"{a} {b} {float(v) * 1.01!r}"
    mass.write_text("\n".join(lines) + "\n")
    spec = _study(tmp_path, "mm/case.toml")
    assert spec.digest() != d0 and next(tasks(spec))["case_digest"] != t0
    # the study's own derivative table
    write_derivative_table(tmp_path / "s.csv", "theodorsen", np.linspace(1.0, 30.0, 30))
    s0 = _study(tmp_path, "case1", 'derivatives = "s.csv"\n')
    d0, t0 = s0.digest(), next(tasks(s0))["case_digest"]
    write_derivative_table(tmp_path / "s.csv", "theodorsen", np.linspace(1.0, 31.0, 30))
    s1 = _study(tmp_path, "case1", 'derivatives = "s.csv"\n')
    assert s1.digest() != d0 and next(tasks(s1))["case_digest"] != t0
    assert next(tasks(_study(tmp_path, "case1")))["case_digest"] == ""


# ----------------------------------------------------------------- mechanism check

def _deck(n, stiffness=1.0, mm=False, supports=None):
    """Case 1's deck in n elements, stiffnesses times ``stiffness``, in N and
    m or in N and mm; ``supports`` replaces the simply supported ends."""
    from dataclasses import replace

    from flutterbench.cases import case1, uniform_deck
    sec = case1().structure.elements[0].section
    u = 1e3 if mm else 1.0                       # mm per m
    sec = replace(sec, EA=sec.EA * stiffness, EI_y=sec.EI_y * stiffness * u**2,
                  EI_z=sec.EI_z * stiffness * u**2, GJ=sec.GJ * stiffness * u**2,
                  mass=sec.mass / u, mass_moment=sec.mass_moment * u)
    st = uniform_deck(300.0 * u, n, 40.0 * u, sec, "clamped")
    return st if supports is None else replace(st, supports=supports(n))


SCALES = [(1.0, False), (1e9, False), (1e-6, False), (1.0, True), (1e9, True)]


@pytest.mark.parametrize("stiffness, mm", SCALES)
def test_a_fine_mechanism_is_caught_at_any_scale(stiffness, mm):
    """1000 elements held against everything but the rotation about the deck
    axis: a mechanism (rigid torsion).  The old check (block inverse iteration
    on K + 1e-8 I, four steps, absolute 1e-14) accepted it at every scale."""
    from flutterbench.structure import assemble
    from flutterbench.structure.assembly import MechanismError
    pinned = lambda n: {0: ("ux", "uy", "uz"), n: ("uy", "uz")}  # noqa: E731
    with pytest.raises(MechanismError, match="free to move in rx"):
        assemble(_deck(1000, stiffness, mm, pinned))
    with pytest.raises(MechanismError, match="free to move in rx"):
        assemble(_deck(20, stiffness, mm, pinned))


@pytest.mark.parametrize("stiffness, mm", SCALES)
def test_a_fine_sound_model_is_accepted_at_any_scale(stiffness, mm):
    from flutterbench.structure import assemble
    for n in (20, 1000):
        assemble(_deck(n, stiffness, mm))                       # clamped: sound
    torsion = lambda n: {0: ("ux", "uy", "uz", "rx"), n: ("uy", "uz")}  # noqa: E731
    assemble(_deck(1000, stiffness, mm, torsion))              # held in torsion: sound


# ----------------------------------------------------------------- form finding

def _demo_layout():
    from flutterbench.cases.suspension import SuspensionLayout
    return SuspensionLayout(main_span=240.0, side_spans=(60.0, 60.0), sag=24.0,
                            cable_spacing=12.0, hanger_spacing=12.0, tower_height=50.0,
                            mid_hanger=2.0, deck_width=14.0, backstay_elements=3)


def test_unconverged_form_finding_warns_and_is_recorded():
    """It returned after max_iter without a word."""
    from flutterbench.cases.suspension import DEMO_PROPERTIES, suspension_bridge
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ok = suspension_bridge(_demo_layout(), DEMO_PROPERTIES)
    assert ok.dead_load.converged and ok.dead_load.geometry_change < 1e-10
    assert not any("form finding" in a for a in ok.structure.assumptions)
    with pytest.warns(RuntimeWarning, match="form finding NOT converged: after 2 iterations"):
        m = suspension_bridge(_demo_layout(), DEMO_PROPERTIES, max_iter=2)
    assert not m.dead_load.converged and m.dead_load.iterations == 2
    note = [a for a in m.structure.assumptions if "form finding" in a]
    assert len(note) == 1 and f"{m.dead_load.geometry_change:.3g} m" in note[0]
    with pytest.raises(ValueError, match="max_iter"):
        suspension_bridge(_demo_layout(), DEMO_PROPERTIES, max_iter=0)


def test_unconverged_form_finding_reaches_the_result():
    """Through a built-in case (Humen's reconstruction) into a result's assumptions."""
    import functools
    from dataclasses import replace

    import flutterbench as fb
    from flutterbench.cases import humen as hm
    from flutterbench.cases.suspension import suspension_bridge
    rec = replace(hm._RECONSTRUCTION, generator=functools.partial(suspension_bridge, max_iter=1))
    with pytest.warns(RuntimeWarning, match="form finding NOT converged"):
        case = rec.case(air_density=hm.AIR_DENSITY, stand_in=hm.STAND_IN)
    assert any("form finding NOT converged" in a for a in case.assumptions)
    assert case.assumptions[-1] == hm.STAND_IN
    p = fb.build_problem(case, n_modes=12)
    assert "form finding NOT converged" in p.metadata()["assumptions"]


# ----------------------------------------------------------------- warnings of threads

def test_overlapping_captures_keep_their_own_warnings():
    """A enters, B enters, A leaves, B warns: with catch_warnings A's exit
    restored the global state and B's warning was lost (or went to A)."""
    import threading

    from flutterbench.studies.worker import thread_warnings
    steps = [threading.Event() for _ in range(4)]
    out = {}

    def a():
        with thread_warnings() as caught:
            steps[0].set()
            steps[1].wait(10)
            warnings.warn("from A", RuntimeWarning)
        steps[2].set()
        out["a"] = [str(w.message) for w in caught]

    def b():
        steps[0].wait(10)
        with thread_warnings() as caught:
            steps[1].set()
            steps[2].wait(10)                      # A has left its capture
            warnings.warn("from B", RuntimeWarning)
            warnings.warn("from B", RuntimeWarning)
        out["b"] = [str(w.message) for w in caught]

    threads = [threading.Thread(target=f) for f in (a, b)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    assert out == {"a": ["from A"], "b": ["from B", "from B"]}


def test_concurrent_solves_record_their_own_warnings(tmp_path):
    """Study points solved on threads (as a threaded Dask worker does): each
    point's record holds its own table's warnings, none of the others'."""
    from concurrent.futures import ThreadPoolExecutor

    from flutterbench.studies.worker import solve_point
    names = [f"table{k}" for k in range(4)]
    for n in names:                     # narrow tables: every solve clamps and warns
        path = write_derivative_table(tmp_path / f"{n}.csv", "theodorsen",
                                      np.linspace(2.0, 6.0, 9))
        path.write_text(path.read_text().replace("# name: theodorsen", f"# name: {n}"))
    text = 'case = "case1"\nsolvers = ["two-mode"]\nspeeds = "0:200:50"\n'

    task_sets = []
    for n in names:
        spec = parse_study(text + f'derivatives = "{n}.csv"\n', tmp_path / "s.toml")
        task_sets.append(next(tasks(spec)))
    for _ in range(2):
        with ThreadPoolExecutor(max_workers=4) as pool:
            rows = list(pool.map(solve_point, task_sets))
        for row, n in zip(rows, names):
            assert row["status"] != "failed", row["reason"]
            assert f"'{n}'" in row["warnings"], (n, row["warnings"])
            assert not any(f"'{m}'" in row["warnings"] for m in names if m != n), row["warnings"]


# ----------------------------------------------------------------- a model without mass

#: the shared three-node frame without its section masses
NO_MASS = FRAME.replace("mass = 100.0\nmass_moment = 10.0\n", "")
assert "mass" not in NO_MASS


def test_a_model_without_mass_says_so(tmp_path, capsys):
    """It failed with "at most 0 natural modes" (or "n_modes ... got 0")."""
    import flutterbench as fb
    from flutterbench.structure import natural_modes
    path = tmp_path / "bare.toml"
    path.write_text(NO_MASS)
    for argv in (["modes", str(path)], ["solve", str(path)],
                 ["solve", str(path), "--natural-modes", "4"], ["modes", str(path), "-n", "3"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "'bare' has no mass" in err and "at most 0" not in err, (argv, err)
        assert "mass_moment" in err and "point_masses" in err
    from flutterbench.errors import NoMassError
    for build in (lambda: fb.build_problem(path), lambda: fb.build_problem(path, n_modes=3),
                  lambda: natural_modes(fb.load_case(path).structure, 3)):
        with pytest.raises(NoMassError, match="has no mass, so it has no natural modes"):
            build()
    # one point mass is enough for a mode
    path.write_text(NO_MASS + "[[frame.point_masses]]\nnode = 2\nmass = 100.0\n")
    assert natural_modes(fb.load_case(path).structure, 1).n_modes == 1


# ----------------------------------------------------------------- buckled under prestress

BUCKLED = NO_MASS.replace('GJ = 1e9\n', 'GJ = 1e9\nmass = 100.0\nmass_moment = 10.0\n').replace(
    "[frame.supports]", """[[frame.trusses]]
nodes = [0, 2]
EA = 1e10
tension = -5e9
group = "stay"
[[frame.trusses]]
nodes = [0, 1]
EA = 1e10
tension = -1e3
group = "strut"
[frame.supports]""")


def test_buckled_structure_names_the_case_file_and_the_group(tmp_path, capsys):
    """The message named neither the case file nor which of the compressed
    groups (both listed) the buckling mode loses its stiffness in."""
    import flutterbench as fb
    path = tmp_path / "buckled.toml"
    path.write_text(BUCKLED)
    for argv in (["modes", str(path)], ["solve", str(path), "--solver", "multimode"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"flutterbench: error: {path}: the structure 'buckled' is "
                              f"unstable under its prestress"), err
        assert "loses its stiffness in truss group 'stay'" in err, err
        assert err.count(str(path)) == 1
    with pytest.raises(ValueError, match=f"^{path}: .*loses its stiffness in truss group"):
        fb.build_problem(path)
