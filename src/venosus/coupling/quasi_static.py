"""A quasi-static start: the coupled problem brought to its loaded steady state before the time steps.

A compliant model started from rest must fill its lumen through its ends before it reaches the loaded
state, which takes seconds of physical time (docs/coupling.md, "The compliant bifurcation"). The loaded
state itself does not depend on that path: it is the steady solution of the coupled problem at the
constant part of the loads. :func:`quasi_static_start` finds it by *load stepping*: coupled steps of a
pseudo time step ``dt`` far above every time scale of the model (inertia, wall and lumped
compliances), so that each step is the steady coupled problem at the load fraction ``f_k`` of
:meth:`QuasiStatic.fractions` (the smooth ramp ``(1 - cos(pi k / K)) / 2``, small increments where the
wall is softest, at low load), then steps at full load until the interface stops changing:

    stabilised when  ||x_k - x_{k-1}|| <= rtol ||x_k||   (a step at full load, at least one),

and raises :class:`~venosus.errors.ConvergenceError` (with the steps and the last change) when it has
not after ``max_holds`` such steps, or when a coupled step fails. Each step's coupling iterations
converge to the caller's :class:`~venosus.coupling.convergence.Convergence`, as in the time steps.

The solvers then continue in physical time from ``t_end``: each must have ``rest_at(t)``, which sets
its clock to ``t`` and its rates (velocities, accelerations, grid velocity) to zero, keeping the state
(the steady flow, the inflated wall); the time steps' :class:`CoupledSolver` then starts with
``initialise(solvers=False)``. The coupling algorithm and the predictor given here are used only
for the start (pass fresh ones: the time steps' Jacobian model starts anew).

>>> from venosus.coupling import Constant, Convergence, IQNILS, LeastSquaresModel, RelativeNorm
>>> from venosus.coupling.tube1d import TubeFlow, TubeWall
>>> flow, wall = TubeFlow(inlet_pressure=lambda t: 0.0), TubeWall()
>>> level = {"P": 0.0}
>>> flow.inlet_pressure = lambda t: level["P"]
>>> rep = quasi_static_start(flow, wall, IQNILS(LeastSquaresModel(q=0)), Constant(),
...                          Convergence(RelativeNorm(1e-8)), QuasiStatic(dt=10.0, load_steps=4),
...                          lambda f: level.update(P=100.0 * f))
>>> rep.converged, rep.load_steps, rep.hold_steps >= 1
(True, 4, True)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from venosus.coupling._checks import count, positive
from venosus.coupling.coupled import CoupledSolver
from venosus.errors import ComputationError, ConvergenceError, InputError


@dataclass(frozen=True)
class QuasiStatic:
    """Settings of :func:`quasi_static_start`.

    dt: the pseudo time step, s (far above the model's time scales: each step is then steady).
    load_steps: ``K``, the load steps up to full load.
    max_holds: steps at full load allowed for the interface to stabilise.
    rtol: stabilised when a step at full load changes the interface by at most ``rtol`` of its norm.
    """

    dt: float = 100.0
    load_steps: int = 8
    max_holds: int = 6
    rtol: float = 1e-3

    def __post_init__(self):
        positive("dt", self.dt, unit="s")
        count("load_steps", self.load_steps, lo=1)
        count("max_holds", self.max_holds, lo=1)
        positive("rtol", self.rtol)

    def fractions(self) -> np.ndarray:
        """The load fraction of each load step, ``(1 - cos(pi k / K)) / 2`` for ``k = 1..K`` (ends at 1)."""
        k = np.arange(1, self.load_steps + 1)
        return 0.5 * (1.0 - np.cos(np.pi * k / self.load_steps))


@dataclass(frozen=True)
class QuasiStaticReport:
    """What :func:`quasi_static_start` did: ``converged`` (stabilised), the number of ``load_steps``
    and ``hold_steps``, per step its load ``fractions``, ``coupling_iterations`` and the relative
    interface ``changes`` (``||x_k - x_{k-1}|| / ||x_k||``), and ``residual``: the last change."""

    converged: bool
    load_steps: int
    hold_steps: int
    residual: float
    fractions: tuple[float, ...] = field(default=())
    coupling_iterations: tuple[int, ...] = field(default=())
    changes: tuple[float, ...] = field(default=())

    def as_dict(self) -> dict:
        return {"converged": self.converged, "load_steps": self.load_steps, "hold_steps": self.hold_steps,
                "iterations": self.load_steps + self.hold_steps, "residual": self.residual,
                "fractions": list(self.fractions), "coupling_iterations": list(self.coupling_iterations),
                "changes": list(self.changes)}


def quasi_static_start(fluid, solid, algorithm, predictor, convergence, start: QuasiStatic,
                       load: Callable[[float], None], *, t_end: float = 0.0,
                       log: Callable[[str], None] | None = None) -> QuasiStaticReport:
    """Initialise ``fluid`` and ``solid`` (at rest) and bring them to the steady coupled state at full
    load; ``load(f)`` applies the load fraction ``f`` (0..1) to the model. Then
    every solver's ``rest_at(t_end)``. Returns the :class:`QuasiStaticReport`; raises
    :class:`ConvergenceError` when the interface did not stabilise (see the module docstring)."""
    for name, s in (("fluid", fluid), ("solid", solid)):
        if not callable(getattr(s, "rest_at", None)):
            raise InputError(f"quasi-static start: the {name} solver {type(s).__name__} has no rest_at(t) "
                             f"(it must be able to restart its clock with zero rates)")
    say = log or (lambda m: None)
    fluid.initialise()
    solid.initialise()
    run = CoupledSolver(fluid, solid, algorithm, predictor, convergence, dt=start.dt, t0=_clock(fluid),
                        keep_history=False)
    run.initialise(solvers=False)
    fractions, its, changes = [], [], []
    x_prev = run.x.flatten()
    plan = [float(f) for f in start.fractions()] + [1.0] * start.max_holds
    holds = 0
    for k, f in enumerate(plan, 1):
        load(f)
        try:
            rec = run.step()
        except ComputationError as err:
            raise ConvergenceError(f"quasi-static start, step {k} (load {f:.3f}): {err}", iterations=k - 1,
                                   residual=changes[-1] if changes else math.nan) from None
        x = run.x.flatten()
        change = float(np.linalg.norm(x - x_prev) / max(np.linalg.norm(x), 1e-300))
        x_prev = x
        fractions.append(f)
        its.append(rec.iterations)
        changes.append(change)
        hold = k > start.load_steps
        holds += hold
        say(f"quasi-static start: step {k}, load {f:.3f}, {rec.iterations} coupling iterations, "
            f"interface change {change:.2e}")
        if hold and change <= start.rtol:
            break
    else:
        raise ConvergenceError(
            f"quasi-static start: the interface still changed by {changes[-1]:.2e} of its norm after {holds} "
            f"steps at full load (expected <= {start.rtol:g}; raise max_holds or the pseudo time step dt)",
            iterations=len(changes), residual=changes[-1])
    load(1.0)
    for s in (fluid, solid):
        s.rest_at(float(t_end))
    return QuasiStaticReport(True, start.load_steps, holds, changes[-1], tuple(fractions), tuple(its),
                             tuple(changes))


def _clock(solver) -> float:
    """The solver's time (its ``t`` attribute if it has one, else 0)."""
    t = getattr(solver, "t", 0.0)
    return float(t) if isinstance(t, (int, float)) and math.isfinite(t) else 0.0
