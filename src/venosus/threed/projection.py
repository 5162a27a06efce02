"""A pressure-correction (projection) step for the rigid CFD, with the lumped ends implicit in its
pressure step (``--solver projection``).

The incremental pressure-correction scheme (Goda 1979, van Kan 1986; the scheme of Oasis), on the P2-P1
spaces and with the ends of :mod:`venosus.threed.fluid`, in three steps per time step (``alpha`` and
``u^h`` of the time scheme: backward Euler 1 and ``u^n``, BDF2 3/2 and ``2 u^n - u^{n-1}/2``; the
convecting velocity ``w`` extrapolated as in ``--convection extrapolated``):

1. tentative velocity: ``rho/dt (alpha u* - u^h, v) + rho ((w . grad) u*, v) + mu (grad u*, grad v) -
   (p^n, div v) + sum_i P_i^n (n, v)_Gamma_i + backflow = 0``, no-slip on the wall. No term couples
   the velocity components, so this is one scalar P2 matrix (two where ``no_tangential`` faces give
   some components more Dirichlet rows), solved three times (BiCGStab, block-Jacobi ILU(0));
2. pressure: ``(grad phi, grad q) = -(alpha rho/dt) (div u*, q)``, ``phi`` the pressure increment, with
   ``phi = Delta P_i`` (uniform) on each end face ``Gamma_i`` (CG, GAMG; the matrix is constant);
3. correction: ``(u, v) = (u*, v) - dt/(alpha rho) (grad phi, v)`` (CG, ILU(0); constant matrix),
   ``p^{n+1} = p^n + phi``.

The ends are implicit in the step (:mod:`venosus.threed.projection_ends`): no explicit lag of the
ends, what makes fractional steps with compliant 0D ends unstable where the coupling is explicit.

Rigid meshes only (no ALE). A splitting error of order ``dt`` (backward Euler) remains, and the
pressure's boundary layer of the incremental scheme; both are measured in docs/threed.md, Flow solvers.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from mpi4py import MPI  # before dolfinx
import ufl
from dolfinx import fem
from dolfinx.fem import petsc
from petsc4py import PETSc

from venosus.errors import InputError
from venosus.threed import linsolve
from venosus.threed.faces import FaceQuantities
from venosus.threed.fluid_params import FluidParams
from venosus.threed.projection_ends import HarmonicEnds
from venosus.threed.split_matrix import SplitMatrix


def _ksp(A, prefix: str, kind: str, rtol: float, max_it: int) -> PETSc.KSP:
    """BiCGStab + block-Jacobi ILU(0) (``momentum``; GMRES(30) stalled on the pipe at dt 0.05 s), CG + GAMG (``poisson``), CG + block-Jacobi ILU(0)
    (``mass``), under ``venosus_ipcs_<prefix>_`` (the options database wins)."""
    ksp = PETSc.KSP().create(A.getComm())
    ksp.setOperators(A)
    ksp.setOptionsPrefix(f"venosus_ipcs_{prefix}_")
    ksp.setType("bcgs" if kind == "momentum" else "cg")
    ksp.getPC().setType("gamg" if kind == "poisson" else "bjacobi")
    ksp.setTolerances(rtol=rtol, atol=1e-300, max_it=max_it)
    ksp.setInitialGuessNonzero(True)
    ksp.setFromOptions()
    return ksp


class Projection(HarmonicEnds, FaceQuantities):
    """The flow of :class:`venosus.threed.fluid.NavierStokes` (same arguments, same face quantities and
    ``step``) by pressure correction (see the module docstring)."""

    def __init__(self, mesh, facet_tags, faces: dict[str, int], wall: int, params: FluidParams = FluidParams(),
                 outlets: tuple[str, ...] = (), no_tangential: tuple[str, ...] = ()):
        self.mesh, self.params, self.faces = mesh, params, dict(faces)
        gdim, fdim = mesh.geometry.dim, mesh.topology.dim - 1
        mesh.topology.create_connectivity(fdim, mesh.topology.dim)
        self.V = fem.functionspace(mesh, ("Lagrange", 2, (gdim,)))
        self.S = fem.functionspace(mesh, ("Lagrange", 2))
        self.Q = fem.functionspace(mesh, ("Lagrange", 1))
        if not np.array_equal(self.V.dofmap.list, self.S.dofmap.list):
            raise InputError("projection solver: the vector and scalar P2 spaces number their nodes differently")
        qd = {"quadrature_degree": params.quadrature_degree}
        dx = ufl.Measure("dx", domain=mesh, metadata=qd)
        self.ds = ds = ufl.Measure("ds", domain=mesh, subdomain_data=facet_tags, metadata=qd)
        n = ufl.FacetNormal(mesh)
        self.u_n, self.u_s = fem.Function(self.V, name="velocity"), fem.Function(self.V)
        self.p_k, self.phi = fem.Function(self.Q, name="pressure"), fem.Function(self.Q)
        self._uh, self._w = fem.Function(self.V), fem.Function(self.V)
        self.P = {k: fem.Constant(mesh, 0.0) for k in faces}
        self.k_dt, self._alpha = fem.Constant(mesh, params.dt), fem.Constant(mesh, 1.0)
        self._corr = fem.Constant(mesh, 1.0)  # dt / (alpha rho) of the correction
        rho, mu = params.rho, params.mu

        # Dirichlet rows of each velocity component: the wall, and no_tangential faces' tangential parts
        n_own = self.S.dofmap.index_map.size_local
        wall_dofs = fem.locate_dofs_topological(self.S, fdim, facet_tags.find(wall))
        rows = [set(wall_dofs.tolist()) for _ in range(gdim)]
        for name in no_tangential:
            normal = self._face_normal(faces[name], n)
            axis = int(np.argmax(np.abs(normal)))
            if abs(abs(normal[axis]) - 1) > 1e-6:
                raise InputError(f"face {name} is not normal to a coordinate axis")
            dofs = fem.locate_dofs_topological(self.S, fdim, facet_tags.find(faces[name]))
            for c in range(gdim):
                if c != axis:
                    rows[c] |= set(dofs.tolist())
        self._rows = [np.array(sorted(r), dtype=np.int32) for r in rows]
        keys = sorted({tuple(r.tolist()) for r in self._rows})
        self._group = [keys.index(tuple(r.tolist())) for r in self._rows]  # component -> matrix group
        start = self.S.dofmap.index_map.local_range[0]
        extra = [np.setdiff1d(np.array(k, dtype=np.int64), wall_dofs) for k in keys]
        self._extra = [(e[e < n_own] + start).astype(PETSc.IntType) for e in extra]
        self._zero_rows = [r[r < n_own] for r in self._rows]  # owned rows whose value is 0 (rigid walls)
        bc_wall = fem.dirichletbc(fem.Function(self.S), wall_dofs)

        # 1. the tentative velocity's scalar matrix, a constant part once and the convection every step
        u, v = ufl.TrialFunction(self.S), ufl.TestFunction(self.S)
        w = self._w
        a_var = rho * ufl.dot(w, ufl.grad(u)) * v * dx
        for k in outlets:
            wn = ufl.dot(w, n)
            a_var += params.beta * rho * 0.25 * (abs(wn) - wn) * u * v * ds(faces[k])
        a_const = mu * ufl.inner(ufl.grad(u), ufl.grad(v)) * dx
        self._mom = SplitMatrix(fem.form(a_var), fem.form(a_const), fem.form(rho * u * v * dx),
                                fem.form(a_var + a_const), [bc_wall])
        # a group with Dirichlet rows beyond the wall's (on any rank) gets its own copy of the matrix
        self._own_copy = [mesh.comm.allreduce(len(e), op=MPI.SUM) > 0 for e in self._extra]
        self._A, self._kmom = None, None  # made at the first assembly
        uV, vV = ufl.TrialFunction(self.V), ufl.TestFunction(self.V)
        self._p_star = fem.Function(self.Q)  # the tentative step's pressure (extrapolated, step())
        L1 = (rho / self.k_dt * ufl.inner(self._uh, vV) + self._p_star * ufl.div(vV)) * dx
        for k, t in faces.items():
            L1 -= self.P[k] * ufl.inner(n, vV) * ds(t)
        self._L1 = fem.form(L1)
        # 2. the pressure increment: the Laplacian with every end face's dofs as Dirichlet rows
        p, q = ufl.TrialFunction(self.Q), ufl.TestFunction(self.Q)
        face_facets = {k: facet_tags.find(t) for k, t in faces.items()}
        self._pdofs = {k: fem.locate_dofs_topological(self.Q, fdim, f) for k, f in face_facets.items()}
        self._pbc_value = {k: fem.Function(self.Q) for k in faces}
        self._pbcs = [fem.dirichletbc(self._pbc_value[k], self._pdofs[k]) for k in faces]
        self._a2 = fem.form(ufl.inner(ufl.grad(p), ufl.grad(q)) * dx)
        self._K = petsc.assemble_matrix(self._a2, bcs=self._pbcs)
        self._K.assemble()
        self._L2 = fem.form(-(self._alpha * rho / self.k_dt) * ufl.div(self.u_s) * q * dx)
        # 3. the correction: scalar mass matrices with each group's Dirichlet rows
        m_form = fem.form(u * v * dx)
        self._M = []
        for ex, own in zip(self._extra, self._own_copy):
            M = petsc.assemble_matrix(m_form, bcs=[bc_wall])
            M.assemble()
            if own:
                M.zeroRowsColumns(ex, diag=1.0)  # symmetric, for CG (the values there are zero)
            self._M.append(M)
        self._L3 = fem.form(ufl.inner(self.u_s, vV) * dx - self._corr * ufl.inner(ufl.grad(self.phi), vV) * dx)

        rt, mi = params.ksp_rtol, params.ksp_max_it
        self._kp = _ksp(self._K, "pressure", "poisson", rt, mi)
        self._kmass = [_ksp(M, "mass", "mass", rt, mi) for M in self._M]
        self._bS = [petsc.create_vector(self.S) for _ in range(2)]  # right-hand side, solution
        self._bV = petsc.create_vector(self.V)
        self._bQ = petsc.create_vector(self.Q)

        self._flux = {k: fem.form(ufl.dot(self.u_n, n) * ds(t)) for k, t in faces.items()}
        self._parea = {k: fem.form(self.p_k * ds(t)) for k, t in faces.items()}
        self._area = {k: self._assemble(fem.form(fem.Constant(mesh, 1.0) * ds(t))) for k, t in faces.items()}
        self._Q = None  # the weak face flows of the last step (flow())
        self.timers = {"assembly": 0.0, "solve": 0.0, "factorisation": 0.0, "coupling": 0.0}
        self.face_pressure = {k: 0.0 for k in faces}
        self.t, self.last_iterations, self.linear_iterations = 0.0, 0, 0
        self.factorisations = self.refactorised_after_failure = self.predicted_starts = 0
        self._u_nm1, self._dt_old = None, None
        self._phi0, self._u0 = fem.Function(self.Q), fem.Function(self.V)
        self._harmonic_basis()

    # -- face quantities (Eq. 8.18), as NavierStokes -------------------------------------------
    @property
    def dofs(self) -> int:
        """Velocity and pressure unknowns (global), as the mixed space would count them."""
        return (self.V.dofmap.index_map.size_global * self.V.dofmap.index_map_bs
                + self.Q.dofmap.index_map.size_global)

    def flow(self, name: str) -> float:
        """Outward flow through face ``name`` (m^3/s) of the last step: the weak flow ``(u* - dt/(alpha
        rho) grad phi, grad psi_k)`` of the face's harmonic function, which the pressure step's
        divergence condition makes exact for the three faces together (their sum is zero: the psi_k sum
        to one); the face integral of the corrected velocity, whose wall values the L2 correction sets
        to zero, is not (measured on grid 1 of the bifurcation: 7 % of the inflow in the first step, and
        with the ramp's stiff ends that imbalance grew by 1.5 a step). Before a step: the face integral."""
        if self._Q is not None:
            return self._Q[name]
        return self._assemble(self._flux[name])

    def mesh_moved(self) -> None:
        raise InputError("the projection solver is for rigid meshes (no ALE): use --solver lagged or krylov")

    # -- the three steps -----------------------------------------------------------------------
    def _vector(self, form, vec, bcs_form=None, bcs=()):
        """``vec`` = the assembled ``form`` (``None``: zero), lifted by and set to the values of ``bcs``."""
        with vec.localForm() as loc:
            loc.set(0.0)
        if form is not None:
            petsc.assemble_vector(vec, form)
        if bcs:
            petsc.apply_lifting(vec, [bcs_form], bcs=[list(bcs)])
        vec.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)
        if bcs:
            petsc.set_bc(vec, list(bcs))

    def _solve(self, ksp, b, x, what: str) -> None:
        t0 = time.perf_counter()
        ksp.solve(b, x)
        self.linear_iterations += linsolve.check(ksp, f"t = {self.t:.4f} s: {what} (projection)")
        self.timers["solve"] += time.perf_counter() - t0

    def _componentwise(self, ksps, target: fem.Function, start: fem.Function, what: str) -> None:
        """Solve each velocity component's scalar system with ``self._bV`` as right-hand side (its
        Dirichlet rows zeroed), from ``start``'s component, into ``target``."""
        b, x = self._bS
        gdim = self.mesh.geometry.dim
        for c in range(gdim):
            b.array[:] = self._bV.array[c::gdim]
            b.array[self._zero_rows[c]] = 0.0
            x.array[:] = start.x.petsc_vec.array[c::gdim]
            self._solve(ksps[self._group[c]], b, x, f"{what}, component {c}")
            target.x.petsc_vec.array[c::gdim] = x.array
        target.x.scatter_forward()

    def _pressure(self, target: fem.Function, values: dict[str, float], rhs: bool) -> None:
        """``target`` = the Laplace/Poisson solve with ``values`` on the faces (the right-hand side of
        step 2 when ``rhs``, zero otherwise)."""
        for k, f in self._pbc_value.items():
            f.x.array[:] = values[k]
        t0 = time.perf_counter()
        self._vector(self._L2 if rhs else None, self._bQ, self._a2, self._pbcs)
        self.timers["assembly"] += time.perf_counter() - t0
        self._solve(self._kp, self._bQ, target.x.petsc_vec, "pressure Poisson solve")
        target.x.scatter_forward()

    def _correct(self, target: fem.Function, phi: fem.Function, factor: float, from_tentative: bool) -> None:
        """``target`` = (u* when ``from_tentative``, else 0) - ``factor`` grad ``phi`` in L2."""
        saved = self.u_s.x.array.copy()
        if not from_tentative:
            self.u_s.x.array[:] = 0.0
        self.phi.x.array[:] = phi.x.array
        self._corr.value = factor
        t0 = time.perf_counter()
        self._vector(self._L3, self._bV)
        self.timers["assembly"] += time.perf_counter() - t0
        self._componentwise(self._kmass, target, target, "velocity correction")
        self.u_s.x.array[:] = saved

    def step(self, ends: Callable[[dict, dict], dict], dt: float | None = None, guess=None) -> int:
        """Advance one time step; ``ends`` as :meth:`venosus.threed.fluid.NavierStokes.step`
        (``guess`` is not used: the step has no outer iteration to start). Returns the iterations of the
        face laws' small system (2 when they do not depend on the face pressure)."""
        prm = self.params
        if dt is not None:
            self.k_dt.value = dt
        dt_now, names = float(self.k_dt.value), list(self.faces)
        bdf2 = prm.scheme == "bdf2" and self._u_nm1 is not None and self._dt_old == dt_now
        alpha = 1.5 if bdf2 else 1.0
        self._alpha.value = alpha
        un = self.u_n.x.array
        self._uh.x.array[:] = 2.0 * un - 0.5 * self._u_nm1 if bdf2 else un
        self._w.x.array[:] = 2.0 * un - self._u_nm1 if bdf2 else un
        # the tentative step's pressure: the last level's (extrapolated from the last two, the scheme was
        # unstable on the tube's steady march at dt 0.05 s, as the literature warns)
        P_star = np.array([self.face_pressure[k] for k in names])
        self._p_star.x.array[:] = self.p_k.x.array
        for k, value in zip(names, P_star):
            self.P[k].value = value
        self.linear_iterations = 0
        # 1. tentative velocity
        t0 = time.perf_counter()
        A = self._mom.assemble(alpha / dt_now)
        if self._A is None:
            self._A = [A.duplicate(copy=True) if own else A for own in self._own_copy]
            self._kmom = [_ksp(Ag, "momentum", "momentum", prm.ksp_rtol, prm.ksp_max_it) for Ag in self._A]
        for Ag, ex, own in zip(self._A, self._extra, self._own_copy):
            if own:
                A.copy(Ag, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
                Ag.zeroRows(ex, diag=1.0)
        self._vector(self._L1, self._bV)
        self.timers["assembly"] += time.perf_counter() - t0
        self._componentwise(self._kmom, self.u_s, self.u_n, "tentative velocity")
        # 2.-3. pressure increment and correction with the face increments zero: phi_0, u_0
        factor = dt_now / (alpha * prm.rho)
        phi0, u0 = self._phi0, self._u0  # the last step's: the solves' starting vectors
        self._pressure(phi0, {k: 0.0 for k in names}, rhs=True)
        self._correct(u0, phi0, factor, from_tentative=True)
        # the face laws and the face increments
        t0 = time.perf_counter()
        dP, it = self._close_ends(ends, names, phi0, factor, P_star)
        self.timers["coupling"] += time.perf_counter() - t0
        self._u_nm1, self._dt_old = un.copy(), dt_now
        self.u_n.x.array[:] = u0.x.array
        self.p_k.x.array[:] = self._p_star.x.array + phi0.x.array
        for j in range(len(names)):
            self.u_n.x.array[:] += factor * dP[j] * self._du[j].x.array
            self.p_k.x.array[:] += dP[j] * self._psi[j].x.array
        self.face_pressure = {k: float(P_star[j] + dP[j]) for j, k in enumerate(names)}
        self.t += dt_now
        self.last_iterations = it
        return it
