"""``venosus fetal``: run a scenario of the fetal venous-return model, list scenarios, sweep."""

from __future__ import annotations

import sys
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("fetal", help="fetal venous-return model: scenarios and sweeps (chapters 2, 8, 9)")
    s = p.add_subparsers(dest="fetal_command", metavar="ACTION", required=True)
    run = s.add_parser("run", help="run one scenario (a YAML file or a built-in name) to periodic state")
    run.add_argument("scenario", metavar="SCENARIO", help="scenario file, or a built-in name (see 'venosus fetal list')")
    run.add_argument("--out", type=Path, required=True, metavar="DIR",
                     help="output folder (summary.json, histories.csv, figures, report.html)")
    run.add_argument("--no-progress", action="store_true", help="no progress line")
    run.set_defaults(func=cmd_run)
    ls = s.add_parser("list", help="list the built-in scenarios")
    ls.set_defaults(func=cmd_list)
    try:
        from venosus.sweep.runner import register_sweep
    except ModuleNotFoundError as exc:
        if not (exc.name or "").startswith("venosus"):
            raise
    else:
        register_sweep(s)


def cmd_list(args) -> int:
    from venosus.fetal.scenarios import builtin_names, load_scenario

    for name in builtin_names():
        print(f"{name:32s} {load_scenario(name).name}")
    return 0


def short_label(text: str, width: int = 40) -> str:
    """``text`` cut at a word boundary to at most ``width`` characters (an ellipsis marks a cut)."""
    if len(text) <= width:
        return text
    cut = text[:width - 1].rsplit(" ", 1)[0].rstrip(" ,;:(")
    return cut + "\u2026"


def run_with_progress(case, show: bool, console=None):
    """run_case, with a live line on a terminal: calibration pass, cycle, and the periodicity criterion.

    A pass stops when the cycle-to-cycle change falls below the tolerance, usually long before
    ``max_cycles``, so no percentage is shown (it would stall far from 100 %): a spinner, the elapsed
    time and which pass and cycle the run is at (:class:`venosus.fetal.run.RunProgress`).
    """
    from venosus.fetal.run import run_case

    if not show:
        return run_case(case)
    from rich.console import Console
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    console = console or Console(stderr=True)
    columns = (SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn())
    with Progress(*columns, transient=True, console=console) as bar:
        task = bar.add_task(f"{short_label(case.name)}: starting", total=None)
        return run_case(case, progress=lambda p: bar.update(task, description=p.describe()))


def run_and_write(case, out, scenario: str, show: bool, console=None):
    """Run ``case`` and write its files into ``out``; a run that stops short of its periodic state
    writes its last pass (marked ``periodic: false``) and fails with exit status 3."""
    from venosus.errors import ComputationError
    from venosus.report.write import write_outputs

    try:
        res = run_with_progress(case, show, console)
    except ComputationError as exc:
        if exc.partial is None:
            raise
        write_outputs(exc.partial, out, scenario=scenario)
        raise type(exc)(f"{exc}; the last cycles computed (not periodic: periodic = false in summary.json) "
                        f"are in {out}/") from None
    return res, write_outputs(res, out, scenario=scenario)


def cmd_run(args) -> int:
    from venosus.fetal.scenarios import load_scenario
    from venosus.io.outputs import output_dir
    from venosus.report.write import OUTPUT_FILES

    out = output_dir(args.out, files=OUTPUT_FILES)
    case = load_scenario(args.scenario)
    res, paths = run_and_write(case, out, args.scenario, not args.no_progress and sys.stderr.isatty())
    o = res.outputs
    print(f"{case.name}: periodic after {o['cycles']} cycles ({res.wall_time_s:.1f} s wall time); "
          f"Q_DV/Q_IUV = {o['Qsplit_DV_IUV']:.2f}, Vmax DV inlet {o['Vmax_DVin_cm_s']:.1f} cm/s, "
          f"PIV {o['PIV_DVin']:.2f}; {len(paths)} files in {out}/")
    return 0
