"""Content digests of a study's input files.

A study's results depend on the *contents* of its files, not on their names:
the case file, every file the case file names (the matrices, DOF map, node
table, modal data and stations of a ``[model]``, a derivative table in
``[aero]``) and the study's own derivative table.  The checkpoint of
``study --resume`` and the workers' model cache are keyed by these digests,
so an edited input is never answered with results of the old one.

The files a case names are found without knowing the case-file layout: every
string value of the case's TOML that, resolved like the loader resolves it
(relative to the case file's folder), is an existing file.  A key added to
the layout later is covered without a change here.
"""
from __future__ import annotations

import hashlib
import tomllib
from pathlib import Path

__all__ = ["case_input_files", "inputs_digest"]

#: bytes read at a time when hashing a (possibly large) model file
_CHUNK = 1 << 20


def _strings(value):
    """Every string in a TOML value (tables and arrays walked)."""
    if isinstance(value, str):
        yield value
    elif isinstance(value, dict):
        for v in value.values():
            yield from _strings(v)
    elif isinstance(value, list):
        for v in value:
            yield from _strings(v)


def case_input_files(case) -> list:
    """The files a case reads: the case file first, then every existing file
    a string of it names (resolved paths, each once); [] for a built-in case.

    Parameters
    ----------
    case : str or Path
        Built-in case name or case-file path.
    """
    path = Path(case)
    if not path.is_file():
        return []
    files = [path.resolve()]
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return files                  # the loader reports it; its bytes are hashed
    for s in _strings(data):
        if not s or "\n" in s:
            continue
        try:
            p = (path.parent / s).resolve()
            if p.is_file() and p not in files:
                files.append(p)
        except (OSError, ValueError):  # not a path (too long, NUL, ...)
            continue
    return files


def _file_digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(_CHUNK), b""):
            h.update(block)
    return h.hexdigest()


def inputs_digest(cases=(), tables=()) -> str:
    """SHA-256 (hex) of the contents of every input file of ``cases`` (their
    case files and the files they name) and of the derivative ``tables``
    (paths; names of closed-form sets are ignored); '' when there is none
    (built-in cases and named sets only).

    Only contents enter (the study's own digest holds the paths): editing
    any of the files changes the digest.
    """
    parts = []
    for i, c in enumerate(cases):
        for k, p in enumerate(case_input_files(c)):
            parts.append(f"case {i} file {k}: {_file_digest(p)}")
    for i, t in enumerate(tables):
        if t is not None and Path(t).is_file():
            parts.append(f"table {i}: {_file_digest(Path(t))}")
    if not parts:
        return ""
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()
