"""A compressible elastic wall with inertia, clamped at its ends: the solid of the 3D flexible tube.

The tube benchmark of the coupling literature (:mod:`venosus.threed.fsi_tube`) specifies a linear
elastic wall (``E``, ``nu``). Two materials (``material=``):

* ``"linear"`` (the benchmark's): Hooke's law in the small-strain tensor ``eps = sym grad u``,
  ``Psi = lambda / 2 (tr eps)^2 + mu eps : eps``, the lumen pressure on the reference surface; the
  step is a linear problem with a constant matrix (for a constant ``dt``), so its LU factorisation is
  made once and each solve is one back-substitution (checked: one Newton iteration per step);
* ``"svk"``: Saint Venant-Kirchhoff, ``Psi(C) = lambda / 2 (tr E)^2 + mu tr(E^2)``, ``E = (C - I)/2``
  (:func:`svk_energy`, a pure UFL function of ``C``), the same law for finite strains, with the
  follower load of :func:`venosus.threed.solid.follower_load`; modified Newton on the first
  factorisation (lagged, persisting across steps), each iteration's residual exact.

with ``lambda = E nu / ((1 + nu)(1 - 2 nu))`` and ``mu = E / (2 (1 + nu))``. Displacement-only P2
elements (``nu = 0.3`` is far from incompressible); the end faces are clamped (``u = 0``, a Dirichlet
condition). Time stepping, checkpoints and measurements are those of
:class:`venosus.threed.solid_alpha.AlphaWall` (generalised-alpha).
"""

from __future__ import annotations

import numpy as np

from venosus.errors import InputError
from venosus.threed.solid import LAGGED, SolidConfig, follower_load, newton_options
from venosus.threed.solid_alpha import AlphaWall, StepReport, alpha_parameters, new_acceleration


def lame(E: float, nu: float) -> tuple[float, float]:
    """``(lambda, mu)`` (Pa) of Young's modulus ``E`` (Pa) and Poisson's ratio ``nu``."""
    if not (E > 0 and -1.0 < nu < 0.5):
        raise InputError(f"elastic wall: E = {E} Pa must be > 0 and nu = {nu} in (-1, 0.5)")
    return E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))


#: the materials of ``ElasticWall(material=...)``
MATERIALS = ("linear", "svk")


def hooke_energy(eps, E: float, nu: float):
    """The small-strain (Hooke) energy density (J/m^3) of the strain tensor ``eps``."""
    import ufl

    lam, mu = lame(E, nu)
    return 0.5 * lam * ufl.tr(eps) ** 2 + mu * ufl.inner(eps, eps)


def svk_energy(C, E: float, nu: float):
    """The Saint Venant-Kirchhoff energy density (J/m^3) as a UFL expression of ``C``."""
    import ufl

    lam, mu = lame(E, nu)
    G = 0.5 * (C - ufl.Identity(3))
    return 0.5 * lam * ufl.tr(G) ** 2 + mu * ufl.inner(G, G)



class ElasticWall(AlphaWall):
    """The Saint Venant-Kirchhoff wall on ``mesh`` (facet tags ``facet_tags``), lumen surface tag
    ``inner``, clamped faces ``clamped`` (tags), Young's modulus ``E`` (Pa), Poisson's ratio ``nu``,
    density ``density`` (kg/m^3), generalised-alpha ``rho_inf``; ``config`` gives the quadrature
    degree and the Newton tolerances (:class:`venosus.threed.solid.SolidConfig`)."""

    label = "elastic wall"

    def __init__(self, mesh, facet_tags, inner: int, clamped, E: float, nu: float, density: float,
                 rho_inf: float = 1.0, material: str = "linear", config: SolidConfig | None = None):
        import mpi4py  # noqa: F401
        import ufl
        from dolfinx import fem
        from dolfinx.fem.petsc import NonlinearProblem

        lame(E, nu)
        if material not in MATERIALS:
            raise InputError(f"elastic wall: material {material!r}, expected one of {', '.join(MATERIALS)}")
        self.material = material
        if not density > 0:
            raise InputError(f"elastic wall: density must be positive, not {density} kg/m^3")
        self.mesh, self.config = mesh, config or SolidConfig()
        self.E, self.nu, self.density, self.rho_inf = float(E), float(nu), float(density), float(rho_inf)
        am, af, gamma, beta = alpha_parameters(self.rho_inf)
        self.alpha_m, self.alpha_f, self.gamma, self.beta = am, af, gamma, beta
        self.V = self.W = fem.functionspace(mesh, ("Lagrange", 2, (3,)))
        self._umap = np.arange(len(fem.Function(self.V).x.array))
        self.Q = fem.functionspace(mesh, ("Lagrange", 1))
        self.w = fem.Function(self.W, name="displacement")
        self.u_n, self.v_n, self.a_n = (fem.Function(self.V) for _ in range(3))
        self.P_n, self.P_new = fem.Function(self.Q), fem.Function(self.Q)
        self.t = 0.0
        self.reports: list[StepReport] = []
        self.lagged, self.jacobians = True, 0  # modified Newton (LAGGED below)
        self._init_counters()
        fdim = mesh.topology.dim - 1
        mesh.topology.create_connectivity(fdim, mesh.topology.dim)
        clamped_facets = np.concatenate([facet_tags.find(int(t)) for t in np.atleast_1d(clamped)])
        if mesh.comm.allreduce(len(clamped_facets)) == 0:
            raise InputError(f"elastic wall: no facets with the clamped tags {list(np.atleast_1d(clamped))}")
        zero = fem.Function(self.V)
        self.bcs = [fem.dirichletbc(zero, fem.locate_dofs_topological(self.V, fdim, clamped_facets))]
        c = {k: fem.Constant(mesh, float(x)) for k, x in
             dict(dt=1.0, am=am, af=af, beta=beta, rho=self.density).items()}
        self._dt = c["dt"]
        qd = {"quadrature_degree": self.config.quadrature_degree}
        dx = ufl.Measure("dx", domain=mesh, metadata=qd)
        ds = ufl.Measure("ds", domain=mesh, subdomain_data=facet_tags, metadata=qd)
        u, v = self.w, ufl.TestFunction(self.V)
        a_new = new_acceleration(u, self.u_n, self.v_n, self.a_n, c["dt"], c["beta"])
        a_m = (1 - c["am"]) * a_new + c["am"] * self.a_n
        u_m = (1 - c["af"]) * u + c["af"] * self.u_n
        P_m = (1 - c["af"]) * self.P_new + c["af"] * self.P_n
        I3 = ufl.Identity(3)
        if material == "linear":
            eps = ufl.variable(ufl.sym(ufl.grad(u_m)))
            stress = ufl.inner(ufl.diff(hooke_energy(eps, self.E, self.nu), eps), ufl.sym(ufl.grad(v)))
            load = follower_load(mesh, P_m, I3, v, ds(int(inner)))  # F = I: on the reference surface
            energy = hooke_energy(ufl.sym(ufl.grad(self.u_n)), self.E, self.nu)
        else:
            Fm = ufl.variable(I3 + ufl.grad(u_m))
            stress = ufl.inner(ufl.diff(svk_energy(Fm.T * Fm, self.E, self.nu), Fm), ufl.grad(v))
            load = follower_load(mesh, P_m, Fm, v, ds(int(inner)))
            Fn = I3 + ufl.grad(self.u_n)
            energy = svk_energy(Fn.T * Fn, self.E, self.nu)
        residual = c["rho"] * ufl.dot(a_m, v) * dx + stress * dx + load
        options = newton_options(self.config) | LAGGED
        self.problem = NonlinearProblem(residual, self.w, bcs=self.bcs, petsc_options_prefix="venosus_elastic_wall_",
                                        form_compiler_options=qd, petsc_options=options)
        self._strain = fem.form(energy * dx)
        self._kinetic = fem.form(0.5 * c["rho"] * ufl.dot(self.v_n, self.v_n) * dx)
        self._inner_dofs = fem.locate_dofs_topological(self.V, fdim, facet_tags.find(int(inner)))
        self._inner_dofs = self._inner_dofs[self._inner_dofs < self.V.dofmap.index_map.size_local]
