"""``time-domain``: integrate the full-order equations and measure growth.

The paper's verification of case 1 (section 4.1, Figs. 9-11): at a wind
speed U the integrated system ``M x'' + D x' + (K - Kae) x = 0`` (D from
:func:`~flutterbench.solvers.problem.damping_operator`: ``C - Cae`` or the
modified form of Eq. 12) is released from an initial disturbance and its
free response shows whether it decays or grows.  The self-excited forces
depend on the response frequency, so ``Kae``, ``Cae`` are evaluated at the
frequency w of the mode being checked:

- ``frequency='eigen'`` (what the paper does): w from the full-order
  frequency iteration at U (:func:`~.tracking.advance`, the mode tracked
  from U = 0 along the sweep);
- ``frequency='response'``: w from the response itself -- integrate with
  w0, measure the response frequency w1, repeat with w0 = w1 until
  ``|w1 - w0| <= frequency_tol w1``; no eigen-solve at all.

Each integration is Newmark's average-acceleration method
(:class:`~.integrators.AverageAcceleration`: one sparse LU of the
effective stiffness per (U, w), unconditionally stable, exact sign of the
growth rate for every time step).  The growth rate is measured on the
modal coordinate ``q_j = phi_j^T M x`` of the checked natural mode j
(:mod:`.growth`: the envelope of the extrema, or a matrix-pencil fit that
picks the component at the response frequency), and turned into the
continuous-time eigenvalue by undoing the scheme's known amplitude and
period error (:func:`~.integrators.continuous_eigenvalue`).  The critical
speed is the root of the measured growth rate, bracketed by the first pair
of sweep speeds where the checked mode goes from decaying to growing and
found by Brent's method to ``speed_tol``.

Memory is bounded: an integration keeps three numbers per step (``max_steps``
steps at most), stops once the modal amplitude has grown by ``max_growth``,
and only decimated histories (at most ``max_samples`` samples) of the runs
below, at and above the critical speed are returned.

The fixed-frequency system is only physical for the checked mode: with the
aerodynamics of a high-frequency mode, other modes of the integrated system
can be spuriously unstable (a large negative aerodynamic stiffness
``w^2 Ks``).  The modal coordinate and, with ``measure='pencil'``, the
frequency selection keep such components out of the measurement.

What it verifies: at a given (U, w) the integrated system is linear and
time-invariant, so its response contains the frequency-domain eigenvalue
exactly; the time domain confirms the eigen-solution, the mode tracking and
the onset search by an independent route (integration, measurement on the
response, root finding on a different function), and with
``frequency='response'`` also the frequency iteration.  It does not model
frequency-dependent aerodynamics in time (no rational-function
approximation), any more than the paper's does.

:mod:`.mode_check` holds the checks of one mode, :mod:`.time_result` the
result Dataset.
"""
from __future__ import annotations

import warnings

from ..base import Solver, register
from ..frequency.physical import PhysicalBasis
from ..common import prepare_speeds, select_modes
from .mode_check import (FREQUENCY_SOURCES, INITIAL_CONDITIONS, MIN_PERIODS,
                         MIN_STEPS_PER_PERIOD, ModeCheck, Settings, _number, crossed,
                         locate_onset, midspan_node)
from ..progress import progress_bar
from .history import Table, critical, dataset
from ..frequency.tracking import IterationOptions

__all__ = ["FREQUENCY_SOURCES", "INITIAL_CONDITIONS", "MIN_PERIODS", "MIN_STEPS_PER_PERIOD",
           "TimeDomainSolver", "midspan_node"]


@register
class TimeDomainSolver(Solver):
    """Free response of the full-order model integrated in time; the
    critical speed is where the measured growth rate of a mode changes sign
    (the paper's Figs. 9-11)."""

    name = "time-domain"
    description = ("full-order Newmark (average acceleration) free response at the mode's "
                   "response frequency; growth measured on the response, onset by root "
                   "finding")
    basis = "physical"
    max_modes = None

    def solve(self, problem, *, wind_speeds=None, modes=None, frequency="eigen",
              steps_per_period=40, periods=12, time_step=None, duration=None,
              skip_periods=2.0, initial="mode", amplitude=0.1, measure="pencil",
              speed_tol=1e-3, growth_tol=1e-6, max_growth=1e3, max_steps=200_000,
              max_samples=2000, frequency_tol=1e-6, tol=1e-8, max_iter=50,
              min_correlation=0.9, n_eig=3, stop_at_flutter=False, progress=False):
        """Time-domain flutter check.

        Parameters
        ----------
        problem : FlutterProblem
        wind_speeds : array_like, shape (n,), m s-1, optional
            Increasing sweep; the onset is bracketed by two of its speeds
            (default: see :func:`default_wind_speeds`).
        modes : int or sequence of int, optional
            The first ``modes`` natural modes, or the 1-based modes listed,
            are checked (default: all of the problem's natural modes).
        frequency : {'eigen', 'response'}
            Where the response frequency of the aerodynamics comes from: the
            full-order frequency iteration (the paper) or an iteration on the
            measured response frequency (no eigen-solves).
        steps_per_period : float
            Time steps per natural period of the checked mode (>= 20).
        periods : float
            Length of each run in natural periods of the checked mode (>= 3).
        time_step, duration : float, s, optional
            Absolute step and length (override the two above).  Every run
            checks them against the period of the response it integrates:
            fewer than 20 steps per period or fewer than
            ``max(3, skip_periods + 2)`` periods raise ValueError.
        skip_periods : float
            Initial transient left out of the measurement, in periods of the
            response.
        initial : {'mode', 'impulse'}
            Initial disturbance: the checked natural mode shape (displacement,
            at rest) or an impulse at mid-span (initial vertical and torsional
            velocity of the mid-span deck node).
        amplitude : float, m
            Largest initial deck-edge displacement ``|h| + B/2 |alpha|``
            (``'mode'``), or that divided by the natural period over 2 pi as
            an edge velocity (``'impulse'``).  The problem is linear; this
            only scales the histories.
        measure : {'pencil', 'envelope'}
            Growth-rate measurement on the modal coordinate: a matrix-pencil
            fit picking the component at the response frequency, or the
            least-squares slope of the log of the extrema (see
            :mod:`flutterbench.solvers.growth`).
        speed_tol : float, m s-1
            Tolerance of the critical speed (Brent's method).
        growth_tol : float
            A sweep point counts as growing when its measured damping ratio
            is below ``-growth_tol``.
        max_growth : float
            A run stops once the modal amplitude exceeds ``max_growth`` times
            its initial value.
        max_steps : int
            Largest number of time steps of a run (ValueError beyond).
        max_samples : int
            Largest number of stored samples per time history.
        frequency_tol : float
            Relative tolerance of the ``'response'`` frequency iteration.
        tol, max_iter, min_correlation, n_eig :
            Frequency iteration and tracking, as for ``full-order``
            (``max_iter`` also bounds the ``'response'`` iteration).
        stop_at_flutter : bool
            End the sweep at the first speed past an onset.
        progress : bool
            Show a progress bar.

        Returns
        -------
        xarray.Dataset
            The common result variables (``eigenvalue`` = measured growth
            rate + i measured frequency, continuous time), plus
            ``growth_rate``, ``aero_frequency``, ``frequency_domain_eigenvalue``
            (``'eigen'`` only), ``fit_residual``, ``stopped_early``, and time
            histories ``modal_coordinate``, ``midspan_vertical``,
            ``midspan_torsion`` over dimensions ``history`` (``below``,
            ``critical``, ``above`` the onset; ``highest`` speed without
            flutter) and ``time``.
        """
        problem.require_physical(self.name)  # a modal model has no K, M to integrate
        settings = Settings(frequency=frequency, steps_per_period=steps_per_period,
                            periods=periods, time_step=time_step, duration=duration,
                            skip_periods=skip_periods, initial=initial, amplitude=amplitude,
                            measure=measure, max_growth=max_growth, max_steps=max_steps,
                            max_samples=max_samples, frequency_tol=frequency_tol,
                            max_iter=max_iter)
        _number("speed_tol", speed_tol, 0.0, strict=True)
        _number("growth_tol", growth_tol, 0.0)
        U = prepare_speeds(problem, wind_speeds)
        idx = select_modes(problem, modes)
        opts = IterationOptions(tol=float(tol), max_iter=int(max_iter), n_eig=int(n_eig),
                                min_correlation=float(min_correlation))
        basis = PhysicalBasis(problem)
        checks = [ModeCheck(problem, basis, j, settings, opts) for j in idx]
        n, m = len(U), len(idx)
        table = Table(n, m)
        prev = [c.start() for c in checks]
        brackets = {}
        last = n
        with progress_bar(n, f"{self.name} sweep", progress) as bar:
            for i, u in enumerate(U):
                for c, chk in enumerate(checks):
                    p = chk.point(float(u), prev[c])
                    table.put(i, c, p)
                    if c not in brackets and i > 0 and crossed(prev[c], p, growth_tol):
                        brackets[c] = (prev[c], p)
                    prev[c] = p
                if bar is not None:
                    bar(1)
                if stop_at_flutter and brackets:
                    last = i + 1
                    break
        table.trim(last)
        U = U[:last]
        if not table.converged.all():
            bad = int((~table.converged).sum())
            unres = sum(c.n_unresolved for c in checks)
            why = (f" ({unres} with a response frequency the runs cannot resolve, e.g. an "
                   f"overdamped branch)" if unres else "")
            warnings.warn(f"time-domain check failed or did not converge at {bad} (speed, "
                          f"mode) points{why}; they are flagged in the result's 'converged' "
                          f"variable", RuntimeWarning, stacklevel=3)
        onsets = {c: locate_onset(checks[c], a, b, speed_tol) for c, (a, b) in
                  brackets.items()}
        crit, histories = critical(onsets, brackets, checks, idx, U, prev)
        options = dict(frequency=frequency, steps_per_period=steps_per_period,
                       periods=periods, time_step=time_step, duration=duration,
                       skip_periods=skip_periods, initial=initial, amplitude=amplitude,
                       measure=measure, speed_tol=speed_tol, growth_tol=growth_tol,
                       max_growth=max_growth, max_steps=max_steps, max_samples=max_samples,
                       frequency_tol=frequency_tol, tol=tol, max_iter=max_iter,
                       min_correlation=min_correlation, n_eig=n_eig,
                       stop_at_flutter=stop_at_flutter, eigen_solves=basis.n_solves)
        return dataset(problem, self.name, U, idx, table, crit, onsets, histories, checks,
                       options)

