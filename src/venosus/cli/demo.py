"""``venosus demo``: the 36-week reference case end to end, in well under a minute.

Runs a fetal venous-return scenario (default: the thesis reference case, Table 8.4 case 2) to periodic
state, prints its clinical outputs next to the values of its thesis Table 8.4 row (``thesis_case``;
model only for a scenario that is not a Table 8.4 case) and writes ``summary.json``,
``histories.csv``, the figures and a self-contained ``report.html`` (:mod:`venosus.report.write`).
The lumped ends are the packaged reference calibration (``--ends FILE``: another one,
``--uncalibrated``: Table 8.3's raw Rc_HeR; :mod:`venosus.fetal.ends`).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("demo", help="run the 36-week reference case and write a report (well under a minute)",
                       description=__doc__.splitlines()[0].split(": ", 1)[1])
    p.add_argument("--out", type=Path, default=Path("demo-out"), metavar="DIR",
                   help="output directory (default: demo-out)")
    p.add_argument("--scenario", default="reference", metavar="NAME_OR_FILE",
                   help="built-in scenario name or scenario YAML file (default: reference; "
                        "see 'venosus fetal list')")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    from venosus.cli.fetal import ends_options

    ends_options(p)
    p.set_defaults(func=cmd_demo)


def _console(stderr: bool = False):
    from rich.console import Console

    console = Console(stderr=stderr, highlight=False)
    if not console.is_terminal:  # a log or a pipe: wide enough for the table
        console = Console(stderr=stderr, highlight=False, width=110)
    return console


def summary_table(fres):
    """A rich table of the clinical outputs next to the values of the case's thesis Table 8.4 row."""
    from rich.table import Table

    from venosus.report.data import COMPARED_OUTPUTS, LABELS, digits, comparison_rows, reference_source

    rows = comparison_rows(fres)
    if rows:
        table = Table(title=f"1D model against {reference_source(fres.case)}", title_justify="left")
    else:
        table = Table(title=f"1D model only ({reference_source(fres.case)})", title_justify="left")
    table.add_column("output", justify="left", no_wrap=True, min_width=24)
    for col, just in (("unit", "center"), ("1D model", "right"), ("thesis", "right"),
                      ("model - thesis", "right"), ("relative", "right")):
        table.add_column(col, justify=just)
    for r in rows:
        d = digits(r["unit"], r["key"])
        if r["shared_input"]:
            diff, rel = "[dim]input[/dim]", ""
        else:
            diff, rel = f"{r['difference']:+.{d}f}", f"{100 * r['relative_difference']:+.0f} %"
        table.add_row(r["key"], r["unit"], f"{r['model']:.{d}f}", f"{r['thesis']:.{d}f}", diff, rel)
    if not rows:
        for key in COMPARED_OUTPUTS:
            if key in fres.outputs:
                unit = LABELS[key][1]
                table.add_row(key, unit, f"{fres.outputs[key]:.{digits(unit, key)}f}", "[dim]-[/dim]", "", "")
    o = fres.outputs
    for key, unit in (("Q_DVin_ml_min", "ml/min"), ("portocaval_gradient_mmHg", "mmHg")):
        if key in o:
            table.add_row(key, unit, f"{o[key]:.2f}", "", "", "")
    for k, what in (("S", "systolic peak"), ("D", "diastolic peak"), ("A", "atrial nadir")):
        if f"{k}_cm_s" in fres.features:
            table.add_row(f"{k}_cm_s ({what})", "cm/s", f"{fres.features[f'{k}_cm_s']:.1f}", "", "", "")
    return table


def cmd_demo(args) -> int:
    from venosus.cli.fetal import base_case, describe_ends, run_and_write
    from venosus.fetal.scenarios import load_scenario
    from venosus.io.outputs import output_dir
    from venosus.report.write import OUTPUT_FILES

    t0 = time.perf_counter()
    base = base_case(args)
    out = output_dir(args.out, files=OUTPUT_FILES)
    case = load_scenario(args.scenario, base)
    console = _console()
    show = not args.no_progress and sys.stderr.isatty()
    fres, paths = run_and_write(case, out, args.scenario, show, _console(stderr=True) if show else None)
    from venosus.report.data import lead

    o = fres.outputs
    what, why = lead(fres)
    console.print(what, highlight=False)
    if why:
        console.print(why, highlight=False)
    console.print(f"{case.name}: periodic state after {o['cycles']} cycles, "
                  f"{o['calibration_iterations']} calibration pass(es), {fres.wall_time_s:.1f} s wall time")
    console.print(describe_ends(case), highlight=False)
    console.print(summary_table(fres))
    console.print(f"wrote {len(paths)} files to {out}/ in {time.perf_counter() - t0:.1f} s in all; "
                  f"open {paths['report']} in a browser (works offline)")
    return 0
