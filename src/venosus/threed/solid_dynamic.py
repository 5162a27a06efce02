"""The wall solid with inertia, for a partitioned FSI coupling (thesis Sec. 8.2.2: "the density for all
veins is set to 1200 kg m^-3"; the thesis' Abaqus run was an implicit dynamic analysis).

:class:`DynamicWall` is the wall of :class:`~venosus.threed.solid.StaticWall` -- the same Eq. 8.12
material per region, mixed P2-P1 incompressible formulation, follower lumen pressure and penalised end
constraints (the forms of :mod:`venosus.threed.solid`, imported) -- plus the inertia ``rho_w a``.

Time integration: the generalised-alpha method of :mod:`venosus.threed.solid_alpha` (Chung and
Hulbert 1993), whose :class:`~venosus.threed.solid_alpha.AlphaWall` this wall extends with its forms:
the inertia ``rho_w a_{n+1-alpha_m}``, the Eq. 8.12 stress at ``u_{n+1-alpha_f}`` and the follower
pressure at ``P_{n+1-alpha_f}``.

The coupling API (see :mod:`venosus.coupling.solver`): :meth:`DynamicWall.step` solves one step for a
given lumen pressure (a number or a P1 field: the fluid's interface pressure) and raises
:class:`~venosus.errors.ConvergenceError` with the state unchanged when Newton fails;
:meth:`~DynamicWall.checkpoint` / :meth:`~DynamicWall.restore` copy ``u, v, a, t`` (and the mixed
solution and load); :attr:`~DynamicWall.displacement`, :meth:`~DynamicWall.interface_displacement`,
:meth:`~DynamicWall.kinetic_energy`, :meth:`~DynamicWall.strain_energy`. Pre-stress:
:meth:`DynamicWall.from_static` starts at rest from a StaticWall's equilibrium at a given pressure.
"""

from __future__ import annotations

import numpy as np

from venosus.errors import InputError
from venosus.threed.solid import (LAGGED, StaticWall, end_penalty, follower_load, newton_options, penalty_modulus,
                                  strain_energy)
from venosus.threed.solid_alpha import AlphaWall, StepReport, alpha_parameters, new_acceleration

#: wall density of Sec. 8.2.2 (kg/m^3)
WALL_DENSITY = 1200.0
#: the Newton Jacobians of ``DynamicWall(jacobian=...)``: "full" (a new one every iteration) or "lagged"
#: (modified Newton: kept across iterations and steps, renewed after a slow or failed solve; the FSI's)
JACOBIANS = ("full", "lagged")


class DynamicWall(AlphaWall):
    """The wall of ``static`` (a :class:`StaticWall`, in its current state: pre-stressed if loaded)
    with inertia of density ``density`` (kg/m^3) and generalised-alpha time stepping (``rho_inf``)."""

    label = "dynamic wall"

    def __init__(self, static: StaticWall, density: float = WALL_DENSITY, rho_inf: float = 1.0,
                 jacobian: str = "full"):
        import mpi4py  # noqa: F401
        import ufl
        from dolfinx import fem
        from dolfinx.fem.petsc import NonlinearProblem

        if not density > 0:
            raise InputError(f"wall density must be positive, not {density} kg/m^3")
        if jacobian not in JACOBIANS:
            raise InputError(f"dynamic wall: jacobian {jacobian!r}, expected one of {', '.join(JACOBIANS)}")
        self.lagged, self.jacobians = jacobian == "lagged", 0
        self._init_counters()
        self.static, self.mesh, self.config = static, static.mesh, static.config
        self.density, self.rho_inf = float(density), float(rho_inf)
        am, af, gamma, beta = alpha_parameters(self.rho_inf)
        self.alpha_m, self.alpha_f, self.gamma, self.beta = am, af, gamma, beta
        mesh, cfg, self.W = self.mesh, self.config, static.W
        self._rings = static._rings
        self.V, self._umap = self.W.sub(0).collapse()
        self._umap = np.asarray(self._umap)
        self.Q = fem.functionspace(mesh, ("Lagrange", 1))
        self.w = fem.Function(self.W)
        self.w.x.array[:] = static.w.x.array
        self.u_n, self.v_n, self.a_n = (fem.Function(self.V) for _ in range(3))
        self.u_n.x.array[:] = self.w.x.array[self._umap]
        self.P_n, self.P_new = fem.Function(self.Q), fem.Function(self.Q)
        self.P_n.x.array[:] = float(static.P.value)
        self.P_new.x.array[:] = float(static.P.value)
        self.t = 0.0
        self.reports: list[StepReport] = []
        c = {k: fem.Constant(mesh, float(x)) for k, x in
             dict(dt=1.0, am=am, af=af, beta=beta, rho=self.density, s=float(static.s.value)).items()}
        self._dt = c["dt"]
        u, p = ufl.split(self.w)
        v, q = ufl.split(ufl.TestFunction(self.W))
        dx = ufl.Measure("dx", domain=mesh, subdomain_data=static.cell_tags,
                         metadata={"quadrature_degree": cfg.quadrature_degree})
        ds = ufl.Measure("ds", domain=mesh, subdomain_data=static.facet_tags,
                         metadata={"quadrature_degree": cfg.quadrature_degree})
        a_new = new_acceleration(u, self.u_n, self.v_n, self.a_n, c["dt"], c["beta"])
        a_m = (1 - c["am"]) * a_new + c["am"] * self.a_n
        u_m = (1 - c["af"]) * u + c["af"] * self.u_n
        P_m = (1 - c["af"]) * self.P_new + c["af"] * self.P_n
        I3 = ufl.Identity(3)
        Fm = ufl.variable(I3 + ufl.grad(u_m))
        Jm = ufl.det(Fm)
        stress = sum(ufl.inner(ufl.diff(strain_energy(Fm.T * Fm, m), Fm), ufl.grad(v)) * dx(tag)
                     for tag, m in static.materials.items())
        residual = (c["rho"] * ufl.dot(a_m, v) * dx + stress
                    - p * Jm * ufl.inner(ufl.inv(Fm).T, ufl.grad(v)) * dx
                    - q * (ufl.det(I3 + ufl.grad(u)) - 1) * dx
                    + follower_load(mesh, P_m, Fm, v, ds(static.inner))
                    + end_penalty(mesh, static.ends, penalty_modulus(static), c["s"], u, v, ds))
        self.problem = NonlinearProblem(
            residual, self.w, petsc_options_prefix="venosus_solid_dynamic_",
            form_compiler_options={"quadrature_degree": cfg.quadrature_degree},
            petsc_options=newton_options(cfg) | (LAGGED if self.lagged else {}))
        uu = self.u_n
        Fn = I3 + ufl.grad(uu)
        self._strain = fem.form(sum(strain_energy(Fn.T * Fn, m) * dx(tag)
                                    for tag, m in static.materials.items()))
        self._kinetic = fem.form(0.5 * c["rho"] * ufl.dot(self.v_n, self.v_n) * dx)
        fdim = mesh.topology.dim - 1
        self._inner_dofs = fem.locate_dofs_topological(self.V, fdim, static.facet_tags.find(static.inner))
        self._inner_dofs = self._inner_dofs[self._inner_dofs < self.V.dofmap.index_map.size_local]

    @classmethod
    def from_static(cls, static: StaticWall, pressure: float, stretch: bool = True, **kw) -> DynamicWall:
        """At rest in ``static``'s equilibrium at lumen pressure ``pressure`` (Pa): its end
        displacements applied first when ``stretch`` (and not yet applied), then the pressure."""
        if stretch and float(static.s.value) < 1.0:
            static.stretch()
        static.load(pressure)
        return cls(static, **kw)

    def inner_radius(self, name: str = "end") -> float:
        """The mean deformed radius (m) of the inner edge of end face ``name`` (as StaticWall's)."""
        return StaticWall.inner_radius(self, name)

    _deformed_ring = StaticWall._deformed_ring
