"""gmsh meshes of the bifurcation: tagged faces, wall refinement, grid levels 1-4, XDMF output.

The fluid mesh is tetrahedral (P2-P1 needs simplices) and second order: curved facets on the wall
are what make pipe flow accurate (``shared/notes/3d-stack-probes.md``). Instead of the wedge layers
of the thesis the size field grows linearly with the distance d from the wall,
``h(d) = min(h_wall + k d, h_max)``, which resolves the wall layer of every vessel in proportion to
its own radius (the DV gets a fine mesh, the wide IUV a coarser core). Levels 1-4 were calibrated on
case 2 to come close to the cell counts of thesis Table 8.5 (4 392, 28 304, 139 278, 320 536).

Facet tags: Gamma_IUV = 1, Gamma_DV = 2, Gamma_LPV = 3, wall = 4. Cell tags: fluid 1, wall solid 2.
The wall solid (``wall=True``) is the lumen grown by the thickness D/H of Sec. 8.2.2, fragmented with
the fluid so that both meshes share the interface nodes; its facets are tagged 11, 12, 13 (annular
ends at Gamma_IUV/DV/LPV) and 15 (outer surface); the interface keeps the fluid's wall tag 4.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from venosus.errors import ComputationError, ConvergenceError, InputError, VenosusError
from venosus.threed.geometry import Bifurcation
from venosus.units import MM  # gmsh models are in mm, DOLFINx meshes in m

TAGS = {"IUV": 1, "DV": 2, "LPV": 3, "wall": 4}
SOLID_TAGS = {"IUV": 11, "DV": 12, "LPV": 13, "interface": 14, "outer": 15}
FLUID, SOLID = 1, 2


@dataclass(frozen=True)
class GridLevel:
    """Size field in mm: h(d) = min(h_wall + growth * d, h_max), d = distance to the wall; with
    ``dv_across`` > 0 also at most ``r(s) / dv_across`` in and around the DV (:func:`dv_resolved`)."""

    h_wall: float
    growth: float
    h_max: float
    dv_across: float = 0.0


#: one size profile scaled by a factor f per level (cells ~ f^-3); the profile gave 96 054 cells on
#: case 2 at f = 1, and f was chosen to land near the counts of Table 8.5
_BASE = GridLevel(h_wall=0.21, growth=0.35, h_max=0.95)
_FACTORS = {1: 3.30, 2: 1.50, 3: 0.884, 4: 0.669}
LEVELS = {k: GridLevel(_BASE.h_wall * f, _BASE.growth * f, _BASE.h_max * f) for k, f in _FACTORS.items()}


#: the most cells across the local DV radius a grid may ask for (a bound on the work, not a choice of model)
MAX_DV_ACROSS = 12.0


def dv_resolved(level: int | GridLevel, across: float) -> GridLevel:
    """Grid ``level`` with the DV resolved: cells of at most ``r(s) / across`` (mm) where ``r(s)`` is the
    local DV lumen radius (:meth:`Bifurcation.dv_radius`, the isthmus radius upstream of it), in the DV
    lumen and wall from one isthmus diameter before the isthmus to the DV outlet. ``across`` 0: the level
    as it is. Table 8.5's levels do not follow the vessel radius: grid 1 has about one P2 cell across
    the isthmus radius, which forces a near-parabolic profile there (docs/threed.md)."""
    from dataclasses import replace

    if not (isinstance(across, (int, float)) and 0.0 <= across <= MAX_DV_ACROSS):
        raise InputError(f"cells across the DV radius: {across!r}, expected 0 (off) ... {MAX_DV_ACROSS:g}")
    return replace(grid_level(level), dv_across=float(across))


def _dv_size_callback(geom: Bifurcation, lev: GridLevel):
    """gmsh's size callback of :func:`dv_resolved` (lengths in mm)."""
    d = np.asarray(geom.dv_direction, float)
    r_isth = geom.isthmus_diameter / 2
    s_lo, s_hi = geom.s_in - 2 * r_isth, geom.s_in + geom.L_DV
    H = max(geom.wall_thickness()["DV_isthmus"], geom.wall_thickness()["DV_outlet"])

    def size(dim, tag, x, y, z, lc):
        p = np.array([x, y, z])
        s = float(p @ d)
        if s < s_lo or s > s_hi:
            return lc
        r = geom.dv_radius(s)
        rho = float(np.linalg.norm(p - s * d))
        if rho > r + H + r / lev.dv_across:
            return lc
        return min(lc, r / lev.dv_across)
    return size


def grid_level(level: int | GridLevel) -> GridLevel:
    if isinstance(level, GridLevel):
        return level
    try:
        return LEVELS[int(level)]
    except (KeyError, ValueError):
        raise InputError(f"grid level {level!r} unknown (1-4)") from None


def _classify(geom: Bifurcation, surfaces: list[int]) -> dict[str, list[int]]:
    """Split boundary surfaces into the three end faces and the rest, by plane and centre."""
    import gmsh

    out: dict[str, list[int]] = {k: [] for k in ("IUV", "DV", "LPV", "rest")}
    faces = geom.faces()
    for s in surfaces:
        key = "rest"
        if gmsh.model.getType(2, s) == "Plane":
            c = np.asarray(gmsh.model.occ.getCenterOfMass(2, s))
            for name, (centre, normal, radius) in faces.items():
                off = c - centre
                if abs(off @ normal) < 1e-3 and np.linalg.norm(off) < 0.5 * radius:
                    key = name
        out[key].append(s)
    return out


def build(geom: Bifurcation, level: int | GridLevel = 2, *, order: int = 2, wall: bool = False,
          solid_only: bool = False, verbose: bool = False) -> dict:
    """Build and mesh the gmsh model (gmsh must be initialised). Return facts about the mesh.
    ``solid_only`` (with ``wall``) keeps only the wall solid's physical groups, its interface tagged
    ``SOLID_TAGS["interface"]``: the mesh of the static wall analysis (:mod:`venosus.threed.wall_static`)."""
    import gmsh

    from venosus.threed import cad

    lev = grid_level(level)
    gmsh.model.add("bifurcation")
    gmsh.option.setNumber("General.Terminal", 1 if verbose else 0)
    fluid = cad.add_vessel(geom)
    solid = None
    if wall:
        grown = cad.add_vessel(geom, grow=True)
        out, _ = gmsh.model.occ.fragment([(3, grown)], [(3, fluid)])
        gmsh.model.occ.synchronize()
        vols = [t for d, t in out if d == 3]
        masses = {t: gmsh.model.occ.getMass(3, t) for t in vols}
        fluid = min(vols, key=lambda t: abs(masses[t] - cad_volume(geom)))
        solid = [t for t in vols if t != fluid][0]
    gmsh.model.occ.synchronize()

    fb = [t for _, t in gmsh.model.getBoundary([(3, fluid)], oriented=False)]
    parts = _classify(geom, fb)
    for name in ("IUV", "DV", "LPV"):
        if len(parts[name]) != 1:
            raise InputError(f"could not identify the end face Gamma_{name} ({parts[name]})")
        if not (solid_only and wall):
            gmsh.model.addPhysicalGroup(2, parts[name], TAGS[name], name=f"Gamma_{name}")
    if not (solid_only and wall):
        gmsh.model.addPhysicalGroup(2, parts["rest"], TAGS["wall"], name="wall")
        gmsh.model.addPhysicalGroup(3, [fluid], FLUID, name="fluid")
    if solid is not None:
        sb = [t for _, t in gmsh.model.getBoundary([(3, solid)], oriented=False)]
        sparts = _classify_solid(geom, sb, set(parts["rest"]))
        for name, tag in SOLID_TAGS.items():
            if name == "interface" and not solid_only:  # the same facets as the fluid "wall" group (tag 4)
                continue
            gmsh.model.addPhysicalGroup(2, sparts[name], tag, name=f"solid_{name}")
        gmsh.model.addPhysicalGroup(3, [solid], SOLID, name="wall_solid")

    f_dist = gmsh.model.mesh.field.add("Distance")
    gmsh.model.mesh.field.setNumbers(f_dist, "SurfacesList", parts["rest"])
    gmsh.model.mesh.field.setNumber(f_dist, "Sampling", 60)
    f_thr = gmsh.model.mesh.field.add("Threshold")
    gmsh.model.mesh.field.setNumber(f_thr, "InField", f_dist)
    gmsh.model.mesh.field.setNumber(f_thr, "SizeMin", lev.h_wall)
    gmsh.model.mesh.field.setNumber(f_thr, "SizeMax", lev.h_max)
    gmsh.model.mesh.field.setNumber(f_thr, "DistMin", 0.0)
    gmsh.model.mesh.field.setNumber(f_thr, "DistMax", (lev.h_max - lev.h_wall) / lev.growth)
    gmsh.model.mesh.field.setAsBackgroundMesh(f_thr)
    if lev.dv_across > 0:
        gmsh.model.mesh.setSizeCallback(_dv_size_callback(geom, lev))
    for opt in ("MeshSizeExtendFromBoundary", "MeshSizeFromPoints", "MeshSizeFromCurvature"):
        gmsh.option.setNumber(f"Mesh.{opt}", 0)
    gmsh.option.setNumber("Mesh.Algorithm3D", 10)  # HXT: fast, parallel
    gmsh.model.mesh.generate(3)
    gmsh.model.mesh.optimize("Netgen")
    if order > 1:
        gmsh.model.mesh.setOrder(order)
        if order == 2:
            straighten_inverted([fluid] + ([solid] if solid is not None else []))
    if solid_only and solid is not None:
        facts = quality(solid)
        gmsh.model.removeEntities([(3, fluid)], recursive=False)  # DOLFINx takes every cell of the model
        return facts
    return quality(fluid)


#: edges of gmsh's 10-node tetrahedron: node 4 + i lies on the edge (a, b) of vertices
_TET10_EDGES = ((0, 1), (1, 2), (2, 0), (3, 0), (3, 2), (3, 1))


def straighten_inverted(volumes: list[int], threshold: float = 0.02, passes: int = 4) -> int:
    """Fall back to straight edges in badly curved cells: move the edge nodes of every second-order
    tetrahedron whose scaled Jacobian (minSICN) is below ``threshold`` to their edge midpoints.

    Curving the boundary facets of thin near-wall cells (``setOrder(2)``) can invert them (grid 1
    had minSICN -0.10; gmsh's HighOrderElastic optimiser only reached -0.003 and its HighOrder
    optimiser aborted). Straightening a few cells locally gives up a little wall curvature there.
    Returns the number of cells straightened."""
    import gmsh

    done = 0
    for _ in range(passes):
        bad = []
        for v in volumes:
            types, tags, nodes = gmsh.model.mesh.getElements(3, v)
            for etype, et, en in zip(types, tags, nodes):
                if gmsh.model.mesh.getElementProperties(etype)[3] != 10:
                    continue
                q = np.asarray(gmsh.model.mesh.getElementQualities(np.asarray(et, dtype=np.uint64), "minSICN"))
                en = np.asarray(en).reshape(-1, 10)
                bad.extend(en[q < threshold])
        if not bad:
            break
        for cell in bad:
            xyz = [np.asarray(gmsh.model.mesh.getNode(int(t))[0]) for t in cell[:4]]
            for i, (a, b) in enumerate(_TET10_EDGES):
                tag = int(cell[4 + i])
                _, par, dim, _ = gmsh.model.mesh.getNode(tag)
                gmsh.model.mesh.setNode(tag, list(0.5 * (xyz[a] + xyz[b])), list(par) if dim > 0 else [])
        done += len(bad)
    return done


def _classify_solid(geom: Bifurcation, surfaces: list[int], interface: set[int]) -> dict[str, list[int]]:
    import gmsh

    out = {k: [] for k in SOLID_TAGS}
    faces = geom.faces()
    for s in surfaces:
        if s in interface:
            out["interface"].append(s)
            continue
        key = "outer"
        if gmsh.model.getType(2, s) == "Plane":
            c = np.asarray(gmsh.model.occ.getCenterOfMass(2, s))
            for name, (centre, normal, radius) in faces.items():
                if abs((c - centre) @ normal) < 1e-3 and np.linalg.norm(c - centre) < 2 * radius:
                    key = name
        out[key].append(s)
    return out


def cad_volume(geom: Bifurcation) -> float:
    """Volume (mm3) of the lumen solid (builds it in a scratch gmsh model)."""
    import gmsh

    from venosus.threed import cad

    current = gmsh.model.getCurrent()
    gmsh.model.add("scratch")
    v = gmsh.model.occ.getMass(3, cad.add_vessel(geom))
    gmsh.model.remove()
    gmsh.model.setCurrent(current)
    return v


def quality(volume: int) -> dict:
    """Cell count and the minimum / mean scaled Jacobian quality (gmsh minSICN) of a volume."""
    import gmsh

    types, tags, _ = gmsh.model.mesh.getElements(3, volume)
    ids = np.concatenate([np.asarray(t) for t in tags]) if len(tags) else np.zeros(0)
    q = np.asarray(gmsh.model.mesh.getElementQualities(ids.astype(np.uint64), "minSICN"))
    return {"cells": int(ids.size), "quality_min": float(q.min()), "quality_mean": float(q.mean())}


def to_dolfinx(comm):
    """Convert the current gmsh model to DOLFINx, scaled from mm to m (``dolfinx.io.gmsh.MeshData``).
    With a wall solid the result is one conforming mesh holding both (cell tags FLUID and SOLID);
    the FSI issue takes its parts with ``dolfinx.mesh.create_submesh``."""
    from dolfinx.io import gmsh as gmshio
    import gmsh

    data = gmshio.model_to_mesh(gmsh.model, comm, 0, gdim=3)
    data.mesh.geometry.x[:] *= MM
    return data


def calibrated(comm, geom: Bifurcation) -> tuple[Bifurcation, dict | None]:
    """``geom`` with its isthmus diameter calibrated so that the DV-inlet sample volume has the mean
    diameter ``D_DVin`` (:func:`venosus.threed.cad.calibrate_isthmus`, on rank 0); unchanged, with
    ``None``, when ``D_isthmus`` is already set. A failure raises on every rank."""
    import gmsh

    from venosus.threed import cad

    if geom.D_isthmus is not None:
        return geom, None
    result = None
    if comm.rank == 0:
        gmsh.initialize(interruptible=False)
        gmsh.option.setNumber("General.Terminal", 0)
        try:
            result = cad.calibrate_isthmus(geom)
        except (InputError, ConvergenceError) as err:
            result = err
        finally:
            gmsh.finalize()
    result = comm.bcast(result, root=0)
    if isinstance(result, Exception):
        raise result
    return result


def bifurcation_mesh(comm, geom: Bifurcation, level: int | GridLevel = 2, *, order: int = 2,
                     wall: bool = False, solid_only: bool = False):
    """Mesh ``geom`` on rank 0 and distribute it: returns (MeshData, facts with cells and quality)."""
    import gmsh

    gmsh.initialize(interruptible=False)
    try:
        facts = None
        if comm.rank == 0:
            try:
                facts = build(geom, level, order=order, wall=wall, solid_only=solid_only)
            except VenosusError as err:
                facts = err
            except Exception as exc:  # gmsh raises plain Exceptions (e.g. "HXT 3D mesh failed")
                what = "wall solid" if solid_only else "lumen and wall" if wall else "lumen"
                lev = grid_level(level)
                grid = (f"grid {level}" if not isinstance(level, GridLevel) else
                        f"a grid of {lev.h_wall:g} mm at the wall" + (f", {lev.dv_across:g} cells across the DV radius"
                                                                      if lev.dv_across else ""))
                facts = ComputationError(
                    f"gmsh could not mesh the {what} of this geometry on {grid} (D_IUV {geom.D_IUV:g}, "
                    f"D_LPV {geom.D_LPV:g}, D_DVin {geom.D_DVin:g}, D_DVout {geom.D_DVout:g} mm, isthmus "
                    f"{geom.isthmus_diameter:.3g} mm, notch {geom.notch_radius:g} mm): {exc}")
        facts = comm.bcast(facts, root=0)  # every rank raises a failure of rank 0 (none waits for it)
        if isinstance(facts, Exception):
            raise facts
        return to_dolfinx(comm), facts
    finally:
        gmsh.finalize()


def write_xdmf(path, data) -> None:
    """Write a mesh with its cell and facet tags to XDMF (ParaView)."""
    from dolfinx.io import XDMFFile

    mesh = data.mesh
    mesh.topology.create_connectivity(mesh.topology.dim - 1, mesh.topology.dim)
    with XDMFFile(mesh.comm, str(path), "w") as xdmf:
        xdmf.write_mesh(mesh)
        xdmf.write_meshtags(data.cell_tags, mesh.geometry)
        xdmf.write_meshtags(data.facet_tags, mesh.geometry)
