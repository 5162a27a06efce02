"""The Krylov solver's iteration of a flow step, a mixin of :class:`venosus.threed.fluid.NavierStokes`,
whose state it reads and sets.

The lumped ends are in the operator: each linear solve is of ``A + U diag(b~) F^T`` with the face laws
linearised about the latest iterate (:mod:`venosus.threed.end_operator`,
:func:`venosus.threed.interface_solve.linearised`), so a linear step with linear ends is one solve. Its
unit-pressure responses ``y_i`` (every ``jacobian_every`` steps) serve its preconditioner and the
Newton steps of the interface that the ends' ``Zc(P*)`` may still need."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from dolfinx import la

from venosus.threed import interface_solve

#: krylov with extrapolated convection: Newton steps of the interface along the unit-pressure responses
#: before a step solves again (a choice: the ends' Zc(P*) needs one or two)
CORRECTIONS = 3
#: krylov: relative tolerance of the unit-pressure responses (a choice: they serve the preconditioner and
#: the interface corrections, whose steps are ~1e-5 of the pressures, so 1e-4 puts their error on the
#: solution near 1e-9, below that of the solves, ``ksp_rtol``)
RESPONSE_RTOL = 1e-4


class OperatorIteration:
    """The Krylov solver's step iteration, its preconditioner's rebuild and the interface corrections."""

    def _iterate_in_operator(self, ends: Callable, names: list, P: np.ndarray,
                             P_pred: np.ndarray) -> tuple[int, np.ndarray]:
        """The Krylov solver's iteration of a step: every linear solve has the lumped ends in its operator
        (:mod:`venosus.threed.end_operator`), linearised about the latest iterate -- face pressures, flows
        and mean pressures ``P*`` (:func:`~venosus.threed.interface_solve.linearised`); at the first
        iteration about the predicted face pressures ``P_pred`` (the step's extrapolation) with the offset
        ``P* - P`` of the last level, whose solution ``w_h`` holds with its face pressures ``P`` -- so the
        face pressures come with the solve. With extrapolated convection the step is one linear problem:
        it has converged when the interface residual is below ``rtol``, after at most :data:`CORRECTIONS`
        Newton steps of the interface along the unit-pressure responses (the ends' ``Zc(P*)``; a further
        solve, from the moved solution, when they do not suffice or cost more than the solve's
        tolerance, :meth:`_correct`); with implicit convection also the relative velocity update.
        Returns (iterations, P)."""
        prm, kends = self.params, self._kends
        x = self.w_h.x.petsc_vec
        res_u = res_c = np.inf
        for it in range(1, prm.max_iter + 1):
            if it == 1 or not self._linear_step:  # a linear step keeps its matrix
                self._assemble_matrix()
                self._krylov_stale = it > 1  # the preconditioner is the first iteration's
            if it == 1:  # the step's preconditioner, kept for its later iterations
                t0 = time.perf_counter()
                self._rebuild_krylov_preconditioner()
                if kends.G is None or self._steps_since_G >= prm.jacobian_every:
                    self.linear_iterations += kends.responses(RESPONSE_RTOL, f"t = {self.t:.4f} s: ")
                    self._steps_since_G = 0
                kends.measure_errors()
                self.timers["solve"] += time.perf_counter() - t0
            t0 = time.perf_counter()
            Q = np.array([self._fvec[k].dot(x) for k in names])
            P3 = np.array([self.mean_pressure(k) for k in names])
            if it == 1:  # about the predicted face pressures, with the faces' offset P* - P of the last level
                P, P3 = P_pred, P_pred + (P3 - P)
            a, b = interface_solve.linearised(ends, names, P, Q, P3)
            kends.op.set_slopes(b)
            for k, val in zip(names, a):
                self.P[k].value = val
            self.timers["coupling"] += time.perf_counter() - t0
            u_old = self.u_k.x.petsc_vec.copy()
            self._solve_rhs()
            self._split()
            t0 = time.perf_counter()
            P = a + b * np.array([self._fvec[k].dot(x) for k in names])
            P, res_c, within = self._correct(ends, names, P, CORRECTIONS if self._linear_step else 0)
            self.timers["coupling"] += time.perf_counter() - t0
            u_old.axpy(-1.0, self.u_k.x.petsc_vec)
            res_u = u_old.norm() / max(la.norm(self.u_k.x), 1e-30)
            u_old.destroy()
            self._check_finite(res_u, res_c, it)
            if res_c < prm.rtol and within and (self._linear_step or (it > 1 and res_u < prm.rtol)):
                return it, P
        raise self._not_converged(res_u, res_c)

    def _rebuild_krylov_preconditioner(self) -> None:
        """The Krylov split (and the convection of its Schur approximation) for the current matrix."""
        self._schur.update()
        self._kends.woodbury.rebuild()
        self._krylov_stale = False

    def _correct(self, ends: Callable, names: list, P: np.ndarray, steps: int) -> tuple[np.ndarray, float, bool]:
        """The relative interface residual of the current solution at face pressures ``P``, after up to
        ``steps`` Newton steps of the interface that move the solution along the unit-pressure responses
        (``x += dP_k y_k``). Such a move adds at most ``sum |dP_k| e_k`` to the residual of the linear
        system (:meth:`~venosus.threed.end_operator.KrylovEnds.move`); the moves are within budget while
        their sum stays below what the solve itself left, ``ksp_rtol |b|``, so that the solution is one of the linear system to the
        solver's tolerance. Beyond it the step solves once more, from the moved solution (a few
        iterations). Returns (P, relative residual, within budget)."""
        x = self.w_h.x.petsc_vec
        budget, spent = self.params.ksp_rtol * self.b.norm(), 0.0
        for n in range(steps + 1):
            Q = np.array([self._fvec[k].dot(x) for k in names])
            P3 = {k: self.mean_pressure(k) for k in names}
            dP, r = interface_solve.newton_update(ends, names, P, Q, self._kends.G, P3)
            res = float(np.max(np.abs(r))) / interface_solve.residual_scale(P)
            if res < self.params.rtol or n == steps:
                return P, res, spent <= budget
            spent += self._kends.move(x, dP)
            P = P + dP
            self._split()
        raise AssertionError("unreachable")
