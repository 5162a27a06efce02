"""The 3D flexible tube coupled: fluid, wall, interface and coupled solver, and its measurements.

:class:`TubeFSI` builds the benchmark of :mod:`venosus.threed.fsi_tube` on one of its grids: the
conforming meshes, the Navier-Stokes solver on the moving lumen mesh (P2-P1, inlet pressure pulse and
zero outlet pressure, backflow stabilisation on both faces), the harmonic mesh motion with the end
faces fixed, the clamped elastic wall (:class:`~venosus.threed.solid_elastic.ElasticWall`), the
interface node maps (checked conforming), the two coupling adapters and the
:class:`~venosus.coupling.coupled.CoupledSolver`. :meth:`TubeFSI.probes` reads the wall pressure and
the radial wall displacement at the probe sections from the interface vectors.

Measures (every rank computes them from the replicated interface vectors):

* probe pressure: the mean of the interface pressure (P1 nodes) with ``|z - z_probe| <= h / 2``;
* probe displacement: the mean radial displacement ``u . e_r`` of the interface P2 nodes there;
* wave speed (:func:`venosus.coupling.pulse.front_speed`): the distance between the first and the
  last probe over the time between the passages of the pulse's front, each the first time the probe's
  pressure reaches half of its own maximum (linear interpolation between steps).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from venosus.errors import InputError
from venosus.threed.fsi_tube import FLUID_TAGS, GRIDS, SOLID_TAGS, TubeBenchmark, tube_meshes

#: probe sections: name, fraction of the length
PROBES = (("quarter", 0.25), ("mid", 0.5), ("three_quarters", 0.75))
#: generalised-alpha spectral radius of the wall by default: 0.9, about Abaqus' default HHT damping
#: (alpha = -0.05); 1 is the undamped trapezoidal rule (a choice, not the benchmark's)
RHO_INF = 0.9


@dataclass(frozen=True)
class TubeNumerics:
    """The numerical choices of a flexible-tube run (each documented in docs/coupling.md)."""

    grid: str = "coarse"          # GRIDS key
    solver: str = "lagged"        # the fluid's linear solver (venosus.threed.choices.SOLVERS)
    scheme: str = "be"            # the fluid's time levels (and the mesh velocity's)
    material: str = "linear"      # the wall (venosus.threed.solid_elastic.MATERIALS)
    rho_inf: float = RHO_INF      # the wall's generalised-alpha spectral radius
    fluid_rtol: float = 1e-5      # the flow step's nonlinear tolerance (FluidParams' default)

    def __post_init__(self):
        if self.grid not in GRIDS:
            raise InputError(f"flexible tube: grid {self.grid!r}, expected one of {', '.join(GRIDS)}")


class TubeFSI:
    """The coupled flexible tube (see the module docstring); ``algorithm``, ``predictor`` and
    ``convergence`` are the :mod:`venosus.coupling` components of the coupled solver. ``outlet``: a
    :class:`venosus.threed.coupling.LumpedEnd` on the outlet instead of the benchmark's zero pressure
    (the inlet then is a zero resistance to the inlet pressure: the same pulse, through the lumped path)."""

    def __init__(self, comm, bench: TubeBenchmark, numerics: TubeNumerics, algorithm, predictor, convergence,
                 outlet=None):
        from venosus.coupling import CoupledSolver
        from venosus.threed.fluid import FluidParams, NavierStokes
        from venosus.threed.fsi_interface import InterfaceNodes, match
        from venosus.lumped import Resistance, ResistanceState
        from venosus.threed.coupling import LumpedEnd
        from venosus.threed.fsi_solvers import FluidSolver, LumpedFaces, PrescribedPressures, SolidSolver
        from venosus.threed.mesh_motion import MeshMotion
        from venosus.threed.solid_elastic import ElasticWall

        t0 = time.perf_counter()
        self.bench, self.numerics, self.comm = bench, numerics, comm
        self.h, self.h_wall = GRIDS[numerics.grid]
        fm, ff, sm, sf = tube_meshes(comm, bench, self.h, self.h_wall)
        self.t_mesh = time.perf_counter() - t0
        params = FluidParams(rho=bench.rho, mu=bench.mu, dt=bench.dt, solver=numerics.solver,
                             scheme=numerics.scheme, rtol=numerics.fluid_rtol)
        faces = {"inlet": FLUID_TAGS["inlet"], "outlet": FLUID_TAGS["outlet"]}
        self.ns = NavierStokes(fm, ff, faces, FLUID_TAGS["wall"], params, outlets=("inlet", "outlet"))
        self.motion = MeshMotion(fm, ff, FLUID_TAGS["wall"], tuple(faces.values()), fluid=self.ns)
        self.wall = ElasticWall(sm, sf, SOLID_TAGS["inner"], (SOLID_TAGS["start"], SOLID_TAGS["end"]), bench.E,
                                bench.nu, bench.wall_density, rho_inf=numerics.rho_inf, material=numerics.material)
        wf, si = ff.find(FLUID_TAGS["wall"]), sf.find(SOLID_TAGS["inner"])
        nu_f = InterfaceNodes(self.motion.V, wf, "fluid wall")
        nu_s = InterfaceNodes(self.wall.V, si, "solid lumen", reference=nu_f.X)
        np_f = InterfaceNodes(self.ns.Q, wf, "fluid wall")
        np_s = InterfaceNodes(self.wall.Q, si, "solid lumen", reference=np_f.X)
        match(nu_f, nu_s)
        match(np_f, np_s)
        self.nodes_u, self.nodes_p = nu_f, np_f

        law = PrescribedPressures({"inlet": bench.inlet_pressure, "outlet": lambda t: 0.0}) if outlet is None \
            else LumpedFaces({"outlet": outlet, "inlet": LumpedEnd(Resistance(0.0), ResistanceState(0.0, 0.0, 0.0),
                                                                    forcing=bench.inlet_pressure)})
        self.fluid = FluidSolver(self.ns, self.motion, nu_f, np_f, law)
        self.solid = SolidSolver(self.wall, nu_s, np_s)
        self.coupled = CoupledSolver(self.fluid, self.solid, algorithm, predictor, convergence, dt=bench.dt,
                                     keep_history=False)
        self.t_setup = time.perf_counter() - t0
        # probe masks on the replicated interface vectors
        L = bench.length
        Xu, Xp = nu_f.X, np_f.X
        self._er = np.zeros_like(Xu)
        r = np.hypot(Xu[:, 0], Xu[:, 1])
        self._er[:, 0], self._er[:, 1] = Xu[:, 0] / r, Xu[:, 1] / r
        self._mask_p, self._mask_u = {}, {}
        for name, f in PROBES:
            self._mask_p[name] = np.abs(Xp[:, 2] - f * L) <= 0.5 * self.h
            self._mask_u[name] = np.abs(Xu[:, 2] - f * L) <= 0.5 * self.h
            if not (self._mask_p[name].any() and self._mask_u[name].any()):
                raise InputError(f"flexible tube: no interface node within h/2 of the {name} probe")

    @property
    def dofs(self) -> dict:
        """Global unknowns: fluid (velocity and pressure), solid (displacement), mesh motion, and the
        interface sizes (nodes)."""
        V = self.wall.V
        return {"fluid": self.ns.dofs, "solid": V.dofmap.index_map.size_global * V.dofmap.index_map_bs,
                "mesh_motion": self.motion.V.dofmap.index_map.size_global * 3,
                "interface_displacement_nodes": self.nodes_u.size, "interface_pressure_nodes": self.nodes_p.size}

    def probes(self, x, y) -> dict:
        """``{"p_<probe>": Pa, "dr_<probe>": m}`` of the interface displacement ``x`` and pressure ``y``."""
        p, d = y["pressure"], x["displacement"]
        radial = np.einsum("ij,ij->i", d, self._er)
        out = {f"p_{k}": float(p[m].mean()) for k, m in self._mask_p.items()}
        out |= {f"dr_{k}": float(radial[m].mean()) for k, m in self._mask_u.items()}
        return out
