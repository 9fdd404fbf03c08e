"""The paper's structures as built-in cases, and the TOML case-file loader.

>>> sorted(list_cases())[:1]
['case1']
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

from .build import build_problem
from .case import Case
from .case1 import case1
from .casefile import CaseFileError, load_case_file
from .deck import uniform_deck
from .wind_tables import load_wind_tables, require_wind_tables

_BUILTIN: dict[str, tuple[Callable[[], Case], str]] = {
    "case1": (case1, "Hua et al. (2007) 4.1: simply supported thin-airfoil beam, 300 m"),
}


def register_case(name: str, factory: Callable[[], Case], summary: str) -> None:
    """Add a built-in case (used by the bridge modules)."""
    _BUILTIN[name] = (factory, summary)


def _dongting() -> Case:
    from .dongting import dongting  # imported on first use: building it needs a dead-load solve
    return dongting()


register_case("dongting", _dongting,
              "Hua et al. (2007) 4.2: Dongting Lake cable-stayed bridge, 130+310+310+130 m, "
              "reconstructed and calibrated to Table 3")


def _humen() -> Case:
    from .humen import humen
    return humen()


register_case("humen", _humen,
              "Hua et al. (2007) 4.3: Humen suspension bridge, 888 m main span, "
              "reconstructed and calibrated to its fundamental frequencies")


def list_cases() -> dict[str, str]:
    """Names of the built-in cases and a one-line summary of each."""
    return {k: v[1] for k, v in _BUILTIN.items()}


def get_case(name_or_path) -> Case:
    """A built-in case by name, or a case read from a TOML file.

    Raises
    ------
    ValueError
        Unknown name (the message lists the built-in cases), or an invalid file.
    """
    key = str(name_or_path)
    if key in _BUILTIN:
        return _BUILTIN[key][0]()
    p = Path(key)
    if p.suffix.lower() == ".toml" or p.exists():
        return load_case_file(p)
    raise ValueError(
        f"unknown case {key!r}; built-in cases: {', '.join(sorted(_BUILTIN))} "
        f"(or give the path of a .toml case file)")


__all__ = ["Case", "build_problem", "CaseFileError", "case1", "get_case", "list_cases",
           "load_case_file", "register_case", "uniform_deck", "load_wind_tables",
           "require_wind_tables"]
