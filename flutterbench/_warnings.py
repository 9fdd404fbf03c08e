"""Per-thread capture of warnings, safe when threads capture at the same time.

A leaf module (no flutterbench imports).  :func:`warnings.catch_warnings`
saves and restores the process-global ``warnings.showwarning`` and filter
list: two threads that use it at once (two study points on a threaded Dask
worker) restore each other's state, so one task's warnings land in the
other's record, or in none.  :func:`thread_warnings` instead installs one
dispatcher for the whole process while any thread captures (reference
counted, under a lock): a warning raised by a capturing thread goes to that
thread's record, any other thread's warning is shown as before.  While a
capture is active the filters let every warning through each time (an
``"always"`` filter first), so a point's record does not depend on what its
thread ran before; the previous filters and ``showwarning`` come back when
the last capture ends.

>>> import warnings
>>> with thread_warnings() as caught:
...     warnings.warn("a", RuntimeWarning)
...     warnings.warn("a", RuntimeWarning)
>>> [str(w.message) for w in caught]
['a', 'a']
"""
from __future__ import annotations

import contextlib
import threading
import warnings

__all__ = ["thread_warnings"]

_lock = threading.RLock()
#: capturing thread id -> its record (a list of warnings.WarningMessage)
_records: dict = {}
#: (showwarning, filters) of the process before the first active capture
_saved = None


def _dispatch(message, category, filename, lineno, file=None, line=None):
    record = _records.get(threading.get_ident())
    if record is not None:
        record.append(warnings.WarningMessage(message, category, filename, lineno, file, line))
        return
    show = _saved[0] if _saved is not None else warnings._showwarning_orig
    show(message, category, filename, lineno, file, line)


def _install():
    global _saved
    _saved = (warnings.showwarning, warnings.filters)
    warnings.filters = list(warnings.filters)
    warnings.simplefilter("always")
    warnings.showwarning = _dispatch


def _uninstall():
    global _saved
    show, filters = _saved
    _saved = None
    warnings.showwarning = show
    warnings.filters = filters
    warnings._filters_mutated()


@contextlib.contextmanager
def thread_warnings():
    """Record the warnings the calling thread raises inside the block.

    Yields
    ------
    list of warnings.WarningMessage
        Filled as the thread warns (each occurrence; other threads' warnings
        are not in it).  Nested captures in one thread each get their own
        record; the outer one resumes after the inner one ends.
    """
    tid = threading.get_ident()
    caught = []
    with _lock:
        if not _records:
            _install()
        outer = _records.get(tid)
        _records[tid] = caught
    try:
        yield caught
    finally:
        with _lock:
            if outer is None:
                del _records[tid]
            else:
                _records[tid] = outer
            if not _records:
                _uninstall()
