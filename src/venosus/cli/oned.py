"""``venosus oned``: run or check a 1D network file (native YAML or openBF's format)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from venosus.errors import VenosusError


def register(sub) -> None:
    p = sub.add_parser("oned", help="1D compliant-vessel networks (thesis chapter 9)")
    s = p.add_subparsers(dest="oned_command", metavar="ACTION", required=True)
    run = s.add_parser("run", help="run a network and write probes.csv, summary.json and plots")
    run.add_argument("network", type=Path, help="network file (venosus YAML or openBF YAML)")
    run.add_argument("--out", type=Path, required=True, help="output directory")
    run.add_argument("--cycles", type=int, help="run this many cardiac cycles (overrides the file)")
    run.add_argument("--t-end", type=float, help="run to this time in s (overrides the file)")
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
    from venosus.oned.plots import probe_waveforms
    from venosus.oned.simulation import Simulation

    if args.cycles is not None and args.t_end is not None:
        raise InputError("give --cycles or --t-end, not both")
    if args.cycles is not None and args.cycles < 1:
        raise InputError(f"--cycles: {args.cycles} must be >= 1")
    if args.t_end is not None and not (math.isfinite(args.t_end) and args.t_end > 0):
        raise InputError(f"--t-end {args.t_end}: expected a finite time > 0 (s)")
    out = output_dir(args.out, files=("probes.csv", "summary.json", "probes.png"))
    nf = _read(args)
    net, opts = nf.network, nf.options
    sim = Simulation(net, opts)
    sim.plan(t_end=args.t_end, cycles=args.cycles)  # a run that cannot fit is refused before any file
    names = list(sim.sample())
    writer = nf.columns.writer(CsvRowWriter(out / "probes.csv", nf.columns.header(names)), names)
    show = not args.no_progress and sys.stderr.isatty()
    try:
        if show:
            from rich.progress import Progress

            with Progress(transient=True) as bar:
                task = bar.add_task(f"{args.network.name}", total=1.0)
                result = sim.run(t_end=args.t_end, cycles=args.cycles, writer=writer,
                                 progress=lambda f: bar.update(task, completed=f))
        else:
            result = sim.run(t_end=args.t_end, cycles=args.cycles, writer=writer)
    except VenosusError as exc:
        writer.close()
        held = (f"rows t = 0 ... {writer.last_t:.6g} s ({writer.rows} output times, the last before the "
                f"failure) are in {out / 'probes.csv'}" if writer.rows else f"{out / 'probes.csv'} holds no rows")
        write_json(out / "summary.json", {"status": "failed", "error": str(exc), "t_reached": sim.t,
                                          "probes_csv_last_t": writer.last_t, "probes_csv_rows": writer.rows,
                                          "network": str(args.network)})
        raise type(exc)(f"{exc} ({held}; summary.json says why)") from None
    writer.close()
    s = result.summary
    fixed = args.cycles is not None  # the user asked for exactly this many cycles
    failed = s["converged"] is False and not fixed
    summary = {"status": "not_periodic" if failed else "ok", "network": str(args.network), **s}
    with written(out / "summary.json", [str(out / "probes.csv")]):
        write_json(out / "summary.json", summary)
    with written(out / "probes.png", [str(out / "probes.csv"), str(out / "summary.json")]):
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
          f"mass error {s['mass_error_relative']:.2e}{conv}; results in {out}/")
    return 0
