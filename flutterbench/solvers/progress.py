"""Progress bars for long loops: tqdm on stderr, and only on a terminal.

A bar is drawn when it is asked for (``enabled``) *and* ``sys.stderr`` is a
terminal: a redirected log (``flutterbench reproduce > log 2>&1``, a batch
job, a pipe) stays free of carriage-return frames between its tables.  Every
bar of the package (solver sweeps, the reproduce harness, studies) comes
from here.
"""
from __future__ import annotations

import contextlib
import sys

__all__ = ["make_bar", "progress_bar", "stderr_is_terminal"]


def stderr_is_terminal() -> bool:
    """Whether ``sys.stderr`` (as it is now) is an interactive terminal."""
    isatty = getattr(sys.stderr, "isatty", None)
    try:
        return bool(callable(isatty) and isatty())
    except (ValueError, OSError):      # a closed or detached stream
        return False


def make_bar(total, desc=None, enabled=True, unit="speed", **options):
    """A tqdm bar on stderr, or None (not ``enabled``, or stderr not a terminal).

    Parameters
    ----------
    total : int
    desc : str, optional
    enabled : bool
    unit : str
    **options
        Passed to ``tqdm`` (e.g. ``initial``).
    """
    if not (enabled and stderr_is_terminal()):
        return None
    from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=False, **options)


@contextlib.contextmanager
def progress_bar(total, desc, enabled, unit="speed"):
    """Yield a callable ``advance(n)``, or None when no bar is drawn
    (:func:`make_bar`)."""
    bar = make_bar(total, desc, enabled, unit)
    if bar is None:
        yield None
        return
    with bar:
        yield bar.update
