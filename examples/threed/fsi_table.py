"""The compliant bifurcation next to Table 8.4: ``venosus dv fsi`` runs beside the thesis' FSI rows and
the rigid CFD of the same case and grid (Sec. 8.3.6 compares the two).

Reads the ``summary.json`` of each FSI run folder given, the rigid run of the same case and grid from
``--cfd DIR`` (``case{N}_grid{G}_notch0.3_cycles3.json``, as ``examples/threed/cfd_tables.py`` stores
them) and the case's FSI row of Table 8.4; prints a Markdown table (FSI, CFD and thesis FSI per column)
and the FSI-minus-CFD differences, and writes them to ``--md`` when given. No solver is run.

    .venv/bin/python examples/threed/fsi_table.py out/dv_fsi_case1_grid1 out/dv_fsi_case2_grid1 \\
        --cfd benchmarks/results/cfd/calibrated --md benchmarks/results/dv_fsi/tables.md
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

from venosus.thesis.chapter8 import table_8_4_row

COLUMNS = ("h_DVin", "Qsplit_DV_IUV", "PIV_DVin", "PIV_DVout", "DPI_DVin", "DPI_DVout", "h_DVout", "h_LPV",
           "h_IUV", "Vmax_DVin_cm_s")


def check(ok: bool, what: str) -> None:
    if not ok:
        raise SystemExit(f"check failed: {what}")


def fmt(v, digits: int = 3) -> str:
    return "n/a" if v is None else f"{v:.{digits}f}"


def rows(fsi: list[dict], cfd_dir: pathlib.Path | None) -> tuple[list[str], list[str]]:
    """The table's lines and the difference lines (FSI - CFD per column)."""
    head = ["| case | grid | " + " | ".join(COLUMNS) + " | coupling it./step | periodicity | Q_IUV vs Q0 |",
            "|---|---|" + "---|" * (len(COLUMNS) + 3)]
    diffs = []
    for s in fsi:
        case, grid = s["case"], s["grid"]
        thesis = table_8_4_row(case, "FSI").outputs
        cfd = None
        if cfd_dir is not None:
            f = cfd_dir / f"case{case}_grid{grid}_notch0.3_cycles3.json"
            cfd = json.loads(f.read_text()) if f.is_file() else None
        cells = []
        for k in COLUMNS:
            ref = thesis.get(k)
            rigid = None if cfd is None else cfd.get(k)
            cells.append(f"{fmt(s.get(k))} / {fmt(rigid)} ({fmt(ref, 2)})")
        per = s.get("periodicity") or {}
        head.append(f"| {case} | {grid} | " + " | ".join(cells) + f" | {s['mean_coupling_iterations']:.2f} | "
                    f"{fmt(per.get('max_abs_relative_change'), 4)} | {s.get('Q_IUV_vs_Q0_relative', 0):+.4f} |")
        if cfd is not None:
            d = {k: s[k] - cfd[k] for k in COLUMNS if s.get(k) is not None and cfd.get(k) is not None}
            diffs.append(f"case {case}: " + ", ".join(f"{k} {v:+.3f}" for k, v in d.items()))
    return head, diffs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=pathlib.Path, help="dv fsi output folders")
    ap.add_argument("--cfd", type=pathlib.Path, default=None, help="folder of the rigid runs' summaries")
    ap.add_argument("--md", type=pathlib.Path, default=None, help="write the table here too")
    a = ap.parse_args()
    summaries = []
    for d in a.runs:
        f = d / "summary.json" if d.is_dir() else d
        s = json.loads(f.read_text())
        if "h_DVin" not in s:
            print(f"{f}: not a finished cycle (status {s.get('status')}, {s.get('steps')} steps); left out",
                  file=sys.stderr)
            continue
        summaries.append(s)
    table, diffs = rows(summaries, a.cfd)
    text = ("Each cell: FSI / rigid CFD (thesis FSI, Table 8.4).\n\n" + "\n".join(table) + "\n\nFSI - CFD: "
            + ("; ".join(diffs) if diffs else "no rigid runs given") + "\n")
    print(text)
    if a.md is not None:
        a.md.parent.mkdir(parents=True, exist_ok=True)
        a.md.write_text(text)
    # the runs are finished, converged cycles: the coupling converged in every step, the mass balances
    # (the face flows against the sections' IUV inflow), the wall pulsates (DPI > 0)
    check(len(summaries) > 0, "at least one finished dv fsi run")
    for s in summaries:
        check(s["status"] == "ok" and s["converged"], f"case {s['case']}: the coupling converged in every step")
        check(abs(s["extra"]["mass_balance_rel"]) < 1e-2, f"case {s['case']}: mass balance within 1 %")
        check(s["DPI_DVin"] > 0 and s["DPI_DVout"] > 0, f"case {s['case']}: the DV's diameter pulsates")
    return 0


if __name__ == "__main__":
    sys.exit(main())
