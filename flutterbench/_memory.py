"""Memory sizes: the machine's memory and human-readable byte counts.

A leaf module (no flutterbench imports), used where a model or a sweep is
checked against the memory it would need before anything is allocated.

>>> format_bytes(8 * 10**9)
'7.45 GiB'
"""
from __future__ import annotations

import os
from pathlib import Path

__all__ = ["format_bytes", "physical_memory"]

_FALLBACK = 16 * 2**30  # when the operating system does not say


def format_bytes(n: float) -> str:
    """``'7.45 GiB'`` etc. (binary prefixes, three significant digits)."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if abs(n) < 1024:
            return f"{int(n)} B" if unit == "B" else f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} PiB"


def physical_memory() -> int:
    """Bytes of memory this process may use: the machine's physical memory,
    or a smaller control-group limit (containers)."""
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        total = _FALLBACK
    for limit in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(limit).read_text().strip()
        except OSError:
            continue
        if text.isdigit():
            total = min(total, int(text))
    return int(total)
