"""The ``modes`` option: one meaning in every solver.

``modes`` selects natural modes of the problem (``problem.modes``, numbered
from 1):

- ``None`` (default): the solver's physics-based default, by its
  ``default_modes``:

  - ``"basis"`` (multimode): every natural mode of the problem, which by
    default is the flutter band (:mod:`flutterbench.band`);
  - ``"tracked"`` (full-order, time-domain): the modes of the problem that
    the self-excited forces act on: at least :data:`MIN_AERO_SHARE` of the
    mode's whole kinetic energy is vertical or torsional motion of the deck
    (lateral motion too when the derivative set has lateral terms: H5, H6,
    A5, A6, P1-P6).  Cable, tower and purely lateral modes stay in the
    certificate's modal basis, which checks every branch.  (Not the labels:
    a suspension bridge's torsional mode moves its cables too, and a refined
    model can put less than half of its energy in the deck);
  - ``"pair"`` (two-mode): the fundamental vertical-torsional pair.

- an int ``n``: the first n natural modes;
- a sequence of ints: those natural modes (1-based).  For two-mode, the
  pair ``(vertical, torsional)``.

The result records the selection (``modes_selected``) and the rule that
made it (``modes_rule``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..aero.conventions import DERIVATIVE_NAMES
from .estimates import fundamental_pair

#: share of a mode's kinetic energy in vertical and torsional motion of the
#: deck above which full-order tracks it by default
MIN_AERO_SHARE = 0.1
_LATERAL = [j for j, n in enumerate(DERIVATIVE_NAMES) if n[0] == "P" or n[1] in "56"]


@dataclass(frozen=True)
class Selection:
    indices: list       # 0-based natural modes
    rule: str
    given: bool         # chosen by the user (modes option), not by default


def has_lateral_aerodynamics(derivatives, samples=(0.2, 0.5, 1.0, 2.0, 5.0)) -> bool:
    """Whether a derivative set has nonzero lateral/drag terms (sampled in K)."""
    nz = getattr(derivatives, "nonzero", None)
    if callable(nz):
        return any(n[0] == "P" or n[1] in "56" for n in nz())
    vals = np.asarray(derivatives(np.asarray(samples, float)))
    return bool(np.any(vals[_LATERAL] != 0))


def _parse(modes, n, name):
    """0-based indices from an int or a sequence of 1-based numbers."""
    if isinstance(modes, (bool, np.bool_)) or isinstance(modes, (float, np.floating, str)):
        raise ValueError(f"modes must be an integer or a sequence of 1-based mode numbers, "
                         f"got {modes!r}")
    if isinstance(modes, (int, np.integer)):
        if not 1 <= modes <= n:
            raise ValueError(f"modes={modes} must be between 1 and {n} (the natural modes of "
                             f"the problem; build it with more n_modes for more)")
        return list(range(int(modes)))
    try:
        vals = [v for v in modes]
    except TypeError:
        raise ValueError(f"modes must be an integer or a sequence of 1-based mode numbers, "
                         f"got {modes!r}") from None
    if not vals or any(isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer))
                       for v in vals):
        raise ValueError(f"modes must be 1-based natural mode numbers, got {modes!r}")
    bad = [int(v) for v in vals if not 1 <= v <= n]
    if bad:
        raise ValueError(f"mode numbers must be between 1 and {n} (the natural modes of the "
                         f"problem), got {bad}")
    if len(set(int(v) for v in vals)) != len(vals):
        raise ValueError(f"modes lists a mode twice: {list(vals)}")
    return [int(v) - 1 for v in vals] if name == "pair" else sorted(int(v) - 1 for v in vals)


def tracked_modes(problem):
    """0-based modes full-order tracks by default, and the rule in words."""
    m = problem.modes
    lateral = has_lateral_aerodynamics(problem.aero.derivatives)
    share = m.energy_share[:, 0] + m.energy_share[:, 2] + (m.energy_share[:, 1] if lateral
                                                             else 0.0)
    keep = np.asarray(m.deck_fraction) * share >= MIN_AERO_SHARE
    idx = [int(j) for j in np.flatnonzero(keep)]
    what = (f"the modes with >= {MIN_AERO_SHARE:g} of their kinetic energy in "
            f"{'vertical, lateral' if lateral else 'vertical'} and torsional deck motion")
    if not idx:
        idx = list(range(m.n_modes))
        what = "every natural mode (none is a deck mode with vertical or torsional motion)"
    return idx, f"{what}, among the problem's {m.n_modes} natural modes ({_band(problem)})"


def _band(problem):
    b = getattr(problem, "band", None)
    return (b.rule if b is not None
            else f"the lowest {problem.modes.n_modes} natural modes (n_modes={problem.modes.n_modes})")


def select_modes(problem, modes, default="tracked", max_modes=None) -> Selection:
    """Resolve the ``modes`` option (see the module docstring)."""
    m = problem.modes
    n = m.n_modes
    if modes is None:
        if default == "pair":
            pair = fundamental_pair(m)
            if pair is None:
                raise ValueError("the model has no vertical and torsional deck modes among its "
                                 f"{n} natural modes ({', '.join(m.labels)}); name the pair "
                                 f"with modes=(vertical, torsional)")
            idx, rule = list(pair), ("the fundamental pair: the first torsional deck mode "
                                     "and the first vertical deck mode of its symmetry")
        elif default == "basis":
            idx, rule = list(range(n)), f"every natural mode of the problem ({_band(problem)})"
        elif default == "tracked":
            idx, rule = tracked_modes(problem)
        else:
            raise ValueError(f"unknown default_modes {default!r}")
        given = False
    else:
        if default == "pair" and isinstance(modes, (int, np.integer)):
            raise ValueError(f"modes must be a pair (vertical, torsional) of 1-based mode "
                             f"numbers, got {modes!r}")
        idx = _parse(modes, n, default)
        given = True
        rule = f"given: modes={modes!r}"
        if default == "pair" and len(idx) != 2:
            raise ValueError(f"modes must be a pair (vertical, torsional) of 1-based mode "
                             f"numbers, got {modes!r}")
    if max_modes is not None and len(idx) > max_modes:
        raise ValueError(f"this solver uses at most {max_modes} modes, got {len(idx)}")
    return Selection(idx, rule, given)
