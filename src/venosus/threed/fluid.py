"""Incompressible Navier-Stokes with lumped pressures on the end faces (Eqs. 8.10-8.11, 8.17-8.18).

Discretisation: Taylor-Hood P2-P1 (inf-sup stable) on a (second-order) tetrahedral mesh, backward
Euler in time, and per time step a Picard (fixed-point) iteration on the convective velocity::

    rho/dt (u - u^n, v) + rho ((w . grad) u, v) + mu (grad u, grad v) - (p, div v) - (q, div u)
      + sum_i P_i (n, v)_{Gamma_i} + backflow = 0,            w = u^k - u_g

(ALE: ``u_g`` is the grid velocity of Eq. 8.10, zero for rigid walls; on a moving mesh
:class:`venosus.threed.mesh_motion.MeshMotion` moves the geometry, sets ``u_g`` and the wall velocity
``u_wall`` (a Dirichlet value, with lifting) and calls :meth:`NavierStokes.mesh_moved`). The natural condition on each end face is ``mu du/dn - p n = -P_i n``: a uniform
pressure P_i (Eq. 8.17). Backflow stabilisation ``beta rho/2 |w.n|_- (u, v)`` on outlet faces keeps
flow reversal stable.

Implicit lumped coupling. Every lumped block of :mod:`venosus.lumped` gives, for one backward-Euler
step, ``P_i = a_i + b_i Q_i`` exactly (:func:`venosus.lumped.linearise`), with ``Q_i`` the outward face
flow. ``ends(Q, P3) -> {face: (a, b)}`` supplies these coefficients every iteration from the latest
face flows ``Q*`` and mean pressures ``P*`` (Eq. 8.18: the characteristic impedance may depend on
``P*``, Eq. 8.25). The LU solvers close the coupling by Newton steps of the interface between linear
solves (:mod:`venosus.threed.lu_step`), the Krylov solver has the ends in its operator
(:mod:`venosus.threed.krylov_step`). A step has converged when the relative velocity update and the
relative interface residual ``P - (a + b Q)`` are below ``rtol`` (with extrapolated convection, where
the step is linear, the interface residual alone); otherwise :class:`~venosus.errors.ConvergenceError`.
Linear solvers: :mod:`venosus.threed.linsolve`; parameters: :mod:`venosus.threed.fluid_params`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc
from mpi4py import MPI  # noqa: F401 (with DOLFINx)
from petsc4py import PETSc

from venosus.errors import ConvergenceError, InputError
from venosus.threed import choices, components, linsolve, schur
from venosus.threed.end_operator import KrylovEnds
from venosus.threed.faces import FaceQuantities
from venosus.threed.fluid_params import FluidParams
from venosus.threed.krylov_step import OperatorIteration
from venosus.threed.lu_step import InterfaceIteration
from venosus.threed.split_matrix import SplitMatrix

__all__ = ["FluidParams", "NavierStokes", "flow_solver"]


def flow_solver(mesh, facet_tags, faces: dict[str, int], wall: int, params: FluidParams = FluidParams(),
                outlets: tuple[str, ...] = (), no_tangential: tuple[str, ...] = ()):
    """The flow solver ``params.solver`` names: :class:`NavierStokes`, or for ``projection`` the
    pressure-correction step (:class:`venosus.threed.projection.Projection`, its convection extrapolated
    whatever ``params.convection`` says); the same arguments and face quantities."""
    if params.solver == choices.PROJECTION:
        from venosus.threed.projection import Projection

        return Projection(mesh, facet_tags, faces, wall, replace(params, convection="extrapolated"),
                          outlets=outlets, no_tangential=no_tangential)
    return NavierStokes(mesh, facet_tags, faces, wall, params, outlets=outlets, no_tangential=no_tangential)


def _rho_dt(rho: float, alpha, k_dt):
    """``alpha rho / dt`` of the current time level, read from the constants (no reference to the solver:
    PETSc holds the Schur preconditioner that calls it)."""
    return lambda: rho * float(alpha.value) / float(k_dt.value)


class NavierStokes(FaceQuantities, InterfaceIteration, OperatorIteration):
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
        if params.solver == "auto":  # the solver for this many unknowns (choices.resolve)
            params = replace(params, solver=choices.resolve("auto", self.dofs, params.convection))
            self.params = params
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

        self.u_wall = fem.Function(self.V, name="wall_velocity")  # zero: rigid no-slip (moving wall: lifting)
        wall_dofs = fem.locate_dofs_topological((W.sub(0), self.V), fdim, facet_tags.find(wall))
        self.bcs = [fem.dirichletbc(self.u_wall, wall_dofs, W.sub(0))]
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
        # extrapolated and linearised convection: a linear step (one matrix), about the velocity
        # extrapolated from the last levels; linearised also takes Newton's (u . grad) w_ext
        self._linear_step = params.convection in choices.LINEAR_STEP
        self._w_ext = fem.Function(self.V)  # the extrapolated convecting velocity
        w = (self._w_ext if self._linear_step else self.u_k) - self.u_g
        linearised = params.convection == "linearised"
        newton = linearised or (params.newton and not self._linear_step)
        about = self._w_ext if linearised else self.u_k  # Newton's linearisation point
        # time levels: rho/dt (alpha u - u^h), backward Euler alpha = 1, u^h = u^n; BDF2 alpha = 3/2,
        # u^h = 2 u^n - u^{n-1}/2 (from the second step of a constant dt on)
        self._alpha = fem.Constant(mesh, 1.0)
        self._uh = fem.Function(self.V)
        F = (rho / self.k_dt * ufl.inner(self._alpha * u - self._uh, v) * dx
             + rho * ufl.inner(ufl.dot(ufl.grad(u), w), v) * dx
             + mu * ufl.inner(ufl.grad(u), ufl.grad(v)) * dx
             - p * ufl.div(v) * dx - q * ufl.div(u) * dx)
        if newton:  # + the linearised rest of (u . grad) u about u^k (linearised: about w_ext)
            F += rho * ufl.inner(ufl.dot(ufl.grad(about), u - about), v) * dx
        for k, t in faces.items():
            F += self.P[k] * ufl.inner(n, v) * ds(t)
        for k in outlets:
            wn = ufl.dot(w, n)
            F += params.beta * rho * 0.25 * (abs(wn) - wn) * ufl.inner(u, v) * ds(faces[k])
        self.a, self.L = fem.form(ufl.lhs(F)), fem.form(ufl.rhs(F))
        # the matrix as a constant part assembled once and the convective part every iteration
        a_var = rho * ufl.inner(ufl.dot(ufl.grad(u), w), v) * dx
        if newton:
            a_var += rho * ufl.inner(ufl.dot(ufl.grad(about), u), v) * dx
        for k in outlets:
            wn = ufl.dot(w, n)
            a_var += params.beta * rho * 0.25 * (abs(wn) - wn) * ufl.inner(u, v) * ds(faces[k])
        a_const = (mu * ufl.inner(ufl.grad(u), ufl.grad(v)) - p * ufl.div(v) - q * ufl.div(u)) * dx
        # without Newton's term no form couples two velocity components: the matrices leave those
        # (zero) entries out, and the Krylov split preconditions each component alone
        self._decoupled = not newton
        if self._decoupled:
            template = components.decoupled_matrix(W)
            create = (lambda _form: template.duplicate())
        else:
            create = petsc.create_matrix
        self._matrix = SplitMatrix(fem.form(a_var), fem.form(a_const), fem.form(rho * ufl.inner(u, v) * dx),
                                   self.a, self.bcs, create=create)
        if self._decoupled:
            template.destroy()
        self.A = self._matrix.A
        self.b = petsc.create_vector(W)
        # linearised convection: the velocity preconditioned by component blocks of the coupled matrix
        # (grid 2, case 2: 7 % more FGMRES iterations, 16 % less solve time and 14 % less memory than
        # one ILU(0) of the whole velocity block; docs/threed.md, "Extrapolated convection at the isthmus")
        self.ksp = linsolve.make_ksp(self.A, W, params.solver, params.ksp_rtol, params.ksp_max_it,
                                     params.compression, decoupled=self._decoupled,
                                     component_blocks=params.convection == "linearised")
        self._schur = None  # the krylov solver's Schur preconditioner
        if params.solver == "krylov":
            face_facets = np.concatenate([facet_tags.find(t) for t in faces.values()])
            p_faces = fem.locate_dofs_topological(self.Q, fdim, face_facets)
            self._schur = schur.SchurPreconditioner(
                params.schur, self.Q, self._p_map, W, p_faces, w, params.rho, params.mu,
                _rho_dt(params.rho, self._alpha, self.k_dt), params.quadrature_degree)
            linsolve.attach_schur(self.ksp.getPC(), self._schur)
        self._flux = {k: fem.form(ufl.dot(self.u_k, n) * ds(t)) for k, t in faces.items()}
        self._parea = {k: fem.form(self.p_k * ds(t)) for k, t in faces.items()}
        self._area_form = {k: fem.form(fem.Constant(mesh, 1.0) * ds(t)) for k, t in faces.items()}
        self._area = {k: self._assemble(f) for k, f in self._area_form.items()}
        # f_k . x = outward flow through face k of the mixed vector x; -f_k is the load of P_k = 1
        self._fvec, self._fvec_form = {}, {k: fem.form(ufl.inner(v, n) * ds(t)) for k, t in faces.items()}
        for k in faces:
            f = petsc.assemble_vector(self._fvec_form[k])
            f.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)
            self._fvec[k] = f
        self._y = {k: self.b.duplicate() for k in faces}
        # the Krylov solver takes the lumped ends into its operator (venosus.threed.end_operator)
        self._kends = KrylovEnds(self.ksp, self.A, self._fvec, self.bcs) if params.solver == "krylov" else None
        self._G = None
        self._steps_since_G = 0
        self._refactor = True  # lagged LU: factorise at the next iteration
        # the Dirichlet values are zero (rigid no-slip wall, zero tangential velocity), so the
        # right-hand side needs no lifting; a moving wall (ALE, FSI: nonzero ``u_wall``) must set this
        # to True (venosus.threed.mesh_motion.MeshMotion does)
        self.lifting = False
        self._lag = linsolve.LaggedLU(self.ksp, comm, params.lag_max_it) if params.solver in choices.LAGGED else None
        self.face_pressure = {k: 0.0 for k in faces}
        self._u_nm1 = self._P_nm1 = None  # previous level, for the extrapolated initial guess
        self._p_nm1 = None  # the previous level's pressure dofs, for the first solve's starting vector
        self._prediction = None  # the first solve's starting vector (mixed dofs), when predicted
        self.predicted_starts = 0  # steps whose first solve started from the prediction (_choose_start)
        self._dt_old = None
        self.t = 0.0
        self.last_iterations = 0
        self.linear_iterations = 0  # Krylov iterations of the last step (all solves)
        # solves that failed on a lagged factorisation (lagged LU) or on a preconditioner of an earlier
        # iteration's matrix (krylov, Newton convection) and were repeated on a new one
        self.refactorised_after_failure = 0
        self._krylov_stale = False  # krylov: the preconditioner is of an earlier matrix of the step
        #: accumulated wall time (s) of the matrix and vector assemblies, the linear solves, the
        #: factorisations (lagged LU, with its unit-pressure responses) and the lumped-end coupling
        self.timers = {"assembly": 0.0, "solve": 0.0, "factorisation": 0.0, "coupling": 0.0}

    @property
    def dofs(self) -> int:
        """Unknowns of the mixed velocity-pressure space (global)."""
        return self.W.dofmap.index_map.size_global * self.W.dofmap.index_map_bs

    @property
    def factorisations(self) -> int:
        """Factorisations of the lagged-LU solver so far (0 for the other solvers)."""
        return 0 if self._lag is None else self._lag.count

    def mesh_moved(self) -> None:
        """After a move of ``mesh.geometry.x`` (ALE): re-assemble what was assembled once on the old
        geometry -- the constant matrix parts (viscous, divergence, mass), the face areas and the face
        flux vectors; the Krylov solver's pressure Laplacian and mass at its next update. The forms
        assembled every iteration read the geometry anyway. Not updated: the face normals of
        ``no_tangential`` (end faces, which the mesh motion keeps fixed)."""
        t0 = time.perf_counter()
        self._matrix.reassemble_constant()
        if self._schur is not None:
            self._schur.mesh_moved()
        self._area = {k: self._assemble(f) for k, f in self._area_form.items()}
        for k, f in self._fvec.items():
            with f.localForm() as loc:
                loc.set(0)
            petsc.assemble_vector(f, self._fvec_form[k])
            f.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)
        if self._kends is not None:
            self._kends.op.set_vectors([self._fvec[k] for k in self.faces])
        self.timers["assembly"] += time.perf_counter() - t0

    # -- face quantities (Eq. 8.18) ------------------------------------------------------------
    def flow(self, name: str) -> float:
        """Outward flow through face ``name`` (m^3/s) of the latest iterate."""
        return self._assemble(self._flux[name])

    # -- one time step ------------------------------------------------------------------------
    def _assemble_matrix(self):
        t0 = time.perf_counter()
        self._matrix.assemble(float(self._alpha.value) / float(self.k_dt.value))
        self.timers["assembly"] += time.perf_counter() - t0

    def _linear_solve(self, rhs: PETSc.Vec, x: PETSc.Vec, what: str) -> None:
        t0 = time.perf_counter()
        lagged = (self._lag is not None and not self._lag.fresh) or (self._kends is not None and self._krylov_stale)
        guess = x.copy() if lagged else None
        self.ksp.solve(rhs, x)
        if guess is not None and self.ksp.getConvergedReason() <= 0:
            # a lagged factorisation, or a Krylov preconditioner of an earlier iteration's matrix, too far
            # from the current matrix: build it again, solve again
            self.linear_iterations += self.ksp.getIterationNumber()
            if self._lag is not None:
                self._factorise()
            else:
                self._rebuild_krylov_preconditioner()
            guess.copy(x)
            self.ksp.solve(rhs, x)
            self.refactorised_after_failure += 1
        if guess is not None:
            guess.destroy()
        its = linsolve.check(self.ksp, f"t = {self.t:.4f} s: {what} ({self.params.solver})")
        self.timers["solve"] += time.perf_counter() - t0
        self.linear_iterations += its
        if self._lag is not None and self._lag.solved(its, time.perf_counter() - t0):
            self._refactor = True

    def _solve_rhs(self) -> None:
        t0 = time.perf_counter()
        b = self.b
        with b.localForm() as loc:
            loc.set(0)
        petsc.assemble_vector(b, self.L)
        if self.lifting:
            petsc.apply_lifting(b, [self.a], bcs=[self.bcs])
        b.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)
        petsc.set_bc(b, self.bcs)
        self.timers["assembly"] += time.perf_counter() - t0
        self._choose_start(b)
        self._linear_solve(b, self.w_h.x.petsc_vec, "Navier-Stokes linear solve")

    def _choose_start(self, rhs: PETSc.Vec) -> None:
        """Before a step's first solve (``rhs`` assembled): start from the extrapolation of the last two
        levels (velocity and pressure) when the step predicted one and its residual ``|rhs - A x|``
        (the solver's operator, the ends' slopes in it) is below that of the last level's solution,
        which ``w_h`` holds (one operator product each; the first level may be a state that solves
        nothing, a fluid at rest under a load, and its extrapolation is then worse). The face laws stay
        linearised about what they were; only where the solver starts changes."""
        pred, self._prediction = self._prediction, None
        if pred is None:
            return
        op, x = self.ksp.getOperators()[0], self.w_h.x.petsc_vec
        r, last = rhs.duplicate(), self.w_h.x.array.copy()
        residual = []
        for start in (last, pred):
            self.w_h.x.array[:] = start
            op.mult(x, r)
            r.aypx(-1.0, rhs)
            residual.append(r.norm())
        r.destroy()
        if residual[1] < residual[0]:
            self.predicted_starts += 1
        else:
            self.w_h.x.array[:] = last

    def _split(self) -> None:
        self.w_h.x.scatter_forward()
        self.u_k.x.array[:] = self.w_h.x.array[self._v_map]
        self.p_k.x.array[:] = self.w_h.x.array[self._p_map]

    def step(self, ends: Callable[[dict, dict], dict], dt: float | None = None, guess=None) -> int:
        """Advance one time step. ``ends(Q, P3) -> {face: (a, b)}`` gives, for the outward face flows
        ``Q*`` (m^3/s) and mean face pressures ``P*`` (Pa) of the latest iterate, the coefficients of
        the face pressure at the new time level, ``P = a + b Q`` (a prescribed pressure has b = 0).
        ``guess``: ``(u, P)``, the velocity dofs and face pressures to start the iteration from instead
        of the extrapolation of the last two levels (a coupled step's previous solve of the same step).
        Returns the number of nonlinear iterations."""
        prm = self.params
        if dt is not None:
            self.k_dt.value = dt
        names = list(self.faces)
        krylov = prm.solver == "krylov"
        dt_now = float(self.k_dt.value)
        bdf2 = prm.scheme == "bdf2" and self._u_nm1 is not None and self._dt_old == dt_now
        self._alpha.value = 1.5 if bdf2 else 1.0
        un = self.u_n.x.array
        self._uh.x.array[:] = 2.0 * un - 0.5 * self._u_nm1 if bdf2 else un
        # initial guess: linear extrapolation from the last two levels (u^n alone on the first step)
        P = np.array([self.face_pressure[k] for k in names], dtype=float)
        if self._u_nm1 is None:
            self.u_k.x.array[:] = un
        else:
            ratio = dt_now / self._dt_old
            self.u_k.x.array[:] = un + ratio * (un - self._u_nm1)
            P = P + ratio * (P - self._P_nm1)
        # extrapolated convection: w = u^n with backward Euler (the semi-implicit Euler scheme; its linear
        # extrapolation failed on the bifurcation at t = 0.47 s), the linear extrapolation with BDF2
        self._w_ext.x.array[:] = self.u_k.x.array if bdf2 else un
        p_n = self.p_k.x.array.copy()
        self._prediction = None
        if guess is not None:
            self.u_k.x.array[:] = guess[0]
            P = np.asarray(guess[1], dtype=float).copy()
        elif self._u_nm1 is not None and self._p_nm1 is not None:
            # the first linear solve starts from the extrapolated velocity and pressure, not from the last
            # level (its residual O(dt^2) instead of O(dt): fewer Krylov iterations to the same tolerance)
            self._prediction = self.w_h.x.array.copy()
            self._prediction[self._v_map] = self.u_k.x.array
            self._prediction[self._p_map] = p_n + ratio * (p_n - self._p_nm1)
        self.linear_iterations = 0
        if krylov:  # linearised about the solution w_h holds (the last level's): its own face pressures
            it, P = self._iterate_in_operator(ends, names, np.array([self.face_pressure[k] for k in names]), P)
        else:
            it, P = self._iterate_interface(ends, names, P)
        self._u_nm1 = self.u_n.x.array.copy()
        self._p_nm1 = p_n
        self._dt_old = dt_now
        self._P_nm1 = np.array([self.face_pressure[k] for k in names], dtype=float)
        self.face_pressure = dict(zip(names, P.tolist()))
        self._steps_since_G += 1
        self.u_n.x.array[:] = self.u_k.x.array
        self.t += float(self.k_dt.value)
        self.last_iterations = it
        return it

    def _check_finite(self, res_u: float, res_c: float, it: int) -> None:
        if not (np.isfinite(res_u) and np.isfinite(res_c)):
            raise ConvergenceError(f"t = {self.t:.4f} s: non-finite iterate", iterations=it, residual=float("nan"))

    def _not_converged(self, res_u: float, res_c: float) -> ConvergenceError:
        prm = self.params
        return ConvergenceError(
            f"t = {self.t:.4f} s: nonlinear iteration did not converge in {prm.max_iter} iterations "
            f"(velocity update {res_u:.2e}, interface residual {res_c:.2e}, tol {prm.rtol:.0e})",
            iterations=prm.max_iter, residual=max(res_u, res_c))

