"""Mesh motion for the ALE flow solver (Sec. 8.2, Eq. 8.10): harmonic extension of a wall displacement.

The displacement ``d`` of the fluid mesh from its reference (initial) configuration solves the
vector Laplace problem ``-div(k grad d) = 0`` with ``d = d_wall`` on the wall facets and ``d = 0`` on
the ``fixed`` facets (the end faces: they stay where they are, no sliding; on the dofs the wall
shares with them, the rims, the fixed faces win, so a wall displacement should vanish there). The
problem is posed on the reference mesh, total (not incremental) displacement: its matrix is
assembled and factorised once (MUMPS), every move is one back-substitution, and the motion has no
drift. ``k`` is 1 (``stiffening="none"``: reproduces an affine boundary motion exactly) or, Jasak-type,
the reference mean cell volume over the cell's (``"volume"``: small cells, near a refined wall, are
stiffer and move more rigidly).

Geometry. The mesh is isoparametric (P2 geometry); the displacement lives on the Lagrange vector
space of the coordinate element's degree, whose dofs sit on the geometry nodes. The node -> dof map
is built cell by cell from the two dofmaps (same basix element, same local numbering) and checked at
construction against the dof coordinates, so ``mesh.geometry.x = x_ref + d`` at the nodes is the
exact P2 (curved) displaced mesh.

Sliding end faces (``sliding=``, for a wall that is free radially at its ends, as the thesis' end
constraints of Sec. 8.2.2): a planar end face stays planar and normal to itself. Its nodes take the
in-plane displacement of its rim (the wall nodes on the face) scaled by their distance from the face
centre, ``(rho(x) / rho_rim(theta)) [d_r(theta) e_r + d_theta(theta) e_theta]`` with ``theta, rho``
the polar coordinates in the face plane and the rim's radial and angular components ``d_r, d_theta``
and radius ``rho_rim`` linearly interpolated (periodically) between the rim nodes, plus the rim's mean
displacement along the face normal (the end displacement ``Delta L`` of Sec. 8.2.2 moves the face as a
whole). A uniform radial expansion of a circular rim gives the exact linear field on the face. The rim
nodes of every rank are gathered for this (a ring of a few hundred nodes); on the rim the face's value
replaces the wall's (the rim's deviation from its mean normal displacement is dropped).

Grid velocity: first order ``u_g = (x^{n+1} - x^n)/dt`` for backward Euler; with ``scheme="bdf2"``
``u_g = (3 x^{n+1} - 4 x^n + x^{n-1}) / (2 dt)`` from the second move of a constant ``dt`` on (the same
time levels as the flow's BDF2). Quality: per cell the minimum over 11 points (vertices, edge
midpoints, centroid) of ``det J / det J_ref``; a move that would bring it below ``min_quality`` is
refused (the mesh stays as it was) with :class:`MeshQualityError`.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import contextmanager

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc
from mpi4py import MPI
from petsc4py import PETSc

from venosus.errors import ComputationError, InputError

STIFFENING = ("none", "volume")
_REF_POINTS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0.5, 0, 0], [0, 0.5, 0], [0, 0, 0.5],
                        [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5], [0.25, 0.25, 0.25]], dtype=float)


class MeshQualityError(ComputationError):
    """A mesh move would have (nearly) tangled the mesh: the worst ``det J / det J_ref`` too small."""


class MeshMotion:
    """Harmonic-extension mesh motion of ``mesh`` (see the module docstring).

    ``wall``: facet tag(s) whose displacement is prescribed; ``fixed``: facet tags held at zero
    displacement; ``fluid``: a :class:`~venosus.threed.fluid.NavierStokes` on ``mesh`` whose grid
    velocity ``u_g`` (and, ``wall_velocity=True``, its wall Dirichlet value, with lifting) each move
    sets, and whose mesh-dependent matrices it re-assembles (``fluid.mesh_moved``)."""

    def __init__(self, mesh, facet_tags, wall, fixed=(), *, stiffening: str = "none", min_quality: float = 0.1,
                 fluid=None, wall_velocity: bool = True, scheme: str | None = None, sliding=()):
        if stiffening not in STIFFENING:
            raise InputError(f"mesh stiffening {stiffening!r}: expected one of {STIFFENING}")
        self.mesh, self.fluid, self.min_quality = mesh, fluid, float(min_quality)
        self.wall_velocity = wall_velocity
        self.scheme = scheme if scheme is not None else (fluid.params.scheme if fluid is not None else "be")
        gdim, tdim = mesh.geometry.dim, mesh.topology.dim
        degree = mesh.geometry.cmaps[0].degree
        self.V = V = fem.functionspace(mesh, ("Lagrange", degree, (gdim,)))
        # geometry node -> block dof of V, cell by cell (same element layout), checked on the coordinates
        gdm, vdm = mesh.geometry.dofmaps[0], V.dofmap.list
        if gdm.shape != vdm.shape:
            raise RuntimeError(f"geometry dofmap {gdm.shape} and P{degree} dofmap {vdm.shape} differ")
        self._node_dof = np.full(mesh.geometry.x.shape[0], -1, dtype=np.int64)
        self._node_dof[gdm.ravel()] = vdm.ravel()
        X = V.tabulate_dof_coordinates()
        if np.any(self._node_dof < 0) or not np.allclose(X[self._node_dof], mesh.geometry.x, rtol=0,
                                                         atol=1e-12 * np.ptp(mesh.geometry.x)):
            raise RuntimeError("geometry nodes and displacement dofs do not coincide")
        self.x_ref = mesh.geometry.x.copy()
        self._X_ref = X.copy()
        fdim = tdim - 1
        mesh.topology.create_connectivity(fdim, tdim)
        tags = lambda t: np.unique(np.concatenate([facet_tags.find(int(i)) for i in np.atleast_1d(t)]
                                                  or [np.zeros(0, np.int32)])).astype(np.int32)
        self._wall_dofs = fem.locate_dofs_topological(V, fdim, tags(wall))
        self._fixed_dofs = fem.locate_dofs_topological(V, fdim, tags(fixed)) if len(fixed) else \
            np.zeros(0, np.int32)
        self._g = fem.Function(V)  # the boundary values of the current move
        self._sliding = [_SlidingFace(V, X, tags(t), self._wall_dofs, f"sliding face {t}") for t in sliding]
        slide_dofs = [f.dofs for f in self._sliding]
        bc_dofs = np.unique(np.concatenate([self._wall_dofs, self._fixed_dofs, *slide_dofs])).astype(np.int32)
        self._bcs = [fem.dirichletbc(self._g, bc_dofs)]
        # det J at the sample points, reference
        self._detJ = fem.Expression(ufl.JacobianDeterminant(mesh), _REF_POINTS)
        self._cells = np.arange(mesh.topology.index_map(tdim).size_local, dtype=np.int32)
        self._det_ref = self._det()
        if np.any(self._det_ref <= 0):
            raise InputError("reference mesh has cells with det J <= 0")
        k = fem.Constant(mesh, 1.0)
        if stiffening == "volume":
            k = fem.Function(fem.functionspace(mesh, ("DG", 0)))
            vol = self._det_ref.mean(axis=1)
            mean = mesh.comm.allreduce(vol.sum(), op=MPI.SUM) / mesh.comm.allreduce(vol.size, op=MPI.SUM)
            k.x.array[: vol.size] = mean / vol
            k.x.scatter_forward()
        u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
        a = fem.form(k * ufl.inner(ufl.grad(u), ufl.grad(v)) * ufl.dx(metadata={"quadrature_degree": 2 * degree}))
        self._A = petsc.assemble_matrix(a, bcs=self._bcs)  # unit diagonal on the boundary rows
        self._A0 = petsc.assemble_matrix(a)                # unconstrained: the lifting -A0 g
        self._A.assemble(), self._A0.assemble()
        self._ksp = PETSc.KSP().create(mesh.comm)
        self._ksp.setOperators(self._A)
        self._ksp.setType("preonly")
        self._ksp.getPC().setType("lu")
        self._ksp.getPC().setFactorSolverType("mumps")
        self._b = self._A.createVecLeft()
        #: total displacement from the reference, of this and the previous two moves; grid velocity
        self.d = fem.Function(V, name="mesh_displacement")
        self._d_prev, self._d_prev2 = np.zeros_like(self.d.x.array), None
        self.u_g = fem.Function(V, name="grid_velocity")
        self._dt_prev = None
        self.steps = 0
        self.last_quality = 1.0

    # -- quality ----------------------------------------------------------------------------------
    def _det(self) -> np.ndarray:
        return np.asarray(self._detJ.eval(self.mesh, self._cells)).reshape(len(self._cells), -1)

    def quality(self) -> tuple[float, int]:
        """(worst det J / det J_ref over the cells and sample points, global; its local cell index or -1)."""
        ratio = (self._det() / self._det_ref).min(axis=1) if len(self._cells) else np.ones(0)
        local = float(ratio.min()) if ratio.size else np.inf
        worst = self.mesh.comm.allreduce(local, op=MPI.MIN)
        return worst, (int(np.argmin(ratio)) if ratio.size and local == worst else -1)

    # -- one move ---------------------------------------------------------------------------------
    def _set_geometry(self, d: np.ndarray, what: str) -> None:
        """The mesh at the displacement ``d`` (the array of ``self.d``), or unmoved with a
        :class:`MeshQualityError` naming ``what`` when that would bring the quality below ``min_quality``."""
        bs = self.mesh.geometry.dim
        x_old = self.mesh.geometry.x.copy()
        self.mesh.geometry.x[:, :bs] = self.x_ref[:, :bs] + d.reshape(-1, bs)[self._node_dof]
        q, cell = self.quality()
        if not q >= self.min_quality:
            self.mesh.geometry.x[:] = x_old
            raise MeshQualityError(f"{what}: worst cell quality (det J / det J_ref) {q:.3g} below "
                                   f"{self.min_quality:g} (local cell {cell}); mesh not moved")
        self.last_quality = q

    def _boundary_values(self, d_wall) -> None:
        g = self._g.x.array
        if callable(d_wall) and not isinstance(d_wall, fem.Function):
            values = np.asarray(d_wall(self._X_ref.T), dtype=float)  # of the reference coordinates
            values = values.T.reshape(-1, self.mesh.geometry.dim)
        else:
            if d_wall.function_space is not self.V:
                tmp = fem.Function(self.V)
                tmp.interpolate(d_wall)
                d_wall = tmp
            values = d_wall.x.array.reshape(-1, self.mesh.geometry.dim)
        bs = self.mesh.geometry.dim
        g[:] = 0.0
        g.reshape(-1, bs)[self._wall_dofs] = values[self._wall_dofs]
        for face in self._sliding:
            g.reshape(-1, bs)[face.dofs] = face.values(values)
        g.reshape(-1, bs)[self._fixed_dofs] = 0.0

    def displacement(self, d_wall: fem.Function | Callable) -> fem.Function:
        """Harmonic extension of ``d_wall`` (total, from the reference mesh) into ``self.d``; does
        not move the mesh."""
        self._boundary_values(d_wall)
        b = self._b
        self._A0.mult(self._g.x.petsc_vec, b)
        b.scale(-1.0)
        petsc.set_bc(b, self._bcs)
        self._ksp.solve(b, self.d.x.petsc_vec)
        if self._ksp.getConvergedReason() <= 0:
            raise ComputationError(f"mesh motion step {self.steps + 1}: linear solve failed "
                                   f"(KSP reason {self._ksp.getConvergedReason()})")
        self.d.x.scatter_forward()
        return self.d

    def move(self, d_wall: fem.Function | Callable, dt: float | None = None) -> fem.Function:
        """Move the mesh to the harmonic extension of the wall displacement ``d_wall`` (total, from
        the reference; a Function on ``self.V`` or a callable of the reference coordinates, shape
        (3, n) -> (3, n)). ``dt`` (default: the fluid's) sets the grid velocity. Returns the increment
        ``d^{n+1} - d^n`` (a Function on ``self.V``). Raises :class:`MeshQualityError`, the mesh left
        unmoved, when the move would bring the worst ``det J / det J_ref`` below ``min_quality``."""
        if dt is None:
            if self.fluid is None:
                raise InputError("mesh motion without a fluid needs dt")
            dt = float(self.fluid.k_dt.value)
        d = self.displacement(d_wall).x.array
        self._set_geometry(d, f"mesh motion step {self.steps + 1}")
        bdf2 = self.scheme == "bdf2" and self._d_prev2 is not None and self._dt_prev == dt
        if bdf2:
            self.u_g.x.array[:] = (3.0 * d - 4.0 * self._d_prev + self._d_prev2) / (2.0 * dt)
        else:
            self.u_g.x.array[:] = (d - self._d_prev) / dt
        inc = fem.Function(self.V, name="mesh_increment")
        inc.x.array[:] = d - self._d_prev
        self._d_prev2, self._d_prev, self._dt_prev = self._d_prev, d.copy(), dt
        self.steps += 1
        if self.fluid is not None:
            self.fluid.u_g.interpolate(self.u_g)
            if self.wall_velocity:
                self.fluid.u_wall.interpolate(self.u_g)
                self.fluid.lifting = True
            self.fluid.mesh_moved()
        return inc

    def place(self, d_wall: fem.Function | Callable) -> None:
        """Start from the harmonic extension of ``d_wall`` at rest: the mesh moved there with zero grid
        (and wall) velocity, the displacement history reset to it (the initial configuration of a
        coupled run whose wall starts displaced, e.g. stretched by its end displacements)."""
        d = self.displacement(d_wall).x.array
        self._set_geometry(d, "mesh motion, initial displacement")
        self._d_prev, self._d_prev2, self._dt_prev = d.copy(), None, None
        self.u_g.x.array[:] = 0.0
        if self.fluid is not None:
            self.fluid.u_g.x.array[:] = 0.0
            self.fluid.u_wall.x.array[:] = 0.0
            self.fluid.mesh_moved()

    @contextmanager
    def reference(self):
        """``with motion.reference():`` the mesh at its reference coordinates inside the block (to
        evaluate fields at reference points: the ALE map of a point, e.g. section samplers made on the
        reference mesh), moved back after it. Nothing is re-assembled."""
        x = self.mesh.geometry.x.copy()
        self.mesh.geometry.x[:] = self.x_ref
        try:
            yield
        finally:
            self.mesh.geometry.x[:] = x

    def destroy(self) -> None:
        for obj in (self._ksp, self._A, self._A0, self._b):
            obj.destroy()


class _SlidingFace:
    """A planar end face whose nodes follow its rim in the face plane (see the module docstring)."""

    def __init__(self, V, X, facets, wall_dofs, name):
        comm = V.mesh.comm
        fdim = V.mesh.topology.dim - 1
        self.dofs = fem.locate_dofs_topological(V, fdim, facets)
        n_owned = V.dofmap.index_map.size_local
        rim = np.intersect1d(self.dofs, wall_dofs)
        self._rim_owned = rim[rim < n_owned]
        pts = np.concatenate(comm.allgather(X[self.dofs[self.dofs < n_owned]]))
        if len(pts) < 4:
            raise InputError(f"mesh motion: {name} has {len(pts)} nodes (expected a face)")
        mean = pts.mean(axis=0)
        _, sv, vt = np.linalg.svd(pts - mean)
        if sv[2] > 1e-6 * sv[0]:
            raise InputError(f"mesh motion: {name} is not planar (its nodes lie {sv[2] / sv[0]:.2g} of its "
                             f"size off a plane); a sliding face must be plane")
        self.e1, self.e2, self.normal = vt[0], vt[1], vt[2]
        self.comm = comm
        self._rim_X = np.concatenate(comm.allgather(X[self._rim_owned]))
        if len(self._rim_X) < 3:
            raise InputError(f"mesh motion: {name} shares {len(self._rim_X)} nodes with the wall (expected its rim)")
        # the centre: the least-squares circle through the rim (exact for a circular rim)
        a, b = (self._rim_X - mean) @ self.e1, (self._rim_X - mean) @ self.e2
        (x0, y0, _), *_ = np.linalg.lstsq(np.stack([2 * a, 2 * b, np.ones_like(a)], axis=1), a ** 2 + b ** 2,
                                          rcond=None)
        self.centre = mean + x0 * self.e1 + y0 * self.e2
        self._theta_rim, self._rho_rim = self._polar(self._rim_X)
        self._order = np.argsort(self._theta_rim)
        self._theta, self._rho = self._polar(X[self.dofs])

    def _polar(self, x):
        d = x - self.centre
        a, b = d @ self.e1, d @ self.e2
        return np.arctan2(b, a), np.hypot(a, b)

    def _frame(self, theta):
        """The in-plane radial and angular unit vectors at the angles ``theta``, each (n, 3)."""
        c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
        return c * self.e1 + s * self.e2, -s * self.e1 + c * self.e2

    def values(self, wall_values: np.ndarray) -> np.ndarray:
        """The face nodes' displacements from the rim's (``wall_values``: the local wall field, (-1, 3)):
        the rim's radial and angular components interpolated in theta, scaled by rho / rho_rim."""
        d_rim = np.concatenate(self.comm.allgather(wall_values[self._rim_owned]))
        o = self._order
        th, rho, d = self._theta_rim[o], self._rho_rim[o], d_rim[o]
        er, et = self._frame(th)
        radial, angular = np.einsum("ij,ij->i", d, er), np.einsum("ij,ij->i", d, et)
        ext = lambda v, shift=0.0: np.concatenate([v[-1:] - shift, v, v[:1] + shift])
        th_ext = ext(th, 2 * np.pi)
        at = lambda v: np.interp(self._theta, th_ext, ext(v))
        scale = (self._rho / at(rho))[:, None]
        er_f, et_f = self._frame(self._theta)
        shift = float(np.mean(d @ self.normal)) * self.normal
        return scale * (at(radial)[:, None] * er_f + at(angular)[:, None] * et_f) + shift
