"""Exception types, and the exit status the command line gives each (README, "Exit status").

The CLI turns every :class:`VenosusError` into a one-line message (no traceback):

======  ==========================================================================================
status  meaning
======  ==========================================================================================
0       success
2       bad input (:class:`InputError`): a file, key, flag or value, or an output place that cannot
        be written; nothing was computed
3       a failed computation (:class:`ComputationError`: :class:`ConvergenceError`,
        :class:`StabilityError`): what was computed up to the failure is written, and the message
        says what the files hold
4       the results could not be written at the end (:class:`OutputError`); the message names what
        was written and what was not
1       an internal error (a bug): one line naming it, the traceback with ``VENOSUS_DEBUG=1``
======  ==========================================================================================
"""

from __future__ import annotations


class VenosusError(Exception):
    """Base class of all errors venosus reports to a user."""

    exit_status = 2


class InputError(VenosusError, ValueError):
    """Bad input: a file, key, row or value that is not what was expected."""

    exit_status = 2


class ComputationError(VenosusError, RuntimeError):
    """A computation that started from valid input and failed (exit status 3).

    ``partial``: what was computed before the failure, when it is worth writing (e.g. the last pass of
    a run that did not reach its periodic state); the command writes it and says so.
    """

    exit_status = 3
    partial = None


class ConvergenceError(ComputationError):
    """An iterative solve (Newton, coupling, optimisation, periodic state) did not reach its tolerance."""

    def __init__(self, message: str, *, iterations: int | None = None, residual: float | None = None):
        super().__init__(message)
        self.iterations = iterations
        self.residual = residual


class StabilityError(ComputationError):
    """A time integration became unstable (NaN, non-positive area, CFL > 1)."""


class OutputError(VenosusError, OSError):
    """Results were computed but could not all be written (exit status 4)."""

    exit_status = 4
