"""Rigid-wall CFD of the IUV / DV / LPV bifurcation with lumped ends (thesis Sec. 8.2.2, Table 8.4).

``run(comm, config, out)`` meshes the Table 8.4 case, couples :class:`~venosus.threed.fluid.NavierStokes`
to the UV compartment / HeR / IVC blocks of :mod:`venosus.threed.ends` (implicitly, every nonlinear
iteration), ramps the boundary values from zero over ``t_ramp`` and then runs ``cycles`` cardiac
cycles of 0.43 s with 5 ms steps. The isthmus is first calibrated so that the sample volume's mean
diameter is ``D_DVin`` (:func:`venosus.threed.mesh.calibrated`) unless ``geometry`` sets ``D_isthmus``. Every step the face flows and pressures and the section quantities
(:mod:`venosus.threed.post`) are recorded; the last cycle is reduced by :mod:`venosus.threed.report`
to ``summary.json`` (Table 8.4 column names), figures and history CSV. XDMF fields (velocity and
pressure on the P2 geometry) are written every ``fields_every`` steps of the last cycle. A step whose
nonlinear iteration fails is retried once as two half steps (counted in ``timing.halved_steps``);
a second failure raises :class:`~venosus.errors.ConvergenceError`.
"""

from __future__ import annotations

import json
import pathlib
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from venosus.errors import ConvergenceError, InputError
from venosus.thesis import INPUTS
from venosus.units import MMHG

from venosus.threed.mesh import TAGS

#: the three lumped-end faces and the wall of the fluid mesh, by their facet tags
FACES = {k: TAGS[k] for k in ("IUV", "DV", "LPV")}
WALL = TAGS["wall"]
DV_SECTIONS = ("DVin_0", "DVin_1", "DVin_2", "DVout")


@dataclass(frozen=True)
class CFDConfig:
    case: int = 1
    grid: int = 1
    cycles: int = 3
    t_ramp: float = 0.2          # s, initialisation phase (a choice; the thesis gives no length)
    dt: float = INPUTS.time_step_ms * 1e-3  # s (Sec. 8.2.2)
    ivc_waveform: str = ""       # CSV t_over_T,PW replacing the built-in IVC waveform (Eq. 8.22)
    A_wave_extra_mmHg: float = 0.0  # raised end-diastolic pressure: extra A-wave height
    solver: str = "lagged"       # GMRES + lagged MUMPS LU; "direct" or "krylov" (docs/threed.md)
    wave_speed_m_s: float | None = None
    geometry: dict = field(default_factory=dict)  # overrides, e.g. {"notch_radius": 0.5}
    fields_every: int = 4        # XDMF output interval (steps) in the last cycle; 0: none
    section_points: int = 60     # sampling grid per section (n x n)
    max_steps: int | None = None  # benchmarking: stop after this many steps (timing only, no summary)

    def __post_init__(self):
        if self.cycles < 1:
            raise InputError(f"cycles must be >= 1, got {self.cycles}")


def _steps(cfg: CFDConfig, period: float) -> tuple[int, int]:
    n_ramp = int(round(cfg.t_ramp / cfg.dt))
    n_cycle = int(round(period / cfg.dt))
    if abs(n_cycle * cfg.dt - period) > 1e-6 * period:
        raise InputError(f"dt = {cfg.dt} s does not divide the period {period} s")
    return n_ramp, n_cycle


def _advance(ns, ends, t_new: float, dt: float) -> int:
    """One fluid step to ``t_new`` coupled implicitly to the lumped ends; then advance their states."""
    def coefficients(Q, P3):
        return {k: e.coefficients(t_new, dt, P3[k], ns.area(k)) for k, e in ends.items()}

    it = ns.step(coefficients, dt=dt)
    for k, e in ends.items():
        e.accept(ns.flow(k), t_new, dt, ns.mean_pressure(k), ns.area(k))
    return it


def run(comm, cfg: CFDConfig, out: pathlib.Path, log=print) -> dict:
    from dolfinx import fem
    from dolfinx.io import XDMFFile

    from venosus.threed import ends as ends_mod
    from venosus.threed import mesh as mesh_mod
    from venosus.threed import report
    from venosus.threed.fluid import FluidParams, NavierStokes
    from venosus.thesis import case_inputs
    from venosus.threed.geometry import Bifurcation
    from venosus.threed.post import Section, SectionSampler

    t_wall0 = time.perf_counter()
    geom, calibration = mesh_mod.calibrated(comm, Bifurcation.from_case(cfg.case, **cfg.geometry))
    data, facts = mesh_mod.bifurcation_mesh(comm, geom, cfg.grid)
    params = FluidParams(dt=cfg.dt, solver=cfg.solver)
    # backflow stabilisation on all three faces: on Gamma_IUV it acts on the inflow (w.n < 0) and
    # adds rho/2 (u.n)^2 there (a total-pressure-like inlet, ~0.05 mmHg at the IUV velocities);
    # without it grid 1 diverged at t = 0.675 s (case 1), as the coarse pipe did at its inflow face
    ns = NavierStokes(data.mesh, data.facet_tags, FACES, WALL, params, outlets=("IUV", "DV", "LPV"),
                      no_tangential=("IUV",))
    faces = geom.faces()
    radii = {k: faces[k][2] * 1e-3 for k in FACES}
    ecfg = ends_mod.EndsConfig(PA_IVC_mmHg=case_inputs(cfg.case)["PA_IVC_mmHg"], t_ramp=cfg.t_ramp,
                               wave_speed_m_s=cfg.wave_speed_m_s, rho=params.rho, ivc_waveform=cfg.ivc_waveform,
                               A_wave_extra_mmHg=cfg.A_wave_extra_mmHg)
    ends = ends_mod.bifurcation_ends(ecfg, radii, {k: ns.area(k) for k in FACES})
    samplers = {name: SectionSampler(data.mesh, Section(c * 1e-3, nrm, r * 1e-3), n=cfg.section_points)
                for name, (c, nrm, r) in geom.sections().items()}
    n_ramp, n_cycle = _steps(cfg, ecfg.period)
    n_total = n_ramp + cfg.cycles * n_cycle
    last_start = n_total - n_cycle
    truncated = cfg.max_steps is not None and cfg.max_steps < n_total
    if truncated:
        n_total = cfg.max_steps
    t_setup = time.perf_counter() - t_wall0
    if comm.rank == 0:
        out.mkdir(parents=True, exist_ok=True)
        log(f"case {cfg.case} grid {cfg.grid}: {facts['cells']} cells (min quality {facts['quality_min']:.3f}), "
            f"{ns.W.dofmap.index_map.size_global} dofs, {n_ramp} ramp + {cfg.cycles} x {n_cycle} steps, "
            f"solver {cfg.solver}, setup {t_setup:.1f} s")
    comm.barrier()

    xdmf = None
    if cfg.fields_every > 0:
        xdmf = XDMFFile(comm, str(out / "fields.xdmf"), "w")
        xdmf.write_mesh(data.mesh)
        p_out = fem.Function(fem.functionspace(data.mesh, ("Lagrange", 2)), name="pressure")  # P1 -> P2 geometry

    hist = {"t_s": [], "iterations": [], "linear_iterations": [], "step_s": []}
    for k in FACES:
        hist[f"Q_{k}_ml_min"], hist[f"P_{k}_mmHg"] = [], []
    for name in samplers:
        for q in ("Q", "A", "Vmax", "Vmean"):
            hist[f"{name}_{q}"] = []
    profiles = {name: [] for name in DV_SECTIONS}
    mmhg = MMHG
    retries = 0
    for n in range(n_total):
        if n == n_ramp:
            ends_mod.release(ends)
        t_new = ns.t + cfg.dt
        t0 = time.perf_counter()

        try:
            it = _advance(ns, ends, t_new, cfg.dt)
        except ConvergenceError as err:  # retry the step as two half steps (state is unchanged)
            if comm.rank == 0:
                log(f"step {n + 1}: {err}; retrying with two steps of {cfg.dt / 2:g} s")
            it = _advance(ns, ends, t_new - cfg.dt / 2, cfg.dt / 2)
            it += _advance(ns, ends, t_new, cfg.dt / 2)
            ns.k_dt.value = cfg.dt
            retries += 1
        step_s = time.perf_counter() - t0
        hist["t_s"].append(ns.t), hist["iterations"].append(it), hist["step_s"].append(step_s)
        hist["linear_iterations"].append(ns.linear_iterations)
        for k in FACES:
            hist[f"Q_{k}_ml_min"].append(ns.flow(k) * 6e7)
            hist[f"P_{k}_mmHg"].append(ns.face_pressure[k] / mmhg)
        for name, s in samplers.items():
            m = s.measure(ns.u_n)
            for q in ("Q", "A", "Vmax", "Vmean"):
                hist[f"{name}_{q}"].append(m[q])
        if n >= last_start - 1:  # the last cycle and its start point
            for name in DV_SECTIONS:
                profiles[name].append(samplers[name].normal_velocity(ns.u_n))
            if xdmf is not None and (n - last_start) % cfg.fields_every == 0:
                p_out.interpolate(ns.p_k)
                xdmf.write_function(ns.u_n, ns.t)
                xdmf.write_function(p_out, ns.t)
        if comm.rank == 0 and (n % 10 == 0 or n >= n_total - 6):
            log(f"step {n + 1}/{n_total} t = {ns.t:.3f} s: {it} it, {ns.linear_iterations} lin. it, "
                f"{step_s:.2f} s; Q_IUV {-hist['Q_IUV_ml_min'][-1]:.1f} Q_DV {hist['Q_DV_ml_min'][-1]:.1f} "
                f"Q_LPV {hist['Q_LPV_ml_min'][-1]:.1f} ml/min; P_IUV {hist['P_IUV_mmHg'][-1]:.2f} mmHg")
    if xdmf is not None:
        xdmf.close()
    t_run = time.perf_counter() - t_wall0 - t_setup
    after_ramp = hist["step_s"][n_ramp:] or hist["step_s"]
    timing = {"setup_s": t_setup, "run_s": t_run, "steps": n_total, "ranks": comm.size,
              "seconds_per_step": t_run / n_total, "seconds_per_cycle": t_run / n_total * n_cycle,
              "seconds_per_step_after_ramp": float(np.mean(after_ramp)),
              "seconds_per_cycle_after_ramp": float(np.mean(after_ramp)) * n_cycle,
              "mean_nonlinear_iterations_after_ramp": float(np.mean(hist["iterations"][n_ramp:] or hist["iterations"])),
              "dofs": ns.W.dofmap.index_map.size_global, "cells": facts["cells"], "halved_steps": retries,
              "factorisations": ns.factorisations, "linear_iterations": int(np.sum(hist["linear_iterations"]))}
    if truncated:
        return {"timing": timing, "truncated": True}
    summary = report.summary(cfg.case, geom, hist, last_start, ecfg.period)
    summary.update({"grid": cfg.grid, "cells": facts["cells"], "quality_min": facts["quality_min"],
                    "dofs": ns.W.dofmap.index_map.size_global, "cycles": cfg.cycles, "t_ramp_s": cfg.t_ramp,
                    "dt_s": cfg.dt, "solver": cfg.solver, "notch_radius_mm": geom.notch_radius,
                    "D_isthmus_mm": geom.isthmus_diameter, "isthmus_calibration": calibration,
                    "timing": timing, "config": asdict(cfg)})
    if comm.rank == 0:
        report.figures(out, hist, last_start, {k: samplers[k] for k in DV_SECTIONS}, profiles, summary)
        (out / "summary.json").write_text(json.dumps(summary, indent=2))
        report.write_history(out / "history.csv", hist)
    return summary
