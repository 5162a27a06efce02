"""``venosus oned``: run or check a 1D network file (native YAML or openBF's format), and plot a
vessel from a run's results.h5."""

from __future__ import annotations

import contextlib
import math
import sys
from pathlib import Path

from venosus.errors import VenosusError


def register(sub) -> None:
    p = sub.add_parser("oned", help="1D compliant-vessel networks (thesis chapter 9)")
    s = p.add_subparsers(dest="oned_command", metavar="ACTION", required=True)
    run = s.add_parser("run", help="run a network and write probes.csv, results.h5, summary.json and plots")
    run.add_argument("network", type=Path, help="network file (venosus YAML or openBF YAML)")
    run.add_argument("--out", type=Path, required=True, help="output directory")
    run.add_argument("--cycles", type=int, help="run this many cardiac cycles (overrides the file)")
    run.add_argument("--t-end", type=float, help="run to this time in s (overrides the file)")
    run.add_argument("--field-interval", type=float, metavar="S",
                     help="store every vessel's p, q, A in results.h5 this often, in s (rounded to a multiple "
                          "of the probe output interval) (default: 0.01)")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    chk = s.add_parser("check", help="validate a network file only")
    chk.add_argument("network", type=Path, metavar="FILE", help="network file (venosus YAML or openBF YAML)")
    for q in (run, chk):
        q.add_argument("--strict", action="store_true",
                       help="openBF files: a key openBF ignores is an error (default: a warning naming it)")
        q.add_argument("--probe", action="append", metavar="NAME=VESSEL@FRACTION",
                       help="add a probe at a fraction 0-1 of a vessel's length, repeatable")
    run.set_defaults(func=cmd_run)
    chk.set_defaults(func=cmd_check)
    plot = s.add_parser("plot", help="plot one vessel from a run's results.h5: waveforms at points along it "
                                     "(--at) or a space-time picture (--along)")
    plot.add_argument("result", type=Path, metavar="RESULT", help="a run's output folder, or its results.h5")
    plot.add_argument("--vessel", required=True, metavar="NAME", help="the vessel (its name in the network file)")
    plot.add_argument("--at", type=float, action="append", metavar="FRACTION",
                      help="pressure and flow waveforms at this fraction of the vessel's length (0: inlet node, "
                           "1: outlet node); repeat for several points (default: 0.5)")
    plot.add_argument("--along", action="store_true",
                      help="space-time picture instead: position along the vessel against time, colour = "
                           "pressure and flow")
    plot.add_argument("--out", type=Path, metavar="FILE",
                      help="the figure to write, .png, .pdf or .svg (default: NAME_at_FRACTION.png or "
                           "NAME_along.png next to results.h5)")
    plot.set_defaults(func=cmd_plot)


def _read(args):
    """The network file with --strict and --probe; each key openBF ignores is one warning line on stderr."""
    import warnings

    from venosus.oned.config import read_network_file
    from venosus.oned.openbf import OpenBFWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", OpenBFWarning)
        try:
            return read_network_file(args.network, strict=args.strict, probes=args.probe)
        finally:
            for w in caught:
                if issubclass(w.category, OpenBFWarning):
                    print(f"venosus oned: warning: {w.message}", file=sys.stderr)
                else:
                    warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)


def cmd_check(args) -> int:

    from venosus.errors import InputError
    from venosus.oned.simulation import Simulation

    nf = _read(args)
    net, opts = nf.network, nf.options
    nodes = sum(v.nodes for v in net.vessels)
    if opts.t_end is None and opts.cycles is None:
        raise InputError(f"{args.network}: solver: give t_end or cycles (or pass --t-end/--cycles to run)")
    if opts.cycles is not None and opts.period is None and Simulation(net, opts).signal_period() is None:
        raise InputError(f"{args.network}: solver.period: a periodic run needs the period (give "
                         f"solver.period, or use a periodic inflow table)")
    def n(k, one, many):
        return f"{k} {one if k == 1 else many}"

    print(f"{args.network}: ok: {n(len(net.vessels), 'vessel', 'vessels')}, {n(nodes, 'node', 'nodes')}, "
          f"{n(len(net.junctions), 'junction', 'junctions')}, {n(len(net.boundaries), 'boundary', 'boundaries')}, "
          f"{n(len(net.probes), 'probe', 'probes')}")
    return 0


def cmd_run(args) -> int:
    from venosus.errors import ConvergenceError, InputError
    from venosus.io.outputs import output_dir, written
    from venosus.io.results import CsvRowWriter, write_json
    from venosus.units import MMHG
    from venosus.oned.fields import DEFAULT_FIELD_INTERVAL, field_indices, field_stride
    from venosus.oned.plots import probe_waveforms
    from venosus.oned.results_file import ResultsWriter
    from venosus.oned.simulation import Simulation

    if args.cycles is not None and args.t_end is not None:
        raise InputError("give --cycles or --t-end, not both")
    if args.cycles is not None and args.cycles < 1:
        raise InputError(f"--cycles: {args.cycles} must be >= 1")
    if args.t_end is not None and not (math.isfinite(args.t_end) and args.t_end > 0):
        raise InputError(f"--t-end {args.t_end}: expected a finite time > 0 (s)")
    fi = DEFAULT_FIELD_INTERVAL if args.field_interval is None else args.field_interval
    if not (math.isfinite(fi) and fi > 0):
        raise InputError(f"--field-interval {fi}: expected a finite time > 0 (s)")
    out = output_dir(args.out, files=("probes.csv", "summary.json", "probes.png", "results.h5"))
    nf = _read(args)
    net, opts = nf.network, nf.options
    sim = Simulation(net, opts)
    # a run that cannot fit is refused before any file
    t_end, _, period, n_cycle, n_out = sim.plan(t_end=args.t_end, cycles=args.cycles, field_interval=fi)
    dt_out = (t_end - sim.t) / n_out
    names = list(sim.sample())
    writer = nf.columns.writer(CsvRowWriter(out / "probes.csv", nf.columns.header(names)), names)
    fields = ResultsWriter(out / "results.h5", net, field_stride(dt_out, fi) * dt_out, dt_out,
                           period if n_cycle else None, len(field_indices(n_out, dt_out, fi)))
    fixed = args.cycles is not None  # the user asked for exactly this many cycles
    try:
        result = _run(sim, args, writer, fields, fi)
        s = result.summary
        failed = s["converged"] is False and not fixed
        status = "not_periodic" if failed else "ok"
        fields.close(status=status)
    except VenosusError as exc:
        writer.close()
        with contextlib.suppress(VenosusError):  # a results.h5 that cannot be written is already the error
            fields.close(status="failed", error=str(exc))
        held = (f"rows t = 0 ... {writer.last_t:.6g} s ({writer.rows} output times, the last before the "
                f"failure) are in {out / 'probes.csv'}" if writer.rows else f"{out / 'probes.csv'} holds no rows")
        write_json(out / "summary.json", {"status": "failed", "error": str(exc), "t_reached": sim.t,
                                          "probes_csv_last_t": writer.last_t, "probes_csv_rows": writer.rows,
                                          "results_h5_last_t": fields.last_t, "results_h5_times": fields.rows,
                                          "network": str(args.network)})
        raise type(exc)(f"{exc} ({held}; {fields.describe()}; summary.json says why)") from None
    finally:
        fields.close(status="interrupted")  # a no-op once closed (Ctrl-C: the rows written stay)
    writer.close()
    done = [str(out / "probes.csv"), str(out / "results.h5")]
    with written(out / "summary.json", done):
        write_json(out / "summary.json", {"status": status, "network": str(args.network), **s})
    with written(out / "probes.png", [*done, str(out / "summary.json")]):
        probe_waveforms(result, out / "probes.png", title=args.network.name)
    if failed:
        change = s["cycle_change_Pa"][-1] / MMHG if s["cycle_change_Pa"] else float("nan")
        raise ConvergenceError(
            f"{args.network}: not periodic after {s['cycles']} cycles: the last cycle-to-cycle pressure change "
            f"is {change:.3g} mmHg, above solver.tolerance = {opts.tolerance / MMHG:.3g} mmHg (raise solver.cycles "
            f"or the tolerance; the {s['cycles']} cycles computed are in {out}/)",
            iterations=s["cycles"], residual=change)
    conv = "" if s["converged"] is None else f", periodic: {s['converged']}"
    print(f"{args.network}: t = {s['t_end']:.4g} s simulated, {s['steps']} steps, {s['nodes']} nodes, "
          f"{s['wall_time_s']:.2f} s wall time, {s['node_updates_per_s'] / 1e6:.1f} M node updates/s, "
          f"mass error {s['mass_error_relative']:.2e}{conv}; {fields.rows} field times in results.h5; "
          f"results in {out}/")
    return 0


def _run(sim, args, writer, fields, field_interval):
    """The run, with a progress bar on a terminal."""
    kw = dict(t_end=args.t_end, cycles=args.cycles, writer=writer, fields=fields, field_interval=field_interval)
    if args.no_progress or not sys.stderr.isatty():
        return sim.run(**kw)
    from rich.progress import Progress

    with Progress(transient=True) as bar:
        task = bar.add_task(f"{args.network.name}", total=1.0)
        return sim.run(**kw, progress=lambda f: bar.update(task, completed=f))


def cmd_plot(args) -> int:
    from venosus.errors import InputError
    from venosus.io.outputs import output_file, written
    from venosus.io.schema import suggest
    from venosus.oned.plots import vessel_space_time, vessel_waveforms
    from venosus.oned.results_file import read

    if args.along and args.at:
        raise InputError("give --at or --along, not both")
    fractions = args.at or [0.5]
    for f in fractions:
        if not (math.isfinite(f) and 0.0 <= f <= 1.0):
            raise InputError(f"--at {f}: expected a fraction of the vessel's length, 0 (inlet) to 1 (outlet)")
    if args.out is not None and args.out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise InputError(f"--out {args.out}: expected a .png, .pdf or .svg file")
    path = args.result / "results.h5" if args.result.is_dir() else args.result
    if args.result.is_dir() and not path.exists():
        raise InputError(f"{args.result}: no results.h5 in this folder (venosus oned run writes it)")
    res = read(path)
    if args.vessel not in res.vessels:
        shown = ", ".join(res.vessels[:6]) + (f", ... ({len(res.vessels) - 6} more)" if len(res.vessels) > 6 else "")
        raise InputError(f"--vessel {args.vessel}: no such vessel in {path}{suggest(args.vessel, res.vessels)} "
                         f"(it has {shown})")
    if len(res.t) < (2 if args.along else 1):
        raise InputError(f"{path}: holds {len(res.t)} field time(s); a {'space-time' if args.along else 'waveform'} "
                         f"plot needs {2 if args.along else 1} (the run stopped at once?)")
    name = f"{args.vessel}_along.png" if args.along else f"{args.vessel}_at_{'_'.join(f'{f:g}' for f in fractions)}.png"
    out = output_file(args.out if args.out is not None else path.parent / name)
    vessel = res.vessel(args.vessel)
    title = f"{Path(res.network).name}: vessel '{args.vessel}'" + ("" if res.status == "ok" else f" (run {res.status})")
    with written(out):
        if args.along:
            vessel_space_time(vessel, out, title=title + ", pressure and flow along it")
        else:
            vessel_waveforms(vessel, fractions, out, title=title)
    print(f"{out}: vessel '{args.vessel}', {len(res.t)} field times, t = {res.t[0]:.4g} ... {res.t[-1]:.4g} s")
    return 0
