"""When a time step's coupling iterations stop, and the record each step leaves.

The iterations of a step stop when the residual ``r^k = S(F(x^k)) - x^k`` (Eq. 3.23) satisfies the
criterion, ``||r^k|| <= eps_0`` in the thesis (Sec. 3.2.3):

* :class:`AbsoluteNorm` ``(tol)``: ``||r^k|| <= tol`` (in the units of the interface input);
* :class:`RelativeNorm` ``(tol)``: ``||r^k|| <= tol ||r^0||``, relative to the step's first residual;
* combined with ``&`` / ``|`` (or :class:`And` / :class:`Or`): both, either.

:class:`Convergence` adds the iteration cap: a step that reaches ``max_iterations`` without meeting the
criterion raises :class:`~venosus.errors.ConvergenceError` (``on_max="raise"``, the default; the error
carries ``iterations`` and ``residual``), or warns with :class:`CouplingWarning` and goes on with the
last iterate (``on_max="warn"``). Either way its :class:`StepRecord` says ``converged=False``:
``converged`` is True only when the criterion was met.

>>> c = Convergence(RelativeNorm(1e-6) | AbsoluteNorm(1e-12), max_iterations=20)
>>> c.criterion.is_satisfied(1e-13, 1.0), c.criterion.is_satisfied(1e-3, 1.0)
(True, False)
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

from venosus.coupling._checks import choice, count, positive
from venosus.errors import ConvergenceError, InputError

#: accepted values of ``on_max``
ON_MAX = ("raise", "warn")


class CouplingWarning(UserWarning):
    """A time step's coupling iterations stopped at the cap without meeting the criterion."""


class Criterion:
    """A test on the residual norm of a coupling iteration; combine with ``&`` and ``|``."""

    def is_satisfied(self, norm: float, initial_norm: float) -> bool:
        """Whether ``norm`` (this iteration's ``||r^k||``) meets the criterion, given ``initial_norm``
        (the step's first ``||r^0||``)."""
        raise NotImplementedError

    def __and__(self, other: Criterion) -> And:
        return And(self, other)

    def __or__(self, other: Criterion) -> Or:
        return Or(self, other)


class AbsoluteNorm(Criterion):
    """``||r^k|| <= tolerance``.

    Args:
        tolerance: > 0, in the units of the interface input.
    """

    def __init__(self, tolerance: float):
        self.tolerance = positive("tolerance", tolerance)

    def is_satisfied(self, norm: float, initial_norm: float) -> bool:
        """``norm <= tolerance``."""
        return norm <= self.tolerance

    def __repr__(self) -> str:
        return f"AbsoluteNorm({self.tolerance:g})"


class RelativeNorm(Criterion):
    """``||r^k|| <= tolerance ||r^0||`` (``r^0``: the residual of the step's first iteration).

    Args:
        tolerance: > 0, dimensionless. A step whose first residual is exactly zero is converged.
    """

    def __init__(self, tolerance: float):
        self.tolerance = positive("tolerance", tolerance)

    def is_satisfied(self, norm: float, initial_norm: float) -> bool:
        """``norm <= tolerance * initial_norm``."""
        return norm <= self.tolerance * initial_norm

    def __repr__(self) -> str:
        return f"RelativeNorm({self.tolerance:g})"


class And(Criterion):
    """All of the criteria."""

    def __init__(self, *criteria: Criterion):
        self.criteria = _criteria("And", criteria)

    def is_satisfied(self, norm: float, initial_norm: float) -> bool:
        """True when every criterion is."""
        return all(c.is_satisfied(norm, initial_norm) for c in self.criteria)

    def __repr__(self) -> str:
        return "(" + " & ".join(map(repr, self.criteria)) + ")"


class Or(Criterion):
    """Any of the criteria."""

    def __init__(self, *criteria: Criterion):
        self.criteria = _criteria("Or", criteria)

    def is_satisfied(self, norm: float, initial_norm: float) -> bool:
        """True when one criterion is."""
        return any(c.is_satisfied(norm, initial_norm) for c in self.criteria)

    def __repr__(self) -> str:
        return "(" + " | ".join(map(repr, self.criteria)) + ")"


def _criteria(what: str, criteria: tuple) -> tuple[Criterion, ...]:
    if not criteria or not all(isinstance(c, Criterion) for c in criteria):
        raise InputError(f"{what}{criteria!r}: expected one or more Criterion objects")
    return tuple(criteria)


@dataclass(frozen=True)
class StepRecord:
    """What one time step's coupling iterations did.

    Attributes:
        step: the step's number ``n + 1`` (1 for the first step).
        time: the time at the end of the step, s.
        converged: True only if the criterion was met (never at the cap).
        iterations: the number of evaluations of ``S(F(x))`` in the step.
        residual: the last ``||r^k||``.
        residuals: every ``||r^k||`` of the step, in order.
    """

    step: int
    time: float
    converged: bool
    iterations: int
    residual: float
    residuals: tuple[float, ...]


class Convergence:
    """The stopping rule of a time step: a criterion and an iteration cap.

    Args:
        criterion: the :class:`Criterion` to meet.
        max_iterations: the cap on evaluations of ``S(F(x))`` per step, >= 1.
        on_max: ``"raise"`` (:class:`~venosus.errors.ConvergenceError`) or ``"warn"``
            (:class:`CouplingWarning`, then the step is accepted) when the cap is hit.
        order: the norm of the residual (2: Euclidean; ``numpy.inf``: largest magnitude).

    Raises:
        InputError: any argument out of range.
    """

    def __init__(self, criterion: Criterion, max_iterations: int = 50, on_max: str = "raise",
                 order: float = 2):
        if not isinstance(criterion, Criterion):
            raise InputError(f"criterion = {criterion!r}: expected a Criterion (AbsoluteNorm, RelativeNorm, And, Or)")
        self.criterion = criterion
        self.max_iterations = count("max_iterations", max_iterations, lo=1)
        self.on_max = choice("on_max", on_max, ON_MAX)
        self.order = positive("order", order)

    def is_satisfied(self, residuals: list[float] | tuple[float, ...]) -> bool:
        """Whether the last of a step's residual norms meets the criterion."""
        return self.criterion.is_satisfied(residuals[-1], residuals[0])

    def at_cap(self, record: StepRecord) -> None:
        """Called when a step stopped at the cap: raise or warn according to ``on_max``.

        Raises:
            ConvergenceError: with ``iterations`` and ``residual`` of the record (``on_max="raise"``).
        """
        msg = (f"coupling step {record.step} (t = {record.time:.6g} s) did not converge in "
               f"{record.iterations} iterations: residual {record.residual:.3e}, first "
               f"{record.residuals[0]:.3e}, criterion {self.criterion!r}")
        if self.on_max == "raise":
            raise ConvergenceError(msg, iterations=record.iterations, residual=record.residual)
        warnings.warn(msg, CouplingWarning, stacklevel=3)

    def __repr__(self) -> str:
        return f"Convergence({self.criterion!r}, max_iterations={self.max_iterations}, on_max={self.on_max!r})"
