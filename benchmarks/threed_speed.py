"""Speed of the bifurcation CFD (``venosus dv cfd``): seconds per cardiac cycle by grid, ranks, solver,
time scheme and convection treatment, with the split of a step and the peak memory per rank.

Each configuration runs case 1 under ``mpirun -n R`` for a short ramp (``--ramp``) and then
``--steps`` time steps of the cardiac cycle, and reports the mean wall time per step after the
ramp times the 86 steps of a 0.43 s cycle (5 ms steps). That is an extrapolation from the first
steps of the first cycle, stated as such in the output; the full-run timing of ``venosus dv cfd``
(``timing`` in its summary.json) is the direct measurement. Meshing and form compilation are
excluded (``setup_s`` is reported separately). The split (assembly / solve / factorisation shares of
a step, ramp included) and ``peak_rss_MiB_per_rank`` come from the run's ``timing``.

    .venv/bin/python benchmarks/threed_speed.py --grids 1 2 --ranks 1 2 --solvers lagged direct --steps 12
    .venv/bin/python benchmarks/threed_speed.py --grids 1 --ranks 1 --convections implicit extrapolated
    .venv/bin/python benchmarks/threed_speed.py --grids 2 3 --ranks 1 --solvers krylov --schurs pcd cc \
        --schemes bdf2 --convections extrapolated

Results go to ``benchmarks/results/threed_speed.json`` and a Markdown table on stdout.

Whole runs are tabulated from their output folders instead (``--summaries``, no run): the measured
seconds per cycle after the ramp, the peak memory of all ranks, the clinical numbers of each
``dv cfd`` run and the step-to-step alternation of Vmax at the isthmus (``step_oscillation``), with the
speed and memory against the first folder's::

    .venv/bin/python benchmarks/threed_speed.py --summaries out/lagged_r2 out/krylov_r2 \
        --out benchmarks/results/threed_cycles_grid3.json
"""

from __future__ import annotations

import argparse
import csv
import json
import pathlib
import subprocess
import sys
import tempfile

from venosus.threed.choices import CONVECTION, SCHEMES, SCHUR_CHOICES, SOLVERS  # no DOLFINx

BIN = pathlib.Path(sys.executable).parent

SCRIPT = """
import json, sys
from mpi4py import MPI
from venosus.threed import cfd
grid, solver, ramp, steps, out = int(sys.argv[1]), sys.argv[2], float(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
scheme, convection, schur = sys.argv[6], sys.argv[7], sys.argv[8]
n_ramp = int(round(ramp / 5e-3))
cfg = cfd.CFDConfig(case=1, grid=grid, cycles=1, t_ramp=ramp, solver=solver, fields_every=0,
                    max_steps=n_ramp + steps, scheme=scheme, convection=convection, schur=schur)
import pathlib
res = cfd.run(MPI.COMM_WORLD, cfg, pathlib.Path(out), log=lambda m: None)
if MPI.COMM_WORLD.rank == 0:
    print("RESULT " + json.dumps(res["timing"]))
"""


def run_one(grid, ranks, solver, ramp, steps, timeout, scheme="be", convection="implicit", schur="pcd"):
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [str(BIN / "mpirun"), "-n", str(ranks), sys.executable, "-c", SCRIPT, str(grid), solver,
               str(ramp), str(steps), tmp, scheme, convection, schur]
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return {"error": f"timed out after {timeout} s"}
        for line in p.stdout.splitlines():
            if line.startswith("RESULT "):
                return json.loads(line[7:])
        return {"error": (p.stderr or p.stdout).strip().splitlines()[-1] if (p.stderr or p.stdout) else "no output"}


def alternation(folder: pathlib.Path, summary: dict) -> float | None:
    """The step-to-step alternation of Vmax at the isthmus section DVin_0 over the last cycle
    (``step_oscillation`` of the summary; from history.csv for a summary written before it had one)."""
    from venosus.threed import report  # no DOLFINx

    if summary.get("step_oscillation"):
        return summary["step_oscillation"].get("DVin_0")
    path = folder / "history.csv"
    if not path.is_file():
        return None
    with open(path, newline="") as f:
        vmax = [float(row["DVin_0_Vmax"]) for row in csv.DictReader(f)]
    n_cycle = round(summary["extra"]["period_s"] / summary["dt_s"])
    return report.step_oscillation(vmax[-(n_cycle + 1):])


def tabulate(folders: list[str], out: pathlib.Path | None) -> int:
    """The table of whole ``dv cfd`` runs from their summary.json files (the first row is the reference
    of the ratios), printed, and written as JSON to ``out`` when given. A folder without a summary, or a
    run that did not finish its cycle, is an error."""
    rows = []
    for folder in folders:
        path = pathlib.Path(folder) / "summary.json"
        if not path.is_file():
            print(f"--summaries: {path} does not exist (run dv cfd --out {folder} first)", file=sys.stderr)
            return 2
        s = json.loads(path.read_text())
        t = s["timing"]
        if s.get("truncated"):
            print(f"--summaries: {path} is of a run stopped by --steps, not a whole cycle", file=sys.stderr)
            return 2
        rows.append({"folder": folder, "grid": s["grid"], "dofs": t["dofs"], "ranks": t["ranks"],
                     "solver": t["solver"], "scheme": t["scheme"], "convection": t["convection"],
                     "ksp_rtol": t.get("ksp_rtol"),
                     "steps": t["steps"], "run_min": t["run_s"] / 60, "s_per_step": t["seconds_per_step"],
                     "s_per_step_after_ramp": t["seconds_per_step_after_ramp"],
                     "s_per_cycle_after_ramp": t["seconds_per_cycle_after_ramp"],
                     "peak_GB_all_ranks": sum(t["peak_rss_MiB_per_rank"]) / 1024,
                     "factorisations": t["factorisations"], "linear_iterations": t["linear_iterations"],
                     **{k: s[k] for k in ("h_DVin", "Qsplit_DV_IUV", "PIV_DVin", "h_DVout", "h_LPV")},
                     "alternation_DVin_0": alternation(pathlib.Path(folder), s)})
    ref = rows[0]
    print("| grid (unknowns) | ranks | solver, scheme, convection, ksp_rtol | run min | s/step after ramp | s/cycle after "
          "ramp | speed vs row 1 | peak GB (all ranks) | memory vs row 1 | factorisations, iterations | "
          "h_DVin / split / PIV_DVin | Vmax alternation at DVin_0 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        rtol = "" if r["ksp_rtol"] is None else f", {r['ksp_rtol']:g}"
        print(f"| {r['grid']} ({r['dofs']}) | {r['ranks']} | {r['solver']}, {r['scheme']}, {r['convection']}{rtol} | "
              f"{r['run_min']:.1f} | {r['s_per_step_after_ramp']:.2f} | {r['s_per_cycle_after_ramp']:.0f} | "
              f"{ref['s_per_cycle_after_ramp'] / r['s_per_cycle_after_ramp']:.2f}x | {r['peak_GB_all_ranks']:.2f} | "
              f"{r['peak_GB_all_ranks'] / ref['peak_GB_all_ranks']:.0%} | {r['factorisations']}, "
              f"{r['linear_iterations']} | {r['h_DVin']:.4f} / {r['Qsplit_DV_IUV']:.4f} / {r['PIV_DVin']:.4f} | "
              f"{'-' if r['alternation_DVin_0'] is None else format(r['alternation_DVin_0'], '.4f')} |")
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(rows, indent=2))
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--solvers", nargs="+", default=["lagged"], choices=SOLVERS)
    ap.add_argument("--schemes", nargs="+", default=["be"], choices=SCHEMES)
    ap.add_argument("--convections", nargs="+", default=["implicit"], choices=CONVECTION)
    ap.add_argument("--schurs", nargs="+", default=["pcd"], choices=SCHUR_CHOICES,
                    help="the krylov solver's Schur approximations (pcd, cc); the other solvers run once")
    ap.add_argument("--ramp", type=float, default=0.05)
    ap.add_argument("--steps", type=int, default=12)
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--out", help="the JSON results (default: results/threed_speed.json for the runs; with "
                    "--summaries only when given, so a table does not overwrite the runs' file)")
    ap.add_argument("--summaries", nargs="+", metavar="DIR",
                    help="tabulate these finished dv cfd runs' summary.json (the first is the reference) "
                         "instead of running")
    args = ap.parse_args(argv)
    if args.summaries:
        return tabulate(args.summaries, pathlib.Path(args.out) if args.out else None)
    args.out = args.out or str(pathlib.Path(__file__).parent / "results" / "threed_speed.json")
    rows = []
    print("| grid | cells | dofs | ranks | solver | scheme | convection | s/step | s/cycle (extrapolated) | "
          "it./step | GMRES it./step | factorisations | assembly / solve / factor. share | peak MiB/rank | setup s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    configs = [(g, r, s, sc, cv, sh) for g in args.grids for r in args.ranks for s in args.solvers
               for sc in args.schemes for cv in args.convections
               for sh in (args.schurs if s == "krylov" else ["pcd"])]
    for g, r, s, sc, cv, sh in configs:
        t = run_one(g, r, s, args.ramp, args.steps, args.timeout, sc, cv, sh)
        s = f"krylov ({sh})" if s == "krylov" else s
        rows.append({"grid": g, "ranks": r, "solver": s, "scheme": sc, "convection": cv, "steps": args.steps, **t})
        if "error" in t:
            print(f"| {g} | | | {r} | {s} | {sc} | {cv} | failed: {t['error']} | | | | | | | |", flush=True)
            continue
        sp = t["s_per_step"]
        share = " / ".join(f"{sp[k] / sp['total']:.0%}" for k in ("assembly", "solve", "factorisation"))
        print(f"| {g} | {t['cells']} | {t['dofs']} | {r} | {s} | {sc} | {cv} | {t['seconds_per_step_after_ramp']:.2f} | "
              f"{t['seconds_per_cycle_after_ramp']:.0f} | {t['mean_nonlinear_iterations_after_ramp']:.1f} | "
              f"{t['linear_iterations'] / max(t['steps'], 1):.1f} | {t['factorisations']} | {share} | "
              f"{max(t['peak_rss_MiB_per_rank']):.0f} | {t['setup_s']:.0f} |", flush=True)
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
