#!/usr/bin/env python3
"""Peer comparison: flutterbench's multimode against wawi 0.0.19 (NTNU).

    bash benchmarks/peer/setup.sh        # once: wawi in benchmarks/peer/.venv
    python3 benchmarks/peer.py [--repeats 3] [--out benchmarks/results/peer]

Same models (case 1; Humen with its modes exported to wawi), same modes,
same Theodorsen derivatives, same 0.5 % Rayleigh damping, same machine, same
run, one BLAS thread, medians of ``--repeats``.  The timed work on each side is the whole critical-speed
analysis on given modes (the modal analysis is not timed on either side):

- flutterbench ``multimode`` (K-search, default speeds: 61 from 0 to 1.5 x
  the larger closed-form estimate, with the per-speed table), and with
  ``critical_only=True``;
- wawi ``wind.itflutter_cont`` (iterative eigen-solution of every mode at
  every speed, adaptive steps from 5 m/s by 5 m/s, halved at each
  overshoot until below 1e-3 m/s; see ``benchmarks/peer/wawi_flutter.py``).

Without ``benchmarks/peer/.venv`` the wawi column is skipped with a message.
"""
from __future__ import annotations

import argparse
import json
import time
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from common import median_time  # noqa: E402

PEER_PYTHON = HERE / "peer" / ".venv" / "bin" / "python"
PEER_SCRIPT = HERE / "peer" / "wawi_flutter.py"
#: (case, modes) compared
MODELS = (("case1", 10), ("case1", 20), ("humen", 20))
#: modal damping of the compared problems (Rayleigh, least squares over the
#: modes).  Undamped, wawi's stepping never starts: modes without
#: self-excited forces (lateral ones) have Re(lambda) = +-1e-16, and wawi
#: reads the first positive one as an overshoot at the first speed.
DAMPING = 0.005


def export_modes(problem, m, path):
    """The first m modes of a problem on its deck points, as wawi reads them."""
    st = problem.system.structure
    deck = np.asarray(st.deck_nodes, int)
    x = st.nodes[deck, 0]
    order = np.argsort(x)
    deck, x = deck[order], x[order]
    full = problem.modes.full_shapes()[:, :m]
    phi = full[(6 * deck[:, None] + np.arange(6)).ravel()]
    w = problem.modes.omega[:m]
    d = problem.damping
    Cs = np.zeros((m, m)) if d is None else d.alpha * np.eye(m) + d.beta * np.diag(w**2)
    np.savez(path, phi=phi, x=x, Ms=np.eye(m), Cs=Cs, Ks=np.diag(w**2), B=problem.width,
             rho=problem.air_density)


def peer_available():
    return PEER_PYTHON.exists()


def run_peer(path, repeats):
    res = subprocess.run([str(PEER_PYTHON), str(PEER_SCRIPT), str(path), "--repeats",
                          str(repeats)], capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise RuntimeError(f"wawi run failed: {res.stderr[-2000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def study(repeats, out):
    """Rows of the peer table (one per model)."""

    from flutterbench.cases import build_problem
    from flutterbench.solvers import get_solver
    mm = get_solver("multimode")
    rows = []
    if not peer_available():
        print(f"peer: {PEER_PYTHON} not found; wawi column skipped (run "
              f"'bash benchmarks/peer/setup.sh' to set it up)", file=sys.stderr)
    out.mkdir(parents=True, exist_ok=True)
    for case, m in MODELS:
        problem = build_problem(case, n_modes=m, damping_ratio=DAMPING)
        mm.run(problem, modes=m, certify=False)                      # warm-up
        r = {"case": case, "modes": m, "n_dofs": problem.system.n_dofs}
        # like for like with the peer (which has no certificate): without it; the
        # certified default is timed on its own, once, on a fresh problem
        r["t_mm"], ds = median_time(lambda: mm.run(problem, modes=m, certify=False), repeats)
        r["t_mm_crit"], dc = median_time(
            lambda: mm.run(problem, modes=m, critical_only=True, certify=False), repeats)
        fresh = build_problem(case, n_modes=m, damping_ratio=DAMPING)
        t0 = time.perf_counter()
        dcert = mm.run(fresh, modes=m)
        r["t_mm_certified"] = time.perf_counter() - t0
        r["certificate"] = dcert.attrs.get("certificate_status", "")
        r["U_mm"], r["f_mm"] = float(ds.critical_wind_speed), float(ds.critical_frequency)
        r["U_mm_crit"] = float(dc.critical_wind_speed)
        if peer_available():
            path = out / f"{case}_{m}.npz"
            export_modes(problem, m, path)
            p = run_peer(path, repeats)
            r.update(t_wawi=p["t_median"], U_wawi=p["U_cr"], f_wawi=p["f_cr"],
                     wawi_speeds=p["n_speeds"])
            r["ratio_wawi_mm"] = r["t_wawi"] / r["t_mm"]
            r["ratio_wawi_mm_crit"] = r["t_wawi"] / r["t_mm_crit"]
            r["ratio_wawi_mm_certified"] = r["t_wawi"] / r["t_mm_certified"]
            r["rel_U_wawi"] = abs(r["U_wawi"] / r["U_mm"] - 1)
        rows.append(r)
        print(json.dumps(r), file=sys.stderr, flush=True)
    return rows


PEER_COLUMNS = [
    ("case", "model", "{}"), ("modes", "modes", "{:d}"), ("n_dofs", "DOFs", "{:d}"),
    ("t_mm", "multimode s", "{:.3f}"), ("t_mm_crit", "multimode crit.-only s", "{:.3f}"),
    ("t_wawi", "wawi s", "{:.3f}"), ("ratio_wawi_mm", "wawi / multimode", "{:.1f}"),
    ("ratio_wawi_mm_crit", "wawi / MM crit.", "{:.1f}"),
    ("t_mm_certified", "multimode + certificate (default) s", "{:.3f}"),
    ("ratio_wawi_mm_certified", "wawi / MM + certificate", "{:.1f}"),
    ("U_mm", "U_cr multimode m/s", "{:.4f}"), ("U_wawi", "U_cr wawi m/s", "{:.4f}"),
    ("rel_U_wawi", "rel. diff", "{:.1e}"), ("wawi_speeds", "wawi speeds", "{:d}"),
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(HERE / "results" / "peer"))
    args = ap.parse_args(argv)
    from common import md_table
    from threadpoolctl import threadpool_limits
    import os
    load = os.getloadavg()
    with threadpool_limits(limits=1, user_api="blas"):
        rows = study(args.repeats, Path(args.out))
    text = (f"Load average at start {', '.join(f'{x:.2f}' for x in load)}.\n\n"
            + md_table(rows, PEER_COLUMNS) + "\n")
    (Path(args.out) / "peer.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
