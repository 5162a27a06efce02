"""Incremental pressure correction (a fractional-step scheme) with implicitly coupled lumped ends.

The scalable path of the 3D flow (``solver="projection"``): per time step three small, well-behaved
linear problems instead of one saddle-point system, each with an iterative solver whose cost and
memory grow about linearly with the grid (no factorisation). Taylor-Hood P2-P1 as in
:mod:`venosus.threed.fluid`; time levels by backward Euler or BDF2 (``FluidParams.scheme``), with
``alpha`` 1 or 3/2 and ``u^h = u^n`` or ``2 u^n - u^{n-1}/2``:

1. **Tentative velocity** u* (each component on its own: the same scalar P2 matrix, Oasis' saving),
   with the convecting velocity extrapolated from the last two levels,
   ``w = u^n + (dt/dt_old)(u^n - u^{n-1}) - u_g`` (linear: no nonlinear iteration), the last pressure
   ``p^n`` and the last face pressures ``P^n`` in the traction condition of Eq. 8.17::

       rho/dt (alpha u* - u^h, v) + rho ((w . grad) u*, v) + mu (grad u*, grad v)
           - (p^n, div v) + sum_i P_i^n (n, v)_i + backflow = 0

   GMRES with block-Jacobi ILU(0); the constant mass and viscous matrices are assembled once, the
   convection (and backflow) part every step.
2. **Pressure increment** phi = p^{n+1} - p^n: ``(grad phi, grad q) = -rho alpha/dt (div u*, q)``, with
   ``phi = P_i^{n+1} - P_i^n`` on each pressure face; conjugate gradients with smoothed-aggregation
   multigrid (PETSc GAMG) on the constant P1 Laplacian.
3. **Velocity correction** ``(u^{n+1}, v) = (u* - dt/(rho alpha) grad phi, v)`` (no-slip rows kept):
   conjugate gradients with Jacobi on the constant P2 mass matrix.

**Implicit lumped ends.** Steps 2-3 are linear in the new face pressures ``P^{n+1}``, so the face
flows are ``Q = Q0 + G (P^{n+1} - P^n)``, where ``Q0`` comes from the increment with ``phi = 0`` on the
faces and ``G_ji`` is the flow through face j of the correction by the harmonic ``phi_i`` (1 on face
i, 0 on the others). ``G`` depends only on the mesh and ``dt/alpha``: it is computed once (three
Laplace and nine mass solves) and scaled. The face pressures then solve the small nonlinear problem
``P = a(P*) + b(P*) Q(P)`` of the lumped blocks by Newton (:func:`venosus.threed.interface_solve.solve`,
to ``FluidParams.rtol``) every step: the coupling is exactly as implicit as the monolithic solver's.

Every linear solve checks its converged reason (:func:`venosus.threed.linsolve.check`). The options
prefixes are ``pc_u_`` (velocity), ``pc_p_`` (pressure) and ``pc_m_`` (mass): any PETSc option can
override them. The splitting error is first order in time for the pressure near open faces (the
standard incremental form); measured in docs/threed.md against Womersley flow.
"""

from __future__ import annotations

import time

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc
from mpi4py import MPI
from petsc4py import PETSc

from venosus.errors import InputError
from venosus.threed import interface_solve, linsolve


def _ksp(A: PETSc.Mat, prefix: str, kind: str, rtol: float, max_it: int) -> PETSc.KSP:
    ksp = PETSc.KSP().create(A.getComm())
    ksp.setOperators(A)
    ksp.setOptionsPrefix(prefix)
    ksp.setTolerances(rtol=rtol, atol=1e-50, max_it=max_it)
    ksp.setInitialGuessNonzero(True)
    pc = ksp.getPC()
    if kind == "velocity":
        ksp.setType("gmres")
        ksp.setGMRESRestart(100)
        pc.setType("bjacobi")
    elif kind == "pressure":
        ksp.setType("cg")
        pc.setType("gamg")
    else:
        ksp.setType("cg")
        pc.setType("jacobi")
    ksp.setFromOptions()
    return ksp


class PressureCorrection:
    """The fractional-step counterpart of :class:`venosus.threed.fluid.NavierStokes`, with the same
    public surface (``step``, ``flow``, ``mean_pressure``, ``area``, ``u_n``, ``p_k``, ``t``,
    ``face_pressure``, iteration counts, ``timers``), so :mod:`venosus.threed.cfd` runs either."""

    def __init__(self, mesh, facet_tags, faces: dict[str, int], wall: int, params,
                 outlets: tuple[str, ...] = (), no_tangential: tuple[str, ...] = ()):
        import basix.ufl

        if not faces:
            raise InputError("projection solver: at least one pressure face is needed (the pressure level)")
        self.mesh, self.params, self.faces = mesh, params, dict(faces)
        comm, gdim, fdim = mesh.comm, mesh.geometry.dim, mesh.topology.dim - 1
        mesh.topology.create_connectivity(fdim, mesh.topology.dim)
        self.V = fem.functionspace(mesh, basix.ufl.element("Lagrange", mesh.basix_cell(), 2, shape=(gdim,)))
        self.S = fem.functionspace(mesh, ("Lagrange", 2))
        self.Q = fem.functionspace(mesh, ("Lagrange", 1))
        self._maps = [self.V.sub(c).collapse()[1] for c in range(gdim)]
        qd = {"quadrature_degree": params.quadrature_degree}
        dx = ufl.Measure("dx", domain=mesh, metadata=qd)
        ds = ufl.Measure("ds", domain=mesh, subdomain_data=facet_tags, metadata=qd)
        self.ds, n = ds, ufl.FacetNormal(mesh)
        rho, mu = params.rho, params.mu

        self.u_n = fem.Function(self.V, name="velocity")
        self.u_g = fem.Function(self.V, name="grid_velocity")  # ALE grid velocity (Eq. 8.10)
        self.p_k = fem.Function(self.Q, name="pressure")
        self._w = fem.Function(self.V)       # convecting velocity (extrapolated) minus grid velocity
        self._uh = fem.Function(self.V)      # u^h of the time scheme
        self._us = [fem.Function(self.S) for _ in range(gdim)]  # tentative / corrected components
        self._phi = fem.Function(self.Q)
        self.k_dt = fem.Constant(mesh, params.dt)
        self._alpha = fem.Constant(mesh, 1.0)
        self.P = {k: fem.Constant(mesh, PETSc.ScalarType(0.0)) for k in faces}

        # Dirichlet rows per component: the wall, plus the tangential components on no_tangential faces
        S_imap = self.S.dofmap.index_map
        wall_dofs = fem.locate_dofs_topological(self.S, fdim, facet_tags.find(wall))
        comp_dofs = [[wall_dofs] for _ in range(gdim)]
        for name in no_tangential:
            nrm = self._face_normal(faces[name], n)
            axis = int(np.argmax(np.abs(nrm)))
            if abs(abs(nrm[axis]) - 1) > 1e-6:
                raise InputError(f"face {name} is not normal to a coordinate axis")
            dofs = fem.locate_dofs_topological(self.S, fdim, facet_tags.find(faces[name]))
            for c in range(gdim):
                if c != axis:
                    comp_dofs[c].append(dofs)
        groups: dict[bytes, list[int]] = {}
        self._bc_local = []
        for c in range(gdim):
            d = np.unique(np.concatenate(comp_dofs[c])).astype(np.int32)
            self._bc_local.append(d)
            groups.setdefault(d.tobytes(), []).append(c)
        zero = fem.Function(self.S)

        u, v = ufl.TrialFunction(self.S), ufl.TestFunction(self.S)
        wv = self._w
        a_const = rho * u * v * dx, mu * ufl.inner(ufl.grad(u), ufl.grad(v)) * dx
        a_var = rho * ufl.dot(wv, ufl.grad(u)) * v * dx
        for k in outlets:
            wn = ufl.dot(wv, n)
            a_var += params.beta * rho * 0.25 * (abs(wn) - wn) * u * v * ds(faces[k])
        self._a_var = fem.form(a_var)
        self._a_mass, self._a_visc = (fem.form(f) for f in a_const)
        self._L_u = []
        for c in range(gdim):
            L = rho / self.k_dt * self._uh[c] * v * dx + self.p_k * v.dx(c) * dx
            for k, t in faces.items():
                L -= self.P[k] * n[c] * v * ds(t)
            self._L_u.append(fem.form(L))
        # every velocity matrix shares the convection form's sparsity, so sums are value-only (AXPY)
        self._Mass, self._Visc = petsc.create_matrix(self._a_var), petsc.create_matrix(self._a_var)
        for mat, form in ((self._Mass, self._a_mass), (self._Visc, self._a_visc)):
            petsc.assemble_matrix(mat, form)
            mat.assemble()
        self._Avar = petsc.create_matrix(self._a_var)
        # one matrix, BC set, velocity KSP and mass KSP per group of components with equal rows
        self._groups = []
        for key, comps in groups.items():
            d = self._bc_local[comps[0]]
            bc = fem.dirichletbc(zero, d)
            owned = d[d < S_imap.size_local].astype(PETSc.IntType) + S_imap.local_range[0]
            rows = PETSc.IS().createGeneral(owned, comm=comm)
            A = self._Visc.duplicate(copy=False)  # the full sparsity, assembled
            A.setOption(PETSc.Mat.Option.KEEP_NONZERO_PATTERN, True)  # zeroRows keeps the sparsity
            M = petsc.assemble_matrix(self._a_mass, bcs=[bc])
            M.assemble()
            g = {"comps": comps, "bc": bc, "rows": rows, "A": A, "M": M,
                 "ksp_u": _ksp(A, "pc_u_", "velocity", params.ksp_rtol, params.ksp_max_it),
                 "ksp_m": _ksp(M, "pc_m_", "mass", params.ksp_rtol, params.ksp_max_it)}
            self._groups.append(g)
        self._group_of = {c: g for g in self._groups for c in g["comps"]}

        # pressure increment: Laplacian with phi given on the pressure faces
        p, q = ufl.TrialFunction(self.Q), ufl.TestFunction(self.Q)
        face_facets = {k: facet_tags.find(t) for k, t in faces.items()}
        self._p_face_dofs = {k: fem.locate_dofs_topological(self.Q, fdim, f) for k, f in face_facets.items()}
        all_face = np.unique(np.concatenate(list(self._p_face_dofs.values()))).astype(np.int32)
        self._phi_bc_fun = fem.Function(self.Q)
        self._phi_bc = fem.dirichletbc(self._phi_bc_fun, all_face)
        self._Kp = petsc.assemble_matrix(fem.form(ufl.inner(ufl.grad(p), ufl.grad(q)) * dx), bcs=[self._phi_bc])
        self._Kp.assemble()
        self._ksp_p = _ksp(self._Kp, "pc_p_", "pressure", params.ksp_rtol, params.ksp_max_it)
        self._a_p = fem.form(ufl.inner(ufl.grad(p), ufl.grad(q)) * dx)
        self._L_p = fem.form(-rho * self._alpha / self.k_dt * ufl.div(self._us_vector()) * q * dx)
        self._L_corr = [fem.form(rho * self._phi.dx(c) * v * dx) for c in range(gdim)]

        self._flux_vec = {}  # f_{k,c} . u_c = outward flow through face k
        for k, t in faces.items():
            self._flux_vec[k] = []
            for c in range(gdim):
                f = petsc.assemble_vector(fem.form(n[c] * v * ds(t)))
                f.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)
                self._flux_vec[k].append(f)
        self._flux = {k: fem.form(ufl.dot(self.u_n, n) * ds(t)) for k, t in faces.items()}
        self._parea = {k: fem.form(self.p_k * ds(t)) for k, t in faces.items()}
        self._area = {k: self._assemble(fem.form(fem.Constant(mesh, 1.0) * ds(t))) for k, t in faces.items()}
        self._b_u = petsc.create_vector(self.S)
        self._b_p = petsc.create_vector(self.Q)
        self._unit = None  # per face: (phi_k, [du_k,c]) for dt/(rho alpha) = 1, and G for it
        self._u_nm1 = None
        self._dt_old = None
        self.face_pressure = {k: 0.0 for k in faces}
        self.lifting = False  # a moving wall (nonzero Dirichlet values) is not supported yet
        self.t = 0.0
        self.last_iterations = 0
        self.linear_iterations = 0
        self.coupling_iterations = 0
        self.timers = {"assembly": 0.0, "solve": 0.0, "coupling": 0.0}

    # -- facts shared with NavierStokes -------------------------------------------------------
    factorisations = 0

    @property
    def dofs(self) -> int:
        """Velocity and pressure unknowns (global), as the Taylor-Hood mixed space counts them."""
        return (self.V.dofmap.index_map.size_global * self.V.dofmap.index_map_bs
                + self.Q.dofmap.index_map.size_global)

    def _assemble(self, form) -> float:
        return self.mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)

    def _face_normal(self, tag, n):
        return np.array([self._assemble(fem.form(n[i] * self.ds(tag))) for i in range(3)]) / \
            self._assemble(fem.form(fem.Constant(self.mesh, 1.0) * self.ds(tag)))

    def _us_vector(self):
        return ufl.as_vector([self._us[c] for c in range(len(self._us))])

    def area(self, name: str) -> float:
        return self._area[name]

    def flow(self, name: str) -> float:
        return self._assemble(self._flux[name])

    def mean_pressure(self, name: str) -> float:
        return self._assemble(self._parea[name]) / self._area[name]

    # -- the three linear problems --------------------------------------------------------------
    def _solve(self, ksp, b, x, what):
        t0 = time.perf_counter()
        ksp.solve(b, x)
        self.linear_iterations += linsolve.check(ksp, f"t = {self.t:.4f} s: {what} (projection)")
        self.timers["solve"] += time.perf_counter() - t0

    def _rhs(self, b, form, bcs):
        with b.localForm() as loc:
            loc.set(0)
        petsc.assemble_vector(b, form)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)
        petsc.set_bc(b, bcs)

    def _increment(self, phi_face: dict | None):
        """phi from the current u* (or, ``phi_face`` given, the harmonic phi with those face values and
        no u* source) into self._phi."""
        t0 = time.perf_counter()
        self._phi_bc_fun.x.array[:] = 0.0
        if phi_face is None:
            self._rhs(self._b_p, self._L_p, [self._phi_bc])
        else:
            for k, val in phi_face.items():
                self._phi_bc_fun.x.array[self._p_face_dofs[k]] = val
            with self._b_p.localForm() as loc:
                loc.set(0)
            petsc.apply_lifting(self._b_p, [self._a_p], [[self._phi_bc]])
            self._b_p.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)
            petsc.set_bc(self._b_p, [self._phi_bc])
        self.timers["assembly"] += time.perf_counter() - t0
        self._solve(self._ksp_p, self._b_p, self._phi.x.petsc_vec, "pressure increment (CG/GAMG)")
        self._phi.x.scatter_forward()

    def _correction(self, scale: float, out: list) -> None:
        """``out[c] = M^-1 (M u*_c - scale (d phi/dx_c, v))`` for every component (no-slip rows zero)."""
        for c, f_out in enumerate(out):
            g = self._group_of[c]
            t0 = time.perf_counter()
            b = self._b_u
            with b.localForm() as loc:
                loc.set(0)
            petsc.assemble_vector(b, self._L_corr[c])
            b.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)
            b.scale(-scale)
            if f_out is self._us[c]:  # the correction of u*; else a unit response from zero
                self._Mass.multAdd(self._us[c].x.petsc_vec, b, b)
            petsc.set_bc(b, [g["bc"]])
            self.timers["assembly"] += time.perf_counter() - t0
            self._solve(g["ksp_m"], b, f_out.x.petsc_vec, f"velocity correction {c}")
            f_out.x.scatter_forward()

    def _unit_responses(self) -> None:
        """Harmonic phi_k per face and its correction for dt/(rho alpha) = 1; G for that scale."""
        names = list(self.faces)
        resp = {}
        for k in names:
            self._increment({j: (1.0 if j == k else 0.0) for j in names})
            du = [fem.Function(self.S) for _ in self._us]
            self._correction(1.0, du)
            resp[k] = (self._phi.x.array.copy(), du)
        G = np.array([[sum(self._flux_vec[j][c].dot(resp[i][1][c].x.petsc_vec) for c in range(len(self._us)))
                       for i in names] for j in names])
        self._unit = (resp, G)

    # -- one time step ------------------------------------------------------------------------
    def step(self, ends, dt: float | None = None) -> int:
        """Advance one step (see the module docstring); ``ends(Q, P3) -> {face: (a, b)}`` as for
        :meth:`venosus.threed.fluid.NavierStokes.step`. Returns 1 (one linear pass per step)."""
        prm = self.params
        if dt is not None:
            self.k_dt.value = dt
        dt = float(self.k_dt.value)
        names = list(self.faces)
        self.linear_iterations = 0
        if self._unit is None:
            self._unit_responses()
        bdf2 = prm.scheme == "bdf2" and self._u_nm1 is not None and self._dt_old == dt
        alpha = 1.5 if bdf2 else 1.0
        self._alpha.value = alpha
        un = self.u_n.x.array.copy()  # u^n (u_n is overwritten below)
        if self._u_nm1 is None:
            self._w.x.array[:] = un - self.u_g.x.array
            self._uh.x.array[:] = un
        else:
            ratio = dt / self._dt_old
            self._w.x.array[:] = un + ratio * (un - self._u_nm1) - self.u_g.x.array
            self._uh.x.array[:] = 2.0 * un - 0.5 * self._u_nm1 if bdf2 else un
        Pn = np.array([self.face_pressure[k] for k in names], dtype=float)
        for k, val in zip(names, Pn):
            self.P[k].value = val

        # 1. tentative velocity, component by component
        t0 = time.perf_counter()
        self._Avar.zeroEntries()
        petsc.assemble_matrix(self._Avar, self._a_var)
        self._Avar.assemble()
        self._Avar.axpy(1.0, self._Visc, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        self._Avar.axpy(alpha / dt, self._Mass, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        for g in self._groups:
            self._Avar.copy(g["A"], structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
            g["A"].zeroRows(g["rows"], diag=1.0)
            g["ksp_u"].setOperators(g["A"])
        self.timers["assembly"] += time.perf_counter() - t0
        for c, uc in enumerate(self._us):
            g = self._group_of[c]
            t0 = time.perf_counter()
            uc.x.array[:] = un[self._maps[c]]
            self._rhs(self._b_u, self._L_u[c], [g["bc"]])
            self.timers["assembly"] += time.perf_counter() - t0
            self._solve(g["ksp_u"], self._b_u, uc.x.petsc_vec, f"tentative velocity {c} (GMRES/ILU)")
            uc.x.scatter_forward()

        # 2-3. increment and correction with phi = 0 on the faces (P^{n+1} = P^n), then the ends
        self._increment(None)
        scale = dt / (prm.rho * alpha)
        self._correction(scale, self._us)
        Q0 = np.array([sum(self._flux_vec[k][c].dot(self._us[c].x.petsc_vec) for c in range(len(self._us)))
                       for k in names])
        t0 = time.perf_counter()
        resp, G1 = self._unit
        P, its, _ = interface_solve.solve(ends, names, Pn, Q0, scale * G1, rtol=prm.rtol,
                                          max_iter=prm.max_iter, where=f"t = {self.t + dt:.4f} s: ")
        self.coupling_iterations = its
        dP = P - Pn
        for k, d in zip(names, dP):
            self._phi.x.array[:] += d * resp[k][0]
            for c, uc in enumerate(self._us):
                uc.x.array[:] += d * scale * resp[k][1][c].x.array
        for c, uc in enumerate(self._us):
            self.u_n.x.array[self._maps[c]] = uc.x.array
        self.timers["coupling"] += time.perf_counter() - t0

        self._u_nm1 = un
        self._dt_old = dt
        self.u_n.x.scatter_forward()
        self.p_k.x.array[:] += self._phi.x.array
        self.face_pressure = dict(zip(names, P.tolist()))
        self.t += dt
        self.last_iterations = 1
        return 1
