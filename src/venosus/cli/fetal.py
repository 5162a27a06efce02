"""``venosus fetal``: run a scenario of the fetal venous-return model, list scenarios, calibrate the
lumped ends, sweep."""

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
    ends_options(run)
    run.set_defaults(func=cmd_run)
    ls = s.add_parser("list", help="list the built-in scenarios")
    ls.set_defaults(func=cmd_list)
    cal = s.add_parser("calibrate", help="the reference-case calibration of the lumped ends: Rc_HeR for the "
                       "measured flow split (Sec. 8.2.2)",
                       description="Adjusts the HeR Windkessel resistance Rc_HeR of the reference case until its "
                                   "1D run gives the target split Q_DV/Q_IUV (within 0.005), and writes the "
                                   "calibration (every run) as JSON for --ends FILE.")
    cal.add_argument("--target-split", type=float, default=None, metavar="S",
                     help="Q_DV/Q_IUV to reach (default: Haugen's measured 54.2/96.7 = 0.5605)")
    cal.add_argument("--out", type=Path, default=Path("fetal_ends.json"), metavar="FILE",
                     help="the calibration file to write (default: fetal_ends.json)")
    cal.set_defaults(func=cmd_calibrate)
    try:
        from venosus.sweep.runner import register_sweep
    except ModuleNotFoundError as exc:
        if not (exc.name or "").startswith("venosus"):
            raise
    else:
        register_sweep(s)


def ends_options(parser) -> None:
    """``--ends FILE`` and ``--uncalibrated``: the lumped ends a run starts from (default: the packaged
    reference calibration, :data:`venosus.fetal.ends.REFERENCE`)."""
    parser.add_argument("--ends", metavar="FILE", default=None,
                        help="a calibration of the lumped ends ('venosus fetal calibrate --out FILE'; default: "
                             "the packaged reference calibration)")
    parser.add_argument("--uncalibrated", action="store_true",
                        help="the raw Table 8.3 ends (Rc_HeR 0.16 mmHg s/ml), without the reference-case calibration")


def base_case(args):
    """The reference case on the ends that ``--ends`` / ``--uncalibrated`` choose (what scenarios start from)."""
    from venosus.fetal.case import FetalCase
    from venosus.fetal.ends import choose_ends

    return FetalCase().with_ends(choose_ends(args.ends, args.uncalibrated))


def describe_ends(case) -> str:
    """Which ends a case runs on, one line: the calibration file (or uncalibrated) and its Rc_HeR."""
    from venosus.fetal.ends import REFERENCE, UNCALIBRATED_SOURCE

    where = ("Table 8.3, uncalibrated" if case.ends_calibration == UNCALIBRATED_SOURCE
             else f"calibrated, {case.ends_calibration}")
    note = ""
    if case.ends_calibration == REFERENCE.source and case.Rc_HeR_mmHg_s_ml != REFERENCE.Rc_HeR_mmHg_s_ml:
        note = f"; the scenario changed it from {REFERENCE.Rc_HeR_mmHg_s_ml:.4g}"
    return f"lumped ends: Rc_HeR = {case.Rc_HeR_mmHg_s_ml:.4g} mmHg s/ml ({where}{note})"


def cmd_calibrate(args) -> int:
    from venosus.errors import ComputationError
    from venosus.fetal import calibration as cal
    from venosus.io.outputs import output_file, written

    target = cal.TARGET_SPLIT if args.target_split is None else cal.check_target(args.target_split)
    out = output_file(args.out)
    print(f"fetal calibration of Rc_HeR for the split Q_DV/Q_IUV = {target:.4f} (+/- {cal.TOLERANCE}), "
          f"starting from Table 8.3's {cal.INPUTS.Rc_HeR_mmHg_s_ml} mmHg s/ml", flush=True)
    try:
        rec = cal.calibrate(target=target, log=lambda line: print(line, flush=True))
    except ComputationError as err:
        if err.partial is None:
            raise
        with written(out):
            cal.write(out, err.partial)
        raise type(err)(f"{err}; every run measured is in {out} (\"converged\": false)") from None
    with written(out):
        cal.write(out, rec)
    print(f"calibrated: Rc_HeR = {rec.Rc_HeR_mmHg_s_ml:.4g} mmHg s/ml (Table 8.3: "
          f"{rec.table_8_3_Rc_HeR_mmHg_s_ml:g}), split {rec.split:.4f} (target {target:.4f}) after "
          f"{rec.iterations} runs, {rec.wall_time_s:.0f} s; written to {out}; use it with: venosus fetal run "
          f"SCENARIO --ends {out}", flush=True)
    return 0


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

    base = base_case(args)
    out = output_dir(args.out, files=OUTPUT_FILES)
    case = load_scenario(args.scenario, base)
    print(describe_ends(case), flush=True)
    res, paths = run_and_write(case, out, args.scenario, not args.no_progress and sys.stderr.isatty())
    o = res.outputs
    print(f"{case.name}: periodic after {o['cycles']} cycles ({res.wall_time_s:.1f} s wall time); "
          f"Q_DV/Q_IUV = {o['Qsplit_DV_IUV']:.2f}, Vmax DV inlet {o['Vmax_DVin_cm_s']:.1f} cm/s, "
          f"PIV {o['PIV_DVin']:.2f}; {len(paths)} files in {out}/")
    return 0
