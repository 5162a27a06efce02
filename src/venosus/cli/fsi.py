"""``venosus fsi``: partitioned fluid-structure interaction with :mod:`venosus.coupling` (Sec. 3.2.3).

    venosus fsi tube1d --coupling iqn-ils --reuse 10 --out out/tube1d
    venosus fsi tube1d --coupling aitken --steps 100 --out out/tube1d_aitken

``tube1d`` runs the 1D flexible tube (:mod:`venosus.coupling.tube1d`: inviscid incompressible flow in a
tube of linear-elastic rings, a pressure pulse at the inlet, an absorbing outlet) with the chosen coupling
algorithm, and writes ``summary.json``, ``history.csv`` (one row per time step, written as the steps
finish) and ``tube1d.png``. The wave speed is measured from the arrival of the pulse's peak at two probes
(``L/4`` and ``3L/4``) and compared with the Moens-Korteweg speed. A coupling that fails (the iteration
cap, or a diverged iterate that the fluid cannot solve) exits with status 3; the steps finished are in
``history.csv`` and ``summary.json`` says ``"status": "failed"``. See docs/coupling.md.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from venosus.cli.dv_common import int_in
from venosus.coupling.pulse import peak_speed
from venosus.io.schema import check_number

#: the choices of ``--coupling`` (the algorithms' ``name``)
COUPLINGS = ("gauss-seidel", "aitken", "iqn-ils")
#: the relaxation ``--omega`` of each coupling by default (the algorithms' own defaults) and its range
OMEGA_DEFAULT = {"gauss-seidel": 1.0, "aitken": 0.01, "iqn-ils": 0.01}
OMEGA_MAX = {"gauss-seidel": 2.0, "aitken": 1.0, "iqn-ils": 1.0}
#: IQN-ILS' reuse by default (docs/coupling.md: 5.2 iterations per step on the default tube)
REUSE_DEFAULT = 10
#: the convergence criterion of docs/coupling.md: relative 1e-6, or an absolute floor (m)
TOLERANCE_DEFAULT = 1e-6
ABSOLUTE_FLOOR_M = 1e-13
#: the iteration cap per step by default (Aitken needs up to 216 on the default tube)
MAX_ITERATIONS_DEFAULT = 500
#: probe positions as fractions of the length; the wave speed is measured between the first and last
PROBES = (("quarter", 0.25), ("mid", 0.5), ("three_quarters", 0.75))
#: the most time levels kept for the figure's x-t map (a longer run is sampled)
MAP_ROWS = 600
FILES = ("summary.json", "history.csv", "tube1d.png")
GS_HINT = ("; plain Gauss-Seidel is unstable on this tube: on the default tube it converges only for "
           "--omega < 0.0023, in thousands of iterations per step (docs/coupling.md); use --coupling iqn-ils")
#: a probe's peak counts from this fraction of the inlet amplitude up (the damped pulse keeps 0.6 of it at 3L/4)
PEAK_FLOOR = 0.1
WAVE_SPEED_METHOD = ("peak arrival: (z_three_quarters - z_quarter) / (t_peak_three_quarters - t_peak_quarter), "
                     "each t_peak the vertex of a parabola through the largest pressure sample at that probe and "
                     "its two neighbours; null unless the peak (at least 0.1 of the inlet amplitude) has passed "
                     "both probes (the pressure fell below half of it since)")


def register(sub) -> None:
    p = sub.add_parser("fsi", help="partitioned fluid-structure interaction (venosus.coupling, Sec. 3.2.3)")
    fsi = p.add_subparsers(dest="fsi_command", metavar="SUBCOMMAND")
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])
    t = fsi.add_parser("tube1d", help="the 1D flexible tube coupled by Gauss-Seidel, Aitken or IQN-ILS: "
                                      "summary.json, history.csv, tube1d.png")
    t.add_argument("--coupling", choices=COUPLINGS, default="iqn-ils",
                   help="coupling algorithm (default: iqn-ils)")
    t.add_argument("--reuse", type=int, default=None, metavar="Q",
                   help=f"IQN-ILS: time steps whose columns are reused, 0-100 (default: {REUSE_DEFAULT})")
    t.add_argument("--omega", type=float, default=None, metavar="W",
                   help="relaxation (-): Gauss-Seidel's constant omega, 0 < W < 2 (default: 1); Aitken's bound "
                        "on each step's first omega, 0 < W <= 1 (default: 0.01); IQN-ILS' relaxation while its "
                        "model is empty, 0 < W <= 1 (default: 0.01)")
    t.add_argument("--steps", type=int, default=100, metavar="N", help="time steps, 1-100000 (default: 100)")
    t.add_argument("--dt", type=float, default=1e-4, metavar="S",
                   help="time step (s), 1e-6 ... 1e-3 (default: 1e-4)")
    t.add_argument("--amplitude-mmhg", type=float, default=10.0, metavar="MMHG",
                   help="amplitude of the sin^2 inlet pulse of 3 ms (mmHg), 0 < P <= 100 (default: 10)")
    t.add_argument("--cells", type=int, default=100, metavar="N",
                   help="cells along the tube, 4-10000 (default: 100)")
    t.add_argument("--tolerance", type=float, default=TOLERANCE_DEFAULT, metavar="R",
                   help=f"relative coupling tolerance ||r|| <= R ||r0||, 0 < R < 1, or ||r|| <= "
                        f"{ABSOLUTE_FLOOR_M:g} m (default: {TOLERANCE_DEFAULT:g})")
    t.add_argument("--max-iterations", type=int, default=MAX_ITERATIONS_DEFAULT, metavar="N",
                   help=f"coupling iterations per step before the run fails, 1-100000 "
                        f"(default: {MAX_ITERATIONS_DEFAULT})")
    t.add_argument("--out", type=Path, default=Path("out/tube1d"), metavar="DIR",
                   help="output folder (default: out/tube1d)")
    t.set_defaults(func=cmd_tube1d)
    from venosus.cli import fsi_tube

    fsi_tube.register(fsi)


# -- the command -------------------------------------------------------------------------------------
def coupling_flags(args) -> dict:
    """``--coupling``, ``--reuse`` and ``--omega`` checked (one-line InputError naming the flag):
    ``{"coupling", "reuse", "omega"}`` (``reuse`` None unless IQN-ILS)."""
    from venosus.errors import InputError

    coupling = args.coupling
    if args.reuse is not None and coupling != "iqn-ils":
        raise InputError(f"--reuse {args.reuse}: applies to --coupling iqn-ils only (got --coupling {coupling})")
    reuse = None
    if coupling == "iqn-ils":
        reuse = REUSE_DEFAULT if args.reuse is None else int_in(args.reuse, "--reuse", 0, 100)
    omega = OMEGA_DEFAULT[coupling]
    if args.omega is not None:
        omega = check_number(args.omega, f"--omega (--coupling {coupling})", lo=0.0, lo_open=True,
                             hi=OMEGA_MAX[coupling], hi_open=coupling == "gauss-seidel")
    return {"coupling": coupling, "reuse": reuse, "omega": omega}


def check(args) -> dict:
    """Every flag against its range (one-line InputError naming the flag); the run's settings."""
    return {
        **coupling_flags(args),
        "steps": int_in(args.steps, "--steps", 1, 100_000),
        "dt": check_number(args.dt, "--dt", lo=1e-6, hi=1e-3, unit="s"),
        "amplitude_mmHg": check_number(args.amplitude_mmhg, "--amplitude-mmhg", lo=0.0, lo_open=True, hi=100.0,
                                       unit="mmHg"),
        "cells": int_in(args.cells, "--cells", 4, 10_000),
        "tolerance": check_number(args.tolerance, "--tolerance", lo=0.0, lo_open=True, hi=1.0, hi_open=True),
        "max_iterations": int_in(args.max_iterations, "--max-iterations", 1, 100_000),
    }


def algorithm(s: dict):
    """The coupling algorithm of the settings ``s``."""
    from venosus.coupling import IQNILS, Aitken, GaussSeidel, LeastSquaresModel

    if s["coupling"] == "gauss-seidel":
        return GaussSeidel(omega=s["omega"])
    if s["coupling"] == "aitken":
        return Aitken(omega_initial=s["omega"])
    return IQNILS(LeastSquaresModel(q=s["reuse"]), omega=s["omega"])


def columns() -> list[str]:
    """history.csv's header (units in the names; pressures in mmHg, displacements in mm)."""
    return (["t_s", "step", "coupling_iterations", "residual_m", "residual_first_m", "p_inlet_mmHg"]
            + [f"p_{name}_mmHg" for name, _ in PROBES] + [f"dr_{name}_mm" for name, _ in PROBES])


def cmd_tube1d(args) -> int:
    from venosus.coupling import (AbsoluteNorm, Convergence, CoupledSolver, Linear, PressurePulse, RelativeNorm,
                                  TubeFlow, TubeParameters, TubeWall)
    from venosus.coupling.models import EPSILON
    from venosus.errors import ComputationError
    from venosus.io.outputs import output_dir, written
    from venosus.io.results import CsvRowWriter, write_json
    from venosus.units import MMHG

    s = check(args)
    out = output_dir(args.out, files=FILES)  # last check: a refused run computes nothing
    tube = TubeParameters(cells=s["cells"])
    pulse = PressurePulse(amplitude=s["amplitude_mmHg"] * MMHG, p_ref=tube.p_ref)
    flow, wall = TubeFlow(tube, inlet_pressure=pulse), TubeWall(tube)
    criterion = RelativeNorm(s["tolerance"]) | AbsoluteNorm(ABSOLUTE_FLOOR_M)
    run = CoupledSolver(flow, wall, algorithm(s), Linear(), Convergence(criterion, max_iterations=s["max_iterations"]),
                        dt=s["dt"], keep_history=False)
    z_probe = np.array([f * tube.length for _, f in PROBES])
    name = describe(s)
    c_mk = tube.wave_speed
    print(f"fsi tube1d: {name}, {s['steps']} steps of {s['dt'] * 1e3:g} ms, {tube.cells} cells, "
          f"{s['amplitude_mmHg']:g} mmHg pulse; Moens-Korteweg c = {c_mk:.4f} m/s", flush=True)

    steps, every = s["steps"], max(1, round(s["steps"] / 10))
    stride = max(1, math.ceil(steps / MAP_ROWS))
    rows: list[list[float]] = []
    xt_t, xt_p = [0.0], [flow.pressure / MMHG]
    writer = CsvRowWriter(out / "history.csv", columns(), every=1)
    t_start = time.perf_counter()

    def record(r, rec) -> None:
        dr = np.asarray(r.x["displacement"])
        p = flow.pressure
        row = [rec.step, rec.iterations, rec.residual, rec.residuals[0], pulse(r.time) / MMHG,
               *(np.interp(z_probe, tube.z, p) / MMHG), *(np.interp(z_probe, tube.z, dr) * 1e3)]
        writer.row(r.time, row)
        rows.append([r.time, *row])
        if rec.step % stride == 0 or rec.step == steps:
            xt_t.append(r.time)
            xt_p.append(p / MMHG)
        if rec.step % every == 0 or rec.step == steps:
            its = [x[2] for x in rows]
            print(f"step {rec.step}/{steps} (t = {r.time * 1e3:.2f} ms): {rec.iterations} coupling iterations, "
                  f"residual {rec.residual:.2e} m; mean {np.mean(its):.2f} per step, "
                  f"{time.perf_counter() - t_start:.1f} s", flush=True)

    run.initialise()
    failure = None
    try:
        run.run(steps, record)
    except ComputationError as err:
        failure = err
    finally:
        writer.close()
    wall_time = time.perf_counter() - t_start
    hist = np.array(rows, dtype=float).reshape(-1, len(columns()))
    col = {k: i for i, k in enumerate(columns())}
    p_first, p_last = hist[:, col["p_quarter_mmHg"]], hist[:, col["p_three_quarters_mmHg"]]
    speed = peak_speed(hist[:, 0], p_first, p_last, z_probe[2] - z_probe[0], s["dt"],
                       PEAK_FLOOR * s["amplitude_mmHg"])
    its = hist[:, col["coupling_iterations"]]
    summary = {
        "status": "failed" if failure else "ok",
        "coupling": s["coupling"], "algorithm": repr(run.algorithm), "reuse": s["reuse"], "omega": s["omega"],
        "filter_epsilon": EPSILON if s["coupling"] == "iqn-ils" else None, "predictor": "linear",
        "mean_coupling_iterations": float(np.mean(its)) if its.size else None,
        "max_coupling_iterations": int(np.max(its)) if its.size else None,
        "min_coupling_iterations": int(np.min(its)) if its.size else None,
        "total_coupling_iterations": int(np.sum(its)),
        "converged": failure is None,
        "wave_speed_m_s": speed["c"],
        "wave_speed_method": WAVE_SPEED_METHOD,
        "moens_korteweg_m_s": c_mk,
        "wave_speed_relative_to_moens_korteweg": None if speed["c"] is None else speed["c"] / c_mk - 1.0,
        "t_peak_quarter_s": speed["t1"], "t_peak_three_quarters_s": speed["t2"],
        "steps": len(rows), "steps_requested": steps, "dt_s": s["dt"], "t_end_s": rows[-1][0] if rows else 0.0,
        "wall_time_s": wall_time,
        "length_m": tube.length, "r0_m": tube.r0, "h_m": tube.h, "E_Pa": tube.E, "rho_kg_m3": tube.rho,
        "cells": tube.cells, "p_ref_Pa": tube.p_ref,
        "amplitude_mmHg": s["amplitude_mmHg"], "pulse_duration_s": pulse.duration, "pulse_shape": "sin^2",
        "outlet": f"resistance Zc = rho c / A0 = {flow.zc:.6g} Pa s/m^3 (absorbing)",
        **{f"z_{key}_m": round(float(z), 12) for (key, _), z in zip(PROBES, z_probe)},
        "tolerance_relative": s["tolerance"], "tolerance_absolute_m": ABSOLUTE_FLOOR_M,
        "max_iterations": s["max_iterations"],
        "peak_p_quarter_mmHg": float(np.max(p_first)) if rows else None,
        "peak_p_three_quarters_mmHg": float(np.max(p_last)) if rows else None,
    }
    if failure is not None:
        summary["error"] = str(failure)
    done = [str(out / "history.csv")]
    with written(out / "summary.json", done):
        write_json(out / "summary.json", summary)
    done.append(str(out / "summary.json"))
    if rows:
        with written(out / "tube1d.png", done):
            figure(out / "tube1d.png", np.array(xt_t), np.array(xt_p), tube, hist, summary, name)
        done.append(str(out / "tube1d.png"))
    if failure is not None:
        held = (f"the {len(rows)} steps done (t = {rows[0][0] * 1e3:.4g} ... {rows[-1][0] * 1e3:.4g} ms) are in "
                f"{out / 'history.csv'}" if rows else f"no step finished: {out / 'history.csv'} holds its header only")
        err = type(failure)(f"{name} failed at step {len(rows) + 1} of {steps} (t = "
                            f"{(len(rows) + 1) * s['dt'] * 1e3:.4g} ms): {failure}; {held}; summary.json says "
                            f"\"status\": \"failed\"{GS_HINT if s['coupling'] == 'gauss-seidel' else ''}")
        for key in ("iterations", "residual"):
            if hasattr(failure, key):
                setattr(err, key, getattr(failure, key))
        raise err from None
    c_text = ("not measured (the peak has not passed both probes: run more steps)" if speed["c"] is None else
              f"{speed['c']:.4f} m/s ({summary['wave_speed_relative_to_moens_korteweg']:+.2%} against "
              f"Moens-Korteweg {c_mk:.4f} m/s)")
    print(f"{name}: {len(rows)} steps converged, {summary['mean_coupling_iterations']:.2f} coupling iterations "
          f"per step (max {summary['max_coupling_iterations']}), {wall_time:.2f} s; wave speed {c_text}; "
          f"{len(done)} files in {out}/", flush=True)
    return 0


def describe(s: dict) -> str:
    """The coupling in words, e.g. ``IQN-ILS (q = 10)``."""
    if s["coupling"] == "iqn-ils":
        return f"IQN-ILS (q = {s['reuse']}, omega = {s['omega']:g})"
    if s["coupling"] == "aitken":
        return f"Aitken (omega_initial = {s['omega']:g})"
    return f"Gauss-Seidel (omega = {s['omega']:g})"


# -- the figure --------------------------------------------------------------------------------------
def figure(path, t_map, p_map, tube, hist, summary, name) -> None:
    """tube1d.png: the pressure wave in z-t, the pressure at the probes, the coupling iterations per step."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.0, 6.4), dpi=120, layout="constrained")
    ax = fig.subplot_mosaic([["map", "probes"], ["map", "iterations"]], width_ratios=[1.0, 1.25])
    t_ms = hist[:, 0] * 1e3
    z_mm = tube.z * 1e3
    m = ax["map"]
    lo, hi = min(float(np.min(p_map)), 0.0), float(np.max(p_map))
    mesh = m.pcolormesh(z_mm, t_map * 1e3, p_map, shading="nearest", cmap="magma_r", vmin=lo,
                        vmax=hi if hi > lo else lo + 1e-12, rasterized=True)
    fig.colorbar(mesh, ax=m, label="pressure (mmHg)", shrink=0.85)
    c = summary["moens_korteweg_m_s"]
    t_pk = 0.5 * summary["pulse_duration_s"]
    tt = np.array([t_pk, t_pk + tube.length / c])
    m.plot((tt - t_pk) * c * 1e3, tt * 1e3, color="k", lw=1.0, ls="--",
           label=f"Moens-Korteweg c = {c:.3f} m/s (from the inlet peak)")
    colours = {"quarter": "#1f77b4", "mid": "#2ca02c", "three_quarters": "#d62728"}
    for key, frac in PROBES:
        m.axvline(frac * tube.length * 1e3, color=colours[key], lw=0.8, ls=":")
    for key, tk in (("quarter", summary["t_peak_quarter_s"]), ("three_quarters", summary["t_peak_three_quarters_s"])):
        if tk is not None:
            m.plot([summary[f"z_{key}_m"] * 1e3], [tk * 1e3], "o", color=colours[key], ms=6)
    m.set_xlim(0.0, tube.length * 1e3)
    m.set_ylim(0.0, float(t_map[-1]) * 1e3 if t_map[-1] > 0 else 1.0)
    m.set_xlabel("z (mm)")
    m.set_ylabel("t (ms)")
    m.set_title("pressure wave along the tube", fontsize=10)
    m.legend(loc="upper left", fontsize=7, frameon=True)

    q = ax["probes"]
    q.plot(t_ms, hist[:, 5], color="0.5", lw=1.0, ls="--", label="inlet (imposed)")
    for j, (key, frac) in enumerate(PROBES):
        q.plot(t_ms, hist[:, 6 + j], color=colours[key], lw=1.5, label=f"z = {frac * tube.length * 1e3:g} mm")
    speed = summary["wave_speed_m_s"]
    if speed is not None:
        q.set_title(f"measured peak speed {speed:.3f} m/s ({summary['wave_speed_relative_to_moens_korteweg']:+.2%} "
                    f"vs Moens-Korteweg)", fontsize=10)
    else:
        q.set_title("wave speed not measured (the peak has not passed both probes)", fontsize=10)
    for key, tk in (("quarter", summary["t_peak_quarter_s"]), ("three_quarters", summary["t_peak_three_quarters_s"])):
        if tk is not None:
            q.axvline(tk * 1e3, color=colours[key], lw=0.7, ls=":")
    q.set_xlabel("t (ms)")
    q.set_ylabel("pressure (mmHg)")
    q.legend(fontsize=7, frameon=False, loc="upper right")

    it = ax["iterations"]
    it.step(hist[:, 1], hist[:, 2], where="mid", color="#6a3d9a", lw=1.3)
    mean = summary["mean_coupling_iterations"]
    it.axhline(mean, color="#6a3d9a", lw=0.8, ls="--", label=f"mean {mean:.2f}")
    it.set_xlabel("time step")
    it.set_ylabel("coupling iterations")
    status = "" if summary["converged"] else f" (failed after {summary['steps']} steps)"
    it.set_title(f"{name}: iterations per step{status}", fontsize=10)
    it.set_ylim(bottom=0)
    it.legend(fontsize=8, frameon=False)
    for a in (q, it):
        a.grid(True, color="0.88", lw=0.6)
        a.set_axisbelow(True)
        for side in ("top", "right"):
            a.spines[side].set_visible(False)
    fig.suptitle(f"1D flexible tube, L = {tube.length * 1e3:g} mm, r0 = {tube.r0 * 1e3:g} mm, h = {tube.h * 1e3:g} mm, "
                 f"E = {tube.E / 1e3:g} kPa, {tube.cells} cells, dt = {summary['dt_s'] * 1e3:g} ms", fontsize=10)
    fig.savefig(path, format="png", facecolor="white")
