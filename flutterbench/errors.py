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

__all__ = ["InputTypeError", "ModelSizeError"]


class InputTypeError(TypeError, ValueError):
    """A user-supplied argument of the wrong type (the message names it)."""


class ModelSizeError(ValueError):
    """A model or a sweep too large to hold in memory (the message gives the estimate)."""
