"""Regenerate the figures and tables of docs/residual-correction.md.

    python3 docs/figures/residual_correction.py [--quick]

Two studies (``flutterbench study``), each multimode with and without the
static residual correction against ``full-order --critical-only`` as the
number of natural modes grows: humen (built-in case) and the solid
cantilever that ansys-mapdl-reader ships (its ``.full`` file, read as in
tests/test_import_ansys.py).  Writes ``residual-correction-humen.png`` /
``.csv`` and ``residual-correction-solid.png`` / ``.csv`` beside this file.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import xarray as xr

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))

from flutterbench.cli import main as cli  # noqa: E402
from flutterbench.studies.builtin.modes_convergence import write_outputs  # noqa: E402

HUMEN = """
name = "residual-correction-humen"
description = "humen: multimode with and without the residual correction against full-order"
solvers = ["multimode", "full-order"]
speeds = "0:140:10"
n_modes = {n}
damping = 0.0
[grid]
case = ["humen"]
modes = {modes}
residual = ["none", "static"]
[options.multimode]
certify = false
[options.full-order]
modes = 20
"""

SOLID = """
name = "residual-correction-solid"
description = "ANSYS solid cantilever: multimode with and without the residual correction"
solvers = ["multimode", "full-order"]
# speeds: the solvers' default (0 to 90550 length units/s, above the 1e4 m/s
# a study file accepts: this model is in its own units)
n_modes = {n}
[grid]
case = ["cantilever.toml"]
modes = {modes}
residual = ["none", "static"]
[options.multimode]
certify = false
[options.full-order]
modes = 10
"""

CANTILEVER = """
name = "cantilever"
description = "ansys-mapdl-reader example: solid cantilever"
[model]
format = "ansys-full"
file = "{full}"
nodes = "{cdb}"
axes = ["z", "x", "y"]
[deck]
width = 1.0
stations = "sections"
[aero]
air_density = 2e-5
"""


def run(text, folder, stem):
    study = folder / f"{stem}.toml"
    study.write_text(text)
    out = folder / f"{stem}.nc"
    assert cli(["study", str(study), "-o", str(out), "--no-progress"]) == 0
    ds = xr.load_dataset(out)
    return write_outputs(ds, HERE, stem)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="three bases per case")
    ap.add_argument("--only", choices=("humen", "solid"), help="one of the two studies")
    args = ap.parse_args(argv)
    from ansys.mapdl.reader import examples
    humen = [12, 20, 31] if args.quick else [12, 16, 20, 24, 31, 40, 60, 80]
    solid = [4, 10, 20] if args.quick else [3, 4, 5, 6, 8, 10, 12, 15, 20, 30, 40]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "cantilever.toml").write_text(
            CANTILEVER.format(full=examples.fullfile, cdb=examples.hexarchivefile))
        for text, stem in ((HUMEN.format(n=max(humen), modes=humen), "residual-correction-humen"),
                           (SOLID.format(n=max(solid), modes=solid), "residual-correction-solid")):
            if args.only is None or stem.endswith(args.only):
                print(*run(text, folder, stem))


if __name__ == "__main__":
    main()
