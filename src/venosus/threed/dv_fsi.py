"""The compliant DV bifurcation: partitioned FSI of the IUV / DV / LPV with lumped ends (thesis Sec. 8.2.2,
the FSI rows of Table 8.4, the coupling of the Appendix / Fig. 8.6).

:class:`DVFSI` builds, for a Table 8.4 case and grid:

* the conforming lumen and wall mesh of :func:`venosus.threed.mesh.bifurcation_mesh` (``wall=True``),
  split into a fluid and a solid mesh (:func:`venosus.threed.fsi_mesh.split`; a mesh without wall cells
  is refused);
* the fluid: :class:`~venosus.threed.fluid.NavierStokes` as in the rigid CFD (same faces, backflow
  stabilisation, no tangential velocity on Gamma_IUV), on a moving mesh (:class:`MeshMotion`, harmonic
  extension; the three end faces *slide*: they follow their rim in plane and translate with it, as the
  wall ends are free radially);
* the lumped ends of the rigid CFD (:func:`venosus.threed.ends.bifurcation_ends`, calibrated or not, as
  the :class:`~venosus.threed.cfd.CFDConfig` says) as the face law :class:`LumpedFaces` (coupled every
  flow iteration with the current face area ``A**`` and pressure ``P*``, advanced once per step);
* the wall: the Eq. 8.12 solid of the static analysis (:func:`venosus.threed.wall_static.wall_solid`:
  Table 8.2 materials, mixed u-p incompressible, the Sec. 8.2.2 end constraints) stretched by its end
  displacements ``Delta L`` at zero pressure, then made dynamic (:class:`DynamicWall`, 1200 kg/m^3,
  generalised-alpha, modified Newton with a lagged Jacobian); the fluid mesh starts at the stretched
  wall (:meth:`MeshMotion.place`). Two starts: from rest, the pre-stress by the lumen pressure coming
  from the initialisation ramp of the flow itself (the pressures rise from zero over ``t_ramp``, the
  wall with them), or quasi-static (:meth:`DVFSI.quasi_static`, with ``t_ramp`` 0): the steady
  coupled state at the constant loads found by load stepping
  (:func:`venosus.coupling.quasi_static.quasi_static_start`), from which the cycles start at once
  (from rest the compliant lumen takes seconds to fill through the ends: docs/coupling.md);
* the interface node maps (checked conforming) and the :class:`~venosus.coupling.coupled.CoupledSolver`.

Measurements on the moving mesh:

* the sections (:class:`~venosus.threed.post.SectionSampler`) are made on the reference mesh and sampled
  with the mesh at its reference coordinates (:meth:`MeshMotion.reference`): each section point is a
  point of the ALE map, carried with the mesh; ``h = Vmean / Vmax`` of a section is then the
  moving section's to the extent that the motion near it is a uniform dilation (the wall moves a few
  per cent of the radius), and its area is the reference area (so Q_X / A_X is not the moving
  section's mean velocity: the face flows are, measured on the current mesh);
* the lumen diameter at a section (:class:`SectionDiameter`): twice the mean distance of the deformed
  interface nodes within half a local radius of the section plane from the section axis carried with
  them (the axis moved by the nodes' mean in-plane displacement: a vessel that moves sideways is not a
  wider one), from the replicated interface displacement; ``DPI = max D / min D - 1`` over the last cycle (Eq. 8.9, spline
  extrema of Sec. 8.3.4); ``DPI_DVin`` is the mean over the three sections of the DV-inlet sample volume.
"""

from __future__ import annotations

import copy
import dataclasses
import time

import numpy as np

from venosus.errors import InputError
from venosus.units import MM, MMHG

#: the wall's generalised-alpha spectral radius (about Abaqus' default HHT damping, as the tube's)
RHO_INF = 0.9
#: the fluid facet tags carried to the fluid mesh, and the solid's (the interface is the fluid wall tag)
FLUID_FACETS = (1, 2, 3, 4)
SOLID_FACETS = (4, 11, 12, 13, 15)
#: the quasi-static start (:meth:`DVFSI.quasi_static`; choices, docs/coupling.md): 8 load steps, up to 40
#: at full load to a change of 1e-4 of the interface; pseudo steps of 0.1 s with the mesh's velocity
#: left out of the flow, and up to START_FLOW_ITERATIONS flow iterations per solve
START = dict(dt=0.1, load_steps=8, max_holds=40, rtol=1e-4)
START_FLOW_ITERATIONS = 150
#: the sections whose lumen diameter is followed (DPI)
DIAMETER_SECTIONS = ("DVin_0", "DVin_1", "DVin_2", "DVout")
#: fewest interface nodes that define a section's diameter (a choice)
MIN_DIAMETER_NODES = 8


class SectionDiameter:
    """The lumen diameter at a section from the interface nodes (see the module docstring).

    ``X``: the reference coordinates of the replicated interface displacement nodes (m, (n, 3));
    ``centre``, ``normal``: the section (m); ``radius``: the local lumen radius (m)."""

    def __init__(self, name: str, X: np.ndarray, centre, normal, radius: float):
        c, n = np.asarray(centre, float), np.asarray(normal, float) / np.linalg.norm(normal)
        d = X - c
        axial = d @ n
        radial = d - np.outer(axial, n)
        rho = np.linalg.norm(radial, axis=1)
        half = 0.5 * radius
        for _ in range(4):
            mask = (np.abs(axial) <= half) & (rho >= 0.5 * radius) & (rho <= 1.5 * radius)
            if mask.sum() >= MIN_DIAMETER_NODES:
                break
            half *= 2
        else:
            raise InputError(f"section {name}: {int(mask.sum())} interface nodes within {half * 1e3:.2f} mm of its "
                             f"plane (expected >= {MIN_DIAMETER_NODES}); the wall mesh is too coarse there")
        self.name, self.mask, self.centre, self.normal = name, mask, c, n
        self.X = X[mask]
        self.reference = self.diameter(np.zeros_like(X))

    def diameter(self, displacement: np.ndarray) -> float:
        """The diameter (m) for the interface displacement ``displacement`` ((n, 3), m): about the section
        axis moved by the nodes' mean in-plane displacement (a rigid shift of the ring changes nothing;
        measured on dv unload's wall, where the DV inlet moves 1.4-1.6 mm with the junction, the fixed
        axis read 3-5 times the reference diameter for a lumen 1.2-1.7 times wider)."""
        u = displacement[self.mask]
        d = self.X + u - self.centre
        d -= np.outer(d @ self.normal, self.normal)
        shift = u.mean(axis=0)
        shift -= (shift @ self.normal) * self.normal
        return 2.0 * float(np.mean(np.linalg.norm(d - shift, axis=1)))

    def shift(self, displacement: np.ndarray) -> np.ndarray:
        """The mean displacement (m, (3,)) of the section's ring of nodes: how far the section moved
        (at ``DVin_0``, the isthmus, the DV's insertion point of Sec. 8.3.2)."""
        return np.asarray(displacement, float)[self.mask].mean(axis=0)


class DVFSI:
    """The coupled bifurcation of ``cfg`` (a :class:`venosus.threed.cfd.CFDConfig`: case, grid, step,
    ends) with the coupling components ``algorithm``, ``predictor``, ``convergence``; the wall's
    ``rho_inf``; the wall's end displacements ``delta_l_mm`` (mm per end over Sec. 8.2.2's). Attributes:
    ``geom, calibration, facts, ns, motion, wall, ends, samplers, diameters, fluid, solid, coupled,
    nodes_u, nodes_p, t_setup, delta_l_mm`` and :attr:`dofs`."""

    def __init__(self, comm, cfg, algorithm, predictor, convergence, *, rho_inf: float = RHO_INF, log=None,
                 delta_l_mm: dict | None = None):
        from venosus.coupling import CoupledSolver
        from venosus.thesis import case_inputs
        from venosus.threed import ends as ends_mod
        from venosus.threed import fluid
        from venosus.threed import mesh as mesh_mod
        from venosus.threed.cfd import FACES, WALL
        from venosus.threed.fsi_interface import InterfaceNodes, match
        from venosus.threed.fsi_mesh import split
        from venosus.threed.fsi_solvers import FluidSolver, LumpedFaces, SolidSolver
        from venosus.threed.geometry import Bifurcation
        from venosus.threed.mesh_motion import MeshMotion
        from venosus.threed.post import Section, SectionSampler
        from venosus.threed.solid_dynamic import DynamicWall
        from venosus.threed.wall_static import delta_l, wall_solid

        say = log or (lambda m: None)
        t0 = time.perf_counter()
        self.comm, self.cfg = comm, cfg
        # unused copies for a quasi-static start (its Jacobian model and predictor are its own)
        self._start_parts = (copy.deepcopy(algorithm), copy.deepcopy(predictor), convergence)
        self.geom, self.calibration = mesh_mod.calibrated(comm, Bifurcation.from_case(cfg.case, **cfg.geometry))
        data, facts = mesh_mod.bifurcation_mesh(comm, self.geom, mesh_mod.dv_resolved(cfg.grid, cfg.dv_cells),
                                                wall=True)
        present = set().union(*comm.allgather(set(np.unique(data.cell_tags.values).tolist())))
        if mesh_mod.SOLID not in present:
            raise InputError(f"dv fsi: the mesh of case {cfg.case} grid {cfg.grid} has no wall cells (cell tag "
                             f"{mesh_mod.SOLID}); FSI needs the conforming wall mesh")
        fm, ff = split(data.mesh, data.cell_tags, data.facet_tags, mesh_mod.FLUID, keep=FLUID_FACETS)
        sm, sf = split(data.mesh, data.cell_tags, data.facet_tags, mesh_mod.SOLID, keep=SOLID_FACETS)
        params = fluid.FluidParams(dt=cfg.dt, solver=cfg.solver, scheme=cfg.scheme, convection=cfg.convection,
                                   schur=cfg.schur)
        self.ns = ns = fluid.NavierStokes(fm, ff, FACES, WALL, params, outlets=("IUV", "DV", "LPV"),
                                          no_tangential=("IUV",))
        self.motion = MeshMotion(fm, ff, WALL, (), fluid=ns, sliding=tuple(FACES.values()))
        self.delta_l_mm = delta_l(delta_l_mm)
        static, counts = wall_solid(self.geom, sm, sf, WALL, dL_mm=self.delta_l_mm)
        say(f"wall: {counts['cells']} cells ({counts['dv_cells']} DV); stretching the ends by Delta L "
            + ", ".join(f"{k} {v:.3f}" for k, v in self.delta_l_mm.items()) + " mm")
        static.stretch()
        self.wall = DynamicWall(static, rho_inf=rho_inf, jacobian="lagged")
        self.facts = dict(facts, solid_cells=counts["cells"], solid_dv_cells=counts["dv_cells"])
        faces = self.geom.faces()
        radii = {k: faces[k][2] * MM for k in FACES}
        self.ecfg = ends_mod.EndsConfig(
            PA_IVC_mmHg=case_inputs(cfg.case)["PA_IVC_mmHg"], t_ramp=cfg.t_ramp, wave_speed_m_s=cfg.wave_speed_m_s,
            wave_speed_table=cfg.wave_speed_table, Rc_HeR_mmHg_s_ml=cfg.Rc_HeR_mmHg_s_ml, rho=params.rho,
            ivc_waveform=cfg.ivc_waveform, A_wave_extra_mmHg=cfg.A_wave_extra_mmHg)
        self.ends = ends_mod.bifurcation_ends(self.ecfg, radii, {k: ns.area(k) for k in FACES})
        self.samplers = {name: SectionSampler(fm, Section(c * MM, nrm, r * MM), n=cfg.section_points)
                         for name, (c, nrm, r) in self.geom.sections().items()}
        wf, si = ff.find(WALL), sf.find(WALL)
        nu_f = InterfaceNodes(self.motion.V, wf, "fluid wall")
        nu_s = InterfaceNodes(self.wall.V, si, "solid lumen", reference=nu_f.X)
        np_f = InterfaceNodes(ns.Q, wf, "fluid wall")
        np_s = InterfaceNodes(self.wall.Q, si, "solid lumen", reference=np_f.X)
        match(nu_f, nu_s)
        match(np_f, np_s)
        self.nodes_u, self.nodes_p = nu_f, np_f
        self.fluid = FluidSolver(ns, self.motion, nu_f, np_f, LumpedFaces(self.ends))
        self.solid = SolidSolver(self.wall, nu_s, np_s)
        # the fluid mesh starts at the stretched wall, at rest
        from dolfinx import fem

        start = fem.Function(self.motion.V)
        nu_f.scatter(self.solid.output()["displacement"], start.x.array)
        self.motion.place(start)
        self.coupled = CoupledSolver(self.fluid, self.solid, algorithm, predictor, convergence, dt=cfg.dt,
                                     keep_history=False)
        sections = self.geom.sections()
        self.diameters = {}
        for name in DIAMETER_SECTIONS:
            c, nrm, _ = sections[name]
            s_axial = float(np.dot(c, self.geom.dv_direction))
            self.diameters[name] = SectionDiameter(name, nu_f.X, c * MM, nrm, self.geom.dv_radius(s_axial) * MM)
        self.t_setup = time.perf_counter() - t0

    def close(self) -> None:
        """Destroy the solvers' PETSc objects with direct factorisations (the dynamic and static walls'
        Newton solves, the displacement control, the flow's and the mesh motion's linear solvers) in this
        fixed order on every rank, then collect: at exit, the garbage collector destroyed them in a
        different order on the two ranks, and their collective MUMPS finalisations deadlocked (measured:
        both ranks in ``NonlinearProblem.__del__`` after the run had written everything)."""
        import gc

        self.wall.close()
        self.wall.static.close()
        for ksp in (getattr(self.ns, "ksp", None), getattr(self.motion, "_ksp", None)):
            if ksp is not None:
                ksp.destroy()
        gc.collect()

    def quasi_static(self, start, log=None) -> dict:
        """The quasi-static start (``start``: a :class:`~venosus.coupling.quasi_static.QuasiStatic`): the
        lumped ends held at fractions of their constant loads (:func:`venosus.threed.ends.hold`), the
        fluid and wall stepped with ``start.dt`` to the steady coupled state, then every clock at
        t = 0 with zero rates. Needs ``cfg.t_ramp`` 0 (the cycles start at once). Returns the report
        (:meth:`QuasiStaticReport.as_dict`) with the pseudo step, the tolerance, the seconds it took
        and the lumen diameters it reached; raises :class:`~venosus.errors.ConvergenceError`."""
        from venosus.coupling.quasi_static import quasi_static_start
        from venosus.threed import ends as ends_mod
        from venosus.threed.fsi_solvers import StaticSolidSolver

        if self.cfg.t_ramp != 0:
            raise InputError(f"dv fsi: a quasi-static start runs without a ramp (t_ramp 0), not {self.cfg.t_ramp} s")
        algorithm, predictor, convergence = self._start_parts
        t0 = time.perf_counter()
        static = StaticSolidSolver(self.wall, self.solid.nodes_u, self.solid.nodes_p)
        self.wall.static.log = log  # tells of halved load increments
        params = self.ns.params
        self.ns.params = dataclasses.replace(params, max_iter=max(params.max_iter, START_FLOW_ITERATIONS))
        self.fluid.still_mesh = True
        try:
            # the UV compartment's face-law slope dt / C as in the ramp's steps (ends.hold)
            uv = ends_mod.RAMP_COMPLIANCE_FACTOR * start.dt / self.cfg.dt
            rep = quasi_static_start(self.fluid, static, algorithm, predictor, convergence, start,
                                     lambda f: ends_mod.hold(self.ends, f, uv), t_end=0.0, log=log)
        finally:
            ends_mod.end_hold(self.ends)
            self.wall.static.log = None
            self.ns.params = params
            self.fluid.still_mesh = False
        out = rep.as_dict() | {"dt_s": start.dt, "rtol": start.rtol, "seconds": time.perf_counter() - t0,
                               "wall": "static (StaticWall.load_field)"}
        out["diameters_mm"] = {k[2:-3]: v for k, v in self.diameter_columns(self.solid.output()).items()}
        out["face_pressures_mmHg"] = {k: self.ns.face_pressure[k] / MMHG for k in self.ns.faces}
        return out

    @property
    def dofs(self) -> dict:
        """Global unknowns: fluid, solid (displacement and pressure), mesh motion, interface nodes."""
        W = self.wall.W
        return {"fluid": self.ns.dofs, "solid": W.dofmap.index_map.size_global * W.dofmap.index_map_bs,
                "mesh_motion": self.motion.V.dofmap.index_map.size_global * 3,
                "interface_displacement_nodes": self.nodes_u.size, "interface_pressure_nodes": self.nodes_p.size}

    def diameter_columns(self, x) -> dict[str, float]:
        """``{"D_<section>_mm": ...}`` of the interface displacement ``x`` (replicated)."""
        d = x["displacement"]
        return {f"D_{k}_mm": s.diameter(d) / MM for k, s in self.diameters.items()}
