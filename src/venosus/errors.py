"""Exception types. The CLI turns every :class:`VenosusError` into a one-line message (no traceback)."""

from __future__ import annotations


class VenosusError(Exception):
    """Base class of all errors venosus reports to a user."""


class InputError(VenosusError, ValueError):
    """Bad input: a file, key, row or value that is not what was expected."""


class ConvergenceError(VenosusError, RuntimeError):
    """An iterative solve (Newton, coupling, optimisation) did not reach its tolerance."""

    def __init__(self, message: str, *, iterations: int | None = None, residual: float | None = None):
        super().__init__(message)
        self.iterations = iterations
        self.residual = residual


class StabilityError(VenosusError, RuntimeError):
    """A time integration became unstable (NaN, non-positive area, CFL > 1)."""
