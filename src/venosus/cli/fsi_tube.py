"""``venosus fsi tube``: the 3D flexible tube of the coupling literature, partitioned and coupled.

    venosus fsi tube --coupling iqn-ils --reuse 10 --out out/fsi_tube
    venosus fsi tube --coupling aitken --grid coarse --out out/fsi_tube_aitken
    mpirun -n 2 venosus fsi tube --coupling iqn-ils --out out/fsi_tube       # any number of ranks
    venosus fsi tube --coupling iqn-ils --out out/fsi_tube --resume          # after a killed run

The benchmark (:mod:`venosus.threed.fsi_tube`): tube 0.05 m, radius 5 mm, wall 1 mm, E = 3e5 Pa,
nu = 0.3, wall 1200 kg/m^3, fluid 1000 kg/m^3 and 3 mPa s, inlet pressure 1333.2 Pa for 3 ms, 100
steps of 0.1 ms, relative coupling tolerance 1e-3. Written to ``--out``: ``summary.json`` (at least
``mean_coupling_iterations``, ``max_coupling_iterations``, ``wave_speed_m_s``, ``moens_korteweg_m_s``,
``converged``), ``history.csv`` (one row per step as the steps finish: wall pressure and radial
displacement at the probes, coupling iterations), ``fsi_tube.png``, ``wall.xdmf`` (the wall's
displacement at the last step, for ParaView) and ``checkpoint/`` (the state after the last multiple of
``--checkpoint-every`` steps, one file per rank, for ``--resume``). A failed coupling exits with status
3, the steps done kept in ``history.csv`` and ``"status": "failed"`` in summary.json.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from venosus.cli.dv_common import int_in
from venosus.cli.fsi import COUPLINGS, REUSE_DEFAULT, algorithm, coupling_flags
from venosus.io.schema import check_number

TOLERANCE_DEFAULT = 1e-3           # the benchmark's relative coupling tolerance
ABSOLUTE_FLOOR_M = 1e-12           # ||r|| below this (m) is converged whatever the first residual
MAX_ITERATIONS_DEFAULT = 100
FILES = ("summary.json", "history.csv", "fsi_tube.png", "wall.xdmf")
WAVE_SPEED_METHOD = ("front passage: (z_three_quarters - z_quarter) / (t_three_quarters - t_quarter), each t "
                     "the first time the probe's wall pressure reaches half of its own maximum over the run (linear "
                     "interpolation between steps); see peak_passed_last_probe")


#: the grids of venosus.threed.fsi_tube.GRIDS (named here so that the CLI starts without the 3D stack)
GRIDS = ("coarse", "fine")


def register(fsi) -> None:
    t = fsi.add_parser("tube", help="the 3D flexible tube (fluid and wall on DOLFINx) coupled by Aitken or "
                                    "IQN-ILS: summary.json, history.csv, fsi_tube.png, wall.xdmf")
    t.add_argument("--coupling", choices=COUPLINGS, default="iqn-ils", help="coupling algorithm (default: iqn-ils)")
    t.add_argument("--reuse", type=int, default=None, metavar="Q",
                   help=f"IQN-ILS: time steps whose columns are reused, 0-100 (default: {REUSE_DEFAULT})")
    t.add_argument("--omega", type=float, default=None, metavar="W",
                   help="relaxation (-): Gauss-Seidel's omega, 0 < W < 2 (default 1); Aitken's first omega of a "
                        "step, 0 < W <= 1 (default 0.01); IQN-ILS' while its model is empty (default 0.01)")
    t.add_argument("--grid", choices=GRIDS, default="coarse",
                   help="coarse: 2 mm cells; fine: 1.25 mm in the core, 1 mm at and in the wall (default: coarse)")
    t.add_argument("--steps", type=int, default=100, metavar="N", help="time steps, 1-10000 (default: 100)")
    t.add_argument("--dt", type=float, default=1e-4, metavar="S", help="time step (s), 1e-6 ... 1e-3 (default: 1e-4)")
    t.add_argument("--scheme", choices=("be", "bdf2"), default="be",
                   help="the fluid's time levels and mesh velocity: be (backward Euler) or bdf2 (default: be)")
    t.add_argument("--tolerance", type=float, default=TOLERANCE_DEFAULT, metavar="R",
                   help=f"relative coupling tolerance ||r|| <= R ||r0||, 0 < R < 1 (default: {TOLERANCE_DEFAULT:g})")
    t.add_argument("--max-iterations", type=int, default=MAX_ITERATIONS_DEFAULT, metavar="N",
                   help=f"coupling iterations per step before the run fails, 1-10000 (default: {MAX_ITERATIONS_DEFAULT})")
    t.add_argument("--solver", choices=("lagged", "direct"), default="lagged",
                   help="the fluid's linear solver (default: lagged)")
    t.add_argument("--wall", choices=("linear", "svk"), default="linear",
                   help="wall material: linear (Hooke, the benchmark's) or svk (Saint Venant-Kirchhoff) (default: linear)")
    t.add_argument("--checkpoint-every", type=int, default=10, metavar="N",
                   help="write checkpoint/ every N steps, 0: never (default: 10)")
    t.add_argument("--resume", action="store_true", help="continue from --out's checkpoint/")
    t.add_argument("--out", type=Path, default=Path("out/fsi_tube"), metavar="DIR",
                   help="output folder (default: out/fsi_tube)")
    t.set_defaults(func=cmd_tube)


def check(args) -> dict:
    """Every flag against its range (one-line InputError naming the flag); the run's settings."""
    return {**coupling_flags(args), "grid": args.grid,
            "steps": int_in(args.steps, "--steps", 1, 10_000),
            "dt": check_number(args.dt, "--dt", lo=1e-6, hi=1e-3, unit="s"), "scheme": args.scheme,
            "tolerance": check_number(args.tolerance, "--tolerance", lo=0.0, lo_open=True, hi=1.0, hi_open=True),
            "max_iterations": int_in(args.max_iterations, "--max-iterations", 1, 10_000),
            "solver": args.solver, "wall": args.wall,
            "checkpoint_every": int_in(args.checkpoint_every, "--checkpoint-every", 0, 10_000),
            "resume": bool(args.resume)}


def columns() -> list[str]:
    from venosus.threed.fsi_run import PROBES

    return (["t_s", "step", "coupling_iterations", "residual_m", "residual_first_m", "p_inlet_mmHg"]
            + [f"p_{k}_mmHg" for k, _ in PROBES] + [f"dr_{k}_mm" for k, _ in PROBES]
            + ["flow_iterations", "s_step", "s_fluid", "s_solid"])


def cmd_tube(args) -> int:
    from mpi4py import MPI

    from venosus.coupling import AbsoluteNorm, Convergence, Linear, RelativeNorm
    from venosus.coupling.pulse import front_speed
    from venosus.errors import ComputationError
    from venosus.io import checkpoint
    from venosus.io.outputs import output_dir, written
    from venosus.io.results import write_json
    from venosus.threed.fsi_run import PROBES, TubeFSI, TubeNumerics
    from venosus.threed.fsi_solvers import time_solves
    from venosus.threed.fsi_tube import TubeBenchmark
    from venosus.units import MMHG

    comm = MPI.COMM_WORLD
    root = comm.rank == 0
    say = (lambda *a: print(*a, flush=True)) if root else (lambda *a: None)
    s = check(args)
    out = output_dir(args.out, files=FILES)
    settings = {k: v for k, v in s.items() if k not in ("resume", "steps")}
    if s["resume"] and not checkpoint.path(out, comm).is_file():
        checkpoint.read(out, comm, settings)  # the one-line refusal, before any meshing
    bench = TubeBenchmark(steps=s["steps"], dt=s["dt"])
    numerics = TubeNumerics(grid=s["grid"], solver=s["solver"], material=s["wall"], scheme=s["scheme"])
    criterion = RelativeNorm(s["tolerance"]) | AbsoluteNorm(ABSOLUTE_FLOOR_M)
    model = TubeFSI(comm, bench, numerics, algorithm(s), Linear(),
                    Convergence(criterion, max_iterations=s["max_iterations"]))
    run, dofs = model.coupled, model.dofs
    name = s["coupling"] + (f" (q = {s['reuse']})" if s["reuse"] is not None else "")
    say(f"fsi tube: {name}, grid {s['grid']} (fluid {dofs['fluid']} dofs, solid {dofs['solid']}, interface "
        f"{dofs['interface_displacement_nodes']} nodes), {comm.size} rank(s), {bench.steps} steps of "
        f"{bench.dt * 1e3:g} ms; Moens-Korteweg c = {bench.moens_korteweg:.3f} m/s; set-up {model.t_setup:.1f} s")
    rows: list[list[float]] = []
    if s["resume"]:
        saved = checkpoint.read(out, comm, settings)
        run.restore_checkpoint(saved["coupled"])
        rows = saved["rows"]
        say(f"resumed after step {run.n} (t = {run.time * 1e3:.2f} ms) from {out / 'checkpoint'}")
    else:
        run.initialise()
    cols = columns()
    hist_path = out / "history.csv"

    def write_history() -> None:
        if root:
            with written(hist_path):
                with hist_path.open("w") as fh:
                    fh.write(",".join(cols) + "\n")
                    for r in rows:
                        fh.write(",".join(f"{v:.9g}" for v in r) + "\n")

    write_history()
    every = max(1, round(bench.steps / 10))
    t_start = time.perf_counter()
    timers = {"fluid": 0.0, "solid": 0.0}
    time_solves({"fluid": model.fluid, "solid": model.solid}, timers)
    failure = None
    while run.n < bench.steps:
        t0, f0, s0 = time.perf_counter(), timers["fluid"], timers["solid"]
        try:
            rec = run.step()
        except ComputationError as err:
            failure = err
            break
        pr = model.probes(run.x, run.y)
        rows.append([rec.time, rec.step, rec.iterations, rec.residual, rec.residuals[0],
                     bench.inlet_pressure(rec.time) / MMHG, *(pr[f"p_{k}"] / MMHG for k, _ in PROBES),
                     *(pr[f"dr_{k}"] * 1e3 for k, _ in PROBES), float(np.sum(model.fluid.flow_iterations)),
                     time.perf_counter() - t0, timers["fluid"] - f0, timers["solid"] - s0])
        if root:
            with written(hist_path), hist_path.open("a") as fh:
                fh.write(",".join(f"{v:.9g}" for v in rows[-1]) + "\n")
        if s["checkpoint_every"] and rec.step % s["checkpoint_every"] == 0:
            checkpoint.write(out, comm, settings, {"coupled": run.save_checkpoint(), "rows": rows})
        if rec.step % every == 0 or rec.step == bench.steps:
            its = [r[2] for r in rows]
            say(f"step {rec.step}/{bench.steps} (t = {rec.time * 1e3:.2f} ms): {rec.iterations} coupling iterations "
                f"(mean {np.mean(its):.2f}), p_mid {rows[-1][7]:.3f} mmHg, dr_mid {rows[-1][10] * 1e3:.3f} um, "
                f"{time.perf_counter() - t_start:.0f} s")
    wall_time = time.perf_counter() - t_start
    hist = np.array(rows, dtype=float).reshape(-1, len(cols))
    col = {k: i for i, k in enumerate(cols)}
    z = {k: f * bench.length for k, f in PROBES}
    speed = front_speed(hist[:, 0], hist[:, col["p_quarter_mmHg"]], hist[:, col["p_three_quarters_mmHg"]],
                        z["three_quarters"] - z["quarter"]) if len(rows) else {"c": None, "t1": None, "t2": None}
    its = hist[:, col["coupling_iterations"]]
    n_done = len(rows)
    summary = {
        "status": "failed" if failure else "ok", "converged": failure is None,
        "coupling": s["coupling"], "algorithm": repr(run.algorithm), "reuse": s["reuse"], "omega": s["omega"],
        "predictor": "linear", "tolerance_relative": s["tolerance"], "tolerance_absolute_m": ABSOLUTE_FLOOR_M,
        "max_iterations": s["max_iterations"],
        "mean_coupling_iterations": float(np.mean(its)) if n_done else None,
        "max_coupling_iterations": int(np.max(its)) if n_done else None,
        "min_coupling_iterations": int(np.min(its)) if n_done else None,
        "total_coupling_iterations": int(np.sum(its)),
        "wave_speed_m_s": speed["c"], "wave_speed_method": WAVE_SPEED_METHOD,
        "moens_korteweg_m_s": bench.moens_korteweg, "lame_wave_speed_m_s": bench.lame_wave_speed,
        "wave_speed_relative_to_lame": None if speed["c"] is None else speed["c"] / bench.lame_wave_speed - 1,
        "lame_dr_mm_at_inlet_pressure": bench.lame_displacement(bench.pressure) * 1e3,
        "wave_speed_relative_to_moens_korteweg": None if speed["c"] is None else speed["c"] / bench.moens_korteweg - 1,
        "t_front_quarter_s": speed["t1"], "t_front_three_quarters_s": speed["t2"],
        # False: the last probe's pressure is still rising at the last step, so its "half maximum" is
        # half of a value below the pulse's peak there (the front time is early, the speed high)
        "peak_passed_last_probe": bool(n_done and np.argmax(hist[:, col["p_three_quarters_mmHg"]]) < n_done - 1),
        "max_dr_mid_mm": float(np.max(hist[:, col["dr_mid_mm"]])) if n_done else None,
        "max_p_mid_mmHg": float(np.max(hist[:, col["p_mid_mmHg"]])) if n_done else None,
        "steps": n_done, "steps_requested": bench.steps, "dt_s": bench.dt, "grid": s["grid"],
        "h_m": model.h, "h_wall_m": model.h_wall, "dofs": dofs, "ranks": comm.size,
        "fluid": {"solver": s["solver"], "scheme": numerics.scheme, "rtol": numerics.fluid_rtol,
                  "wall_load": "pressure (viscous traction left out)"},
        "wall": {"material": s["wall"], "rho_inf": numerics.rho_inf, "ends": "clamped"},
        "benchmark": {k: getattr(bench, k) for k in ("length", "radius", "thickness", "E", "nu", "wall_density",
                                                     "rho", "mu", "pressure", "pulse")},
        "probes_z_m": z, "probe_width_m": model.h,
        "timing": {"setup_s": model.t_setup, "wall_time_s": wall_time,
                   "s_per_step": float(np.mean(hist[:, col["s_step"]])) if n_done else None,
                   "s_per_coupling_iteration": float(np.sum(hist[:, col["s_step"]]) / max(np.sum(its), 1)),
                   "fluid_share": float(np.sum(hist[:, col["s_fluid"]]) / max(np.sum(hist[:, col["s_step"]]), 1e-30)),
                   "solid_share": float(np.sum(hist[:, col["s_solid"]]) / max(np.sum(hist[:, col["s_step"]]), 1e-30))},
    }
    if failure is not None:
        summary["error"] = str(failure)
    done = [str(hist_path)]
    if root:
        with written(out / "summary.json", done):
            write_json(out / "summary.json", summary)
    done.append(str(out / "summary.json"))
    _write_wall(comm, out / "wall.xdmf", model, done)
    done.append(str(out / "wall.xdmf"))
    if root and n_done:
        with written(out / "fsi_tube.png", done):
            figure(out / "fsi_tube.png", hist, col, summary, name)
        done.append(str(out / "fsi_tube.png"))
    if failure is not None:
        held = (f"the {n_done} steps done are in {hist_path}" if n_done else f"no step finished: {hist_path} "
                f"holds its header only")
        err = type(failure)(f"fsi tube ({name}) failed at step {n_done + 1} of {bench.steps}: {failure}; {held}; "
                            f"summary.json says \"status\": \"failed\"")
        raise err from None
    c_text = ("not measured (the front has not passed both probes)" if speed["c"] is None else
              f"{speed['c']:.3f} m/s ({summary['wave_speed_relative_to_moens_korteweg']:+.1%} against "
              f"Moens-Korteweg {bench.moens_korteweg:.3f} m/s, "
              f"{summary['wave_speed_relative_to_lame']:+.1%} against Lame's thick wall {bench.lame_wave_speed:.3f} m/s)")
    say(f"fsi tube ({name}): {n_done} steps converged, {summary['mean_coupling_iterations']:.2f} coupling iterations "
        f"per step (max {summary['max_coupling_iterations']}), {wall_time:.0f} s; wave speed {c_text}; "
        f"{len(done)} files in {out}/")
    return 0


def _write_wall(comm, path, model, done) -> None:
    """The wall's displacement at the last finished step (XDMF on the P2 wall mesh)."""
    from dolfinx.io import XDMFFile

    from venosus.io.outputs import written

    with written(path, done):
        with XDMFFile(comm, str(path), "w") as xdmf:
            u = model.wall.u_n
            u.name = "displacement"
            xdmf.write_mesh(model.wall.mesh)
            xdmf.write_function(u, model.wall.t)


def figure(path, hist, col, summary, name) -> None:
    """Wall pressure and radial displacement at the probes against time, and coupling iterations."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from venosus.threed.fsi_run import PROBES

    t = hist[:, 0] * 1e3
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8), constrained_layout=True)
    for k, f in PROBES:
        ax[0].plot(t, hist[:, col[f"p_{k}_mmHg"]], label=f"z = {f:g} L")
        ax[1].plot(t, hist[:, col[f"dr_{k}_mm"]] * 1e3, label=f"z = {f:g} L")
    ax[0].plot(t, hist[:, col["p_inlet_mmHg"]], "k:", lw=1, label="inlet")
    ax[0].set(xlabel="t (ms)", ylabel="wall pressure (mmHg)", title="pressure at the probes")
    ax[1].set(xlabel="t (ms)", ylabel="radial wall displacement (um)", title="wall displacement")
    ax[2].plot(hist[:, col["step"]], hist[:, col["coupling_iterations"]], "o-", ms=2)
    ax[2].set(xlabel="time step", ylabel="coupling iterations", ylim=(0, None),
              title=f"{name}: mean {summary['mean_coupling_iterations']:.2f}")
    for a in ax[:2]:
        a.legend(fontsize=8)
    c = summary["wave_speed_m_s"]
    fig.suptitle(f"3D flexible tube, grid {summary['grid']}: wave speed "
                 f"{'n/a' if c is None else f'{c:.2f}'} m/s (Moens-Korteweg {summary['moens_korteweg_m_s']:.2f} m/s)")
    fig.savefig(path, dpi=150)
    plt.close(fig)
