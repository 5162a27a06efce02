"""The initial (unloaded) geometry of the compliant bifurcation (thesis Sec. 8.2.2, Fig. 8.2, Table 8.4).

Table 8.4's diameters are the FSI's *time-averaged loaded* diameters (and the rigid CFD's): Fig. 8.2
shows an "initial" and a "pressurized" fluid domain, and the wall of Eq. 8.12 inflates strongly at the
physiological pressures (the static analysis: the DV outlet's lumen area doubles by 5 mmHg). A
compliant model that starts from Table 8.4's diameters therefore runs with vessels 30-50 % wider than
the thesis'. :func:`unload` finds the initial diameters ``D0`` (``D_IUV``, ``D_LPV``, ``D_DVin``,
``D_DVout``; the other parameters and the wall's ``D/H`` ratios as given) whose static inflation gives
Table 8.4's, by the fixed point

    D0_{k+1} = D_target / ratio(D0_k),

(the plain update; from the second iteration on, each diameter takes the secant step on
``loaded(D0) = D_target`` through its last two iterations instead, where that slope is positive and
the step stays within a factor 2 of the plain one: the loaded DV inlet depends on its own ``D0``, so
the plain update only contracts by about 0.24 per iteration there),
``ratio`` the loaded-over-initial diameter of the static analysis of ``D0_k`` (the isthmus calibrated to
``D0_DVin``, the wall of :func:`venosus.threed.wall_static.bifurcation_wall` stretched by its end
displacements, then loaded in turn to ``P_DV``, ``P_LPV`` and ``P_IUV``, uniform in the lumen): the DV
face's at ``P_DV``, the LPV face's at ``P_LPV``, the IUV face's and the DV-inlet sample volume's (the mean
over its three sections of :class:`venosus.threed.dv_fsi.SectionDiameter` on the lumen surface) at
``P_IUV``. Faces: ``sqrt(A / A0)`` of the lumen area their inner edge encloses. The pressures are the
design point: by default the cycle-mean face pressures of the calibrated rigid case 2 (the last run of
the packaged calibration of :mod:`venosus.threed.calibration`). Converged when every ``D0`` changes by
less than ``rtol`` (relative); each iteration's ``D0`` and ratios are reported.

The notch fillet at the isthmus (``notch_radius``, a feature of the vessel's shape) is scaled with the
DV-inlet diameter, ``notch0 = notch D0_DVin / D_DVin``, so that it inflates to its loaded size with the
vessel; a loaded-size notch on an unloaded isthmus does not mesh (measured: case 2 grid 1, D0 = 4.12 /
2.39 / 0.71 / 1.83 mm, the 0.3 mm notch on a 0.57 mm isthmus: gmsh's HXT fails; scaled to 0.13 mm it
meshes, 13 359 fluid and 16 861 wall cells, although the wall, 0.10-0.37 mm thick, is thinner than the
grid's 0.69 mm wall cells). ``notch_radius`` is part of the result.

This is a named calibration step in the sense of the thesis' own choices (Sec. 8.2.2 chose ``Delta L`` so
that the pressurised junction keeps its place; its initial geometry, Fig. 8.2, is lost): it changes the
four initial diameters only, and says by how much.
"""

from __future__ import annotations

import gc
from dataclasses import dataclass, field

import numpy as np

from venosus.errors import ComputationError, ConvergenceError, InputError
from venosus.units import MM, MMHG

#: the diameters the fixed point adjusts (Table 8.4's inputs), and where each is measured
DIAMETERS = ("D_IUV", "D_LPV", "D_DVin", "D_DVout")
DVIN_SECTIONS = ("DVin_0", "DVin_1", "DVin_2")


@dataclass(frozen=True)
class DesignPressures:
    """The uniform lumen pressures (Pa) of the static inflation, per face."""

    P_IUV: float
    P_LPV: float
    P_DV: float

    def __post_init__(self):
        for k in ("P_IUV", "P_LPV", "P_DV"):
            v = getattr(self, k)
            if not (np.isfinite(v) and 0 < v < 40 * MMHG):
                raise InputError(f"unloaded geometry: {k} = {v / MMHG:.3g} mmHg, expected 0 ... 40 mmHg")

    @classmethod
    def from_calibration(cls, data: dict) -> DesignPressures:
        """The cycle-mean face pressures of the last run of a calibration record (``dv calibrate``'s)."""
        means = data["runs"][-1]["means"]
        return cls(P_IUV=means["P_IUV"], P_LPV=means["P_LPV"], P_DV=means["P_DV"])


@dataclass
class UnloadReport:
    """The result: the initial diameters (mm), whether the fixed point converged, its iterations and
    residual (the largest relative change of ``D0`` in the last iteration), and every iteration's
    ``{"D0_mm", "ratio", "loaded_mm"}``."""

    D0_mm: dict
    converged: bool
    iterations: int
    residual: float
    history: list = field(default_factory=list)


def loaded_ratios(comm, geom, grid, pressures: DesignPressures, log=None, dL_mm: dict | None = None) -> dict[str, float]:
    """The loaded-over-initial diameter ratio of each of :data:`DIAMETERS` (see the module docstring)."""
    return static_analysis(comm, geom, grid, pressures, log=log, dL_mm=dL_mm)["ratio"]


def static_analysis(comm, geom, grid, pressures: DesignPressures, log=None, dL_mm: dict | None = None) -> dict:
    """The wall of ``geom`` on ``grid`` stretched by its end displacements (the thesis', or ``dL_mm``
    over them) and loaded in turn to ``P_DV``, ``P_LPV``, ``P_IUV`` (the module docstring): ``{"ratio":
    the loaded-over-initial diameter of each of DIAMETERS, "shift_mm": the mean displacement (mm,
    [x, y, z]) of the isthmus section DVin_0, the DV's insertion point, at P_IUV}``."""
    from dolfinx import fem

    from venosus.threed.dv_fsi import SectionDiameter
    from venosus.threed.wall_static import bifurcation_wall

    wall, _ = bifurcation_wall(comm, geom, grid, dL_mm=dL_mm)
    wall.log = log  # the load steps' progress (halvings, displacement-controlled steps)
    wall.stretch()
    V, umap = wall.W.sub(0).collapse()
    fdim = wall.mesh.topology.dim - 1
    inner = fem.locate_dofs_topological(V, fdim, wall.facet_tags.find(wall.inner))
    inner = inner[inner < V.dofmap.index_map.size_local]
    X = np.concatenate(comm.allgather(V.tabulate_dof_coordinates()[inner]))
    sections = geom.sections()
    gauges = {}
    for name in DVIN_SECTIONS:
        c, nrm, _ = sections[name]
        s_axial = float(np.dot(c, geom.dv_direction))
        gauges[name] = SectionDiameter(name, X, c * MM, nrm, geom.dv_radius(s_axial) * MM)
    radii = {e.name: e.radius for e in wall.ends}

    def face(name):
        return float(np.sqrt(wall.lumen_area(name) / (np.pi * radii[name] ** 2)))

    out = {}
    try:
        for P, faces in ((pressures.P_DV, ("DV",)), (pressures.P_LPV, ("LPV",)), (pressures.P_IUV, ("IUV",))):
            rep = wall.load(P)
            if log is not None:
                log(f"  static wall at {P / MMHG:.2f} mmHg: {rep.iterations} Newton iterations, residual {rep.residual:.1e}")
            for k in faces:
                out[{"DV": "D_DVout", "LPV": "D_LPV", "IUV": "D_IUV"}[k]] = face(k)
        u = wall.w.x.array[np.asarray(umap)].reshape(-1, 3)[inner]
        d = np.concatenate(comm.allgather(u))
        out["D_DVin"] = float(np.mean([g.diameter(d) / g.reference for g in gauges.values()]))
        shift = gauges[DVIN_SECTIONS[0]].shift(d) / MM
    finally:  # every rank here together: the wall's PETSc objects go now (StaticWall.close), then the rest
        wall.close()
        del wall
        gc.collect()
    return {"ratio": out, "shift_mm": [float(x) for x in shift]}


def next_diameters(history: list, target: dict, update: str = "secant") -> dict[str, float]:
    """The next ``D0`` (mm) from the iterations so far (each ``{"D0_mm", "ratio", "loaded_mm"}``): the
    plain update ``D_target / ratio`` of the last, or (``update="secant"``, with two iterations or
    more) the safeguarded secant step of the module docstring, per diameter."""
    if update not in ("secant", "plain"):
        raise InputError(f"unloaded geometry: update {update!r}, expected 'secant' or 'plain'")
    last = history[-1]
    out = {k: target[k] / float(last["ratio"][k]) for k in DIAMETERS}
    if update == "plain" or len(history) < 2:
        return out
    prev = history[-2]
    if not all(isinstance(h.get(key), dict) for h in (prev, last) for key in ("D0_mm", "loaded_mm")):
        return out  # a hand-made record without the diameters: the plain update
    for k in DIAMETERS:
        d0, d1 = float(prev["D0_mm"][k]), float(last["D0_mm"][k])
        l0, l1 = float(prev["loaded_mm"][k]), float(last["loaded_mm"][k])
        if abs(d1 - d0) <= 1e-9 * abs(d1):
            continue
        slope = (l1 - l0) / (d1 - d0)
        if not (np.isfinite(slope) and slope > 0.0):
            continue
        step = d1 - (l1 - target[k]) / slope
        if 0.5 * out[k] <= step <= 2.0 * out[k]:
            out[k] = step
    return out


def unload(comm, case: int, grid: int, pressures: DesignPressures, overrides: dict | None = None,
           rtol: float = 2e-3, max_iter: int = 8, log=None, dv_cells: float = 0.0,
           resume: list | None = None, on_iteration=None, update: str = "secant",
           dL_mm: dict | None = None, start: dict | None = None) -> UnloadReport:
    """The initial diameters of ``case`` on ``grid`` (see the module docstring); raises
    :class:`ConvergenceError` (with the iterations so far in ``partial``) when ``max_iter`` is reached.

    ``resume``: the ``history`` of an earlier run of the same problem; the fixed point goes on from its
    last iterations (they count towards ``max_iter``). ``update``: ``"secant"`` or ``"plain"``
    (:func:`next_diameters`). ``dL_mm``: the wall's end displacements over the thesis'
    (:func:`venosus.threed.wall_static.delta_l`). ``start``: the first iteration's ``D0`` (mm, each of
    :data:`DIAMETERS`; e.g. another grid's result) instead of the target. ``on_iteration(history)`` is
    called after every iteration (so that a stopped run keeps what it computed)."""
    from venosus.threed import mesh as mesh_mod
    from venosus.threed.geometry import Bifurcation

    base = Bifurcation.from_case(case, **(overrides or {}))
    target = {k: float(getattr(base, k)) for k in DIAMETERS}
    D0 = dict(target)
    if start is not None and not resume:
        try:
            D0 = {k: float(start[k]) for k in DIAMETERS}
        except (KeyError, TypeError, ValueError):
            raise InputError("unloaded geometry: the start needs the initial diameters " + ", ".join(DIAMETERS)
                             + " (mm)") from None
    history, residual = [dict(h) for h in (resume or [])], np.inf

    def notch(D):  # the notch fillet inflates with the isthmus (module docstring)
        return {"notch_radius": float(base.notch_radius) * D["D_DVin"] / target["D_DVin"]}

    if history:
        last = history[-1]
        try:
            ratio = {k: float(last["ratio"][k]) for k in DIAMETERS}
            residual = float(last["change"])
        except (KeyError, TypeError, ValueError):
            raise InputError("unloaded geometry: the history to resume from needs 'ratio' (" + ", ".join(DIAMETERS)
                             + ") and 'change' in its last iteration") from None
        if residual < rtol:
            D0 = {k: float(last["D0_mm"][k]) for k in DIAMETERS}
            return UnloadReport(dict(D0, **notch(D0)), True, len(history), residual, history)
        try:
            D0 = next_diameters(history, target, update)
        except (KeyError, TypeError, ValueError):
            raise InputError("unloaded geometry: the history to resume from needs 'D0_mm' and 'loaded_mm' ("
                             + ", ".join(DIAMETERS) + ") in its iterations") from None


    for it in range(len(history) + 1, max_iter + 1):
        try:
            geom, _ = mesh_mod.calibrated(comm, base.replace(**D0, **notch(D0)))
            ratio = loaded_ratios(comm, geom, mesh_mod.dv_resolved(grid, dv_cells), pressures, log=log, dL_mm=dL_mm)
        except ComputationError as err:  # the trial geometry cannot be meshed, or its wall not loaded
            failed = ConvergenceError(f"unloaded geometry, iteration {it} (" + ", ".join(
                f"{k} {D0[k]:.3f}" for k in DIAMETERS) + f" mm): {err}", iterations=it - 1, residual=residual)
            failed.partial = history
            raise failed from None
        loaded = {k: D0[k] * ratio[k] for k in DIAMETERS}
        history.append({"D0_mm": dict(D0, **notch(D0)), "ratio": ratio, "loaded_mm": loaded})
        new = next_diameters(history, target, update)
        residual = max(abs(new[k] / D0[k] - 1) for k in DIAMETERS)
        history[-1]["change"] = residual
        if on_iteration is not None:
            on_iteration(history)
        if log is not None:
            log(f"unloading iteration {it}: " + ", ".join(f"{k} {D0[k]:.3f} -> loaded {loaded[k]:.3f} mm"
                                                         for k in DIAMETERS) + f"; change {residual:.2e}")
        if residual < rtol:
            return UnloadReport(dict(D0, **notch(D0)), True, it, residual, history)
        D0 = new
    err = ConvergenceError(f"unloaded geometry: the initial diameters still changed by {residual:.2e} (tol "
                           f"{rtol:.0e}) after {max_iter} iterations", iterations=max_iter, residual=residual)
    err.partial = history
    raise err
