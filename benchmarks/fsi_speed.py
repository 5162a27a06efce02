"""Speed of the partitioned 3D FSI: ``venosus fsi tube`` on its grids and rank counts.

Each configuration runs ``mpirun -n R venosus fsi tube --grid G --coupling C --steps N
--checkpoint-every 0`` in a temporary folder and reads its ``summary.json``: seconds per time step
and per coupling iteration (the time loop only), the fluid's and the solid's shares, coupling
iterations per step, the dofs. The first steps need more coupling iterations (IQN-ILS' model starts
empty), so short runs overstate the per-step cost of a long one; ``s/it`` does not depend on that.

    .venv/bin/python benchmarks/fsi_speed.py [--grids coarse fine] [--ranks 1 2] [--steps 20]
        [--couplings iqn-ils] [--out benchmarks/results/fsi_speed.json]

One BLAS/OpenMP thread per rank. Prints a Markdown table and writes every row to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

BIN = pathlib.Path(sys.executable).parent


def one(grid: str, ranks: int, coupling: str, steps: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "run"
        cmd = [str(BIN / "mpirun"), "-n", str(ranks), str(BIN / "venosus"), "fsi", "tube", "--grid", grid,
               "--coupling", coupling, "--steps", str(steps), "--checkpoint-every", "0", "--out", str(out)]
        env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
        t0 = time.perf_counter()
        p = subprocess.run(cmd, env=env, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            tail = (p.stderr or p.stdout).strip().splitlines()[-1:] or ["(no output)"]
            return {"grid": grid, "ranks": ranks, "coupling": coupling, "steps": steps, "error": tail[0]}
        s = json.loads((out / "summary.json").read_text())
    t = s["timing"]
    return {"grid": grid, "ranks": ranks, "coupling": coupling, "steps": steps, "dofs": s["dofs"],
            "s_per_step": t["s_per_step"], "s_per_coupling_iteration": t["s_per_coupling_iteration"],
            "fluid_share": t["fluid_share"], "solid_share": t["solid_share"], "setup_s": t["setup_s"],
            "mean_coupling_iterations": s["mean_coupling_iterations"], "command_s": wall}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", nargs="+", default=["coarse", "fine"])
    ap.add_argument("--ranks", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--couplings", nargs="+", default=["iqn-ils"])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("benchmarks/results/fsi_speed.json"))
    a = ap.parse_args()
    rows = []
    print("| grid | ranks | coupling | fluid dofs | solid dofs | it./step | s/step | s/it. | fluid | solid |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for grid in a.grids:
        for ranks in a.ranks:
            for coupling in a.couplings:
                r = one(grid, ranks, coupling, a.steps)
                rows.append(r)
                if "error" in r:
                    print(f"| {grid} | {ranks} | {coupling} | failed: {r['error']} |||||||", flush=True)
                    continue
                print(f"| {grid} | {ranks} | {coupling} | {r['dofs']['fluid']} | {r['dofs']['solid']} | "
                      f"{r['mean_coupling_iterations']:.2f} | {r['s_per_step']:.2f} | "
                      f"{r['s_per_coupling_iteration']:.3f} | {r['fluid_share']:.0%} | {r['solid_share']:.0%} |",
                      flush=True)
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps({"steps": a.steps, "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
