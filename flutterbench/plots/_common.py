"""Helpers shared by the flutter and buffeting plots: pyplot, units, lists.

pyplot is imported lazily.  When nothing has chosen a backend yet and no
display is available (a batch job, a CI machine), the non-interactive Agg
backend is selected explicitly; otherwise matplotlib's own choice stands, so
that ``plt.show()`` in an interactive session or a script on a desktop shows
the returned figure.  ``flutterbench plot`` always draws with Agg.  Library
code never calls ``plt.show()``.
"""
from __future__ import annotations

import os
import sys
import textwrap

import numpy as np

#: CF unit strings of the results -> the form printed on an axis.
_UNIT_TEXT = {"m s-1": "m/s", "s-1": "1/s", "1": "1", "Hz": "Hz", "m": "m", "rad": "rad"}


def pyplot():
    """``matplotlib.pyplot``, with the Agg backend when non-interactive."""
    if "matplotlib.pyplot" not in sys.modules and not _backend_chosen() and _headless():
        import matplotlib
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _backend_chosen() -> bool:
    if os.environ.get("MPLBACKEND"):
        return True
    import matplotlib
    getter = getattr(matplotlib.rcParams, "_get_backend_or_none", None)
    return getter is not None and getter() is not None


def _headless() -> bool:
    """No display to show a window on (Linux without X11 or Wayland)."""
    return sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def unit_text(units) -> str:
    """A CF unit string as printed on an axis (``"m s-1"`` -> ``"m/s"``)."""
    return _UNIT_TEXT.get(str(units), str(units))


def axis_label(name, units) -> str:
    """``"wind speed (m/s)"``."""
    return f"{name} ({unit_text(units)})"


def wrap(text, width=110) -> str:
    return "\n".join(textwrap.wrap(" ".join(str(text).split()), width)) if text else ""


def format_values(values, unit="", limit=12) -> str:
    """``"0, 10, 20 m/s"``, or ``"0, 10, ..., 200 m/s (21 values)"`` when long."""
    v = [f"{float(x):g}" for x in np.asarray(values, float).ravel()]
    if len(v) > limit:
        v = v[:3] + ["..."] + v[-2:] + [f"({len(values)} values)"]
    return ", ".join(v) + (f" {unit}" if unit else "")


def format_ranges(numbers) -> str:
    """Integers as ranges: ``[1, 2, 3, 5, 7, 8]`` -> ``"1-3, 5, 7-8"``."""
    nums = sorted({int(n) for n in np.asarray(numbers).ravel()})
    out, i = [], 0
    while i < len(nums):
        j = i
        while j + 1 < len(nums) and nums[j + 1] == nums[j] + 1:
            j += 1
        out.append(str(nums[i]) if i == j else f"{nums[i]}-{nums[j]}")
        i = j + 1
    return ", ".join(out)


def add_footnote(fig, note, line_height):
    """Write ``note`` (lines) at the figure's bottom left, shrinking the
    constrained layout by ``line_height`` (figure fraction) per line at the
    bottom and the top; nothing for an empty note."""
    if not note:
        return
    n_lines = note.count("\n") + 1
    fig.get_layout_engine().set(rect=(0, 0.02 + line_height * n_lines, 1,
                                      0.98 - line_height * n_lines))
    fig.text(0.01, 0.01, note, fontsize=7, va="bottom", ha="left", gid="footnote")
