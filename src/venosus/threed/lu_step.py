"""The LU solvers' iteration of a flow step (``direct``, ``lagged``, ``compressed``), a mixin of
:class:`venosus.threed.fluid.NavierStokes`, whose state it reads and sets.

Within an iteration the discrete problem is linear, so its solution for face pressures ``P`` is
``x(P) = x0 + sum_i (P_i - P0_i) y_i`` where ``y_i`` solves the system for a unit pressure on face i;
the face flows are ``Q = Q0 + G (P - P0)`` with ``G_ji = Q_j(y_i)``. The coupled face pressures then
solve the 3 x 3 system ``(I - diag(b) G) P = a + diag(b) (Q0 - G P0)`` (a Newton step on the interface,
exact when ``G`` is current; when ``a, b`` depend on ``P*`` through ``Zc(P*)``, their
finite-difference derivative, with ``P* ~ P``, joins the Jacobian). The direct solver refreshes ``G``
every iteration from its factorisation, the lagged-LU solver with each new factorisation (``y_i`` by
one back-substitution): the latter makes it an interface quasi-Newton method, which changes the path,
not the converged answer."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from dolfinx import la
from dolfinx.fem import petsc

from venosus.threed import choices, interface_solve, linsolve


class InterfaceIteration:
    """The LU solvers' step iteration and the factorisations and unit-pressure responses it needs."""

    def _factorise(self) -> None:
        """Lagged LU: factorise the current matrix and take the unit-pressure responses ``y_i``, hence
        ``G``, from that factorisation (one back-substitution each, no GMRES). The compressed LU's
        factors are not exact enough for ``G`` (single precision on a matrix whose velocity and
        pressure rows differ by many orders of magnitude: measured, the interface residual of grid 2
        stalled at 0.28), so its ``y_i`` are GMRES solves on the new factorisation."""
        t0 = time.perf_counter()
        pc = self._lag.factorise()
        if self.params.solver == "lagged":
            self._unit_responses(lambda k, rhs, y: pc.apply(rhs, y))
        else:
            def gmres(k, rhs, y):
                y.set(0.0)
                self.ksp.solve(rhs, y)
                self.linear_iterations += linsolve.check(
                    self.ksp, f"t = {self.t:.4f} s: unit-pressure response of face {k} ({self.params.solver})")
            self._unit_responses(gmres)
        self._refactor = False
        self.timers["factorisation"] += time.perf_counter() - t0

    def _refresh_jacobian(self) -> None:
        """Unit-pressure responses y_i by full linear solves, and the interface Jacobian."""
        self._unit_responses(lambda k, rhs, y: self._linear_solve(rhs, y, f"unit-pressure response of face {k}"))

    def _unit_responses(self, solve) -> None:
        """``y_i = solve(-f_i)`` for a unit pressure on each face i, then ``G_ji = Q_j(y_i)``."""
        rhs = self.b.duplicate()
        for k in self.faces:
            self._fvec[k].copy(rhs)
            rhs.scale(-1.0)
            # a unit-pressure response is an increment: zero Dirichlet values (also on a moving wall)
            petsc.set_bc(rhs, self.bcs, alpha=0.0)
            solve(k, rhs, self._y[k])
        rhs.destroy()
        names = list(self.faces)
        self._G = np.array([[self._fvec[j].dot(self._y[i]) for i in names] for j in names])
        self._steps_since_G = 0

    def _iterate_interface(self, ends: Callable, names: list, P: np.ndarray) -> tuple[int, np.ndarray]:
        """The LU solvers' iteration of a step: linear solves for the face pressures ``P``, each followed by a
        Newton step of the interface on ``G`` (the module docstring). Returns (iterations, P)."""
        prm = self.params
        lagged = prm.solver in choices.LAGGED
        refresh = True
        if lagged and (self._G is None or self._steps_since_G >= prm.refactor_every):
            self._refactor = True
        res_u = res_c = np.inf
        for it in range(1, prm.max_iter + 1):
            if it == 1 or not self._linear_step:  # a linear step keeps its matrix
                self._assemble_matrix()
            else:
                refresh = False  # G of this matrix is known
            if lagged:
                if self._refactor:
                    self._factorise()
                elif self._linear_step and it == 1:  # the step's matrix is final: its exact G (GMRES)
                    self._refresh_jacobian()
            elif refresh:  # direct: G of every new matrix
                self._refresh_jacobian()
            u_old = self.u_k.x.petsc_vec.copy()
            for k, val in zip(names, P):
                self.P[k].value = val
            self._solve_rhs()
            x = self.w_h.x.petsc_vec
            self._split()
            Q0 = np.array([self._fvec[k].dot(x) for k in names])
            t0 = time.perf_counter()
            P3 = {k: self.mean_pressure(k) for k in names}
            dP, r = interface_solve.newton_update(ends, names, P, Q0, self._G, P3)
            self.timers["coupling"] += time.perf_counter() - t0
            for k, d in zip(names, dP):
                x.axpy(d, self._y[k])
            P = P + dP
            self._split()
            u_old.axpy(-1.0, self.u_k.x.petsc_vec)  # la.norm: PETSc caches norms of array-modified vectors
            res_u = u_old.norm() / max(la.norm(self.u_k.x), 1e-30)
            res_c = float(np.max(np.abs(r))) / interface_solve.residual_scale(P)
            u_old.destroy()
            self._check_finite(res_u, res_c, it)
            if it > 1 and res_u < prm.rtol and res_c < prm.rtol:
                break
        else:
            raise self._not_converged(res_u, res_c)
        return it, P
