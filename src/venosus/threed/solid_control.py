"""Displacement-controlled pressure loads of the static wall (:class:`venosus.threed.solid.StaticWall`).

Why: the walls of Eq. 8.12 are soft, then stiffen exponentially. A tube of the LPV/IUV material at
D/H 11 inflates from 1.1 to 1.4 times its radius between 1.1 and 3.6 mmHg (``dP/dlambda`` about
6 mmHg there; the neo-Hookean part alone saturates at ``2 c1 H / R`` = 3.6 mmHg), and beyond 1.5 the
exponential takes the pressure to 78 mmHg by 1.6 (:func:`venosus.wall.tube.tube_state`). A Newton
step of a pressure increment taken with the soft tangent overshoots into the stiff part, where the
residual overflows or cells invert, and the line search creeps (measured on the unloaded bifurcation
of ``dv unload``: every full step infinite, accepted steps of 1e-6 to 1e-4, docs/coupling.md).

How: the control is the mean normal displacement of the lumen surface, ``c(u) = int u . n dA / A``
(``n`` the lumen's outward reference normal, into the wall: for a uniform tube the inner radius less
``R_i``; linear in ``u``, so its gradient ``g`` is one assembled vector), and the
lumen pressure ``P`` is an unknown. Each control value is a bordered Newton solve (Crisfield's
bordering: one LU of the tangent ``J``, two solves, ``J a = -R``, ``J b = -dR/dP``, ``dP = -(c - c* +
g.a) / g.b``, ``du = a + dP b``), whose steps stay bounded where ``dP/dc`` is small. The control moves
in increments sized from the tangent (``dc/dP = g.b``), doubled when easy and halved on failure like
the pressure increments, and capped by the tangent's prediction of the pressure left; once ``P``
passes the target, safeguarded Newton steps on ``log P(c)`` come within 1e-3 of it and a
pressure-controlled Newton lands on the target itself.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from venosus.errors import ConvergenceError

#: Newton steps on P(c) to land on the target pressure (each a bordered solve) before giving up
LANDING_STEPS = 8
#: the landing's pressure-controlled Newton starts when a control state is this close to the target
LANDING_RTOL = 1e-3
#: a control increment is at most this multiple of the tangent's prediction for the pressure left
OVERSHOOT = 1.5
#: and at most this fraction of the thinnest wall (the tangent of a soft wall predicts far too much)
MAX_STEP = 0.5
#: control steps of one load before it gives up (a load that many steps long has stalled)
MAX_CONTROL_STEPS = 200


@dataclass(frozen=True)
class ControlStep:
    """One converged displacement-controlled state: control ``c`` (m), pressure (Pa), iterations."""

    control: float
    pressure: float
    iterations: int
    residual: float


class DisplacementControl:
    """Bordered Newton solves of ``wall`` (a :class:`~venosus.threed.solid.StaticWall`) at given
    values of the control ``c(u)``; :meth:`load` brings the wall to a target pressure through them."""

    def __init__(self, wall):
        from dolfinx.fem import petsc
        from petsc4py import PETSc

        self.wall = wall
        snes = wall.problem.solver
        self.snes = snes
        self.J = snes.getJacobian()[0]
        self.R = wall.w.x.petsc_vec.duplicate()
        self.rP = wall.w.x.petsc_vec.duplicate()
        g = petsc.assemble_vector(wall.normal_form)
        g.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)
        self.g = g
        self.area = wall.inner_area
        self.ksp = PETSc.KSP().create(wall.mesh.comm)
        self.ksp.setOptionsPrefix("venosus_solid_control_")
        self.ksp.setType("preonly")
        pc = self.ksp.getPC()
        pc.setType("lu")
        pc.setFactorSolverType("mumps")
        self.ksp.setFromOptions()
        self.steps: list[ControlStep] = []
        self.rate = float("nan")  # dc/dP (m/Pa) of the last converged state
        self.increment = 0.0  # m: the control increment the last load ended with (where the next starts)

    def close(self) -> None:
        """Destroy this control's PETSc objects (see :meth:`venosus.threed.solid.StaticWall.close`)."""
        for obj in (self.ksp, self.R, self.rP, self.g):
            obj.destroy()

    def control(self) -> float:
        """``c(u)`` of the current state (m)."""
        return self.g.dot(self.wall.w.x.petsc_vec) / self.area

    def _assemble(self, P: float):
        from dolfinx.fem import petsc
        from petsc4py import PETSc

        wall = self.wall
        x = wall.w.x.petsc_vec
        wall.P.value = P
        self.snes.computeFunction(x, self.R)
        self.snes.computeJacobian(x, self.J)
        with self.rP.localForm() as loc:
            loc.set(0.0)
        petsc.assemble_vector(self.rP, wall.unit_load_form)
        self.rP.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)

    def tangent_rate(self) -> float:
        """``dc/dP`` (m/Pa) of the current state along the pressure-controlled path."""
        self._assemble(float(self.wall.P.value))
        self.ksp.setOperators(self.J)
        b = self.rP.duplicate()
        self.ksp.solve(self.rP, b)
        self.rate = -self.g.dot(b) / self.area
        b.destroy()
        return self.rate

    def solve(self, target: float) -> ControlStep:
        """The equilibrium with ``c(u) = target`` (m), from the current state; the pressure is the
        solve's. Raises :class:`ConvergenceError` (state restored) when Newton does not converge."""
        wall, cfg = self.wall, self.wall.config
        x = wall.w.x.petsc_vec
        saved, P0 = wall.w.x.array.copy(), float(wall.P.value)
        P, res, a, b = P0, np.inf, x.duplicate(), x.duplicate()
        it = 0
        try:
            for it in range(1, cfg.max_iterations + 1):
                self._assemble(P)
                res = self.R.norm()
                scale = max(abs(P), abs(P0), 1.0) * self.rP.norm()
                gap = self.control() - target
                on_target = abs(gap) <= 1e-9 * abs(target) + 1e-15
                if np.isfinite(res) and res <= max(cfg.atol, cfg.rtol * scale) and on_target:
                    if it > 1:  # dc/dP along the path (du/dP = b), of the last iteration's tangent
                        self.rate = self.g.dot(b) / self.area
                    step = ControlStep(target, P, it - 1, float(res))
                    self.steps.append(step)
                    wall.record(it - 1, float(res))
                    return step
                if not np.isfinite(res):
                    break
                self.ksp.setOperators(self.J)
                self.R.scale(-1.0)
                self.ksp.solve(self.R, a)
                self.rP.scale(-1.0)
                self.ksp.solve(self.rP, b)
                dP = -(gap * self.area + self.g.dot(a)) / self.g.dot(b)
                a.axpy(dP, b)
                x.axpy(1.0, a)
                wall.w.x.scatter_forward()
                P += dP
        finally:
            a.destroy()
            b.destroy()
        wall.w.x.array[:] = saved
        wall.P.value = P0
        raise ConvergenceError(f"wall solid: displacement-controlled Newton did not converge at mean normal "
                               f"displacement {target * 1e3:.4f} mm ({it} iterations, residual {res:.3g})",
                               iterations=it, residual=float(res))

    def load(self, P_target: float, first: float) -> None:
        """From the current converged state (pressure below ``P_target``, Pa) to ``P_target``: control
        increments of about the tangent's response to ``first`` Pa (doubled when easy, halved on a
        failure, never more than the tangent's prediction of ``OVERSHOOT`` times the pressure left nor
        ``MAX_STEP`` times the thinnest wall; a later load starts from the increment the last one ended
        with where that is larger), then :meth:`_land`. Each control step is logged (``wall.log``)."""
        wall, cfg = self.wall, self.wall.config
        rate = self.tangent_rate()
        if not rate > 0.0:
            raise ConvergenceError(f"wall solid: the control does not grow with the pressure at "
                                   f"{float(wall.P.value):.1f} Pa (dc/dP {rate:.3g} m/Pa)", iterations=0,
                                   residual=float("nan"))
        dc, cuts = max(rate * first, self.increment), 0
        for _ in range(MAX_CONTROL_STEPS):
            P_below, c_below = float(wall.P.value), self.control()
            if P_target - P_below <= LANDING_RTOL * abs(P_target):
                # the pressure left is below what a control step resolves (a control value that close
                # is met before any iteration, and the pressure does not move: measured in dv fsi's
                # quasi-static start, 88 steps of 0.46 pm at P = 1369.6 Pa before the run was killed)
                self._finish(P_target)
                return
            dc = min(dc, MAX_STEP * wall.thickness)
            dc = min(dc, OVERSHOOT * self.rate * (P_target - P_below)) if self.rate > 0.0 else dc
            t0 = time.perf_counter()
            try:
                step = self.solve(c_below + dc)
            except ConvergenceError as err:
                self._tell(f"control step of {dc * 1e6:.3g} um from P = {P_below:.1f} Pa failed "
                           f"({time.perf_counter() - t0:.0f} s: {err.iterations} iterations, residual "
                           f"{err.residual:.2g}); halving it")
                cuts += 1
                if cuts > cfg.max_cuts:
                    raise err
                dc /= 2
                continue
            self._tell(f"control {step.control * 1e3:.4f} mm (+{dc * 1e6:.3g} um): P = {step.pressure:.1f} Pa, "
                       f"{step.iterations} iterations, {time.perf_counter() - t0:.0f} s")
            cuts = 0
            self.increment = dc
            if step.pressure >= P_target:
                self._land(P_target, c_below, (step.control, step.pressure))
                return
            dc = 2 * dc if step.iterations <= cfg.fast_iterations else dc
        raise ConvergenceError(f"wall solid: the displacement-controlled load to P = {P_target:.1f} Pa stalled at "
                               f"P = {float(wall.P.value):.1f} Pa after {MAX_CONTROL_STEPS} control steps",
                               iterations=MAX_CONTROL_STEPS, residual=abs(P_target - float(wall.P.value)))

    def _tell(self, message: str) -> None:
        if self.wall.log is not None:
            self.wall.log("    wall solid: " + message)

    def _land(self, P_target: float, c_low: float, high: tuple) -> None:
        """The state at ``P_target`` between the control ``c_low`` (a state below the target) and
        ``high`` (c, P; the current state, above it): Newton on ``log P(c) = log P_target`` with the
        path's slope of the current state, bisection where it would leave the bracket; a control value
        whose solve fails is moved halfway towards the current state (``max_cuts`` times at most); then
        a pressure-controlled Newton from the state within ``LANDING_RTOL`` of the target onto it
        (measured: in dv fsi's quasi-static start a landing's first guess gave a NaN residual, which
        ended the run)."""
        wall = self.wall
        lo, hi = c_low, high[0]
        c, P = high
        for _ in range(LANDING_STEPS):
            if abs(P - P_target) <= LANDING_RTOL * abs(P_target):
                break
            # Newton on log P(c) (the wall's pressure grows about exponentially with the control)
            guess = c + np.log(P_target / P) * P * self.rate if self.rate > 0.0 and P > 0.0 else np.nan
            c = guess if lo < guess < hi else 0.5 * (lo + hi)
            for cut in range(wall.config.max_cuts + 1):
                try:
                    P = self.solve(c).pressure
                    break
                except ConvergenceError as err:
                    self._tell(f"landing: the control {c * 1e3:.4f} mm failed ({err.iterations} iterations); "
                               f"halfway towards the current state")
                    if cut == wall.config.max_cuts:
                        raise
                    c = 0.5 * (c + self.control())
            if P < P_target:
                lo = c
            else:
                hi = c
        else:
            raise ConvergenceError(f"wall solid: the landing on P = {P_target:.1f} Pa did not come within "
                                   f"{LANDING_RTOL:g} of it in {LANDING_STEPS} control steps (P = {P:.1f} Pa)",
                                   iterations=LANDING_STEPS, residual=abs(P - P_target))
        self._finish(P_target)

    def _finish(self, P_target: float) -> None:
        """A pressure-controlled Newton from the current state (within ``LANDING_RTOL`` of
        ``P_target``) onto ``P_target``; on failure the state is kept and the error raised."""
        wall = self.wall
        saved, P_state = wall.w.x.array.copy(), float(wall.P.value)
        wall.P.value = P_target
        ok, its, res = wall._newton()
        if not ok:  # the state within LANDING_RTOL is kept
            wall.w.x.array[:] = saved
            wall.w.x.scatter_forward()
            wall.P.value = P_state
            raise ConvergenceError(f"wall solid: the landing on P = {P_target:.1f} Pa did not converge "
                                   f"({its} iterations, residual {res:.3g})", iterations=its, residual=res)
        wall.record(its, res)
