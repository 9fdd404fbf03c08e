"""Dask worker plugins of the local cluster (imports distributed: load lazily)."""
from __future__ import annotations

import signal
import threading

from distributed.diagnostics.plugin import WorkerPlugin


class IgnoreSigint(WorkerPlugin):
    """Local workers share the terminal's process group, so Ctrl-C reaches
    them too.  They ignore it; the client then stops them cleanly (no worker
    tracebacks), after the checkpoint is flushed."""

    name = "flutterbench-ignore-sigint"

    def setup(self, worker):
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
