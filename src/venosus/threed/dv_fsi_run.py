"""A run of the compliant bifurcation (``venosus dv fsi``): the schedule of the rigid CFD, coupled steps,
checkpoints, and the Table 8.4 columns with the DPI.

:func:`run` takes a built :class:`~venosus.threed.dv_fsi.DVFSI` through the ramp (the constant parts of
the ends from zero, the wall inflating with them) and ``cycles`` cardiac cycles of
:func:`venosus.threed.cfd._schedule`; after each coupled step it records what the rigid CFD records
(:class:`~venosus.threed.history.History`, sections sampled on the reference mesh) plus the coupling
iterations and residual, the solid's Newton iterations and the lumen diameters at the DV sections,
appends the row to ``history.csv``, and every ``checkpoint_every`` steps writes ``checkpoint/``
(:mod:`venosus.io.checkpoint`). ``resume`` continues from it. The last cycle is reduced by
:func:`venosus.threed.report.summary` (the rigid CFD's keys, ``model`` "FSI") plus ``DPI_DVin``,
``DPI_DVout`` and the coupling counts; the thesis' FSI row of the case is stored beside it.

A step that fails (coupling cap, solid Newton, a tangled mesh, the flow) stops the run: the steps done
stay in ``history.csv``, ``summary.json`` says ``"status": "failed"`` with the error, and
:class:`~venosus.errors.ComputationError` is raised with a message that says what the files hold.
"""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

import numpy as np

from venosus.errors import ComputationError
from venosus.io import checkpoint
from venosus.io.outputs import written

#: the coupling columns of history.csv, after those of the rigid CFD
COUPLING_COLUMNS = ("coupling_iterations", "coupling_residual_m", "solid_newton_iterations")
FILES = ("summary.json", "history.csv", "wall.xdmf", "velocity_profiles.png", "histories.png")


def _dpi(t, d) -> float:
    from venosus.clinical.indices import dpi_value, spline_extrema

    e = spline_extrema(np.asarray(t, float), np.asarray(d, float))
    return dpi_value(e.y_max, e.y_min)


def dpi_columns(hist: dict, last_start: int) -> dict:
    """``DPI_DVin`` (mean over DVin_0-2), ``DPI_DVout`` and each section's DPI over the closed last
    cycle (its start point included, as :func:`venosus.threed.report.summary`)."""
    i0 = max(last_start - 1, 0)
    t = hist["t_s"][i0:]
    per = {k: _dpi(t, hist[f"D_{k}_mm"][i0:]) for k in ("DVin_0", "DVin_1", "DVin_2", "DVout")}
    return {"DPI_DVin": float(np.mean([per[f"DVin_{i}"] for i in range(3)])), "DPI_DVout": per["DVout"],
            "DPI_sections": per}


class _Rows:
    """history.csv written as the steps finish (rank 0): the header once, then one row per step."""

    def __init__(self, path: Path, columns: dict, root: bool):
        self.path, self.root, self.keys = path, root, list(columns)
        if root:
            with written(path), path.open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(self.keys)
                for row in zip(*(columns[k] for k in self.keys)):
                    w.writerow([f"{v:.9g}" for v in row])

    def append(self, columns: dict) -> None:
        if self.root:
            with written(self.path), self.path.open("a", newline="") as fh:
                csv.writer(fh).writerow([f"{columns[k][-1]:.9g}" for k in self.keys])


def _record(prior: dict, timers: dict, wall) -> dict:
    """The solves' record of the whole run: the times of the fluid and wall solves and the wall's rescues
    and tries of the processes before a resume (``prior``, from the checkpoint) plus this process's."""
    tries = dict(wall.tries)
    for k, v in prior.get("tries", {}).items():
        tries[k] = tries.get(k, 0) + v
    return {"fluid_s": prior.get("fluid_s", 0.0) + timers["fluid"],
            "solid_s": prior.get("solid_s", 0.0) + timers["solid"],
            "rescued": [*prior.get("rescued", []), *wall.rescued], "tries": tries}


def run(model, cfg, out: Path, *, checkpoint_every: int = 10, resume: bool = False, settings: dict | None = None,
        start=None, log=print) -> dict:
    """Run ``model`` (a DVFSI of ``cfg``) into ``out``; the summary (see the module docstring). ``start``:
    a :class:`~venosus.coupling.quasi_static.QuasiStatic` for the quasi-static start before the cycles
    (not on ``resume``: the checkpoint holds the state), reported in summary.json's ``initialisation``."""
    from venosus.thesis import table_8_4_row
    from venosus.threed import ends as ends_mod
    from venosus.threed import report
    from venosus.threed.cfd import DV_SECTIONS, FACES, _schedule, peak_rss_mib
    from venosus.threed.fsi_solvers import time_solves
    from venosus.threed.history import History

    comm, root = model.comm, model.comm.rank == 0
    say = (lambda m: log(m)) if root else (lambda m: None)
    sched = _schedule(cfg, model.ecfg.period)
    run_ = model.coupled
    extra = (*COUPLING_COLUMNS, *(f"D_{k}_mm" for k in model.diameters))
    hist = History(FACES, model.samplers, profile_sections=DV_SECTIONS, extra=extra)
    settings = dict(settings or {})
    prior, timers = {}, {"fluid": 0.0, "solid": 0.0}
    if resume:
        saved = checkpoint.read(out, comm, settings)
        run_.restore_checkpoint(saved["coupled"])
        hist.columns, hist.profiles = saved["columns"], saved["profiles"]
        init = saved.get("initialisation")
        prior = saved.get("record", {})  # the solves' times and counts before the checkpoint
        if run_.n >= sched.n_ramp:
            ends_mod.release(model.ends)
        say(f"resumed after step {run_.n} (t = {run_.time:.3f} s) from {out / 'checkpoint'}")
    if not resume:
        init = None
        if start is not None:
            say(f"quasi-static start: {start.load_steps} load steps of {start.dt:g} s, then at most "
                f"{start.max_holds} at full load to a change below {start.rtol:g}")
            try:
                init = model.quasi_static(start, log=say)
            except ComputationError as err:
                _failed_start(model, cfg, out, err, root)
            say(f"quasi-static start: converged in {init['iterations']} steps ({init['seconds']:.0f} s); face "
                f"pressures {', '.join(f'{k} {v:.2f}' for k, v in init['face_pressures_mmHg'].items())} mmHg; "
                f"D {', '.join(f'{k} {v:.3f}' for k, v in init['diameters_mm'].items())} mm")
        run_.initialise(solvers=start is None)
        if checkpoint_every and init is not None:  # the start's state, which took the longest (--resume)
            checkpoint.write(out, comm, settings, {"coupled": run_.save_checkpoint(), "columns": hist.columns,
                                                   "profiles": hist.profiles, "initialisation": init,
                                                   "record": _record(prior, timers, model.wall)})
    rows = _Rows(out / "history.csv", hist.columns, root)
    dofs = model.dofs
    say(f"dv fsi case {cfg.case} grid {cfg.grid}: fluid {dofs['fluid']} dofs, wall {dofs['solid']} dofs, interface "
        f"{dofs['interface_displacement_nodes']} nodes; {sched.n_ramp} ramp + {cfg.cycles} x {sched.n_cycle} steps "
        f"of {cfg.dt * 1e3:g} ms on {comm.size} rank(s); set-up {model.t_setup:.0f} s")
    time_solves({"fluid": model.fluid, "solid": model.solid}, timers)
    t_start, failure = time.perf_counter(), None
    while run_.n < sched.n_total:
        n = run_.n
        if n == sched.n_ramp:
            ends_mod.release(model.ends)
        t0, newton0 = time.perf_counter(), len(model.wall.reports)
        try:
            rec = run_.step()
        except ComputationError as err:
            failure = err
            break
        newton = sum(r.iterations for r in model.wall.reports[newton0:])
        col = {"coupling_iterations": rec.iterations, "coupling_residual_m": rec.residual,
               "solid_newton_iterations": newton, **model.diameter_columns(run_.x)}
        flows = {k: model.ns.flow(k) for k in FACES}  # on the current mesh (the split, Q vs Q0)
        with model.motion.reference():
            hist.record(model.ns, model.samplers, int(np.sum(model.fluid.flow_iterations)),
                        time.perf_counter() - t0, extra=col, flows=flows)
            if n >= sched.last_start - 1:
                hist.record_profiles(model.ns, model.samplers)
        rows.append(hist.columns)
        if checkpoint_every and run_.n % checkpoint_every == 0:
            checkpoint.write(out, comm, settings, {"coupled": run_.save_checkpoint(), "columns": hist.columns,
                                                   "profiles": hist.profiles, "initialisation": init,
                                                   "record": _record(prior, timers, model.wall)})
        if root and (n % 5 == 0 or run_.n == sched.n_total):
            its = hist["coupling_iterations"]
            say(f"{hist.progress(n, sched.n_total, model.ns)}; coupling {rec.iterations} it (mean "
                f"{np.mean(its):.2f}), D_DVin_0 {col['D_DVin_0_mm']:.4f} mm, {time.perf_counter() - t_start:.0f} s")
    wall_s = time.perf_counter() - t_start
    steps = len(hist["t_s"])
    rec_ = _record(prior, timers, model.wall)
    its = np.asarray(hist["coupling_iterations"], float)
    timing = {"setup_s": model.t_setup, "run_s": wall_s, "steps": steps, "ranks": comm.size,
              "s_per_step": {"total": float(np.mean(hist["step_s"])) if steps else None,
                             "fluid": rec_["fluid_s"] / max(steps, 1), "solid": rec_["solid_s"] / max(steps, 1)},
              "s_per_coupling_iteration": float(np.sum(hist["step_s"]) / max(its.sum(), 1)),
              "peak_rss_MiB_per_rank": peak_rss_mib(comm), "solid_jacobians": model.wall.jacobians,
              # wall solves rescued by full Newton (DynamicWall._full_newton), and the times they ended at
              "solid_rescues": len(rec_["rescued"]),
              "solid_rescued_t_s": sorted({round(t, 6) for t in rec_["rescued"]}),
              # how many wall solves ended in the first try (warm start or predictor), the retry with a
              # new Jacobian from the last state, or the full Newton
              "solid_tries": rec_["tries"]}
    summary = {"status": "failed" if failure else "ok", "converged": failure is None, "start": _start_name(start),
               "initialisation": init,
               "steps": steps, "steps_requested": sched.n_total, "dofs": dofs, "timing": timing,
               "mean_coupling_iterations": float(its.mean()) if steps else None,
               "max_coupling_iterations": int(its.max()) if steps else None,
               "coupling_iterations_per_step": [int(v) for v in its]}
    complete = failure is None and steps >= sched.n_cycle + 1
    if complete:
        summary |= report.summary(cfg.case, model.geom, hist.columns, sched.last_start, model.ecfg.period)
        summary |= dpi_columns(hist.columns, sched.last_start)
        summary |= report.convergence(hist.columns, sched.last_start, sched.n_cycle, cfg.cycles, model.ecfg.Q0_ml_min)
        summary["model"] = "FSI"
        summary["skew_toward_LPV"] = report.skew_toward_lpv(hist.profiles, model.samplers, model.geom)
        row = table_8_4_row(cfg.case, "FSI")
        summary["extra"]["thesis_FSI"] = {k: v for k, v in row.outputs.items() if v is not None}
    summary |= {"grid": cfg.grid, "mesh": model.facts, "dt_s": cfg.dt, "cycles": cfg.cycles, "t_ramp_s": cfg.t_ramp,
                "truncated": sched.truncated, "calibration": cfg.calibration or None,
                "sections_sampled": "on the reference mesh (ALE map of the section points)",
                "wall": {"material": "Eq. 8.12, Table 8.2", "rho_inf": model.wall.rho_inf, "jacobian": "lagged",
                         "end_displacements": "Delta L applied at zero pressure before the run",
                         "delta_L_mm": model.delta_l_mm}}
    if failure is not None:
        summary["error"] = str(failure)
    done = [str(out / "history.csv")]
    if root:
        with written(out / "summary.json", done):
            (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    done.append(str(out / "summary.json"))
    _write_wall(model, out / "wall.xdmf", done)
    done.append(str(out / "wall.xdmf"))
    if root and complete:
        with written(out / "histories.png", done):
            report.figures(out, hist.columns, sched.last_start, {k: model.samplers[k] for k in DV_SECTIONS},
                           hist.profiles, summary)
    if failure is not None:
        held = (f"the {steps} steps done are in {out / 'history.csv'}" if steps else
                f"no step finished: {out / 'history.csv'} holds its header only")
        raise type(failure)(f"dv fsi case {cfg.case} grid {cfg.grid} failed at step {steps + 1} of {sched.n_total}: "
                            f"{failure}; {held}; summary.json says \"status\": \"failed\"") from None
    return summary


def _start_name(start) -> str:
    return "ramp" if start is None else "quasi-static"


def _failed_start(model, cfg, out: Path, err, root: bool) -> None:
    """A quasi-static start that failed: summary.json says so (no step of the cycles ran); raise."""
    if root:
        with written(out / "summary.json"):
            (out / "summary.json").write_text(json.dumps(
                {"status": "failed", "converged": False, "start": "quasi-static", "steps": 0,
                 "initialisation": {"converged": False, "iterations": err.iterations, "residual": err.residual},
                 "error": str(err)}, indent=2, default=float))
    raise type(err)(f"dv fsi case {cfg.case} grid {cfg.grid}: {err}; no time step ran: {out / 'summary.json'} says "
                    f"\"status\": \"failed\"", iterations=err.iterations, residual=err.residual) from None


def _write_wall(model, path: Path, done: list) -> None:
    """The wall's displacement at the last finished step (XDMF on the P2 wall mesh, for ParaView)."""
    from dolfinx.io import XDMFFile

    with written(path, done):
        with XDMFFile(model.comm, str(path), "w") as xdmf:
            u = model.wall.u_n
            u.name = "displacement"
            xdmf.write_mesh(model.wall.mesh)
            xdmf.write_function(u, model.wall.t)
