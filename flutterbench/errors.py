"""Exceptions for bad input, shared by every layer (this module imports nothing).

The command line turns a :class:`ValueError` (and an :class:`OSError`) into
a one-line message and exit code 2.  A plain :class:`TypeError` is *not*
caught there: inside the package it means a bug, and a bug must give a
traceback.  An argument of the wrong type given by the user raises
:class:`InputTypeError`, which is both a ``TypeError`` (what Python code
expects of a wrong type) and a ``ValueError`` (what the CLI reports as bad
input).

>>> issubclass(InputTypeError, TypeError), issubclass(InputTypeError, ValueError)
(True, True)
"""
from __future__ import annotations

import difflib

__all__ = ["InputTypeError", "ModelSizeError", "NoMassError", "TooManyModesError",
           "did_you_mean"]


def did_you_mean(name, choices) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices`` to ``name``, or ''.

    >>> did_you_mean("n_mode", ["n_modes", "formulation"])
    " (did you mean 'n_modes'?)"
    >>> did_you_mean("zzz", ["n_modes"])
    ''
    """
    close = difflib.get_close_matches(str(name), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


class InputTypeError(TypeError, ValueError):
    """A user-supplied argument of the wrong type (the message names it)."""


class ModelSizeError(ValueError):
    """A model or a sweep too large to hold in memory (the message gives the estimate)."""


class NoMassError(ValueError):
    """A model none of whose DOFs carries mass: it has no natural modes (the
    message says how to give it mass)."""


class TooManyModesError(ValueError):
    """More natural modes asked for than the model has; ``n`` and ``limit``
    (the most it allows) let the command line name its own option."""

    def __init__(self, n, limit, what):
        self.n, self.limit = int(n), int(limit)
        super().__init__(f"n_modes={n} exceeds {what}")
