"""wawi's iterative flutter analysis on modes exported by flutterbench.

Runs inside the peer environment (``benchmarks/peer/.venv``, made by
``benchmarks/peer/setup.sh``), not flutterbench's::

    benchmarks/peer/.venv/bin/python benchmarks/peer/wawi_flutter.py MODEL.npz [--repeats 3]

``MODEL.npz`` (written by ``benchmarks/peer.py``) holds the deck mode shapes
``phi`` (6 per deck point, in the order ux, uy, uz, rx, ry, rz, the order
wawi reads), the deck coordinate ``x`` (m), the modal mass, damping and
stiffness matrices ``Ms``, ``Cs``, ``Ks`` (mass-normalised modes), the deck
width ``B`` (m) and air density ``rho`` (kg/m^3).  The whole critical-speed
analysis is :func:`wawi.wind.itflutter_cont` (adaptive speed steps from
``V0`` by ``dV``, halved at each overshoot until ``dV < tol_V``; at every
speed wawi's iterative eigen-solution of every mode), timed as the median of
``--repeats`` runs with one BLAS thread.  Prints one JSON line.  Its
speed-to-speed re-ordering of the modes is off (``track_by_psi=False``): in
0.0.19 it can drop modes and then fails to stack its results (ValueError,
inhomogeneous shape); the critical speed uses only the largest real part
over all modes, so the re-ordering does not change it.

Derivatives: the same Theodorsen derivatives as flutterbench's
``TheodorsenDerivatives`` (full width, K = B w / U, noncirculatory terms
included), written in wawi's convention: reduced velocity ``v = V / (B w) =
1 / K`` and the signs of H2, H3, A1, A4 reversed (wawi's own
``flatplate_ads`` differs from flutterbench's set by exactly these signs and
by A3's noncirculatory term ``pi / 64``, which is kept here).
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np
from scipy.special import hankel2


def theodorsen_ads():
    """Theodorsen's derivatives as wawi's ``ad_dict`` (functions of v = 1/K)."""
    pi = np.pi

    def FG(v):
        k = 0.5 / np.asarray(v, float)
        h1, h0 = hankel2(1, k), hankel2(0, k)
        C = h1 / (h1 + 1j * h0)
        return C.real, C.imag

    def make(name):
        def f(v):
            F, G = FG(v)
            K = 1.0 / np.asarray(v, float)
            canonical = {          # flutterbench.aero.derivatives.TheodorsenDerivatives
                "H1": -2 * pi * F / K,
                "H2": -(pi / (2 * K)) * (1 + F + 4 * G / K),
                "H3": -(pi / K**2) * (2 * F - G * K / 2),
                "H4": (pi / 2) * (1 + 4 * G / K),
                "A1": pi * F / (2 * K),
                "A2": -(pi / (8 * K)) * (1 - F - 4 * G / K),
                "A3": (pi / (2 * K**2)) * (K**2 / 32 + F - K * G / 4),
                "A4": -pi * G / (2 * K),
            }
            sign = -1.0 if name in ("H2", "H3", "A1", "A4") else 1.0
            return sign * canonical[name] if name in canonical else 0.0 * K
        return f

    keys = [f"{a}{i}" for a in "PHA" for i in range(1, 7)]
    return {k: make(k) for k in keys}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--V0", type=float, default=5.0, help="first speed, m/s")
    ap.add_argument("--dV", type=float, default=5.0, help="initial speed step, m/s")
    ap.add_argument("--tol-V", type=float, default=1e-3, help="final speed step, m/s")
    ap.add_argument("--tol-f", type=float, default=1e-4, help="frequency iteration tolerance")
    ap.add_argument("--max-speeds", type=int, default=200,
                    help="speeds evaluated at most (wawi's itmax['V'], default 50 there, "
                         "too few from 5 m/s by 5 m/s to a 140 m/s onset at 1e-3 m/s)")
    args = ap.parse_args(argv)
    from threadpoolctl import threadpool_limits
    import wawi.wind as ww

    d = np.load(args.model)
    ads = theodorsen_ads()
    calls = []
    iteig = ww.iteig

    def counted(*a, **k):          # one call per speed evaluated
        calls.append(1)
        return iteig(*a, **k)

    ww.iteig = counted

    def run():
        calls.clear()
        return ww.itflutter_cont(d["Ms"], d["Cs"], d["Ks"], d["phi"], d["x"], ads,
                                 float(d["B"]), V=args.V0, rho=float(d["rho"]), dV=args.dV,
                                 tol={"V": args.tol_V, "f": args.tol_f}, itmax={"V": args.max_speeds},
                                 print_progress=False,
                                 track_by_psi=False)

    times = []
    with threadpool_limits(limits=1, user_api="blas"):
        for _ in range(max(1, args.repeats)):
            t = time.perf_counter()
            res = run()
            times.append(time.perf_counter() - t)
    lam = res["lambd"][-1][res["critical_mode"][-1]]
    print(json.dumps({"t_median": float(np.median(times)), "times": times,
                      "U_cr": float(res["V"][-1]), "f_cr": float(abs(lam.imag) / (2 * np.pi)),
                      "n_speeds": len(calls), "converged": len(calls) < args.max_speeds, "damping_at_U_cr": float(lam.real)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
