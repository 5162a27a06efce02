"""The black-box solver protocol, and the fixed-point operator of two solvers (Eqs. 3.18-3.21).

A partitioned code sees each field solver only through its interface (Sec. 3.2.3): the fluid is a
function ``tau = F(D)`` (Eq. 3.18) from the interface displacement to the interface stress, the solid
a function ``D = S(tau)`` (Eq. 3.19). Coupled, the displacement is the fixed point
``D = S(F(D))`` (Eq. 3.20), i.e. the root of the residual ``R(D) = S(F(D)) - D`` (Eqs. 3.21, 3.23).

A :class:`Solver` is anything with the methods below (a structural type, :class:`typing.Protocol`;
no base class needed). Within a time step the coupled solver calls :meth:`Solver.solve` once per
coupling iteration, each time from the state at the start of the step (a solver never accumulates
iterations into its state); :meth:`Solver.finalise_step` accepts the last solve as the new time level.

Call order, for each solver::

    initialise()
    output()                       # once: the interface at rest (the solid's gives the first D)
    for each time step n -> n+1 at time t:
        initialise_step(t)
        solve(x) ... solve(x)      # one call per coupling iteration
        finalise_step()
    save_checkpoint() / restore_checkpoint(state)   # between steps
    finalise()
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from venosus.coupling.interface import Interface
from venosus.errors import InputError

#: the methods every solver has (checked by :func:`check_solver`)
SOLVER_METHODS = ("initialise", "output", "initialise_step", "solve", "finalise_step", "save_checkpoint",
                  "restore_checkpoint", "finalise")


@runtime_checkable
class Solver(Protocol):
    """A black-box field solver of a partitioned coupling (Dirichlet-Neumann: the fluid takes the
    displacement and gives the stress, the solid the reverse)."""

    def initialise(self) -> None:
        """Set up the solver (allocate, read input, set the initial state)."""

    def output(self) -> Interface:
        """The interface data of the current state (after :meth:`initialise`: the state at rest)."""

    def initialise_step(self, t: float) -> None:
        """Begin the time step that ends at time ``t`` (s)."""

    def solve(self, x: Interface) -> Interface:
        """Solve the current step for the interface input ``x``; return the interface output.

        Every call starts from the state at the beginning of the step, so ``solve`` is a function of
        ``x`` alone within a step.
        """

    def finalise_step(self) -> None:
        """Accept the last :meth:`solve` as the solution at the end of the step."""

    def save_checkpoint(self) -> object:
        """Everything needed to continue from the current (finalised) step, as a picklable object."""

    def restore_checkpoint(self, state: object) -> None:
        """Continue from ``state`` (from :meth:`save_checkpoint`, possibly of another instance)."""

    def finalise(self) -> None:
        """Release what :meth:`initialise` took."""


def check_solver(name: str, solver: object) -> Solver:
    """``solver`` if it has every method of :class:`Solver`, else an :class:`InputError` naming the
    missing ones."""
    missing = [m for m in SOLVER_METHODS if not callable(getattr(solver, m, None))]
    if missing:
        raise InputError(f"{name} = {type(solver).__name__}: expected a Solver; missing {', '.join(missing)}")
    return solver  # type: ignore[return-value]


class FixedPoint:
    """The composed operator ``x -> S(F(x))`` of Eq. 3.20 for a fluid ``F`` and a solid ``S``.

    Args:
        fluid: gives the stress for a displacement (Eq. 3.18).
        solid: gives the displacement for a stress (Eq. 3.19).

    Calling it returns ``(y, xt)``: the fluid output ``y = F(x)`` and ``xt = S(y)``, the
    intermediate value ``p~^{k+1}`` of Eq. 3.23; :meth:`residual` gives ``R(x) = xt - x``.
    """

    def __init__(self, fluid: Solver, solid: Solver):
        self.fluid = check_solver("fluid", fluid)
        self.solid = check_solver("solid", solid)

    def __call__(self, x: Interface) -> tuple[Interface, Interface]:
        y = self.fluid.solve(x)
        if not isinstance(y, Interface):
            raise InputError(f"fluid.solve returned {type(y).__name__}: expected an Interface")
        xt = self.solid.solve(y)
        x.check_layout(xt, "solid output")
        return y, xt

    def residual(self, x: Interface) -> Interface:
        """``R(x) = S(F(x)) - x`` (Eq. 3.21)."""
        return self(x)[1] - x
