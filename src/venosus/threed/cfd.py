"""Rigid-wall CFD of the IUV / DV / LPV bifurcation with lumped ends (thesis Sec. 8.2.2, Table 8.4).

``run(comm, config, out)`` meshes the Table 8.4 case, couples :class:`~venosus.threed.fluid.NavierStokes`
to the UV compartment / HeR / IVC blocks of :mod:`venosus.threed.ends` (implicitly, every nonlinear
iteration), ramps the constant boundary values from zero over ``t_ramp`` (the IVC pressure to its
cycle mean, :mod:`venosus.threed.ends`) and then runs ``cycles`` cardiac cycles of 0.43 s with 5 ms
steps. The isthmus is first calibrated so that the sample volume's mean diameter is ``D_DVin``
(:func:`venosus.threed.mesh.calibrated`) unless ``geometry`` sets ``D_isthmus``. Every step the face
flows and pressures and the section quantities (:mod:`venosus.threed.post`) are recorded
(:class:`venosus.threed.history.History`); the last cycle is reduced by :mod:`venosus.threed.report`
to ``summary.json`` (Table 8.4 column names), figures and history CSV, with the periodicity of the
last two cycles and the mean IUV inflow against Q0 (:func:`venosus.threed.report.convergence`, also
logged). XDMF fields (velocity and pressure on the P2 geometry) are written every ``fields_every``
steps of the last cycle. A step whose
nonlinear iteration fails is retried once as two half steps (counted in ``timing.halved_steps``);
a second failure raises :class:`~venosus.errors.ConvergenceError`.

:func:`run` reads as the algorithm: :func:`_setup` (calibrate, mesh, fluid, ends, samplers) and
:func:`_schedule` (step counts), then the step loop (:func:`_step` with its retry,
:meth:`History.record <venosus.threed.history.History.record>`, :class:`_FieldWriter`), then
:func:`_timing`, :func:`_summary` and :func:`_write_outputs`. DOLFINx is imported inside functions only.
"""

from __future__ import annotations

import json
import pathlib
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from venosus.errors import ConvergenceError, InputError
from venosus.thesis import INPUTS

from venosus.threed import choices
from venosus.threed.history import History
from venosus.threed.mesh import TAGS
from venosus.units import MM, MS

#: the three lumped-end faces and the wall of the fluid mesh, by their facet tags
FACES = {k: TAGS[k] for k in ("IUV", "DV", "LPV")}
WALL = TAGS["wall"]
#: the sections whose velocity profiles are kept over the last cycle (figure of Fig. 8.8)
DV_SECTIONS = ("DVin_0", "DVin_1", "DVin_2", "DVout")

#: the fewest steps a run may stop after (``max_steps``): the clinical indices' cubic splines need 4 samples
MIN_STEPS = 4
#: a cycle must be a whole number of steps to this relative tolerance; a choice
PERIOD_TOLERANCE = 1e-6
#: progress: a line every LOG_EVERY steps and for the last LOG_LAST steps; choices
LOG_EVERY = 10
LOG_LAST = 6
#: the XDMF pressure lives on the mesh's geometry space (P2, :func:`venosus.threed.mesh.build` order 2),
#: interpolated from the P1 pressure, so that both fields share the written mesh
PRESSURE_OUTPUT_ELEMENT = ("Lagrange", 2)


@dataclass(frozen=True)
class CFDConfig:
    """A rigid-wall CFD run of the bifurcation: Table 8.4 ``case``, Table 8.5 ``grid`` level, ``cycles`` after
    a ``t_ramp`` (s) initialisation, time step ``dt`` (s), linear ``solver``, the lumped ends' forcing options
    and output settings (``venosus dv cfd`` sets each from its flags)."""

    case: int = 2
    grid: int = 1
    dv_cells: float = 0.0        # cells across the local DV radius (mesh.dv_resolved; 0: Table 8.5's level as it is)
    cycles: int = 3
    t_ramp: float = 0.2          # s, initialisation phase (a choice; the thesis gives no length)
    dt: float = INPUTS.time_step_ms * MS  # s (Sec. 8.2.2)
    ivc_waveform: str = ""       # CSV t_over_T,PW replacing the built-in IVC waveform (Eq. 8.22)
    A_wave_extra_mmHg: float = 0.0  # raised end-diastolic pressure: extra A-wave height
    solver: str = "auto"         # lagged LU, compressed (a linear step: krylov) from 150 k dofs, krylov from 1 M
    #                              (choices.resolve); or "lagged",
    #                              "compressed", "direct", "krylov" (docs/threed.md, Flow solvers)
    scheme: str = "be"           # time levels: "be" (backward Euler) or "bdf2"
    convection: str = "implicit"  # "implicit" (iterated within a step), "extrapolated" or "linearised"
    #                               (a linear step; choices.CONVECTION)
    schur: str = "pcd"           # krylov only: Schur approximation, "pcd" or "cc" (venosus.threed.schur)
    ksp_rtol: float = 1e-8       # lagged, compressed and krylov: relative tolerance of each linear solve (of |b|)
    wave_speed_m_s: float | None = None
    wave_speed_table: str = ""   # folder of 'dv wall-static' tables (Zc(P) of the static analysis); "": tube model
    Rc_HeR_mmHg_s_ml: float | None = None  # None: Table 8.3; else the calibrated value of ``calibration``
    calibration: str = ""        # the calibration file the ends come from ("": uncalibrated)
    geometry: dict = field(default_factory=dict)  # overrides, e.g. {"notch_radius": 0.5}
    fields_every: int = 4        # XDMF output interval (steps) in the last cycle; 0: none (a choice)
    section_points: int = 60     # sampling grid per section (n x n; a choice)
    max_steps: int | None = None  # timing: stop after this many steps (the summary is of the last steps run)

    def __post_init__(self):
        if self.cycles < 1:
            raise InputError(f"cycles must be >= 1, got {self.cycles}")
        if self.max_steps is not None and self.max_steps < 1:
            raise InputError(f"max_steps must be >= 1, got {self.max_steps}")
        choices.check(self.solver, self.scheme, self.convection, self.schur)
        if not 1e-14 <= self.ksp_rtol <= 1e-3:
            raise InputError(f"ksp_rtol must be in [1e-14, 1e-3], got {self.ksp_rtol:g}")
        from venosus.threed.mesh import dv_resolved

        dv_resolved(self.grid, self.dv_cells)  # the grid and the DV cells checked at load time


@dataclass
class _Model:
    """What :func:`_setup` builds: the calibrated geometry, its mesh, the fluid, ends and samplers."""

    geom: object                 # venosus.threed.geometry.Bifurcation (isthmus calibrated)
    calibration: dict            # venosus.threed.mesh.calibrated's record
    mesh: object                 # dolfinx mesh
    facts: dict                  # cells, quality_min of the mesh
    ns: object                   # venosus.threed.fluid.NavierStokes
    ecfg: object                 # venosus.threed.ends.EndsConfig
    ends: dict                   # face -> LumpedEnd
    samplers: dict               # section -> SectionSampler

    @property
    def dofs(self) -> int:
        return self.ns.dofs


@dataclass(frozen=True)
class _Schedule:
    """Step counts: ramp, one cycle, all; the first step of the last cycle; cut by ``max_steps`` (then
    the "last cycle" is the last ``n_cycle`` steps run, or all of them)."""

    n_ramp: int
    n_cycle: int
    n_total: int
    last_start: int
    truncated: bool


def _steps(cfg: CFDConfig, period: float) -> tuple[int, int]:
    n_ramp = int(round(cfg.t_ramp / cfg.dt))
    n_cycle = int(round(period / cfg.dt))
    if abs(n_cycle * cfg.dt - period) > PERIOD_TOLERANCE * period:
        raise InputError(f"dt = {cfg.dt} s does not divide the period {period} s")
    return n_ramp, n_cycle


def _schedule(cfg: CFDConfig, period: float) -> _Schedule:
    n_ramp, n_cycle = _steps(cfg, period)
    n_total = n_ramp + cfg.cycles * n_cycle
    truncated = cfg.max_steps is not None and cfg.max_steps < n_total
    if truncated:
        n_total = cfg.max_steps
    return _Schedule(n_ramp, n_cycle, n_total, max(n_total - n_cycle, 0), truncated)


def _setup(comm, cfg: CFDConfig) -> _Model:
    """Calibrate the isthmus, mesh, and build the fluid, the lumped ends and the section samplers."""
    from venosus.threed import ends as ends_mod
    from venosus.threed import mesh as mesh_mod
    from venosus.threed import fluid
    from venosus.thesis import case_inputs
    from venosus.threed.geometry import Bifurcation
    from venosus.threed.post import Section, SectionSampler

    geom, calibration = mesh_mod.calibrated(comm, Bifurcation.from_case(cfg.case, **cfg.geometry))
    data, facts = mesh_mod.bifurcation_mesh(comm, geom, mesh_mod.dv_resolved(cfg.grid, cfg.dv_cells))
    params = fluid.FluidParams(dt=cfg.dt, solver=cfg.solver, scheme=cfg.scheme, convection=cfg.convection,
                               schur=cfg.schur, ksp_rtol=cfg.ksp_rtol)
    # backflow stabilisation on all three faces: on Gamma_IUV it acts on the inflow (w.n < 0) and
    # adds rho/2 (u.n)^2 there (a total-pressure-like inlet, ~0.05 mmHg at the IUV velocities);
    # without it grid 1 diverged at t = 0.675 s (case 1), as the coarse pipe did at its inflow face
    ns = fluid.flow_solver(data.mesh, data.facet_tags, FACES, WALL, params, outlets=("IUV", "DV", "LPV"),
                    no_tangential=("IUV",))
    faces = geom.faces()
    radii = {k: faces[k][2] * MM for k in FACES}  # faces: name -> (centre, normal, radius)
    ecfg = ends_mod.EndsConfig(PA_IVC_mmHg=case_inputs(cfg.case)["PA_IVC_mmHg"], t_ramp=cfg.t_ramp,
                               wave_speed_m_s=cfg.wave_speed_m_s, wave_speed_table=cfg.wave_speed_table,
                               Rc_HeR_mmHg_s_ml=cfg.Rc_HeR_mmHg_s_ml, rho=params.rho, ivc_waveform=cfg.ivc_waveform,
                               A_wave_extra_mmHg=cfg.A_wave_extra_mmHg)
    ends = ends_mod.bifurcation_ends(ecfg, radii, {k: ns.area(k) for k in FACES})
    samplers = {name: SectionSampler(data.mesh, Section(c * MM, nrm, r * MM), n=cfg.section_points)
                for name, (c, nrm, r) in geom.sections().items()}
    return _Model(geom, calibration, data.mesh, facts, ns, ecfg, ends, samplers)


def _advance(ns, ends, t_new: float, dt: float) -> int:
    """One fluid step to ``t_new`` coupled implicitly to the lumped ends; then advance their states."""
    def coefficients(Q, P3):
        return {k: e.coefficients(t_new, dt, P3[k], ns.area(k)) for k, e in ends.items()}

    it = ns.step(coefficients, dt=dt)
    for k, e in ends.items():
        e.accept(ns.flow(k), t_new, dt, ns.mean_pressure(k), ns.area(k))
    return it


def _step(comm, ns, ends, n: int, dt: float, log) -> tuple[int, bool]:
    """Step ``n`` to t + dt; a failed nonlinear iteration is retried once as two half steps (a choice;
    the state is unchanged by the failure). Returns (nonlinear iterations, whether it was halved)."""
    t_new = ns.t + dt
    try:
        return _advance(ns, ends, t_new, dt), False
    except ConvergenceError as err:
        if comm.rank == 0:
            log(f"step {n + 1}: {err}; retrying with two steps of {dt / 2:g} s")
        it = _advance(ns, ends, t_new - dt / 2, dt / 2)
        it += _advance(ns, ends, t_new, dt / 2)
        ns.k_dt.value = dt
        return it, True


class _FieldWriter:
    """XDMF velocity and pressure every ``every`` steps of the last cycle (``every`` 0: nothing)."""

    def __init__(self, comm, out: pathlib.Path, mesh, every: int):
        self.every = every
        self.xdmf = None
        if every > 0:
            import mpi4py  # noqa: F401  (before dolfinx)
            from dolfinx import fem
            from dolfinx.io import XDMFFile

            self.xdmf = XDMFFile(comm, str(out / "fields.xdmf"), "w")
            self.xdmf.write_mesh(mesh)
            self.p_out = fem.Function(fem.functionspace(mesh, PRESSURE_OUTPUT_ELEMENT), name="pressure")

    def write(self, k: int, ns) -> None:
        """After step ``k`` of the last cycle (k = -1: the step before it, never written unless every = 1)."""
        if self.xdmf is not None and k % self.every == 0:
            self.p_out.interpolate(ns.p_k)
            self.xdmf.write_function(ns.u_n, ns.t)
            self.xdmf.write_function(self.p_out, ns.t)

    def close(self) -> None:
        if self.xdmf is not None:
            self.xdmf.close()


def _announce(comm, cfg: CFDConfig, model: _Model, sched: _Schedule, t_setup: float, out: pathlib.Path, log):
    if comm.rank == 0:
        out.mkdir(parents=True, exist_ok=True)
        log(f"case {cfg.case} grid {cfg.grid}: {model.facts['cells']} cells (min quality "
            f"{model.facts['quality_min']:.3f}), {model.dofs} dofs, {sched.n_ramp} ramp + {cfg.cycles} x "
            f"{sched.n_cycle} steps, solver {model.ns.params.solver}, setup {t_setup:.1f} s")
    comm.barrier()


def peak_rss_mib(comm) -> list[float]:
    """Peak resident memory of each rank so far (MiB; Linux reports ``ru_maxrss`` in KiB)."""
    import resource

    return comm.allgather(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)


def _timing(comm, t_setup: float, t_run: float, sched: _Schedule, hist: History, model: _Model,
            halved_steps: int, t_output: float) -> dict:
    """Wall times per step and cycle (all steps, and after the ramp), the split of a step (rank 0's
    timers; ``other``: the rest, e.g. the section sampling), iteration and solver counts, peak memory."""
    n_total, n_cycle, n_ramp = sched.n_total, sched.n_cycle, sched.n_ramp
    after_ramp = hist["step_s"][n_ramp:] or hist["step_s"]
    split = {k: v / n_total for k, v in model.ns.timers.items()}
    split["output"] = t_output / n_total
    split["other"] = max(t_run / n_total - sum(split.values()), 0.0)
    return {"s_per_step": {"total": t_run / n_total, **split}, "peak_rss_MiB_per_rank": peak_rss_mib(comm),
            "solver": model.ns.params.solver, "scheme": model.ns.params.scheme,
            "convection": model.ns.params.convection,
            "schur": model.ns.params.schur if model.ns.params.solver == "krylov" else None,
            "ksp_rtol": model.ns.params.ksp_rtol if model.ns.params.solver != "direct" else None,
            "setup_s": t_setup, "run_s": t_run, "steps": n_total, "ranks": comm.size,
            "seconds_per_step": t_run / n_total, "seconds_per_cycle": t_run / n_total * n_cycle,
            "seconds_per_step_after_ramp": float(np.mean(after_ramp)),
            "seconds_per_cycle_after_ramp": float(np.mean(after_ramp)) * n_cycle,
            "mean_nonlinear_iterations_after_ramp": float(np.mean(hist["iterations"][n_ramp:] or hist["iterations"])),
            "dofs": model.dofs, "cells": model.facts["cells"], "halved_steps": halved_steps,
            "factorisations": model.ns.factorisations, "linear_iterations": int(np.sum(hist["linear_iterations"])),
            "refactorised_after_failure": model.ns.refactorised_after_failure}


def _summary(cfg: CFDConfig, model: _Model, hist: History, sched: _Schedule, timing: dict) -> dict:
    """The Table 8.4 columns of the last cycle (:func:`venosus.threed.report.summary`) and the run's facts."""
    from venosus.threed import report

    geom = model.geom
    summary = report.summary(cfg.case, geom, hist.columns, sched.last_start, model.ecfg.period)
    summary.update({"grid": cfg.grid, "dv_cells_across": cfg.dv_cells, "cells": model.facts["cells"], "quality_min": model.facts["quality_min"],
                    "dofs": model.dofs, "cycles": cfg.cycles, "t_ramp_s": cfg.t_ramp,
                    "dt_s": cfg.dt, "solver": model.ns.params.solver, "notch_radius_mm": geom.notch_radius,
                    "D_isthmus_mm": geom.isthmus_diameter, "isthmus_calibration": model.calibration,
                    "skew_toward_LPV": report.skew_toward_lpv(hist.profiles, model.samplers, geom),
                    "timing": timing, "config": asdict(cfg)})
    summary.update(report.convergence(hist.columns, sched.last_start, sched.n_cycle, cfg.cycles,
                                      model.ecfg.Q0_ml_min, truncated=sched.truncated))
    return summary


def _write_outputs(out: pathlib.Path, model: _Model, hist: History, sched: _Schedule, summary: dict) -> None:
    """Figures, ``summary.json`` and ``history.csv`` (rank 0)."""
    from venosus.threed import report

    report.figures(out, hist.columns, sched.last_start, {k: model.samplers[k] for k in DV_SECTIONS},
                   hist.profiles, summary)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    report.write_history(out / "history.csv", hist.columns)


def run(comm, cfg: CFDConfig, out: pathlib.Path, log=print) -> dict:
    """Run ``cfg`` on ``comm`` into ``out``: the summary (Table 8.4 columns, facts, timing, config), or
    with ``truncated`` true when ``max_steps`` cut the run short (then the "last cycle" is the last
    steps run: a timing run, its clinical numbers are not a cycle's)."""
    import mpi4py  # noqa: F401  (before dolfinx, which the modules below import)

    from venosus.threed import ends as ends_mod
    from venosus.threed import report

    if cfg.max_steps is not None and cfg.max_steps < MIN_STEPS:  # dv fsi's truncated summary needs none
        raise InputError(f"max_steps must be >= {MIN_STEPS} (the summary's cubic splines need {MIN_STEPS} "
                         f"samples), got {cfg.max_steps}")
    t_wall0 = time.perf_counter()
    model = _setup(comm, cfg)
    sched = _schedule(cfg, model.ecfg.period)
    t_setup = time.perf_counter() - t_wall0
    _announce(comm, cfg, model, sched, t_setup, out, log)

    ns = model.ns
    fields = _FieldWriter(comm, out, model.mesh, cfg.fields_every)
    hist = History(FACES, model.samplers, profile_sections=DV_SECTIONS)
    halved, t_output = 0, 0.0
    for n in range(sched.n_total):
        if n == sched.n_ramp:
            ends_mod.release(model.ends)
        t0 = time.perf_counter()
        it, was_halved = _step(comm, ns, model.ends, n, cfg.dt, log)
        halved += was_halved
        t1 = time.perf_counter()
        hist.record(ns, model.samplers, it, t1 - t0)
        if n >= sched.last_start - 1:  # the last cycle and its start point
            hist.record_profiles(ns, model.samplers)
            fields.write(n - sched.last_start, ns)
        t_output += time.perf_counter() - t1
        if comm.rank == 0 and (n % LOG_EVERY == 0 or n >= sched.n_total - LOG_LAST):
            log(hist.progress(n, sched.n_total, ns))
    fields.close()
    t_run = time.perf_counter() - t_wall0 - t_setup

    timing = _timing(comm, t_setup, t_run, sched, hist, model, halved, t_output)
    summary = _summary(cfg, model, hist, sched, timing)
    summary["truncated"] = sched.truncated
    if comm.rank == 0:
        _write_outputs(out, model, hist, sched, summary)
        log(report.convergence_line(summary))
    return summary
