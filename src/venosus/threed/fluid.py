"""Incompressible Navier-Stokes with uniform pressures on the end faces (Eqs. 8.10-8.11, 8.17-8.18).

Discretisation: Taylor-Hood P2-P1 (inf-sup stable) on a (second-order) tetrahedral mesh, backward
Euler in time, and per time step a Picard (fixed-point) iteration on the convective velocity::

    rho/dt (u - u^n, v) + rho ((w . grad) u, v) + mu (grad u, grad v) - (p, div v) - (q, div u)
      + sum_i P_i (n, v)_{Gamma_i} + backflow = 0,            w = u^k - u_g

(ALE-ready: ``u_g`` is the grid velocity of Eq. 8.10, zero for rigid walls; the FSI issue moves the
mesh and sets it). The natural condition on each end face is ``mu du/dn - p n = -P_i n``: a uniform
pressure P_i (Eq. 8.17). The face pressures come from a callback (the lumped models) evaluated with
the face flows ``Q_i*`` and mean pressures ``P_i*`` of the latest iterate, every iteration (thesis
Appendix), with Aitken relaxation. The step has converged when the relative velocity update and the
face-pressure update are below ``rtol``; otherwise :class:`~venosus.errors.ConvergenceError`.
Backflow stabilisation ``beta rho/2 |w.n|_- (u, v)`` on outlet faces keeps flow reversal stable.

Each Picard iteration solves the coupled P2-P1 system with a direct solver (MUMPS). That is
robust and exact but costly on the finer grids (see docs/threed.md): an incremental
pressure-correction sweep iterated to convergence was tried first and converged far too slowly
(rate about 0.9 per sweep in a tube), and a block-preconditioned Krylov solver is the planned
replacement.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc
from mpi4py import MPI
from petsc4py import PETSc

from venosus.errors import ConvergenceError, InputError

_DEBUG = False
_AITKEN = True


@dataclass(frozen=True)
class FluidParams:
    rho: float = 1060.0     # kg/m^3 (Sec. 8.2.2)
    mu: float = 4.0e-3      # Pa s (4.0 cP)
    dt: float = 5.0e-3      # s (Sec. 8.2.2)
    beta: float = 1.0       # backflow stabilisation factor
    rtol: float = 1e-5      # nonlinear tolerance (relative update)
    max_iter: int = 60
    quadrature_degree: int = 4
    ksp_rtol: float = 1e-9


def _check(ksp, what):
    reason = ksp.getConvergedReason()
    if reason <= 0:
        raise ConvergenceError(f"{what}: Krylov solver failed (reason {reason})",
                               iterations=ksp.getIterationNumber(), residual=ksp.getResidualNorm())


class NavierStokes:
    """Rigid-or-moving-mesh incompressible flow with named pressure faces.

    ``faces``: name -> facet tag of each pressure face; ``wall``: tag of the no-slip wall;
    ``outlets``: face names that get backflow stabilisation; ``no_tangential``: face names where
    the tangential velocity is set to zero (faces normal to a coordinate axis only)."""

    def __init__(self, mesh, facet_tags, faces: dict[str, int], wall: int, params: FluidParams = FluidParams(),
                 outlets: tuple[str, ...] = (), no_tangential: tuple[str, ...] = ()):
        import basix.ufl

        self.mesh, self.params, self.faces = mesh, params, dict(faces)
        comm = mesh.comm
        gdim = mesh.geometry.dim
        el_u = basix.ufl.element("Lagrange", mesh.basix_cell(), 2, shape=(gdim,))
        el_p = basix.ufl.element("Lagrange", mesh.basix_cell(), 1)
        self.W = W = fem.functionspace(mesh, basix.ufl.mixed_element([el_u, el_p]))
        self.V, self._v_map = W.sub(0).collapse()
        self.Q, self._p_map = W.sub(1).collapse()
        fdim = mesh.topology.dim - 1
        mesh.topology.create_connectivity(fdim, mesh.topology.dim)
        qd = {"quadrature_degree": params.quadrature_degree}
        dx = ufl.Measure("dx", domain=mesh, metadata=qd)
        ds = ufl.Measure("ds", domain=mesh, subdomain_data=facet_tags, metadata=qd)
        self.ds = ds
        n = ufl.FacetNormal(mesh)

        self.w_h = fem.Function(W)
        self.u_n, self.u_k = fem.Function(self.V, name="velocity"), fem.Function(self.V)
        self.p_k = fem.Function(self.Q, name="pressure")
        self.u_g = fem.Function(self.V, name="grid_velocity")  # ALE grid velocity (Eq. 8.10)
        self.P = {k: fem.Constant(mesh, PETSc.ScalarType(0.0)) for k in faces}
        rho, mu = fem.Constant(mesh, params.rho), fem.Constant(mesh, params.mu)
        self.k_dt = fem.Constant(mesh, params.dt)

        zero = fem.Function(self.V)
        wall_dofs = fem.locate_dofs_topological((W.sub(0), self.V), fdim, facet_tags.find(wall))
        self.bcs = [fem.dirichletbc(zero, wall_dofs, W.sub(0))]
        for name in no_tangential:
            facets = facet_tags.find(faces[name])
            normal = self._face_normal(faces[name], n)
            axis = int(np.argmax(np.abs(normal)))
            if abs(abs(normal[axis]) - 1) > 1e-6:
                raise InputError(f"face {name} is not normal to a coordinate axis")
            for c in range(gdim):
                if c != axis:
                    Vc, _ = W.sub(0).sub(c).collapse()
                    dofs = fem.locate_dofs_topological((W.sub(0).sub(c), Vc), fdim, facets)
                    self.bcs.append(fem.dirichletbc(fem.Function(Vc), dofs, W.sub(0).sub(c)))

        u, p = ufl.TrialFunctions(W)
        v, q = ufl.TestFunctions(W)
        w = self.u_k - self.u_g
        F = (rho / self.k_dt * ufl.inner(u - self.u_n, v) * dx
             + rho * ufl.inner(ufl.dot(ufl.grad(u), w), v) * dx
             + mu * ufl.inner(ufl.grad(u), ufl.grad(v)) * dx
             - p * ufl.div(v) * dx - q * ufl.div(u) * dx)
        for k, t in faces.items():
            F += self.P[k] * ufl.inner(n, v) * ds(t)
        for k in outlets:
            wn = ufl.dot(w, n)
            F += params.beta * rho * 0.25 * (abs(wn) - wn) * ufl.inner(u, v) * ds(faces[k])
        self.a, self.L = fem.form(ufl.lhs(F)), fem.form(ufl.rhs(F))
        self.A = petsc.create_matrix(self.a)
        self.b = petsc.create_vector(W)
        self.ksp = PETSc.KSP().create(comm)
        self.ksp.setOperators(self.A)
        self.ksp.setType("preonly")
        self.ksp.getPC().setType("lu")
        self.ksp.getPC().setFactorSolverType("mumps")
        self.ksp.setOptionsPrefix("ns_")
        self.ksp.setFromOptions()

        self._flux = {k: fem.form(ufl.dot(self.u_k, n) * ds(t)) for k, t in faces.items()}
        self._parea = {k: fem.form(self.p_k * ds(t)) for k, t in faces.items()}
        self._area = {k: self._assemble(fem.form(fem.Constant(mesh, 1.0) * ds(t))) for k, t in faces.items()}
        self.t = 0.0
        self.last_iterations = 0

    # -- face quantities (Eq. 8.18) ------------------------------------------------------------
    def _assemble(self, form) -> float:
        return self.mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)

    def _face_normal(self, tag, n):
        return np.array([self._assemble(fem.form(n[i] * self.ds(tag))) for i in range(3)]) / \
            self._assemble(fem.form(fem.Constant(self.mesh, 1.0) * self.ds(tag)))

    def area(self, name: str) -> float:
        """A** of Eq. 8.18 (m^2)."""
        return self._area[name]

    def flow(self, name: str) -> float:
        """Outward flow through face ``name`` (m^3/s) of the latest iterate."""
        return self._assemble(self._flux[name])

    def mean_pressure(self, name: str) -> float:
        """P* of Eq. 8.18 (Pa): mean pressure over face ``name``."""
        return self._assemble(self._parea[name]) / self._area[name]

    # -- one time step ------------------------------------------------------------------------
    def _solve(self) -> PETSc.Vec:
        """One Picard iteration: assemble and solve the linearised system; return the new velocity."""
        A, b = self.A, self.b
        A.zeroEntries()
        petsc.assemble_matrix(A, self.a, bcs=self.bcs)
        A.assemble()
        with b.localForm() as loc:
            loc.set(0)
        petsc.assemble_vector(b, self.L)
        petsc.apply_lifting(b, [self.a], [self.bcs])
        b.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)
        petsc.set_bc(b, self.bcs)
        self.ksp.solve(b, self.w_h.x.petsc_vec)
        _check(self.ksp, "Navier-Stokes linear solve (MUMPS)")
        self.w_h.x.scatter_forward()
        u_new = self.u_k.x.petsc_vec.duplicate()
        u_new.array[:] = self.w_h.x.array[self._v_map][: len(u_new.array)]
        self.p_k.x.array[:] = self.w_h.x.array[self._p_map]
        return u_new

    def step(self, pressures: Callable[[dict, dict], dict], dt: float | None = None) -> int:
        """Advance one time step. ``pressures(Q, P3D) -> {face: P}`` gives the face pressures at the
        new time level for the face flows Q* (outward, m^3/s) and mean pressures P* of the latest
        iterate (the lumped models). Returns the number of nonlinear iterations."""
        prm = self.params
        if dt is not None:
            self.k_dt.value = dt
        names = list(self.faces)
        self.u_k.x.array[:] = self.u_n.x.array
        P_old = None
        omega, r_prev = getattr(self, '_omega', 0.5), None
        res_u = res_p = np.inf
        for it in range(1, prm.max_iter + 1):
            Q = {k: self.flow(k) for k in names}
            P3 = {k: self.mean_pressure(k) for k in names}
            P_target = np.array([pressures(Q, P3)[k] for k in names], dtype=float)
            if P_old is None:
                P_apply = P_target
            else:  # Aitken relaxation of the face-pressure fixed point
                r = P_target - P_old
                if r_prev is not None and np.dot(r - r_prev, r - r_prev) > 0:
                    omega = -omega * np.dot(r_prev, r - r_prev) / np.dot(r - r_prev, r - r_prev)
                    omega = float(np.clip(omega, 0.1, 1.0))
                P_apply = P_old + (omega if (it > 2 and _AITKEN) else 1.0) * r
                r_prev = r
            for k, val in zip(names, P_apply):
                self.P[k].value = val
            u_new = self._solve()
            du = u_new.copy()
            du.axpy(-1.0, self.u_k.x.petsc_vec)
            scale = max(u_new.norm(), 1e-30)
            res_u = du.norm() / scale
            p_scale = max(np.max(np.abs(P_apply)), 1e-12) if P_old is None else max(np.max(np.abs(P_apply)), 1e-3)
            res_p = 0.0 if P_old is None else float(np.max(np.abs(P_apply - P_old))) / p_scale
            u_new.copy(self.u_k.x.petsc_vec)
            self.u_k.x.scatter_forward()
            u_new.destroy()
            du.destroy()
            if not (np.isfinite(res_u) and np.isfinite(res_p)):
                raise ConvergenceError(f"t = {self.t:.4f} s: non-finite iterate", iterations=it,
                                       residual=float("nan"))
            P_old = P_apply
            if _DEBUG:
                print(f'  it {it} du {res_u:.2e} dP {res_p:.2e} omega {omega:.2f} P {P_apply}', flush=True)
            if it > 1 and res_u < prm.rtol and res_p < prm.rtol:
                break
        else:
            raise ConvergenceError(
                f"t = {self.t:.4f} s: nonlinear iteration did not converge in {prm.max_iter} iterations "
                f"(velocity update {res_u:.2e}, face-pressure update {res_p:.2e}, tol {prm.rtol:.0e})",
                iterations=prm.max_iter, residual=max(res_u, res_p))
        self._omega = omega
        self.u_n.x.array[:] = self.u_k.x.array
        self.t += float(self.k_dt.value)
        self.last_iterations = it
        return it
