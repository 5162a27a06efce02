"""The static analysis of the bifurcation wall: Zc(P) at Gamma_IUV, Gamma_DV, Gamma_LPV (Sec. 8.2.2, Fig. 8.5).

As in the thesis, a uniform pressure is applied to the inner surface of the wall solid of a Table 8.4
case (the lumen grown by D/H of Sec. 8.2.2, :func:`venosus.threed.mesh.build` with ``wall=True``),
after the end displacements ``Delta L`` of the initialisation (Sec. 8.2.2: IUV 1.6 mm, DV 1.6 mm,
LPV 0.6 mm, :data:`venosus.thesis.INPUTS`; the passage of Sec. 8.3.2 that swaps IUV and LPV
contradicts the stretches it reports, 1.04 / 1.11 / 1.03, which these values reproduce). At each
pressure the lumen area enclosed by the inner edge of each end face is measured, and the
Bramwell-Hill wave speed ``c(P)`` (Eq. 7.2) and ``Zc = rho c / A`` (Eq. 8.16) follow
(:class:`venosus.lumped.wave_speed.WaveSpeedTable`).

Materials (Table 8.2, Fig. 8.4): a cell belongs to the DV (yellow in Fig. 8.4) when its midpoint lies
outside the grown IUV-bend-LPV tube and on the DV side; every other cell is LPV/IUV.
"""

from __future__ import annotations

import numpy as np

from venosus.errors import InputError
from venosus.thesis import INPUTS
from venosus.threed.geometry import Bifurcation
from venosus.threed.solid import EndFrame, SolidConfig, StaticWall, WallMaterial
from venosus.units import MM, MMHG

#: cell tags of the two materials of Fig. 8.4
MATERIAL_TAGS = {"LPV_IUV": 21, "DV": 22}
#: default pressure levels (mmHg): fine where the wall is soft (a choice covering 0-20 mmHg)
PRESSURES_MMHG = (0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0,
                  14.0, 16.0, 18.0, 20.0)
FACES = ("IUV", "DV", "LPV")


def check_pressures(pressures_mmHg, flag: str = "--pressures") -> np.ndarray:
    """Pressure levels (mmHg): finite, increasing, from 0 (the unloaded state is the reference)."""
    p = np.asarray(pressures_mmHg, float)
    if p.ndim != 1 or p.size < 3 or not np.all(np.isfinite(p)):
        raise InputError(f"{flag}: expected at least 3 finite pressures (mmHg), got {list(np.atleast_1d(p))}")
    if p[0] != 0.0:
        raise InputError(f"{flag}: the first pressure is {p[0]:g} mmHg; expected 0 (the unloaded reference)")
    if np.any(np.diff(p) <= 0):
        raise InputError(f"{flag}: the pressures must increase, got {list(p)}")
    if p[-1] > 60.0:
        raise InputError(f"{flag}: {p[-1]:g} mmHg is above the 60 mmHg this wall model was fitted for")
    return p


#: the end displacements Delta L of Sec. 8.2.2 (mm), per end face
DELTA_L_MM = {"IUV": INPUTS.dL_IUV_mm, "DV": INPUTS.dL_DV_mm, "LPV": INPUTS.dL_LPV_mm}
#: the range an end displacement may take (mm): a choice, 0 to two thirds of the shortest vessel
#: (L_LPV = 7.5 mm, Table 8.1), about three times the thesis' largest
DELTA_L_RANGE_MM = (0.0, 5.0)


def delta_l(values: dict | None, where: str = "Delta L") -> dict[str, float]:
    """The end displacements (mm) with ``values`` (some or all of IUV, DV, LPV, mm) over the thesis'
    (:data:`DELTA_L_MM`); a one-line InputError naming ``where`` for an unknown end or a value out of
    :data:`DELTA_L_RANGE_MM`."""
    out = dict(DELTA_L_MM)
    lo, hi = DELTA_L_RANGE_MM
    for k, v in (values or {}).items():
        if k not in out:
            raise InputError(f"{where}: unknown end {k!r}, expected {', '.join(FACES)}")
        if not isinstance(v, (int, float)) or not np.isfinite(v) or not lo <= v <= hi:
            raise InputError(f"{where}: {k} = {v!r} mm, expected {lo:g} ... {hi:g} mm")
        out[k] = float(v)
    return out


def end_frames(geom: Bifurcation, dL_mm: dict | None = None) -> tuple[EndFrame, ...]:
    """The three end faces of the wall solid with their end displacements (the thesis', or ``dL_mm``
    over them: :func:`delta_l`), in m."""
    from venosus.threed.mesh import SOLID_TAGS

    dL = delta_l(dL_mm)
    out = []
    for name, (c, n, r) in geom.faces().items():
        out.append(EndFrame(name, SOLID_TAGS[name], tuple(float(x) for x in c * MM),
                            tuple(float(x) for x in n), r * MM, dL[name] * MM))
    return tuple(out)


def is_dv_wall(geom: Bifurcation, x_mm: np.ndarray) -> np.ndarray:
    """True where points ``x_mm`` (mm, (n, 3)) lie in the DV's wall rather than the LPV/IUV's."""
    pts, rad = geom.centreline(600)
    H = geom.wall_thickness()
    grown = rad + np.maximum(H["IUV"], H["LPV"])
    x = np.asarray(x_mm, float)
    d = np.linalg.norm(x[:, None, :] - pts[None, :, :], axis=2)
    in_main = np.any(d <= grown[None, :] * (1 + 1e-6), axis=1)
    return (~in_main) & (x @ geom.dv_direction > 0.0)


def bifurcation_wall(comm, geom: Bifurcation, level, config: SolidConfig | None = None, dL_mm: dict | None = None):
    """The wall solid of ``geom`` on grid ``level`` as a :class:`StaticWall` and the mesh facts."""
    from venosus.threed.mesh import SOLID_TAGS, bifurcation_mesh

    data, facts = bifurcation_mesh(comm, geom, level, wall=True, solid_only=True)
    wall, counts = wall_solid(geom, data.mesh, data.facet_tags, SOLID_TAGS["interface"], config, dL_mm)
    return wall, dict(facts, **counts)


def wall_solid(geom: Bifurcation, mesh, facet_tags, inner: int, config: SolidConfig | None = None,
               dL_mm: dict | None = None):
    """The :class:`StaticWall` of a wall mesh of ``geom`` (the solid-only mesh, or the solid part of
    the conforming FSI mesh: :func:`venosus.threed.fsi_mesh.split`): the Table 8.2 material of each cell
    (:func:`is_dv_wall` of its midpoint), lumen surface tag ``inner``, the end frames of
    :func:`end_frames` (``dL_mm``: end displacements over the thesis'); with ``{"dv_cells", "cells"}``
    (global counts)."""
    from dolfinx import mesh as dmesh

    m, comm = mesh, mesh.comm
    tdim = m.topology.dim
    n_local = m.topology.index_map(tdim).size_local
    cells = np.arange(n_local, dtype=np.int32)
    mid = dmesh.compute_midpoints(m, tdim, cells) / MM
    dv = is_dv_wall(geom, mid)
    values = np.where(dv, MATERIAL_TAGS["DV"], MATERIAL_TAGS["LPV_IUV"]).astype(np.int32)
    tags = dmesh.meshtags(m, tdim, cells, values)
    mats = {MATERIAL_TAGS[k]: WallMaterial.from_thesis(k) for k in MATERIAL_TAGS}
    thin = min(geom.wall_thickness().values()) * MM
    counts = {"dv_cells": int(comm.allreduce(int(dv.sum()))), "cells": int(comm.allreduce(n_local))}
    wall = StaticWall(m, tags, facet_tags, mats, int(inner), end_frames(geom, dL_mm), thin, config or SolidConfig())
    return wall, counts


def inflate(wall: StaticWall, pressures_mmHg, log=None) -> dict[str, np.ndarray]:
    """Stretch the ends, then load each pressure level in turn: the lumen area (m^2) of each end face
    at each level, and the Newton report of each level (``"reports"``)."""
    p = check_pressures(pressures_mmHg)
    wall.stretch()
    areas = {f.name: [] for f in wall.ends}
    reports = []
    for P in p:
        rep = wall.load(P * MMHG)
        reports.append(rep)
        for f in wall.ends:
            areas[f.name].append(wall.lumen_area(f.name))
        if log is not None:
            log(f"P = {P:5.2f} mmHg: " + ", ".join(f"A_{k} = {v[-1] / MM**2:.3f} mm^2" for k, v in areas.items())
                + f" ({rep.iterations} Newton iterations, residual {rep.residual:.2e})")
    return {"P_Pa": p * MMHG, **{k: np.asarray(v) for k, v in areas.items()}, "reports": reports}


def tube_tables(geom: Bifurcation) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(P in mmHg, c in m/s) of the tube-model default of each face (:func:`venosus.threed.ends.wave_speed_table`)."""
    from venosus.threed.ends import P_TABLE_MMHG, wave_speed_table

    return {f: (P_TABLE_MMHG, wave_speed_table(f, geom.faces()[f][2] * MM)) for f in FACES}


def run(comm, geom: Bifurcation, grid: int, pressures_mmHg, out, log=print, dv_cells: float = 0.0) -> dict:
    """The static analysis into ``out`` (created if needed): ``wave_speed_<FACE>.csv`` per interface,
    ``zc.png`` (Fig. 8.5) and ``summary.json``; returns the summary. The isthmus is calibrated first
    unless ``geom`` sets ``D_isthmus`` (:func:`venosus.threed.mesh.calibrated`, as ``dv cfd`` does)."""
    import json
    import time
    from pathlib import Path

    from venosus.lumped.wave_speed import WaveSpeedTable
    from venosus.threed.mesh import calibrated

    p = check_pressures(pressures_mmHg)
    out = Path(out)
    if comm.rank == 0:
        out.mkdir(parents=True, exist_ok=True)
    geom, _ = calibrated(comm, geom)
    rho = INPUTS.density_kg_m3
    t0 = time.perf_counter()
    from venosus.threed.mesh import dv_resolved

    wall, facts = bifurcation_wall(comm, geom, dv_resolved(grid, dv_cells))
    if comm.rank == 0:
        log(f"wall solid: {facts['cells']} cells ({facts['dv_cells']} DV), "
            f"{wall.W.dofmap.index_map.size_global} dofs ({time.perf_counter() - t0:.0f} s)")
    res = inflate(wall, p, log=log if comm.rank == 0 else None)
    tables = {f: WaveSpeedTable.from_areas(f, res["P_Pa"], res[f], rho) for f in FACES}
    reports = res["reports"]
    summary = {"grid": grid, "dv_cells_across": dv_cells, "cells": facts["cells"], "dv_cells": facts["dv_cells"],
               "dofs": int(wall.W.dofmap.index_map.size_global), "pressures_mmHg": p.tolist(),
               "dL_mm": {e.name: e.dL / MM for e in wall.ends},
               "newton": {"converged": True, "load_steps": len(wall.reports),
                          "iterations_total": int(sum(r.iterations for r in wall.reports)),
                          "max_residual": float(max(r.residual for r in reports))},
               "seconds": time.perf_counter() - t0,
               "faces": {f: {"A0_mm2": float(tables[f].A[0] / MM**2),
                             "A_mm2": (tables[f].A / MM**2).tolist(), "c_m_s": tables[f].c.tolist()}
                         for f in FACES}}
    if comm.rank == 0:
        for t in tables.values():
            t.write(out, rho)
        _figure(out / "zc.png", tables, tube_tables(geom), rho)
        (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def _figure(path, tables: dict, tube: dict, rho: float) -> None:
    """Zc(P) and c(P) per interface (as Fig. 8.5), the tube-model default dashed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from venosus.units import ML

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for (f, t), col in zip(tables.items(), ("C0", "C1", "C2")):
        P = t.P / MMHG
        a.plot(P, rho * t.c / t.A / (MMHG / ML), color=col, label=f"$\\Gamma_{{{f}}}$ static analysis")
        b.plot(P, t.c, color=col, label=f"$\\Gamma_{{{f}}}$ static analysis")
        b.plot(*tube[f], color=col, ls="--", label=f"$\\Gamma_{{{f}}}$ tube model (default)")
    a.set(xlabel="lumen pressure P (mmHg)", ylabel="characteristic impedance $Z_c$ (mmHg s/ml)",
          title="$Z_c = \\rho\\, c(P) / A(P)$ (Eq. 8.16)")
    b.set(xlabel="lumen pressure P (mmHg)", ylabel="wave speed c (m/s)", title="Bramwell-Hill c(P) (Eq. 7.2)")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.savefig(path, dpi=150)
    plt.close(fig)
