"""Time to build the Dongting Lake model (dead-load state included), assemble
it and compute its lowest 20 modes.

    python3 benchmarks/bench_dongting_modes.py [--repeat 5]

Prints the best and median of ``--repeat`` runs, with the default BLAS
threading and with one BLAS thread (the generator itself always runs with one).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import build_modes_once  # noqa: E402


def once():
    return build_modes_once("dongting")


def report(title, runs):
    r = np.array([x[:3] for x in runs])
    tot = r.sum(axis=1)
    print(f"{title}: build + dead load {r[:, 0].min():.3f} s, assemble {r[:, 1].min():.3f} s, "
          f"20 modes {r[:, 2].min():.3f} s; total best {tot.min():.3f} s, "
          f"median {np.median(tot):.3f} s ({runs[0][3]} DOFs)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    once()  # warm-up (imports)
    report("default BLAS threads", [once() for _ in range(args.repeat)])
    with threadpool_limits(limits=1, user_api="blas"):
        report("one BLAS thread    ", [once() for _ in range(args.repeat)])
    return 0


if __name__ == "__main__":
    sys.exit(main())
