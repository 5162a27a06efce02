"""OpenCASCADE solid model (through gmsh) of a :class:`~venosus.threed.geometry.Bifurcation`.

``add_vessel(geom, grow=...)`` adds one closed volume, the lumen (``grow=False``) or the lumen grown
by the wall thickness of Sec. 8.2.2 (``grow=True``; D/H = 11 for IUV and LPV, 6 at the DV isthmus,
18 at the DV outlet, interpolated linearly along the bend and the DV cone). The fluid and the wall
solid are then the lumen and (grown - lumen), fragmented so that their meshes conform.

Requires gmsh; imported only by :mod:`venosus.threed.mesh`.
"""

from __future__ import annotations

import gmsh
import numpy as np

from venosus.errors import InputError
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
    r_in = geom.D_DVin / 2 + H["DV_isthmus"]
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
        except Exception as exc:  # OCC reports failure as a generic exception
            raise InputError(f"notch fillet of radius {geom.notch_radius} mm failed: {exc}") from None
        occ.synchronize()
        vols = [t for dim, t in out if dim == 3]
        if len(vols) != 1:
            raise InputError(f"notch fillet of radius {geom.notch_radius} mm failed")
        vol = vols[0]
    return vol
