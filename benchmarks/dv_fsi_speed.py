"""Speed of the compliant bifurcation (``venosus dv fsi``): seconds per time step and coupling iterations
per step, on its grids and rank counts, or read from finished runs.

Two modes:

* ``--runs DIR [DIR ...]``: the ``history.csv`` and ``summary.json`` of finished ``dv fsi`` runs, split
  into the ramp and the cardiac cycles (the ramp's steps load the wall from zero and need fewer flow
  iterations; the cycles' are the cost of a cardiac run);
* ``--grids G [G ...] --ranks R [R ...] --steps N``: ``mpirun -n R venosus dv fsi --case 2 --grid G
  --steps N --checkpoint-every 0`` in a temporary folder. Short runs stay in the ramp (its first
  steps need more coupling iterations while IQN-ILS' model fills), so their s/step is that of the
  ramp; ``s/it`` (seconds per coupling iteration) carries over.

    .venv/bin/python benchmarks/dv_fsi_speed.py --runs out/dv_fsi_case2_grid1
    .venv/bin/python benchmarks/dv_fsi_speed.py --grids 1 2 --ranks 1 --steps 6

One BLAS/OpenMP thread per rank. Prints a Markdown table and writes the rows to ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import pathlib
import subprocess
import sys
import tempfile

BIN = pathlib.Path(sys.executable).parent


def _row(summary: dict, history: list[dict], label: str) -> dict:
    t = summary["timing"]
    n_ramp = round(summary.get("t_ramp_s", 0.2) / summary["dt_s"])
    parts = {"ramp": history[:n_ramp], "cycles": history[n_ramp:]}
    out = {"run": label, "grid": summary["grid"], "ranks": t["ranks"], "dofs": summary["dofs"],
           "steps": summary["steps"], "setup_s": t["setup_s"], "peak_rss_MiB_per_rank": t["peak_rss_MiB_per_rank"],
           "s_per_coupling_iteration": t["s_per_coupling_iteration"],
           "fluid_share": t["s_per_step"]["fluid"] / t["s_per_step"]["total"],
           "solid_share": t["s_per_step"]["solid"] / t["s_per_step"]["total"]}
    for name, rows in parts.items():
        if rows:
            its = [float(r["coupling_iterations"]) for r in rows]
            out[name] = {"steps": len(rows), "s_per_step": sum(float(r["step_s"]) for r in rows) / len(rows),
                         "coupling_iterations_per_step": sum(its) / len(its), "max_coupling_iterations": max(its)}
    return out


def read_run(folder: pathlib.Path) -> dict:
    summary = json.loads((folder / "summary.json").read_text())
    with open(folder / "history.csv") as fh:
        history = list(csv.DictReader(fh))
    return _row(summary, history, str(folder))


def one(grid: int, ranks: int, steps: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "run"
        cmd = [str(BIN / "mpirun"), "-n", str(ranks), str(BIN / "venosus"), "dv", "fsi", "--case", "2", "--grid",
               str(grid), "--steps", str(steps), "--checkpoint-every", "0", "--out", str(out)]
        env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
        p = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if p.returncode != 0:
            tail = (p.stderr or p.stdout).strip().splitlines()[-1:] or ["(no output)"]
            return {"run": f"grid {grid}, {ranks} rank(s), {steps} steps", "error": tail[0]}
        return read_run(out) | {"run": f"grid {grid}, {ranks} rank(s), {steps} steps of the ramp"}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", nargs="+", type=pathlib.Path, default=[])
    ap.add_argument("--grids", nargs="+", type=int, default=[])
    ap.add_argument("--ranks", nargs="+", type=int, default=[1])
    ap.add_argument("--steps", type=int, default=6)
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("benchmarks/results/dv_fsi_speed.json"))
    a = ap.parse_args()
    rows = [read_run(f) for f in a.runs] + [one(g, r, a.steps) for g in a.grids for r in a.ranks]
    print("| run | fluid dofs | wall dofs | part | steps | it./step (max) | s/step | s/it. | fluid | wall | peak MiB/rank |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "error" in r:
            print(f"| {r['run']} | failed: {r['error']} ||||||||||")
            continue
        for part in ("ramp", "cycles"):
            if part in r:
                p = r[part]
                print(f"| {r['run']} | {r['dofs']['fluid']} | {r['dofs']['solid']} | {part} | {p['steps']} | "
                      f"{p['coupling_iterations_per_step']:.2f} ({p['max_coupling_iterations']:.0f}) | "
                      f"{p['s_per_step']:.1f} | {r['s_per_coupling_iteration']:.2f} | {r['fluid_share']:.0%} | "
                      f"{r['solid_share']:.0%} | {max(r['peak_rss_MiB_per_rank']):.0f} |")
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps({"rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
