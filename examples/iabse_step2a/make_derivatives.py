"""Tabulate wawi's BB3 flutter derivatives (IABSE TG3.1 step 2a, the full bridge)
as a flutterbench derivative table: ``bb3_derivatives.csv``.

NOT part of flutterbench or of its tests (they read only the CSV).  It needs
``dill`` and scipy and the pickle of wawi's test model, which is *not* in this
repository (wawi is MIT-licensed; the pickle holds Python code and is loaded
only here, in a throw-away environment)::

    git show 395f0fd8e2196194a5fa56490890e93446e9a65d:tests/models/model_2a/AD_funs_BB3_scanlan.pkl \
        > AD_funs_BB3_scanlan.pkl          # in a clone of github.com/knutankv/wawi
    python3 -m venv /tmp/v && /tmp/v/bin/pip install dill numpy scipy
    # the pickle names a module of its author's session that it does not use:
    mkdir -p stub/spyder_kernels/customize && touch stub/spyder_kernels/__init__.py \
        stub/spyder_kernels/customize/__init__.py stub/spyder_kernels/customize/namespace_manager.py
    PYTHONPATH=stub /tmp/v/bin/python make_derivatives.py AD_funs_BB3_scanlan.pkl

What the pickle holds (read from it, see README.md): eight measured points per
derivative in the Politecnico di Milano form, at U/(fB) = 1.3, 1.7, 3.4, 4.5,
5.7, 10.2, 13.5, 17 for the derivatives of the heave motion and
1.7, 2.2, 3.4, 4.5, 5.7, 10.3, 13.5, 17 for those of the pitch, interpolated
linearly in v = U/(omega B) with the end values held outside (scipy
``interp1d``), then converted to Scanlan's form by the factors -v, v^2 and
pi/2 (the same construction as step 11c's pickle).  H5, A5 and the drag row
(P1..P6) are quasi-steady: constant Milano coefficients made of the static ones,
2 C_L, 2 C_M, 2 (D/B) C_D, (D/B) C_D' and (D/B) C_D' - C_L.

Signs (README.md, "Signs").  flutterbench's axes: h and the lift downward,
alpha and the moment nose-up, p and the drag downwind.  The pickle's values at
U/(fB) = 17 against the quasi-steady ones of the section's static coefficients
(``flutterbench.wind.quasi_steady_derivatives``) and A3* > 0 (C_M' > 0, the same
in every axes) show that its pitch axis is reversed against h and p: the
derivatives that couple alpha with h or p change sign, A1, A4, A5, A6, H2, H3,
P2, P3, which is what wawi's test ``test_IABSE_step2a.py`` does (``AD_dict``,
"sign convention").  Unlike step 11c's, the result is used here as it is: it is
already in h-downward axes (wawi's own are h-upward).
"""
import os
import sys
import tempfile

import dill
import numpy as np

FLIP = {"A1", "A4", "A5", "A6", "H2", "H3", "P2", "P3"}    # wawi test_IABSE_step2a AD_dict
ORDER = [f"{c}{i}" for c in "HAP" for i in range(1, 7)]


def grid():
    """U/(fB): geometric 0.25-1.3, step 0.05 over the measured 1.3-17, geometric 17-2000."""
    low = np.geomspace(0.25, 1.3, 31)[:-1]
    mid = np.round(np.arange(1.3, 17.0 + 1e-9, 0.05), 10)
    high = np.geomspace(17.0, 2000.0, 61)[1:]
    return np.concatenate([low, mid, high])


def main(path, out="bb3_derivatives.csv"):
    # load in a scratch directory: the pickled module may re-create files it once opened
    path, out, here = os.path.abspath(path), os.path.abspath(out), os.getcwd()
    with tempfile.TemporaryDirectory() as scratch, open(path, "rb") as fh:
        os.chdir(scratch)
        try:
            funs = dill.load(fh)
        finally:
            os.chdir(here)
    ur = grid()
    v = ur / (2 * np.pi)                      # wawi's argument U / (omega B)
    cols = {}
    for c in "hap":
        for i, fn in enumerate(funs[f"{c}_fun"]):
            name = f"{c.upper()}{i + 1}"
            vals = np.array([float(fn(x)) for x in v])
            cols[name] = -vals if name in FLIP else vals
    with open(out, "w") as fh:
        fh.write(
            "# name: bb3-iabse-2a\n"
            "# convention: full-width\n"
            "# The BB3 bridge deck flutter derivatives of the IABSE TG3.1 benchmark step 2a\n"
            "# (the full bridge) as used by wawi's tests (github.com/knutankv/wawi, commit\n"
            "# 395f0fd8e2196194a5fa56490890e93446e9a65d, tests/models/model_2a/\n"
            "# AD_funs_BB3_scanlan.pkl, MIT licence), tabulated by make_derivatives.py.\n"
            "# Measured at U/fB = 1.3 (1.7 for the pitch) to 17; outside, wawi's extension\n"
            "# (the Politecnico di Milano coefficients held at their end values).\n"
            "# Signs in flutterbench's axes (h and lift downward, alpha nose-up): the pickle's\n"
            "# A1 A4 A5 A6 H2 H3 P2 P3 negated, as wawi's test does.  Full width B = 31 m,\n"
            "# K = B omega / U.\n")
        fh.write(",".join(["U/fB"] + ORDER) + "\n")
        for k, u in enumerate(ur):
            fh.write(",".join([f"{u:.10g}"] + [f"{cols[n][k]:.10g}" for n in ORDER]) + "\n")
    print(f"wrote {out}: {len(ur)} rows, U/fB {ur[0]:g} to {ur[-1]:g}")


if __name__ == "__main__":
    main(*sys.argv[1:])
