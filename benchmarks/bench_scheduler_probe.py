#!/usr/bin/env python3
"""How fast ``flutterbench study --scheduler ADDR`` refuses an address where nothing listens.

    python3 benchmarks/bench_scheduler_probe.py [--repeats 5]

Before the probe (:func:`flutterbench.studies.engine.check_scheduler`), the
Dask client retried a refused connection for about 20 s.  This measures the
wall time of the whole command (argument parsing, the study file, the probe,
the one-line error) in this process, for a refused port on loopback, and the
time of :func:`check_scheduler` alone; medians of ``--repeats`` runs.  The
test suite checks the behaviour (one probe connection, no Dask client:
``tests/test_bad_inputs_import.py::test_scheduler_refused_fails_fast``),
never the time.  The machine may be shared: the load average is printed.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import os
import socket
import statistics
import tempfile
import time
from pathlib import Path

STUDY = 'case = "case1"\nsolvers = ["multimode"]\nspeeds = "0:150:50"\n'


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    from flutterbench.cli import main as cli
    from flutterbench.studies.engine import check_scheduler
    with tempfile.TemporaryDirectory() as d:
        study = Path(d) / "s.toml"
        study.write_text(STUDY)
        cmd, probe = [], []
        for _ in range(args.repeats):
            addr = f"tcp://127.0.0.1:{free_port()}"
            err = io.StringIO()
            t0 = time.perf_counter()
            with contextlib.redirect_stderr(err):
                code = cli(["study", str(study), "-o", str(Path(d) / "o.nc"), "--scheduler",
                            addr])
            cmd.append(time.perf_counter() - t0)
            assert code == 2 and "refused" in err.getvalue(), (code, err.getvalue())
            t0 = time.perf_counter()
            try:
                check_scheduler(addr)
            except ValueError:
                pass
            probe.append(time.perf_counter() - t0)
    print(f"load average {os.getloadavg()[0]:.2f}; {args.repeats} runs, medians:")
    print(f"  flutterbench study --scheduler <refused>: {statistics.median(cmd) * 1e3:.1f} ms "
          f"(before the probe: about 20 s of client retries)")
    print(f"  check_scheduler alone: {statistics.median(probe) * 1e3:.2f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
