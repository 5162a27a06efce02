"""The generalised-alpha time integration of the FSI's walls, and what every such wall shares.

Time integration: the generalised-alpha method of Chung and Hulbert (J. Appl. Mech. 60 (1993)
371-375, Eqs. 8, 13, 17, 25) with the user's high-frequency spectral radius ``rho_inf`` in [0, 1]::

    alpha_m = (2 rho_inf - 1) / (rho_inf + 1),   alpha_f = rho_inf / (rho_inf + 1),
    gamma = 1/2 - alpha_m + alpha_f,             beta = (1 - alpha_m + alpha_f)^2 / 4,

    M a_{n+1-alpha_m} + f_int(u_{n+1-alpha_f}) = f_ext(P_{n+1-alpha_f}),
        x_{n+1-alpha} = (1 - alpha) x_{n+1} + alpha x_n,
    u_{n+1} = u_n + dt v_n + dt^2 [(1/2 - beta) a_n + beta a_{n+1}]     (Newmark),
    v_{n+1} = v_n + dt [(1 - gamma) a_n + gamma a_{n+1}],

so ``a_{n+1} = (u_{n+1} - u_n - dt v_n) / (beta dt^2) - (1 / (2 beta) - 1) a_n``. The unknowns of a
step's Newton solve are ``u_{n+1}`` and the pressure multiplier ``p`` (it acts at the intermediate
time, with the internal force), with the incompressibility ``J(u_{n+1}) = 1`` and the end penalty at
``t_{n+1}`` (constraints, not forces). ``rho_inf = 1`` gives ``alpha_m = alpha_f = 1/2``, ``gamma =
1/2``, ``beta = 1/4``: the trapezoidal (average-acceleration) limit, undamped and energy-conserving
for a linear system (for this nonlinear wall the energy error is measured in the tests); ``rho_inf <
1`` damps the high frequencies, second-order accurate throughout.

Here: :func:`alpha_parameters`, the Newmark updates :func:`new_acceleration` and
:func:`new_velocity` (UFL or numpy alike), and :class:`AlphaWall`, the base of the elastic tube wall
(:class:`venosus.threed.solid_elastic.ElasticWall`) and of the bifurcation's hyperelastic wall
(:class:`venosus.threed.solid_dynamic.DynamicWall`): the time step's Newton solve with its retries and
warm start, the checkpoint, the load and the measurements. A subclass builds the forms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from venosus.errors import ConvergenceError, InputError
from venosus.threed.solid import LAGGED, destroy_problem


def alpha_parameters(rho_inf: float) -> tuple[float, float, float, float]:
    """``(alpha_m, alpha_f, gamma, beta)`` of Chung and Hulbert (1993) for spectral radius ``rho_inf``."""
    if not 0.0 <= rho_inf <= 1.0:
        raise InputError(f"generalised-alpha: rho_inf must lie in [0, 1], not {rho_inf}")
    am, af = (2 * rho_inf - 1) / (rho_inf + 1), rho_inf / (rho_inf + 1)
    return am, af, 0.5 - am + af, 0.25 * (1 - am + af) ** 2


def new_acceleration(u1, u0, v0, a0, dt, beta):
    """The Newmark acceleration ``a_{n+1}`` of the displacement ``u_{n+1}`` (UFL or numpy alike)."""
    return (u1 - u0 - dt * v0) / (beta * dt ** 2) - (1 / (2 * beta) - 1) * a0


def new_velocity(v0, a0, a1, dt, gamma):
    """The Newmark velocity ``v_{n+1} = v_n + dt [(1 - gamma) a_n + gamma a_{n+1}]``."""
    return v0 + dt * ((1 - gamma) * a0 + gamma * a1)


@dataclass(frozen=True)
class StepReport:
    """One converged time step: the time reached (s), step (s), Newton iterations, final residual (N)."""

    t: float
    dt: float
    iterations: int
    residual: float


@dataclass(frozen=True)
class Checkpoint:
    """A copy of the state: time, displacement, velocity, acceleration, mixed solution, lumen load."""

    t: float
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    w: np.ndarray
    P: np.ndarray


class AlphaWall:
    """What every generalised-alpha wall shares: the time step, its checkpoint, the measurements.

    A subclass builds ``mesh, W, w`` (the unknown: ``u_{n+1}``, with the pressure multiplier for a
    mixed space), ``V, _umap`` (the displacement space and its dofs in ``W``), ``Q`` (P1, the lumen
    load), ``u_n, v_n, a_n, P_n, P_new``, the generalised-alpha numbers of :func:`alpha_parameters`,
    ``_dt`` (the step's ``fem.Constant``), ``problem`` (a SNES ``NonlinearProblem`` of the residual),
    the forms ``_strain, _kinetic`` and ``_inner_dofs`` (the owned displacement dofs of the lumen
    surface), and ``label`` (the name in messages)."""

    label = "wall"

    # -- the time step -----------------------------------------------------------------------
    def _set_load(self, pressure) -> None:
        from dolfinx import fem

        if isinstance(pressure, fem.Function):
            self.P_new.interpolate(pressure)
        elif np.ndim(pressure) == 0:
            self.P_new.x.array[:] = float(pressure)
        else:
            arr = np.asarray(pressure, float)
            n = self.Q.dofmap.index_map.size_local
            if arr.shape != (n,):
                raise InputError(f"{self.label}: a pressure field needs {n} values (the owned P1 dofs), "
                                 f"got shape {arr.shape}")
            self.P_new.x.array[:n] = arr
            self.P_new.x.scatter_forward()

    #: a lagged wall (``lagged`` true: the SNES options of :data:`venosus.threed.solid.LAGGED`) makes a
    #: new Jacobian for the next solve after one that needed more Newton iterations than this, and
    #: retries a failed solve once with a new one (a choice)
    refresh_after = 8
    lagged = False

    def _init_counters(self) -> None:
        """The solves' record (this process): ``rescued``, the end times of those :meth:`_full_newton`
        took; ``tries``, how many ended in each try."""
        self.rescued: list[float] = []
        self.tries = {"first": 0, "retry": 0, "full Newton": 0}

    def _refresh_jacobian(self) -> None:
        """Make the Jacobian (and its LU) anew at the next Newton iteration, then keep it again."""
        from petsc4py import PETSc

        snes = self.problem.solver
        prefix, opts = snes.getOptionsPrefix() or "", PETSc.Options()
        for k in ("snes_lag_jacobian", "snes_lag_preconditioner"):  # (no petsc4py call sets the lag)
            opts[prefix + k] = -2
        snes.setFromOptions()
        for k in ("snes_lag_jacobian", "snes_lag_preconditioner"):
            opts.delValue(prefix + k)
        self.jacobians += 1

    def _newton(self, dt: float, predict: bool = True, start: np.ndarray | None = None) -> tuple[bool, int, float, int]:
        # the start: ``start`` (the mixed solution of an earlier solve of this step), else the
        # predictor u_{n+1} = u_n + dt v_n + dt^2 / 2 a_n, else the last state
        if start is not None:
            self.w.x.array[:] = start
        else:
            self.w.x.array[self._umap] = (self.u_n.x.array + dt * self.v_n.x.array
                                          + 0.5 * dt ** 2 * self.a_n.x.array) if predict else self.u_n.x.array
        snes = self.problem.solver
        self.problem.solve()
        reason, its = snes.getConvergedReason(), int(snes.getIterationNumber())
        res = float(snes.getFunction()[0].norm())
        return reason > 0 and np.isfinite(res) and bool(np.all(np.isfinite(self.w.x.array))), its, res, reason

    #: the last try of a step (:meth:`_full_newton`): full Newton with a backtracking line search
    RESCUE = {"snes_lag_jacobian": 1, "snes_lag_preconditioner": 1, "snes_linesearch_type": "bt"}

    def _full_newton(self, dt: float) -> tuple[bool, int, float, int]:
        """A step's last try: from the last state (no predictor), a new Jacobian every iteration and a
        backtracking line search, then the wall's own options back (measured in dv fsi from the
        unloaded geometry: at step 5 the lagged Newton and its retry with a new Jacobian, both from the
        predictor with full steps, diverged to a residual of 6e7 on the exponential wall)."""
        from petsc4py import PETSc

        snes = self.problem.solver
        prefix, opts = snes.getOptionsPrefix() or "", PETSc.Options()
        own = LAGGED if self.lagged else {"snes_linesearch_type": "bt"}
        for k, v in self.RESCUE.items():
            opts[prefix + k] = v
        snes.setFromOptions()
        try:
            return self._newton(dt, predict=False)
        finally:
            for k in self.RESCUE:
                opts.delValue(prefix + k)
            for k, v in own.items():
                opts[prefix + k] = v
            snes.setFromOptions()
            for k in own:
                opts.delValue(prefix + k)
            self.jacobians += 1

    def step(self, dt: float, pressure, start: np.ndarray | None = None) -> StepReport:
        """Advance by ``dt`` (s) with the lumen pressure ``pressure`` at the end of the step (Pa: a
        number, the owned P1 values, or a DOLFINx Function); one Newton solve (SNES) from ``start``
        (the mixed solution ``w`` of an earlier solve of this step, as a coupling iteration has: a warm
        start) or else from the predictor. A lagged wall retries a failed solve once with a new Jacobian
        from the last state; then :meth:`_full_newton`. Raises :class:`ConvergenceError` (state
        unchanged) when SNES does not converge. ``tries`` counts the solves that ended in each try."""
        if not (np.isfinite(dt) and dt > 0):
            raise InputError(f"{self.label}: time step must be positive, not {dt}")
        saved = self.checkpoint()
        self._set_load(pressure)
        self._dt.value = float(dt)
        ok, its, res, reason = self._newton(dt, start=start)
        tried = "first"
        if not ok and self.lagged:
            self.restore(saved)
            self._set_load(pressure)
            self._refresh_jacobian()
            # from the last state: a start that failed with the kept Jacobian may fail with a new one
            # too (measured in dv fsi case 3 from the unloaded geometry: the predictor's retries went on
            # to the full Newton in every other step)
            ok, its2, res, reason = self._newton(dt, predict=False)
            its += its2
            tried = "retry"
        if not ok:
            self.restore(saved)
            self._set_load(pressure)
            ok, its2, res, reason = self._full_newton(dt)
            its += its2
            tried = "full Newton"
            if ok:
                self.rescued.append(self.t + float(dt))
        if not ok:
            self.restore(saved)
            raise ConvergenceError(
                f"{self.label}: Newton failed in the step t = {self.t:.6g} -> {self.t + dt:.6g} s "
                f"(SNES reason {reason}, {its} iterations, residual {res:.3g})", iterations=its, residual=res)
        self.tries[tried] += 1
        if self.lagged and its > self.refresh_after:
            self._refresh_jacobian()
        u1 = self.w.x.array[self._umap]
        u0, v0, a0 = self.u_n.x.array, self.v_n.x.array, self.a_n.x.array
        a1 = new_acceleration(u1, u0, v0, a0, dt, self.beta)
        v1 = new_velocity(v0, a0, a1, dt, self.gamma)
        self.u_n.x.array[:], self.v_n.x.array[:], self.a_n.x.array[:] = u1, v1, a1
        self.P_n.x.array[:] = self.P_new.x.array
        self.t += float(dt)
        report = StepReport(self.t, float(dt), its, res)
        self.reports.append(report)
        return report

    # -- coupling state ----------------------------------------------------------------------
    def close(self) -> None:
        """Destroy the Newton solve's PETSc objects now, on every rank together (their MUMPS factors are
        freed collectively; left to the garbage collector at exit, the two ranks of dv fsi destroyed
        different objects first and waited for each other for ever)."""
        destroy_problem(self.problem)

    def checkpoint(self) -> Checkpoint:
        """A copy of the state (``u, v, a, t``, the mixed solution and the lumen load)."""
        return Checkpoint(self.t, self.u_n.x.array.copy(), self.v_n.x.array.copy(),
                          self.a_n.x.array.copy(), self.w.x.array.copy(), self.P_n.x.array.copy())

    def restore(self, state: Checkpoint) -> None:
        """Back to ``state`` (from :meth:`checkpoint` of this wall or of one on the same mesh)."""
        self.t = state.t
        self.u_n.x.array[:], self.v_n.x.array[:], self.a_n.x.array[:] = state.u, state.v, state.a
        self.w.x.array[:] = state.w
        self.P_n.x.array[:] = state.P
        self.P_new.x.array[:] = state.P

    def set_velocity(self, expr) -> None:
        """Set the velocity to ``expr`` (a callable of the coordinates, as ``Function.interpolate``)."""
        self.v_n.interpolate(expr)

    # -- measurements ------------------------------------------------------------------------
    @property
    def displacement(self):
        """The displacement ``u_n`` (a DOLFINx Function of the P2 vector space; do not modify)."""
        return self.u_n

    @property
    def velocity(self):
        return self.v_n

    def interface_displacement(self) -> tuple[np.ndarray, np.ndarray]:
        """``(X, u)``: reference coordinates and displacements (m) of the owned P2 nodes of the inner
        (lumen) surface, each ``(n, 3)``: what a coupling passes to the fluid."""
        X = self.V.tabulate_dof_coordinates()[self._inner_dofs]
        return X, self.u_n.x.array.reshape(-1, 3)[self._inner_dofs].copy()

    def _sum(self, form) -> float:
        from mpi4py import MPI
        from dolfinx import fem

        return float(self.mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM))

    def kinetic_energy(self) -> float:
        """``int rho_w v.v / 2 dV`` (J)."""
        return self._sum(self._kinetic)

    def strain_energy(self) -> float:
        """``int Psi(C) dV`` of Eq. 8.12 at ``u_n`` (J; the end penalty's energy is not included)."""
        return self._sum(self._strain)

    def energy(self) -> float:
        return self.kinetic_energy() + self.strain_energy()
