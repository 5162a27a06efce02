"""A straight thick-walled tube for the wall solid, and its check against the tube model.

:func:`tube_mesh` meshes a hollow circular cylinder (inner radius ``Ri``, thickness ``H``, length
``L``; second-order tetrahedra, size ``H / layers``) with facet tags :data:`TUBE_TAGS`.
:func:`tube_solid` makes it a :class:`~venosus.threed.solid.StaticWall` with the end constraints of
Sec. 8.2.2 (an axial stretch ``lambda_z`` shared by the two ends). Under uniform pressure the 3D solution
is the axisymmetric one of :func:`venosus.wall.tube.inflate`, which the tests compare it with
(``tests/threed/test_solid.py``; the numbers are in docs/threed.md).
"""

from __future__ import annotations

import numpy as np

from venosus.threed.solid import EndFrame, SolidConfig, StaticWall, WallMaterial

TUBE_TAGS = {"inner": 1, "outer": 2, "start": 3, "end": 4}
#: the one cell region of the tube
TUBE_CELLS = 1


def tube_mesh(comm, Ri: float, H: float, L: float, layers: int = 2):
    """The meshed tube (``dolfinx.io.gmsh.MeshData``), lengths in m, axis along z from z = 0."""
    import mpi4py  # noqa: F401
    import gmsh
    from dolfinx.io import gmsh as gmshio

    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        if comm.rank == 0:
            gmsh.model.add("tube")
            occ = gmsh.model.occ
            outer = occ.addCylinder(0, 0, 0, 0, 0, L, Ri + H)
            inner = occ.addCylinder(0, 0, 0, 0, 0, L, Ri)
            (vol,), _ = occ.cut([(3, outer)], [(3, inner)])
            occ.synchronize()
            groups = {k: [] for k in TUBE_TAGS}
            for _, s in gmsh.model.getBoundary([vol], oriented=False):
                x, y, z = occ.getCenterOfMass(2, s)
                if abs(z) < 1e-9 * L:
                    groups["start"].append(s)
                elif abs(z - L) < 1e-9 * L:
                    groups["end"].append(s)
                else:
                    lo, hi = gmsh.model.getParametrizationBounds(2, s)
                    px, py, _ = gmsh.model.getValue(2, s, 0.5 * (np.asarray(lo) + np.asarray(hi)))
                    groups["inner" if np.hypot(px, py) < Ri + 0.5 * H else "outer"].append(s)
            for name, tag in TUBE_TAGS.items():
                gmsh.model.addPhysicalGroup(2, groups[name], tag, name=name)
            gmsh.model.addPhysicalGroup(3, [vol[1]], TUBE_CELLS, name="wall")
            size = H / layers
            gmsh.option.setNumber("Mesh.MeshSizeMin", size)
            gmsh.option.setNumber("Mesh.MeshSizeMax", size)
            gmsh.model.mesh.generate(3)
            gmsh.model.mesh.setOrder(2)
        return gmshio.model_to_mesh(gmsh.model, comm, 0, gdim=3)
    finally:
        gmsh.finalize()


def tube_solid(data, material: WallMaterial, Ri: float, H: float, L: float, lambda_z: float = 1.0,
               config: SolidConfig | None = None) -> StaticWall:
    """The tube of ``data`` (:func:`tube_mesh`) as a wall solid; each end is displaced by
    ``(lambda_z - 1) L / 2`` along its outward normal."""
    dL = 0.5 * (lambda_z - 1.0) * L
    ends = (EndFrame("start", TUBE_TAGS["start"], (0.0, 0.0, 0.0), (0.0, 0.0, -1.0), Ri, dL),
            EndFrame("end", TUBE_TAGS["end"], (0.0, 0.0, L), (0.0, 0.0, 1.0), Ri, dL))
    return StaticWall(data.mesh, data.cell_tags, data.facet_tags, {TUBE_CELLS: material},
                      TUBE_TAGS["inner"], ends, H, config or SolidConfig())
