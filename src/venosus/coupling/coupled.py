"""The time loop of a partitioned, implicitly coupled simulation (Sec. 3.2.3; Fig. 8.6 without the ends).

Per time step ``n -> n+1`` :class:`CoupledSolver` does:

1. ``x^0 = predictor.predict()`` (extrapolation from the previous steps);
2. for ``k = 0, 1, ...``: ``y^k = F(x^k)`` (fluid, Eq. 3.18), ``xt^k = S(y^k)`` (solid, Eq. 3.19),
   ``r^k = xt^k - x^k`` (Eq. 3.23); stop when the convergence criterion holds for ``||r^k||``
   (``||R^k|| <= eps_0``) or at the iteration cap; else ``x^{k+1}`` from the coupling algorithm
   (relaxation, Aitken, or the IQN-ILS update of Eq. 3.24);
3. the solvers accept the step; the converged input ``x^k`` is the step's interface displacement.

Each step leaves a :class:`~venosus.coupling.convergence.StepRecord` (converged, iterations, residual
history) in :attr:`CoupledSolver.records`, and its input ``x`` and fluid output ``y`` in
:attr:`CoupledSolver.history`. :meth:`CoupledSolver.save_checkpoint` returns everything the run needs
to go on (a picklable :class:`Checkpoint`); a new solver built the same way and given
:meth:`CoupledSolver.restore_checkpoint` continues bit for bit as the original would have.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from venosus.coupling._checks import count, positive
from venosus.coupling.algorithms import CouplingAlgorithm
from venosus.coupling.convergence import Convergence, StepRecord
from venosus.coupling.interface import Interface
from venosus.coupling.predictors import Predictor
from venosus.coupling.solver import FixedPoint, Solver
from venosus.errors import ComputationError, ConvergenceError, InputError


@dataclass(frozen=True)
class Checkpoint:
    """The state of a coupled run between two steps (picklable).

    Attributes:
        step: the number of finished steps ``n``.
        t0: the start time, s. dt: the time step, s.
        x: the last converged interface input.
        fluid, solid, algorithm, predictor: the components' own checkpoints.
    """

    step: int
    t0: float
    dt: float
    x: Interface
    fluid: object
    solid: object
    algorithm: object
    predictor: object


class CoupledSolver:
    """Two black-box solvers coupled on their interface, stepped in time.

    Args:
        fluid: takes the interface displacement, gives the stress (Eq. 3.18).
        solid: takes the stress, gives the displacement (Eq. 3.19); its :meth:`~Solver.output` after
            ``initialise`` is the first interface input.
        algorithm: the coupling algorithm (:class:`~venosus.coupling.algorithms.GaussSeidel`,
            :class:`~venosus.coupling.algorithms.Aitken`, :class:`~venosus.coupling.algorithms.IQNILS`).
        predictor: the first input of each step (:mod:`venosus.coupling.predictors`).
        convergence: the criterion and the iteration cap of each step.
        dt: time step, s (> 0); the step ``n`` ends at ``t0 + n dt``.
        t0: start time, s.
        keep_history: keep every step's ``(x, y)`` in :attr:`history`.

    Raises:
        InputError: a component of the wrong kind, or ``dt`` not > 0.
    """

    def __init__(self, fluid: Solver, solid: Solver, algorithm: CouplingAlgorithm, predictor: Predictor,
                 convergence: Convergence, dt: float, t0: float = 0.0, keep_history: bool = True):
        self.operator = FixedPoint(fluid, solid)
        self.fluid, self.solid = fluid, solid
        for m in ("initialise_step", "add", "update", "finalise_step", "save_checkpoint", "restore_checkpoint"):
            if not callable(getattr(algorithm, m, None)):
                raise InputError(f"algorithm = {type(algorithm).__name__}: expected a coupling algorithm with {m}()")
        if not isinstance(predictor, Predictor):
            raise InputError(f"predictor = {type(predictor).__name__}: expected a Predictor (Constant, Linear, Quadratic)")
        if not isinstance(convergence, Convergence):
            raise InputError(f"convergence = {type(convergence).__name__}: expected a Convergence")
        self.algorithm, self.predictor, self.convergence = algorithm, predictor, convergence
        self.dt = positive("dt", dt, unit="s")
        self.t0 = float(t0)
        if not math.isfinite(self.t0):
            raise InputError(f"t0 = {t0!r} s: expected a finite number")
        self.keep_history = bool(keep_history)
        self.n = 0
        self.x: Interface | None = None
        self.y: Interface | None = None
        self.records: list[StepRecord] = []
        self.history: list[tuple[Interface, Interface]] = []
        self._initialised = False

    # -- set-up --------------------------------------------------------------------------------
    def initialise(self, solvers: bool = True) -> None:
        """Initialise both solvers and start the predictor from the solid's interface at rest.
        ``solvers=False``: leave the solvers as they are (e.g. after
        :func:`~venosus.coupling.quasi_static.quasi_static_start`) and start from their state."""
        if solvers:
            self.fluid.initialise()
            self.solid.initialise()
        x0 = self.solid.output()
        if not isinstance(x0, Interface):
            raise InputError(f"solid.output() returned {type(x0).__name__}: expected an Interface")
        self.x = x0
        self.predictor.initialise(x0)
        self.n = 0
        self._initialised = True

    @property
    def time(self) -> float:
        """The time of the last finished step, s."""
        return self.t0 + self.n * self.dt

    # -- stepping ------------------------------------------------------------------------------
    def step(self) -> StepRecord:
        """One time step with coupling iterations to convergence; its record.

        Raises:
            ConvergenceError: the cap was hit with ``on_max="raise"``, or a residual was not finite
                (whatever ``on_max``); ``partial`` holds the records of the finished steps, and the run
                stays at the last finished step. A solver's own
                :class:`~venosus.errors.ComputationError` passes through with the same ``partial``.
        """
        if not self._initialised:
            raise InputError("CoupledSolver.step: call initialise() (or restore_checkpoint) first")
        number = self.n + 1
        t = self.t0 + number * self.dt
        self.fluid.initialise_step(t)
        self.solid.initialise_step(t)
        self.algorithm.initialise_step()
        x = self.predictor.predict()
        residuals: list[float] = []
        converged = False
        while True:
            try:
                y, xt = self.operator(x)
            except ComputationError as err:  # a solver failed (e.g. a diverged iterate): keep the records
                if err.partial is None:
                    err.partial = list(self.records)
                raise
            norm = (xt - x).norm(self.convergence.order)
            residuals.append(norm)
            if not math.isfinite(norm):
                err = ConvergenceError(f"coupling step {number} (t = {t:.6g} s): residual {norm} after "
                                       f"{len(residuals)} iterations: expected a finite value (the iteration "
                                       f"diverged)", iterations=len(residuals), residual=norm)
                err.partial = list(self.records)
                raise err
            xf, xtf = x.flatten(), xt.flatten()
            self.algorithm.add(xf, xtf)
            if self.convergence.is_satisfied(residuals):
                converged = True
                break
            if len(residuals) >= self.convergence.max_iterations:
                break
            x = x.unflatten(self.algorithm.update(xf, xtf))
        record = StepRecord(step=number, time=t, converged=converged, iterations=len(residuals),
                            residual=residuals[-1], residuals=tuple(residuals))
        if not converged:
            try:
                self.convergence.at_cap(record)
            except ConvergenceError as err:
                err.partial = list(self.records)
                raise
        self.fluid.finalise_step()
        self.solid.finalise_step()
        self.algorithm.finalise_step()
        self.predictor.update(x)
        self.n, self.x, self.y = number, x, y
        self.records.append(record)
        if self.keep_history:
            self.history.append((x, y))
        return record

    def run(self, steps: int, callback: Callable[[CoupledSolver, StepRecord], None] | None = None
            ) -> list[StepRecord]:
        """``steps`` time steps; ``callback(self, record)`` after each. Returns their records."""
        out = []
        for _ in range(count("steps", steps)):
            rec = self.step()
            if callback is not None:
                callback(self, rec)
            out.append(rec)
        return out

    @property
    def mean_iterations(self) -> float:
        """Mean coupling iterations per finished step (NaN before the first)."""
        return float(np.mean([r.iterations for r in self.records])) if self.records else float("nan")

    def finalise(self) -> None:
        """Finalise both solvers."""
        self.fluid.finalise()
        self.solid.finalise()

    # -- restart -------------------------------------------------------------------------------
    def save_checkpoint(self) -> Checkpoint:
        """Everything needed to continue after the last finished step."""
        if not self._initialised or self.x is None:
            raise InputError("CoupledSolver.save_checkpoint: call initialise() first")
        return Checkpoint(step=self.n, t0=self.t0, dt=self.dt, x=self.x.copy(),
                          fluid=self.fluid.save_checkpoint(), solid=self.solid.save_checkpoint(),
                          algorithm=self.algorithm.save_checkpoint(),
                          predictor=self.predictor.save_checkpoint())

    def restore_checkpoint(self, state: Checkpoint) -> None:
        """Continue from ``state`` (initialises the solvers, then restores every component).

        Raises:
            InputError: ``state`` is not a :class:`Checkpoint`, or its ``dt``/``t0`` differ from this
                solver's (the predictor and the solvers' time levels assume them).
        """
        if not isinstance(state, Checkpoint):
            raise InputError(f"state = {type(state).__name__}: expected a coupling Checkpoint")
        if state.dt != self.dt or state.t0 != self.t0:
            raise InputError(f"checkpoint dt = {state.dt!r} s, t0 = {state.t0!r} s: expected this solver's "
                             f"dt = {self.dt!r} s, t0 = {self.t0!r} s")
        self.fluid.initialise()
        self.solid.initialise()
        self.fluid.restore_checkpoint(state.fluid)
        self.solid.restore_checkpoint(state.solid)
        self.algorithm.restore_checkpoint(state.algorithm)
        self.predictor.restore_checkpoint(state.predictor)
        self.n, self.x, self.y = state.step, state.x.copy(), None
        self._initialised = True
