"""OpenCASCADE solid model (through gmsh) of a :class:`~venosus.threed.geometry.Bifurcation`.

``add_vessel(geom, grow=...)`` adds one closed volume, the lumen (``grow=False``) or the lumen grown
by the wall thickness of Sec. 8.2.2 (``grow=True``; D/H = 11 for IUV and LPV, 6 at the DV isthmus,
18 at the DV outlet, interpolated linearly along the bend and the DV cone). The fluid and the wall
solid are then the lumen and (grown - lumen), fragmented so that their meshes conform.

Requires gmsh; imported only by :mod:`venosus.threed.mesh`.
"""

from __future__ import annotations

import math

import gmsh
import numpy as np

from venosus.errors import ConvergenceError, InputError
from venosus.threed.geometry import Bifurcation

_N_BEND_SECTIONS = 7


def _thickness(geom: Bifurcation, grow: bool) -> dict[str, float]:
    h = geom.wall_thickness()
    return h if grow else dict.fromkeys(h, 0.0)


def _main_vessel(geom: Bifurcation, H: dict[str, float]) -> list[tuple[int, int]]:
    occ = gmsh.model.occ
    r_iuv, r_lpv = geom.D_IUV / 2 + H["IUV"], geom.D_LPV / 2 + H["LPV"]
    iuv = occ.addCylinder(-geom.L_IUV, 0, 0, geom.L_IUV, 0, 0, r_iuv)
    wires = []
    for th in np.linspace(0.0, geom.beta, _N_BEND_SECTIONS):
        c, t = geom.bend_point(th), geom.bend_tangent(th)
        f = 0.5 * (1 - np.cos(np.pi * th / geom.beta))
        r = geom.bend_radius(th) + H["IUV"] + (H["LPV"] - H["IUV"]) * f
        circle = occ.addCircle(*c, r, zAxis=list(t), xAxis=[0.0, 0.0, 1.0])
        wires.append(occ.addWire([circle]))
    bend = occ.addThruSections(wires, makeSolid=True, makeRuled=False)
    c, t = geom.bend_point(geom.beta), geom.bend_tangent(geom.beta)
    lpv = occ.addCylinder(*c, *(geom.L_LPV * t), r_lpv)
    return [(3, iuv), *bend, (3, lpv)]


def _ductus(geom: Bifurcation, H: dict[str, float]) -> list[tuple[int, int]]:
    occ = gmsh.model.occ
    d, s_in = geom.dv_direction, geom.s_in
    r_in = geom.isthmus_diameter / 2 + H["DV_isthmus"]
    r_out = geom.D_DVout / 2 + H["DV_outlet"]
    isthmus = occ.addCylinder(0, 0, 0, *(s_in * d), r_in)
    if abs(r_out - r_in) < 1e-9:  # a straight DV (cases 6 and 8)
        cone = occ.addCylinder(*(s_in * d), *(geom.L_DV * d), r_in)
    else:
        cone = occ.addCone(*(s_in * d), *(geom.L_DV * d), r_in, r_out)
    return [(3, isthmus), (3, cone)]


def _on_dv_side(geom: Bifurcation, x: np.ndarray, H: dict[str, float]) -> bool:
    """Whether point x lies on the lateral surface of the (grown) DV tube or cone."""
    d = geom.dv_direction
    s = float(x @ d)
    if s < -1e-6 or s > geom.s_in + geom.L_DV + 1e-6:
        return False
    f = min(max((s - geom.s_in) / geom.L_DV, 0.0), 1.0)
    r = geom.dv_radius(s) + H["DV_isthmus"] + (H["DV_outlet"] - H["DV_isthmus"]) * f
    return abs(np.linalg.norm(x - s * d) - r) < 1e-3 * max(r, 1.0)


def _surface_point(tag: int) -> np.ndarray:
    lo, hi = gmsh.model.getParametrizationBounds(2, tag)
    return np.asarray(gmsh.model.getValue(2, tag, 0.5 * (np.asarray(lo) + np.asarray(hi))))


def add_vessel(geom: Bifurcation, grow: bool = False) -> int:
    """Add the lumen (or grown lumen) as one OCC volume with the notch fillet; return its tag."""
    occ = gmsh.model.occ
    H = _thickness(geom, grow)
    main, dv = _main_vessel(geom, H), _ductus(geom, H)
    fused, _ = occ.fuse(main[:1], main[1:] + dv)
    occ.synchronize()
    vols = [t for dim, t in fused if dim == 3]
    if len(vols) != 1:
        raise InputError(f"the bifurcation did not fuse into one volume ({len(vols)} pieces)")
    vol = vols[0]
    radius = geom.notch_radius + (H["DV_isthmus"] if grow else 0.0)
    if geom.notch_radius > 0:
        surfaces = [t for _, t in gmsh.model.getBoundary([(3, vol)], oriented=False)]
        dv_side = {s for s in surfaces if gmsh.model.getType(2, s) != "Plane"
                   and _on_dv_side(geom, _surface_point(s), H)}
        main_side = {s for s in surfaces if gmsh.model.getType(2, s) != "Plane"} - dv_side
        edges_of = {s: {abs(c) for _, c in gmsh.model.getBoundary([(2, s)], oriented=False)}
                    for s in surfaces}
        dv_edges = set().union(*(edges_of[s] for s in dv_side)) if dv_side else set()
        main_edges = set().union(*(edges_of[s] for s in main_side)) if main_side else set()
        junction = sorted(dv_edges & main_edges)
        if not junction:
            raise InputError("could not find the DV junction edges for the notch fillet")
        try:
            out = occ.fillet([vol], junction, [radius], removeVolume=True)
            occ.synchronize()  # an impossible fillet can also fail here ("Could not fix wire")
        except Exception as exc:  # OCC reports failure as a generic exception
            raise InputError(f"notch fillet of radius {geom.notch_radius} mm failed: {exc} (set a smaller "
                             f"notch_radius; 0.3 mm builds every Table 8.4 case)") from None
        vols = [t for dim, t in out if dim == 3]
        if len(vols) != 1:
            raise InputError(f"notch fillet of radius {geom.notch_radius} mm failed")
        vol = vols[0]
    return vol


def section_areas(geom: Bifurcation, names=("DVin_0", "DVin_1", "DVin_2")) -> dict[str, float]:
    """Areas (mm^2) of the lumen cut by the section discs of :meth:`Bifurcation.sections`, each the
    connected piece that contains the section centre (as :class:`venosus.threed.post.SectionSampler`
    counts it). Works on the solid model in a scratch gmsh model (gmsh must be initialised)."""
    occ = gmsh.model.occ
    current = gmsh.model.getCurrent() if gmsh.model.list() else None
    gmsh.model.add("sections")
    try:
        vol = add_vessel(geom)
        sections = geom.sections()
        out = {}
        for name in names:
            c, nrm, r = sections[name]
            e1 = np.cross(nrm, [0.0, 0.0, 1.0])
            if np.linalg.norm(e1) < 1e-8:
                e1 = np.cross(nrm, [0.0, 1.0, 0.0])
            disk = occ.addDisk(*c, r, r, zAxis=list(nrm), xAxis=list(e1 / np.linalg.norm(e1)))
            pieces, _ = occ.intersect([(2, disk)], [(3, vol)], removeObject=True, removeTool=False)
            occ.synchronize()
            faces = [t for d, t in pieces if d == 2]
            hit = [t for t in faces if gmsh.model.isInside(2, t, list(c))]
            if len(hit) != 1:
                raise InputError(f"section {name}: the centre lies in {len(hit)} pieces of the lumen cut")
            out[name] = occ.getMass(2, hit[0])
            occ.remove([(2, t) for t in faces], recursive=True)
        return out
    finally:
        gmsh.model.remove()
        if current is not None:
            gmsh.model.setCurrent(current)


def sample_volume_diameter(geom: Bifurcation) -> float:
    """Mean equivalent diameter sqrt(4 A / pi) (mm) of the three DV-inlet sections."""
    return float(np.mean([math.sqrt(4 * a / math.pi) for a in section_areas(geom).values()]))


def calibrate_isthmus(geom: Bifurcation, rtol: float = 2e-3, max_iter: int = 12) -> tuple[Bifurcation, dict]:
    """The geometry with ``D_isthmus`` chosen so that the mean equivalent diameter of the three
    DV-inlet sections equals ``D_DVin`` (thesis Fig. 8.2 note). Fixed point
    ``D_iso <- D_iso D_DVin / D_mean(D_iso)`` (the cut diameters scale nearly with the tube's);
    returns the geometry and ``{"converged", "iterations", "residual", "D_isthmus_mm", "D_sv_mm"}``,
    and raises :class:`ConvergenceError` if the relative mismatch stays above ``rtol``."""
    d_iso = geom.isthmus_diameter
    residual = math.inf
    for it in range(1, max_iter + 1):
        trial = geom.replace(D_isthmus=d_iso)
        d_sv = sample_volume_diameter(trial)
        residual = d_sv / geom.D_DVin - 1
        if abs(residual) < rtol:
            return trial, {"converged": True, "iterations": it, "residual": residual,
                           "D_isthmus_mm": d_iso, "D_sv_mm": d_sv}
        d_iso = d_iso / (1 + residual)
    raise ConvergenceError(f"isthmus calibration: sample-volume diameter off by {residual:.2e} after "
                           f"{max_iter} iterations (tol {rtol:.0e})", iterations=max_iter, residual=residual)
