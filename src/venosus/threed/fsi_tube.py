"""The 3D flexible tube of the FSI coupling literature: its parameters and its conforming meshes.

The benchmark (Formaggia et al., Comput. Methods Appl. Mech. Engrg. 191 (2001) 561-582; used for
IQN-ILS by Degroote et al., Comput. Struct. 87 (2009) 793-801): a straight tube of length 0.05 m,
inner radius 5 mm and wall 1 mm, wall ``E = 3e5 Pa``, ``nu = 0.3``, density 1200 kg/m^3, clamped at
both ends; blood-like fluid 1000 kg/m^3, 3 mPa s, at rest; an inlet pressure of 1333.2 Pa (10 mmHg)
for the first 3 ms, then zero, and zero pressure at the outlet; 100 steps of 0.1 ms. The pressure
pulse travels at about the Moens-Korteweg speed ``c = sqrt(E H / (2 rho R)) = 5.48 m/s``.

:func:`tube_meshes` meshes the lumen and the wall as one gmsh model (the wall cut from the outer
cylinder, the two fragmented so they share one surface mesh), then splits it into the fluid and the
solid mesh (:func:`dolfinx.mesh.create_submesh`): their interface nodes are the same gmsh nodes,
which :mod:`venosus.threed.fsi_interface` relies on. Second-order
tetrahedra of size ``h`` in the core and ``h_wall`` near and in the wall. Facets are tagged by
position (:data:`FLUID_TAGS`, :data:`SOLID_TAGS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from venosus.errors import InputError

#: facet tags of the fluid mesh
FLUID_TAGS = {"inlet": 1, "outlet": 2, "wall": 3}
#: facet tags of the solid mesh
SOLID_TAGS = {"inner": 1, "outer": 2, "start": 3, "end": 4}
#: the named grids of ``venosus fsi tube --grid``: element size in the lumen's core and in the wall (m)
GRIDS = {"coarse": (2.0e-3, 2.0e-3), "fine": (1.25e-3, 1.0e-3)}


@dataclass(frozen=True)
class TubeBenchmark:
    """The flexible tube's data (SI units); the defaults are the benchmark's."""

    length: float = 0.05            # m
    radius: float = 5.0e-3          # m, inner (lumen) radius
    thickness: float = 1.0e-3       # m
    E: float = 3.0e5                # Pa
    nu: float = 0.3                 # -
    wall_density: float = 1200.0    # kg/m^3
    rho: float = 1000.0             # kg/m^3, fluid
    mu: float = 3.0e-3              # Pa s
    pressure: float = 1333.2        # Pa, inlet pressure of the pulse
    pulse: float = 3.0e-3           # s, duration of the pulse
    dt: float = 1.0e-4              # s
    steps: int = 100

    def __post_init__(self):
        for name in ("length", "radius", "thickness", "E", "wall_density", "rho", "mu", "pulse", "dt"):
            if not getattr(self, name) > 0:
                raise InputError(f"flexible tube: {name} must be > 0, not {getattr(self, name)}")
        if not -1.0 < self.nu < 0.5:
            raise InputError(f"flexible tube: nu must lie in (-1, 0.5), not {self.nu}")

    @property
    def moens_korteweg(self) -> float:
        """``sqrt(E H / (2 rho R))`` (m/s), the thin-wall wave speed (5.48 m/s for the benchmark)."""
        return math.sqrt(self.E * self.thickness / (2.0 * self.rho * self.radius))

    def lame_displacement(self, p: float) -> float:
        """Lame's thick cylinder in plane strain (the clamped tube far from its ends): the lumen's radial
        displacement (m) under the pressure ``p`` (Pa), ``(1 + nu) p R^2 / (E (Ro^2 - R^2)) ((1 - 2 nu) R +
        Ro^2 / R)`` with ``Ro = R + H`` (0.1208 mm at 1333.2 Pa)."""
        R, Ro, nu = self.radius, self.radius + self.thickness, self.nu
        return (1 + nu) * p * R ** 2 / (self.E * (Ro ** 2 - R ** 2)) * ((1 - 2 * nu) * R + Ro ** 2 / R)

    @property
    def lame_wave_speed(self) -> float:
        """``1 / sqrt(rho D)`` (m/s) with the distensibility ``D = (dA/dp) / A = 2 u_r / (R p)`` of
        :meth:`lame_displacement`: the long-wave speed of the thick, axially clamped wall (5.25 m/s)."""
        D = 2.0 * self.lame_displacement(1.0) / self.radius
        return 1.0 / math.sqrt(self.rho * D)

    def inlet_pressure(self, t: float) -> float:
        """The inlet pressure at time ``t`` (Pa): ``pressure`` while ``t <= pulse`` (to round-off), else 0."""
        return self.pressure if t <= self.pulse * (1.0 + 1e-9) else 0.0


#: the cell tags of the lumen and the wall in :func:`mesh_model`
FLUID_CELLS, WALL_CELLS = 1, 2


def mesh_model(bench: TubeBenchmark, h: float, h_wall: float, fluid_tag: int = FLUID_CELLS,
               wall_tag: int = WALL_CELLS) -> None:
    """Build and mesh the lumen and the wall in the current gmsh session (a model "fsi_tube"): the two
    volumes fragmented, physical volumes ``fluid_tag`` and ``wall_tag``, size ``h`` in the lumen's core
    and ``h_wall`` from half a cell inside the lumen outwards, P2."""
    import gmsh

    R, H, L = bench.radius, bench.thickness, bench.length
    gmsh.model.add("fsi_tube")
    occ = gmsh.model.occ
    lumen = occ.addCylinder(0, 0, 0, 0, 0, L, R)
    outer = occ.addCylinder(0, 0, 0, 0, 0, L, R + H)
    wall, _ = occ.cut([(3, outer)], [(3, lumen)], removeTool=False)
    occ.fragment([(3, lumen)], wall)
    occ.synchronize()
    vols = sorted(gmsh.model.getEntities(3), key=lambda e: -occ.getMass(*e))
    # the lumen is the larger volume (pi R^2 L against pi (2 R H + H^2) L)
    gmsh.model.addPhysicalGroup(3, [vols[0][1]], fluid_tag, name="fluid")
    gmsh.model.addPhysicalGroup(3, [vols[1][1]], wall_tag, name="wall")
    field = gmsh.model.mesh.field
    field.add("Cylinder", 1)
    for key, value in dict(Radius=R - 0.5 * h, VIn=h, VOut=h_wall, XCenter=0.0, YCenter=0.0, ZCenter=0.5 * L,
                           XAxis=0.0, YAxis=0.0, ZAxis=2.0 * L).items():
        field.setNumber(1, key, value)
    field.setAsBackgroundMesh(1)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.model.mesh.generate(3)
    gmsh.model.mesh.setOrder(2)


def tube_meshes(comm, bench: TubeBenchmark, h: float, h_wall: float | None = None):
    """``(fluid, fluid_facets, solid, solid_facets)``: the conforming P2 meshes of the lumen and the
    wall: element size ``h`` (m) in the lumen's core and ``h_wall`` (default ``h``) from half a cell
    inside the lumen outwards, through the wall."""
    from mpi4py import MPI  # noqa: F401
    import gmsh
    from dolfinx import mesh as dmesh
    from dolfinx.io import gmsh as gmshio

    h_wall = h if h_wall is None else h_wall
    if not (h > 0 and h_wall > 0):
        raise InputError(f"flexible tube mesh: element sizes {h}, {h_wall} m must be positive")
    R, H, L = bench.radius, bench.thickness, bench.length
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        if comm.rank == 0:
            mesh_model(bench, h, h_wall)
        data = gmshio.model_to_mesh(gmsh.model, comm, 0, gdim=3)
    finally:
        gmsh.finalize()
    whole, cells = data.mesh, data.cell_tags
    tol = 1e-6 * L

    def sub(tag, planes, surfaces):
        """The submesh of cell tag ``tag``, its facets tagged: the ``planes`` first (end faces, all
        vertices on them), then the ``surfaces`` (cylinders) among the remaining boundary facets."""
        m, *_ = dmesh.create_submesh(whole, 3, cells.find(tag))
        m.topology.create_connectivity(2, 3)
        found, values = [], []
        for value, where in planes:
            found.append(dmesh.locate_entities_boundary(m, 2, where))
            values.append(np.full(len(found[-1]), value, dtype=np.int32))
        taken = np.concatenate(found)
        for value, where in surfaces:
            f = np.setdiff1d(dmesh.locate_entities_boundary(m, 2, where), taken)
            found.append(f)
            values.append(np.full(len(f), value, dtype=np.int32))
        f, v = np.concatenate(found), np.concatenate(values)
        order = np.argsort(f)
        return m, dmesh.meshtags(m, 2, f[order].astype(np.int32), v[order])

    r = lambda x: np.hypot(x[0], x[1])
    start, end = (lambda x: np.abs(x[2]) < tol), (lambda x: np.abs(x[2] - L) < tol)
    on_lumen = lambda x: np.abs(r(x) - R) < 1e-3 * R
    fluid, ffacets = sub(FLUID_CELLS, [(FLUID_TAGS["inlet"], start), (FLUID_TAGS["outlet"], end)],
                         [(FLUID_TAGS["wall"], on_lumen)])
    solid, sfacets = sub(WALL_CELLS, [(SOLID_TAGS["start"], start), (SOLID_TAGS["end"], end)],
                         [(SOLID_TAGS["inner"], on_lumen),
                          (SOLID_TAGS["outer"], lambda x: np.abs(r(x) - R - H) < 1e-3 * R)])
    return fluid, ffacets, solid, sfacets
