"""The static hyperelastic wall solid on DOLFINx (thesis Sec. 8.2.2, Eqs. 8.12-8.13, Table 8.2).

Material: the isotropic exponential energy of Eq. 8.12, ``Psi(C) = c1 (I1 - 3) + k1 / (2 k2)
(exp[k2 (I1 - 3)^2] - 1)``, a pure UFL function of the right Cauchy-Green tensor ``C``
(:func:`strain_energy`), with ``c1, k1, k2`` of Table 8.2 per cell region (LPV/IUV, DV).

Incompressibility is exact, as in the thesis' hybrid elements (C3D20RH) and in the tube model of
:mod:`venosus.wall.tube`: a mixed displacement-pressure formulation, ``Pi(u, p) = int Psi(C) dV -
int p (J - 1) dV``, with P2 displacements and P1 pressures (Taylor-Hood, inf-sup stable) on the
second-order tetrahedra of :mod:`venosus.threed.mesh`, so no penalty modulus enters the answer.

Load: a uniform lumen pressure ``P`` on the inner surface as a follower load (``P J F^-T N`` on the
reference surface). End constraints of Sec. 8.2.2 / Fig. 8.4, in each end face's local cylindrical
frame (z along the outward normal): free radially, fixed in the angular direction, and displaced by
``Delta L`` along z. They are imposed weakly by a penalty on the end faces, ``int beta [(u.n - dL)
(v.n) + (u.e_theta)(v.e_theta)] dA``, with ``beta = PENALTY_FACTOR * c1_max / H`` (H the thinnest
wall); the constraint error it leaves is measured in ``tests/threed/test_solid.py``.

Solution: load stepping (``Delta L`` first, then the pressure levels), each step a Newton solve
(PETSc SNES, line search, MUMPS) whose converged reason, iteration count and residual are checked and
reported. A pressure load goes in automatic increments: the first of ``first_increment`` (0.25 mmHg)
or, after a first load, of the increment the last load ended with, doubled after an easy one, halved
after a failed one; after ``max_cuts`` halvings in a row
:class:`~venosus.errors.ConvergenceError` is raised with the states reached so far in ``partial``.
(Measured: the DV wall, c1 = 374 Pa, inflates so far at a few mmHg that Newton from the zero-pressure
state does not converge in one increment to 7.4 mmHg: its first update inverts cells, and a line search
that cuts the step to 1e-3 creeps; the earlier rule, halvings counted over the whole load and no
growth, spent 30 iterations on each failed try.) A rising pressure load can also be followed under
displacement control, the mean normal displacement of the lumen surface prescribed and the pressure
solved for (:mod:`venosus.threed.solid_control`; ``SolidConfig.control``): ``"auto"`` hands a load to
it after ``displacement_after_cuts`` failed increments in a row, and every later rising load of the same
wall goes to it at once (measured on the unloaded bifurcation of ``dv unload``: the pressure increments
that failed first cost 365 s of the 670 s from 7.41 to 9.65 mmHg; docs/coupling.md).
The quadrature degree is explicit (an automatic degree for the exponential compiles for minutes).
DOLFINx is imported inside functions only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from venosus.errors import ConvergenceError, InputError
from venosus.threed.solid_forms import (LAGGED, PENALTY_FACTOR, WallMaterial, destroy_problem,  # noqa: F401
                                        end_penalty, follower_load, newton_options, penalty_modulus,
                                        strain_energy)
from venosus.threed.solid_increments import walk
from venosus.units import MMHG

#: the ways a pressure load can be followed (SolidConfig.control)
CONTROLS = ("auto", "pressure", "displacement")


@dataclass(frozen=True)
class EndFrame:
    """An end face of the solid: facet ``tag``, ``centre`` (m) and outward unit ``normal`` of its local
    cylindrical frame, lumen ``radius`` (m) of its inner edge, axial displacement ``dL`` (m)."""

    name: str
    tag: int
    centre: tuple[float, float, float]
    normal: tuple[float, float, float]
    radius: float
    dL: float = 0.0


@dataclass(frozen=True)
class SolidConfig:
    """Numerical choices of the static solve (each a documented choice, not a thesis value)."""

    quadrature_degree: int = 4     # explicit (see the module docstring)
    rtol: float = 1e-9             # Newton: relative residual
    atol: float = 1e-10            # Newton: absolute residual (N; the loads are 1e-3..1e-1 N)
    max_iterations: int = 30       # Newton iterations per load step
    max_cuts: int = 6              # halvings of a load increment in a row (at one state) before giving up
    first_increment: float = 0.25 * MMHG  # Pa: the first pressure increment of a load
    fast_iterations: int = 6       # an increment converged in at most these doubles the next
    stretch_steps: int = 4         # increments of the end displacements
    penalty_factor: float = PENALTY_FACTOR
    #: how a rising pressure load is followed: "pressure" (pressure increments only), "displacement"
    #: (the mean normal displacement of the lumen surface as the control, venosus.threed.solid_control),
    #: "auto" (pressure increments; the rest of the load, and every later rising load of the wall, under
    #: displacement control once ``displacement_after_cuts`` increments in a row have failed)
    control: str = "auto"
    displacement_after_cuts: int = 1

    def __post_init__(self):
        if self.control not in CONTROLS:
            raise InputError(f"wall solid control {self.control!r}: expected one of {CONTROLS}")


@dataclass(frozen=True)
class NewtonReport:
    """One converged load step: the lumen pressure (Pa), end-displacement fraction, Newton iterations
    and the final residual norm."""

    pressure: float
    stretch: float
    iterations: int
    residual: float


@dataclass
class StaticWall:
    """The wall solid of one mesh with its materials, inner surface and end faces.

    ``materials`` maps cell tags to :class:`WallMaterial`; ``inner`` is the facet tag of the lumen
    surface, ``ends`` the :class:`EndFrame` of each end face; ``thickness`` (m) the thinnest wall (it
    scales the penalty)."""

    mesh: object
    cell_tags: object
    facet_tags: object
    materials: dict
    inner: int
    ends: tuple
    thickness: float
    config: SolidConfig = field(default_factory=SolidConfig)
    reports: list = field(default_factory=list)
    log: object = None  #: callable(str) told of every load increment, converged or halved (None: silent)
    _increment: float = field(default=0.0, init=False, repr=False)  # Pa: where the next load starts
    _proportional_first: bool = field(default=False, init=False, repr=False)  # load_field's way (see there)

    def __post_init__(self):
        import mpi4py  # noqa: F401
        import basix.ufl
        import ufl
        from dolfinx import fem
        from dolfinx.fem.petsc import NonlinearProblem

        mesh, cfg = self.mesh, self.config
        if not self.materials:
            raise InputError("the wall solid needs at least one material region")
        tags_present = set(np.unique(self.cell_tags.values).tolist())
        tags_present = set().union(*mesh.comm.allgather(tags_present))
        missing = tags_present - set(self.materials)
        if missing:
            raise InputError(f"wall solid: cell tags {sorted(missing)} have no material "
                             f"(materials given for {sorted(self.materials)})")
        cell = mesh.basix_cell()
        P2 = basix.ufl.element("Lagrange", cell, 2, shape=(3,))
        P1 = basix.ufl.element("Lagrange", cell, 1)
        self.W = fem.functionspace(mesh, basix.ufl.mixed_element([P2, P1]))
        self.w = fem.Function(self.W)
        u, p = ufl.split(self.w)
        test = ufl.TestFunction(self.W)
        v, _ = ufl.split(test)
        dx = ufl.Measure("dx", domain=mesh, subdomain_data=self.cell_tags,
                         metadata={"quadrature_degree": cfg.quadrature_degree})
        ds = ufl.Measure("ds", domain=mesh, subdomain_data=self.facet_tags,
                         metadata={"quadrature_degree": cfg.quadrature_degree})
        F = ufl.Identity(3) + ufl.grad(u)
        C, J = F.T * F, ufl.det(F)
        energy = sum(strain_energy(C, m) * dx(tag) for tag, m in self.materials.items())
        Pi = energy - p * (J - 1) * dx
        self.P = fem.Constant(mesh, 0.0)
        #: a non-uniform part of the lumen pressure (P1, Pa; zero unless :meth:`load_field` sets it)
        self.P_field = fem.Function(fem.functionspace(mesh, ("Lagrange", 1)))
        self.s = fem.Constant(mesh, 0.0)  # fraction of the end displacements applied
        load = follower_load(mesh, self.P + self.P_field, F, v, ds(self.inner))
        # for displacement control (venosus.threed.solid_control): the load of a unit pressure, the
        # gradient of int u . N dA and the lumen surface's reference area
        N = ufl.FacetNormal(mesh)
        self.unit_load_form = fem.form(follower_load(mesh, fem.Constant(mesh, 1.0), F, v, ds(self.inner)))
        self.normal_form = fem.form(-ufl.dot(v, N) * ds(self.inner))  # N of the solid: into the lumen
        self.inner_area = mesh.comm.allreduce(fem.assemble_scalar(fem.form(1.0 * ds(self.inner))))
        constraint = end_penalty(mesh, self.ends, penalty_modulus(self), self.s, u, v, ds)
        residual = ufl.derivative(Pi, self.w, test) + load + constraint
        self.problem = NonlinearProblem(
            residual, self.w, petsc_options_prefix="venosus_solid_",
            form_compiler_options={"quadrature_degree": cfg.quadrature_degree},
            petsc_options=newton_options(cfg))
        self._rings = {e.name: _ring_dofs(self, e) for e in self.ends}
        self._control = None  # the DisplacementControl, made at its first use

    def close(self) -> None:
        """Destroy the PETSc objects of the solve now, on every rank together. Left to the garbage
        collector, they are destroyed when a rank happens to collect, and a PETSc destroy is collective:
        measured under ``mpirun -n 2`` (``dv unload``), rank 0 collected the last iteration's wall while
        compiling the next one's forms, and waited there for rank 1, which waited for the compiler."""
        if self._control is not None:
            self._control.close()
            self._control = None
        destroy_problem(self.problem)

    def record(self, iterations: int, residual: float) -> None:
        """Book a converged load step at the current pressure and stretch."""
        self.reports.append(NewtonReport(float(self.P.value), float(self.s.value), int(iterations), float(residual)))

    # -- load stepping -----------------------------------------------------------------------
    def _newton(self) -> tuple[bool, int, float]:
        snes = self.problem.solver
        self.problem.solve()
        reason, its = snes.getConvergedReason(), snes.getIterationNumber()
        res = float(snes.getFunction()[0].norm())
        return reason > 0 and np.isfinite(res), int(its), res

    def _go(self, P_target: float, s_target: float) -> None:
        """From the current state to (P_target, s_target) along the straight path, in the increments
        of :func:`~venosus.threed.solid_increments.walk`: the first at most the pressure increment the
        last load ended with (``first_increment`` for the first load; a stretch alone: the whole path).
        A rising pressure load is handed to displacement control as ``SolidConfig.control`` says."""
        cfg = self.config
        P0, s0 = float(self.P.value), float(self.s.value)
        dP = abs(P_target - P0)
        first = self._increment or cfg.first_increment
        rising = P_target > P0 and s_target == s0  # a pressure load that displacement control can follow

        def apply(t):
            self.P.value, self.s.value = P0 + t * (P_target - P0), s0 + t * (s_target - s0)

        def handover(cuts):
            return rising and (cfg.control == "displacement" or (cfg.control == "auto" and (
                cuts >= cfg.displacement_after_cuts or self._control is not None)))

        end = walk(self, apply, 1.0 if dP == 0.0 else min(1.0, first / dP), handover=handover,
                   told=lambda t, its, sec: (f"  wall solid: P = {float(self.P.value):.1f} Pa, end displacement "
                                             f"fraction {float(self.s.value):.2f}: {its} Newton iterations, {sec:.0f} s"),
                   failed=lambda t, its, res: (f"  wall solid: Newton did not converge towards P = "
                                               f"{P0 + t * (P_target - P0):.1f} Pa ({its} iterations, residual "
                                               f"{res:.2e}); halving the load increment"),
                   error=lambda done, step, its, res: (
                       f"wall solid: Newton failed at P = {P0 + (done + step) * (P_target - P0):.1f} Pa (end "
                       f"displacement fraction {s0 + done * (s_target - s0):.2f}) after {cfg.max_cuts} halvings "
                       f"of the load increment in a row (last: {its} iterations, residual {res:.3g})"))
        if dP > 0.0:
            self._increment = end.frac * dP  # where the next load starts
        if end.done < 1.0:
            self._displacement_controlled(P_target, end.frac * dP)

    def _displacement_controlled(self, P_target: float, first: float) -> None:
        """The rest of a rising pressure load under displacement control, from the current state
        (the pressure of the last converged increment), control increments sized by ``first`` Pa."""
        from venosus.threed.solid_control import DisplacementControl

        if self._control is None:
            self._control = DisplacementControl(self)
        if self.log is not None:
            self.log(f"  wall solid: displacement control from P = {float(self.P.value):.1f} Pa to {P_target:.1f} Pa")
        try:
            self._control.load(P_target, max(first, self.config.first_increment / 8))
        except ConvergenceError as err:
            err.partial = list(self.reports)
            raise
        self._increment = first

    def stretch(self) -> None:
        """Apply the end displacements ``Delta L`` at zero pressure (the first load steps)."""
        for k in range(1, self.config.stretch_steps + 1):
            self._go(0.0, k / self.config.stretch_steps)

    def load(self, pressure: float) -> NewtonReport:
        """Bring the lumen pressure to ``pressure`` (Pa) from the current state."""
        self._go(float(pressure), float(self.s.value))
        return self.reports[-1] if self.reports else NewtonReport(pressure, float(self.s.value), 0, 0.0)

    def load_field(self, pressure) -> NewtonReport:
        """Bring the lumen pressure to the P1 field ``pressure`` (a DOLFINx Function on this mesh, Pa)
        from the current state: its non-uniform part (the field less its mean over the lumen surface) at
        once and its mean in the increments of :meth:`load`; should that fail, from the state before,
        along the proportional path ``P(x) = P_old(x) + t (P_new(x) - P_old(x))`` in increments of ``t``
        (the whole change first, halved on failure, doubled after an easy one). (Measured: in dv fsi's
        quasi-static start on the unloaded geometry, the second load step's non-uniform part, larger
        than the mean, stalled Newton at 1.9e-5 at once, and every displacement-controlled step from
        that unbalanced state diverged; the non-uniform part alone at the old mean is no better, as it
        puts a negative pressure on part of the wall, and the proportional path then took the whole change
        in 7 Newton iterations, where the failed way had cost about 5 minutes: so once the proportional
        path has been needed, the later fields of the same wall take it at once.)"""
        import ufl
        from dolfinx import fem

        ds = ufl.Measure("ds", domain=self.mesh, subdomain_data=self.facet_tags)
        comm = self.mesh.comm
        area = comm.allreduce(fem.assemble_scalar(fem.form(1.0 * ds(self.inner))))
        saved, old_mean, old = self.w.x.array.copy(), float(self.P.value), self.P_field.x.array.copy()
        n_reports = len(self.reports)
        self.P_field.interpolate(pressure)
        mean = comm.allreduce(fem.assemble_scalar(fem.form(self.P_field * ds(self.inner)))) / area
        new = self.P_field.x.array - mean
        self.P_field.x.array[:] = new
        if not self._proportional_first:
            try:
                return self.load(mean)
            except ConvergenceError as err:
                if self.log is not None:
                    self.log(f"  wall solid: {err}; from the state before along the proportional path")
            self._proportional_first = True  # the later fields of this wall go that way at once
        self.w.x.array[:] = saved
        self.w.x.scatter_forward()
        del self.reports[n_reports:]
        self._proportional(old_mean, old, mean, new)
        return self.reports[-1]

    def _proportional(self, m0: float, f0: np.ndarray, m1: float, f1: np.ndarray) -> None:
        """The lumen pressure from ``m0 + f0`` to ``m1 + f1`` (mean, Pa, and P1 non-uniform part) along
        the straight path, in the increments of :func:`~venosus.threed.solid_increments.walk` (the
        whole path first; see :meth:`load_field`)."""
        def apply(t):
            self.P.value, self.P_field.x.array[:] = m0 + t * (m1 - m0), f0 + t * (f1 - f0)

        walk(self, apply, 1.0,
             told=lambda t, its, sec: f"  wall solid: proportional path {t:.3f}: {its} Newton iterations, {sec:.0f} s",
             failed=lambda t, its, res: None,
             error=lambda done, step, its, res: (
                 f"wall solid: Newton failed on the proportional path to the lumen pressure field at {done:.3f} "
                 f"of it after {self.config.max_cuts} halvings in a row (last: {its} iterations, residual {res:.3g})"))

    # -- measurements ------------------------------------------------------------------------
    def _deformed_ring(self, name: str) -> np.ndarray:
        """The deformed positions of the inner-edge nodes of end face ``name``, from every rank."""
        (idx, X), _, _ = self._rings[name]
        u = self.w.sub(0).collapse().x.array.reshape(-1, 3)
        ring = X + u[idx] if len(idx) else np.zeros((0, 3))
        return np.unique(np.round(np.concatenate(self.mesh.comm.allgather(ring)), 12), axis=0)

    def lumen_area(self, name: str) -> float:
        """The lumen area (m^2) enclosed by the deformed inner edge of end face ``name``."""
        _, frame, exact0 = self._rings[name]
        return _polygon_area(self._deformed_ring(name), frame) * exact0

    def inner_radius(self, name: str) -> float:
        """The mean deformed radius (m) of the inner edge of end face ``name`` about its centre."""
        _, (c, n, _, _), _ = self._rings[name]
        d = self._deformed_ring(name) - c
        d -= np.outer(d @ n, n)
        return float(np.mean(np.linalg.norm(d, axis=1)))


def _frame(e: EndFrame):
    n = np.asarray(e.normal, float) / np.linalg.norm(e.normal)
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(n, a)
    e1 /= np.linalg.norm(e1)
    return np.asarray(e.centre, float), n, e1, np.cross(n, e1)


def _polygon_area(points: np.ndarray, frame) -> float:
    """Area of the closed curve through ``points`` (sorted by angle in the face plane; shoelace)."""
    c, _, e1, e2 = frame
    x, y = (points - c) @ e1, (points - c) @ e2
    order = np.argsort(np.arctan2(y, x))
    x, y = x[order], y[order]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _ring_dofs(wall: StaticWall, e: EndFrame):
    """The displacement nodes on the inner edge of end face ``e`` (owned by this rank), the frame,
    and the factor that makes the reference polygon's area the exact circle's, pi R^2 (the same
    factor then corrects the deformed polygon: the edge stays close to a circle)."""
    V, _ = wall.W.sub(0).collapse()
    X = V.tabulate_dof_coordinates()
    n_owned = V.dofmap.index_map.size_local
    frame = _frame(e)
    c, n, _, _ = frame
    d = X[:n_owned] - c
    axial = d @ n
    radial = np.linalg.norm(d - np.outer(axial, n), axis=1)
    tol = 1e-3 * e.radius
    on = np.flatnonzero((np.abs(axial) < tol) & (np.abs(radial - e.radius) < 10 * tol))
    pts = (on.astype(np.int64), X[on])
    allp = np.unique(np.round(np.concatenate(wall.mesh.comm.allgather(X[on])), 12), axis=0)
    if len(allp) < 8:
        raise InputError(f"wall solid: end face {e.name} has {len(allp)} nodes on its inner edge of radius "
                         f"{e.radius * 1e3:.3f} mm (expected >= 8): check the face centre, normal and radius")
    return pts, frame, np.pi * e.radius ** 2 / _polygon_area(allp, frame)
