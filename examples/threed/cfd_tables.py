"""The rigid-wall CFD runs of thesis chapter 8 and their tables: cases 1, 6, 9 next to Table 8.4's CFD
rows, a grid-sensitivity table like Table 8.5 (case 2), the notch-radius sensitivity (NOTES item 8) and
the DV-resolved grid family with its grid-convergence index.

Every run is ``mpirun -n RANKS venosus dv cfd --case N --grid G --cycles K --set notch_radius=R``
into ``OUT/case{N}_grid{G}_notch{R}_cycles{K}/`` (``..._notch{R}_dv{D}_cycles{K}/`` with ``--dv-cells D``); a run whose ``summary.json`` exists is not
repeated, so the script can be stopped and restarted; a run of fewer cycles than a finished one of
the same configuration in OUT is cut from it (:func:`first_cycles`: the same steps) instead of run.
Tables go to stdout and ``OUT/tables.md``.

    .venv/bin/python examples/threed/cfd_tables.py --out cfd_runs --only cases notch grids

Sets (``--only``): ``cases`` (``--cases``, default 1, 6, 9, on ``--grid``; each next to Table 8.4's
CFD row of the case, or its FSI row where the thesis has no CFD row), ``notch`` (case 2, notch radius 0.15 / 0.3 /
0.6 / 1.0 / 1.5 / 2.0 mm on ``--grid``), ``grids`` (case 2 on grids ``--grids``; grids above 2 run
``--fine-cycles`` cycles to save time), ``dvgrids`` (case 2 on ``--grid`` with ``--dv-cells`` D for each
D of ``--dv-family``: cells of at most r(s) / D across the local DV radius; the three finest give the
grid-convergence index of the DV quantities, :func:`venosus.threed.grid_study.gci`, with the refinement
ratios D_fine / D_coarse, as the cell size in the DV is r(s) / D; the ``grids`` set's three finest give
it for the IUV and LPV, with ratios (cells_fine / cells_coarse)^(1/3)). ``--dv-cells D`` puts the cases
and notch sets on a DV-resolved grid too.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import subprocess
import sys
import time

from venosus.thesis.chapter8 import table_8_4_row
from venosus.threed.report import thesis_cfd

BIN = pathlib.Path(sys.executable).parent
TABLE_8_5 = {1: (4392, 0.663, 0.743, 0.375, 0.537), 2: (28304, 0.644, 0.701, 0.357, 0.525),
             3: (139278, 0.631, 0.690, 0.337, 0.509), 4: (320536, 0.632, 0.688, 0.338, 0.507)}


def run(out: pathlib.Path, case: int, grid: int, notch: float, cycles: int, ranks: int, dv: int = 0) -> dict | None:
    stem = f"case{case}_grid{grid}_notch{notch:g}" + (f"_dv{dv}" if dv else "")
    d = out / f"{stem}_cycles{cycles}"
    if (d / "summary.json").exists():
        return json.loads((d / "summary.json").read_text())
    for k in range(cycles + 1, 11):  # a longer run of the same configuration holds this one
        if (s := first_cycles(out / f"{stem}_cycles{k}", cycles, d)) is not None:
            print(f"{d.name}: the first {cycles} cycle(s) of {stem}_cycles{k}", flush=True)
            return s
    cmd = [str(BIN / "mpirun"), "-n", str(ranks), str(BIN / "venosus"), "dv", "cfd", "--case", str(case),
           "--grid", str(grid), "--cycles", str(cycles), "--fields-every", "0",
           "--set", f"notch_radius={notch:g}", "--out", str(d)] + (["--dv-cells", str(dv)] if dv else [])
    print(f"running {' '.join(cmd[3:])}", flush=True)
    t0 = time.perf_counter()
    d.mkdir(parents=True, exist_ok=True)
    with open(d / "run.log", "w") as log:
        p = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT)
    if p.returncode != 0:
        print(f"  failed (exit {p.returncode}); see {d / 'run.log'}", flush=True)
        return None
    print(f"  done in {time.perf_counter() - t0:.0f} s", flush=True)
    return json.loads((d / "summary.json").read_text())


def first_cycles(longer: pathlib.Path, cycles: int, d: pathlib.Path) -> dict | None:
    """The summary of a ``cycles``-cycle run cut from the finished longer run ``longer`` of the same
    configuration (None if there is none): its first ``n_ramp + cycles n_cycle`` steps are exactly those
    of the shorter run (the schedule differs only in where it stops), so their history reduced by
    :func:`venosus.threed.report.summary` is the shorter run's summary; ``cut_from`` names the source,
    the skew (of the last cycle's stored profiles) is left out, the facts and timing are the source's."""
    import csv
    from types import SimpleNamespace

    import numpy as np

    from venosus.threed import report
    from venosus.threed.cfd import _steps

    if not ((longer / "summary.json").exists() and (longer / "history.csv").exists()):
        return None
    src = json.loads((longer / "summary.json").read_text())
    n_ramp, n_cycle = _steps(SimpleNamespace(t_ramp=src["t_ramp_s"], dt=src["dt_s"]), src["extra"]["period_s"])
    with open(longer / "history.csv") as fh:
        rows = list(csv.DictReader(fh))[:n_ramp + cycles * n_cycle]
    hist = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    geom = SimpleNamespace(**{k: src[f"{k}_mm"] for k in ("D_LPV", "D_DVin", "D_DVout", "D_IUV")})
    last_start = n_ramp + (cycles - 1) * n_cycle
    s = report.summary(src["case"], geom, hist, last_start, src["extra"]["period_s"])
    q0 = src["Q_IUV_mean_ml_min"] / (1 + src["Q_IUV_vs_Q0_relative"])  # the source's Q0
    conv = report.convergence(hist, last_start, n_cycle, cycles, q0)
    facts = {k: src[k] for k in ("grid", "dv_cells_across", "cells", "quality_min", "dofs", "t_ramp_s", "dt_s",
                                 "solver", "notch_radius_mm", "D_isthmus_mm", "isthmus_calibration", "timing")}
    s = {**s, **facts, **conv, "cycles": cycles, "skew_toward_LPV": None, "truncated": False,
         "config": {**src["config"], "cycles": cycles}, "cut_from": longer.name}
    s["extra"]["D_DVin_sections_mm"] = src["extra"]["D_DVin_sections_mm"]
    d.mkdir(parents=True, exist_ok=True)
    (d / "summary.json").write_text(json.dumps(s, indent=1))
    return s


def _f(x, fmt="{:.3f}"):
    return "—" if x is None else fmt.format(x)


def thesis_reference(case: int) -> tuple[str, dict]:
    """``("CFD" or "FSI", values)``: Table 8.4's rigid-CFD row of ``case`` where it has one (cases 1, 6,
    9), its FSI row otherwise."""
    ref = thesis_cfd(case)
    if ref is not None:
        return "CFD", ref
    return "FSI", {k: v for k, v in table_8_4_row(case, "FSI").outputs.items() if v is not None}


def cases_table(rows: dict[int, dict]) -> list[str]:
    """Each quantity as ``this run (thesis)``, the thesis' values from Table 8.4's CFD row of the case,
    or its FSI row where the thesis ran no rigid CFD (the ``ref.`` column says which)."""
    keys = [("h_DVin", "{:.3f}"), ("Qsplit_DV_IUV", "{:.3f}"), ("PIV_DVin", "{:.2f}"), ("PIV_DVout", "{:.2f}"),
            ("h_DVout", "{:.3f}"), ("h_LPV", "{:.3f}"), ("h_IUV", "{:.3f}")]
    lines = ["| case | grid | ref. | " + " | ".join(k for k, _ in keys) +
             " | skew DVin | Vmax_DVin (cm/s) | D_isthmus (mm) | s/cycle |", "|" + "---|" * (len(keys) + 7)]
    for case, s in rows.items():
        model, ref = thesis_reference(case)
        cells = [f"{_f(s[k], fmt)} ({_f(ref.get(k), '{:.2f}')})" for k, fmt in keys]
        skew = (s.get("skew_toward_LPV") or {}).get("DVin")
        lines.append(f"| {case} | {s['grid']} | {model} | " + " | ".join(cells) +
                     f" | {_f(skew, '{:+.2f}')} | {_f(s['Vmax_DVin_cm_s'], '{:.0f}')} | {_f(s['D_isthmus_mm'])} | "
                     f"{s['timing']['seconds_per_cycle']:.0f} |")
    return lines


def grids_table(rows: dict[int, dict]) -> list[str]:
    lines = ["| grid | cells | dofs | cycles | h_LPV | h_DVin | h_DVout | h_IUV | Q_DV/Q_IUV | Table 8.5 (cells; h_LPV, "
             "h_DVin, h_DVout, h_IUV) |", "|" + "---|" * 10]
    for g, s in rows.items():
        ref = TABLE_8_5[g]
        lines.append(f"| {g} | {s['cells']} | {s['dofs']} | {s['cycles']} | {_f(s['h_LPV'])} | {_f(s['h_DVin'])} | "
                     f"{_f(s['h_DVout'])} | {_f(s['h_IUV'])} | {_f(s['Qsplit_DV_IUV'])} | "
                     f"{ref[0]}; {ref[1]}, {ref[2]}, {ref[3]}, {ref[4]} |")
    return lines


def notch_table(rows: dict[float, dict]) -> list[str]:
    lines = ["| notch radius (mm) | D_isthmus (mm) | h_DVin | Vmax_DVin (cm/s) | Q_DV/Q_IUV | PIV_DVin |",
             "|" + "---|" * 6]
    for r, s in rows.items():
        lines.append(f"| {r:g} | {_f(s['D_isthmus_mm'])} | {_f(s['h_DVin'])} | {_f(s['Vmax_DVin_cm_s'], '{:.1f}')} | "
                     f"{_f(s['Qsplit_DV_IUV'])} | {_f(s['PIV_DVin'], '{:.2f}')} |")
    return lines


GCI_KEYS = ("h_DVin", "h_DVout", "h_LPV", "h_IUV", "Qsplit_DV_IUV", "PIV_DVin")
DV_SECTIONS = ("DVin_0", "DVin_1", "DVin_2", "DVout")


def dvgrids_table(rows: dict[int, dict]) -> list[str]:
    """The DV-resolved family: cells, h per DV section (the sample volume DVin_0-2 from the isthmus, 1 mm
    apart, and DVout one outlet radius before Gamma_DV) and the Table 8.4 columns."""
    lines = ["| cells across the DV radius | cells | dofs | cycles | h DVin_0 / DVin_1 / DVin_2 | h_DVin | h_DVout | "
             "h_LPV | h_IUV | Q_DV/Q_IUV | PIV_DVin | Vmax_DVin (cm/s) | skew DVin | s/cycle |", "|" + "---|" * 14]
    for n, s in rows.items():
        sec = s["extra"]["sections"]
        lines.append(f"| {n if n else '0 (grid level)'} | {s['cells']} | {s['dofs']} | {s['cycles']} | "
                     + " / ".join(_f(sec[k]["h"]) for k in DV_SECTIONS[:3]) +
                     f" | {_f(s['h_DVin'])} | {_f(s['h_DVout'])} | {_f(s['h_LPV'])} | {_f(s['h_IUV'])} | "
                     f"{_f(s['Qsplit_DV_IUV'])} | {_f(s['PIV_DVin'])} | {_f(s['Vmax_DVin_cm_s'], '{:.1f}')} | "
                     f"{_f((s.get('skew_toward_LPV') or {}).get('DVin'), '{:+.2f}')} | "
                     f"{s['timing']['seconds_per_cycle']:.0f} |")
    return lines


def gci_table(runs: list[dict], ratios: tuple[float, float], label: str, keys=GCI_KEYS) -> list[str]:
    """The three-grid index of ``runs`` (fine, medium, coarse) for each of ``keys``: the apparent order
    p, the extrapolated value and GCI_fine (Celik et al. 2008); a quantity the refinement does not
    move, or that oscillates or diverges (convergence ratio R = e21 / e32 outside (0, 1)), says so."""
    from venosus.errors import ConvergenceError, InputError
    from venosus.threed.grid_study import gci

    r21, r32 = ratios
    lines = [f"| {label} | fine / medium / coarse | p | extrapolated | GCI fine |", "|---|---|---|---|---|"]
    for k in keys:
        f1, f2, f3 = (float(s[k]) for s in runs)
        vals = f"{f1:.4f} / {f2:.4f} / {f3:.4f}"
        try:
            g = gci(f1, f2, f3, r21, r32)
        except (InputError, ConvergenceError) as e:
            lines.append(f"| {k} | {vals} | — | — | — ({str(e).split(':')[1].strip()}) |")
            continue
        note = "" if g.monotonic else f" ({g.kind}, R = {g.ratio:.2f}: bounds nothing)"
        lines.append(f"| {k} | {vals} | {g.p:.2f} | {g.f_extrapolated:.4f} | {100 * g.gci_fine:.2f} %{note} |")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="cfd_runs")
    ap.add_argument("--only", nargs="+", choices=("cases", "notch", "grids", "dvgrids"),
                    default=["cases", "notch", "grids"])
    ap.add_argument("--grid", type=int, default=1, help="grid of the case and notch sets")
    ap.add_argument("--cases", type=int, nargs="+", default=[1, 6, 9], help="cases of the cases set (1-9)")
    ap.add_argument("--grids", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--cycles", type=int, default=3)
    ap.add_argument("--fine-cycles", type=int, default=1, help="cycles on grids above 2")
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--dv-cells", type=int, default=0, help="the cases and notch sets on this DV-resolved grid")
    ap.add_argument("--dv-family", type=int, nargs="+", default=[0, 2, 3, 4, 6, 8],
                    help="cells across the DV radius of the dvgrids set (0: the grid level)")
    args = ap.parse_args(argv)
    out = pathlib.Path(args.out)
    text = []
    used = []
    if "cases" in args.only:
        rows = {c: run(out, c, args.grid, 0.3, args.cycles, args.ranks, args.dv_cells) for c in args.cases}
        used += [s for s in rows.values() if s]
        dv = f", {args.dv_cells} cells across the DV radius" if args.dv_cells else ""
        text += [f"## Cases {', '.join(map(str, args.cases))} (rigid CFD{dv}) against Table 8.4", ""]
        text += cases_table({c: s for c, s in rows.items() if s}) + [""]
    if "notch" in args.only:
        rows = {r: run(out, 2, args.grid, r, args.cycles, args.ranks, args.dv_cells)
                for r in (0.15, 0.3, 0.6, 1.0, 1.5, 2.0)}
        used += [s for s in rows.values() if s]
        text += [f"## Notch-radius sensitivity (case 2, grid {args.grid})", ""]
        text += notch_table({r: s for r, s in rows.items() if s}) + [""]
    if "grids" in args.only:
        rows = {g: run(out, 2, g, 0.3, args.cycles if g <= 2 else args.fine_cycles, args.ranks) for g in args.grids}
        used += [s for s in rows.values() if s]
        text += ["## Grid sensitivity (case 2) like Table 8.5", ""]
        text += grids_table({g: s for g, s in rows.items() if s}) + [""]
        done = sorted((g for g, s in rows.items() if s), reverse=True)[:3]
        if len(done) == 3:
            c = [rows[g]["cells"] for g in done]
            text += [f"Grid-convergence index, grids {', '.join(map(str, done))}:", ""]
            text += gci_table([rows[g] for g in done], ((c[0] / c[1]) ** (1 / 3), (c[1] / c[2]) ** (1 / 3)),
                              "grids", keys=("h_LPV", "h_IUV", "h_DVin", "h_DVout", "Qsplit_DV_IUV")) + [""]
    if "dvgrids" in args.only:
        rows = {n: run(out, 2, args.grid, 0.3, args.cycles, args.ranks, n) for n in args.dv_family}
        used += [s for s in rows.values() if s]
        text += [f"## The DV-resolved grids (case 2, grid {args.grid})", ""]
        text += dvgrids_table({n: s for n, s in rows.items() if s}) + [""]
        done = sorted((n for n, s in rows.items() if s and n), reverse=True)[:3]
        if len(done) == 3:
            text += [f"Grid-convergence index, {' / '.join(map(str, done))} cells across the DV radius:", ""]
            text += gci_table([rows[n] for n in done], (done[0] / done[1], done[1] / done[2]), "DV-resolved") + [""]
    print("\n".join(text))
    (out / "tables.md").write_text("\n".join(text) + "\n")
    check(used)
    return 0


def check(summaries: list[dict]) -> None:
    """Every run in the tables against independent references (the script's final assertion): what
    enters leaves (|mass balance| below 1e-6 of the inflow: the discrete incompressibility), and the
    calibrated isthmus gives the Doppler sample volume the mean diameter D_DVin of the case's
    Table 8.4 row (Sec. 8.2.2), as measured on the mesh's three sections, within 2 % (grid 1)."""
    from venosus.thesis import case_inputs

    for s in summaries:
        name = f"case {s['case']} grid {s['grid']} notch {s['notch_radius_mm']:g}"
        assert abs(s["extra"]["mass_balance_rel"]) < 1e-6, (name, s["extra"]["mass_balance_rel"])
        d_dvin = case_inputs(s["case"])["D_DVin_mm"]
        assert abs(s["extra"]["D_DVin_sections_mm"] / d_dvin - 1) < 0.02, (name, s["extra"]["D_DVin_sections_mm"])


if __name__ == "__main__":
    sys.exit(main())
