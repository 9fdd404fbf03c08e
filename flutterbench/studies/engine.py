"""Running a study on Dask: a local cluster or an existing scheduler.

By default :func:`run_study` starts a :class:`distributed.LocalCluster` with
one single-threaded worker process per core (Dask's nanny sets
``OMP_NUM_THREADS=1`` and friends, and every solver runs with one BLAS
thread).  ``scheduler='tcp://host:port'`` uses an existing cluster instead
(``dask scheduler`` and ``dask worker`` started by hand, dask-jobqueue on an
HPC scheduler, dask-kubernetes...); flutterbench must be importable on its
workers, and case files readable at the same path.

Tasks are submitted through :class:`distributed.as_completed` with a bounded
window (a few tasks per worker thread in flight), so a study of millions of
points never floods the scheduler; every result is checkpointed (see
:mod:`.checkpoint`) at most ``checkpoint_interval`` seconds after it arrives,
and at once on Ctrl-C or SIGTERM.
"""
from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
import time
import uuid
import warnings

import numpy as np

from .checkpoint import Checkpoint, atomic_write
from .dataset import assemble
from .points import n_points, tasks
from .spec import StudySpec
from .worker import FAILED, failed_row, solve_point

log = logging.getLogger(__name__)


def cpu_count() -> int:
    """Cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


#: Seconds a scheduler address is given to accept a TCP connection (:func:`check_scheduler`).
PROBE_TIMEOUT = 10.0


def check_scheduler(address, timeout: float | None = None) -> None:
    """Refuse at once a scheduler address that is malformed or where nothing listens.

    A ``tcp://`` or ``tls://`` address (the default scheme is tcp) is probed
    with one connection attempt of at most ``timeout`` seconds, so that a
    refused connection or an unknown host fails in milliseconds rather than
    after the client's connection retries.  On ``tcp://`` a Dask scheduler
    speaks first (the 8-byte length of its handshake message); a server that
    stays silent or sends something else (a web server such as the
    dashboard, whose bytes Dask would read as an exabyte-long message) is
    refused.  Other schemes are left to Dask.

    Raises
    ------
    ValueError
        The message names the address and what is wrong with it.
    """
    import socket
    from distributed.comm import get_address_host_port, parse_address
    timeout = PROBE_TIMEOUT if timeout is None else timeout
    if not isinstance(address, str) or not address.strip():
        raise ValueError(f"the scheduler address must be a string such as tcp://host:8786, "
                         f"got {address!r}")
    try:
        scheme, _ = parse_address(address)
        if scheme not in ("tcp", "tls"):
            return
        host, port = get_address_host_port(address)
    except ValueError as exc:
        raise ValueError(f"{address!r} is not a scheduler address such as "
                         f"tcp://10.0.0.1:8786 ({exc})") from None
    if not 0 < port < 65536:
        raise ValueError(f"{address!r}: port {port} is not a TCP port (1-65535)")
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except socket.gaierror:
        raise ValueError(f"cannot connect to the Dask scheduler at {address!r}: unknown host "
                         f"{host!r}") from None
    except TimeoutError:
        raise ValueError(f"cannot connect to the Dask scheduler at {address!r}: no answer "
                         f"within {timeout:g} s") from None
    except OSError as exc:
        raise ValueError(f"cannot connect to the Dask scheduler at {address!r}: "
                         f"{exc.strerror or exc} (is a 'dask scheduler' running there?)"
                         ) from None
    head = b""
    with sock:
        try:
            while scheme == "tcp" and len(head) < 8:
                chunk = sock.recv(8 - len(head))
                if not chunk:
                    break
                head += chunk
        except OSError:   # silent (timeout) or reset: judged by what arrived
            pass
    if scheme == "tcp" and not (len(head) == 8 and 0 < int.from_bytes(head, "little") < 2**24):
        raise ValueError(f"the server at {address!r} accepts connections but is not a Dask "
                         f"scheduler (no Dask handshake within {timeout:g} s; the address of "
                         f"the dashboard or of another service?)")


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None,
                timeout: float = 60.0):
    """``(client, description)`` of a local cluster or of an existing scheduler.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running scheduler (``tcp://host:port``).
    workers : int, optional
        Worker processes of the local cluster (default: one per core).
    timeout : float, s
        How long to wait for the scheduler's first worker (for the
        connection itself at most 20 s).
    """
    from distributed import Client, LocalCluster
    if scheduler is not None:
        if workers is not None:
            raise ValueError("workers: the number of workers applies to the local cluster "
                             "only (an existing scheduler has its own)")
        check_scheduler(scheduler, min(timeout, PROBE_TIMEOUT))
        try:
            client = Client(scheduler, timeout=min(timeout, 20.0))
        except OSError as exc:
            raise ValueError(f"cannot connect to the Dask scheduler at {scheduler!r}: "
                             f"{exc}") from None
        try:
            client.wait_for_workers(1, timeout=timeout)
            nthreads = client.nthreads()
            yield client, (f"dask.distributed scheduler at {scheduler} ({len(nthreads)} "
                           f"workers, {sum(nthreads.values())} threads)")
        finally:
            client.close()
        return
    n = cpu_count() if workers is None else int(workers)
    if n < 1:
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        from ._plugins import IgnoreSigint
        client.register_plugin(IgnoreSigint())
        yield client, (f"dask.distributed LocalCluster ({n} worker processes x 1 thread)")


@contextlib.contextmanager
def _quiet_dask():
    """Dask's INFO messages (cluster start and stop) only in verbose mode."""
    import distributed  # noqa: F401 - its import configures its loggers: first
    lg = logging.getLogger("distributed")
    old = lg.level
    if not log.isEnabledFor(logging.INFO):
        lg.setLevel(logging.ERROR)
    try:
        yield
    finally:
        lg.setLevel(old)


@contextlib.contextmanager
def _sigterm_as_interrupt():
    """SIGTERM (a batch system's time limit) -> KeyboardInterrupt, so the
    checkpoint is flushed as on Ctrl-C."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise KeyboardInterrupt("SIGTERM")
    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


class _NoBar:
    """Stands in for a progress bar that is not drawn."""

    def update(self, n=1):
        pass

    def set_postfix(self, *args, **kwargs):
        pass

    def close(self):
        pass


def _failed_row(index, exc) -> dict:
    return failed_row(index, f"{type(exc).__name__}: {exc}")


def _execute(client, todo, total, done, ckpt, progress, checkpoint_interval, window):
    """Submit the tasks through a bounded window; rows into ``done``."""
    from distributed import KilledWorker, as_completed
    from ..solvers.progress import make_bar
    run = uuid.uuid4().hex[:8]
    it = iter(todo)
    pending = as_completed()
    index_of = {}

    def submit_next():
        task = next(it, None)
        if task is not None:
            fut = client.submit(solve_point, task, key=f"flutterbench-point-{task['index']}"
                                f"-{run}", pure=False)
            index_of[fut.key] = task["index"]
            pending.add(fut)

    for _ in range(window):
        submit_next()
    buffer, last = [], time.monotonic()
    bar = make_bar(total, "study", progress, unit="point", initial=len(done),
                   dynamic_ncols=True) or _NoBar()
    n_failed = sum(1 for r in done.values() if r["status"] == FAILED)
    try:
        for fut in pending:
            index = index_of.pop(fut.key, None)
            try:
                row = fut.result()
            except KilledWorker as exc:  # the point kills its worker: a failure of the point
                row = _failed_row(index, exc)
            except Exception as exc:  # noqa: BLE001 - the engine's trouble, not the point's
                log.warning("point %s not computed (%s: %s); --resume computes it",
                            index, type(exc).__name__, exc)
                submit_next()
                continue
            done[row["index"]] = row
            buffer.append(row)
            n_failed += row["status"] == FAILED
            bar.update(1)
            if n_failed:
                bar.set_postfix(failed=n_failed, refresh=False)
            submit_next()
            if time.monotonic() - last >= checkpoint_interval:
                ckpt.write(buffer)
                buffer, last = [], time.monotonic()
    finally:
        ckpt.write(buffer)
        bar.close()
        if index_of:
            client.cancel([f for f in pending.futures])


def run_study(spec: StudySpec, output, *, scheduler: str | None = None,
              workers: int | None = None, resume: bool = False, progress: bool = True,
              checkpoint_interval: float = 10.0, window: int | None = None):
    """Run a study and write its Dataset to ``output`` (netCDF).

    Parameters
    ----------
    spec : StudySpec
        See :func:`~.spec.load_study`.
    output : path
        The netCDF file written (atomically) when every point is done; the
        checkpoint ``output + '.parts'`` holds finished points meanwhile.
    scheduler : str, optional
        Address of an existing Dask scheduler (default: a local cluster).
    workers : int, optional
        Worker processes of the local cluster (default: one per core).
    resume : bool
        Continue from the checkpoint: only the missing points are computed.
    progress : bool
        Show a progress bar.
    checkpoint_interval : float, s
        Longest time a finished point waits before it is checkpointed.
    window : int, optional
        Tasks in flight (default: 4 per worker thread, at least 8).

    Returns
    -------
    xarray.Dataset
        The study's output (see :mod:`.dataset`).

    Raises
    ------
    ValueError
        A checkpoint exists and ``resume`` is false, or it is another study's;
        the scheduler cannot be reached.
    KeyboardInterrupt
        After the finished points are checkpointed (Ctrl-C, SIGTERM).
    """
    ckpt = Checkpoint(output, spec.digest())
    done = ckpt.start(resume)
    total = n_points(spec)
    n_before = len(done)
    attrs = {}
    t0 = time.perf_counter()
    if n_before < total:
        todo = tasks(spec, skip=set(done))
        try:
            with _sigterm_as_interrupt(), _quiet_dask(), \
                    dask_client(scheduler, workers) as (client, engine):
                threads = sum(client.nthreads().values())
                log.info("study %s: %d points (%d checkpointed) on %s", spec.name, total,
                         n_before, engine)
                _execute(client, todo, total, done, ckpt, progress, checkpoint_interval,
                         window or max(8, 4 * threads))
                attrs.update(engine=engine, engine_threads=int(threads))
        except BaseException:
            if not done:   # nothing finished (e.g. no scheduler): leave no checkpoint
                ckpt.remove()
            raise
    else:
        attrs.update(engine="none (every point was checkpointed)", engine_threads=0)
    wall = time.perf_counter() - t0
    times = [r["solve_time"] for r in done.values() if np.isfinite(r["solve_time"])]
    attrs.update(engine_wall_time_s=round(wall, 3), points_computed=len(done) - n_before,
                 points_resumed=n_before,
                 mean_solve_time_s=round(float(np.mean(times)), 6) if times else np.nan)
    ds = assemble(spec, done, attrs)
    atomic_write(output, lambda p: ds.to_netcdf(p))
    if ds.attrs["n_missing"]:
        warnings.warn(f"{ds.attrs['n_missing']} points of study {spec.name!r} were not "
                      f"computed (status 'missing' in {output}); run again with --resume "
                      f"to compute them", RuntimeWarning, stacklevel=2)
    else:
        ckpt.remove()
    return ds
