"""Speed of the 1D solver on one core: node updates per second and seconds per cardiac cycle.

Cases: the thesis bifurcation (Table 9.1, 3 x 401 nodes) and openBF's ADAN56 (77 segments, 8859
nodes). The compiled kernels are warmed up first (numba compiles on first use and caches on disk),
so the numbers are the steady stepping speed. Run: ``.venv/bin/python benchmarks/oned_speed.py``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

from venosus.oned.config import load_network
from venosus.oned.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
CASES = {
    "bifurcation (Table 9.1)": ROOT / "examples" / "oned" / "bifurcation.yaml",
    "ADAN56 (openBF)": ROOT.parent / "shared" / "benchmarks" / "openbf-models" / "boileau2015" / "adan56"
    / "adan56.yaml",
}


def measure(path: Path, steps: int, repeats: int) -> dict:
    net, opts = load_network(path)
    best = None
    for _ in range(repeats):
        sim = Simulation(net, opts)
        sim.advance(max_steps=5)  # compile / load the cache
        t0 = time.perf_counter()
        sim.advance(max_steps=steps)
        el = time.perf_counter() - t0
        best = el if best is None else min(best, el)
    per_step = best / steps
    out = {"nodes": sim.nodes, "steps": steps, "s_per_step": per_step,
           "node_updates_per_s": sim.nodes / per_step, "dt_s": (sim.t) / (steps + 5)}
    period = opts.period or sim.signal_period()
    if period:
        out["s_per_cycle"] = per_step * period / out["dt_s"]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()
    results = {}
    for name, path in CASES.items():
        if not path.exists():
            print(f"{name}: {path} not found, skipped")
            continue
        r = measure(path, args.steps, args.repeats)
        results[name] = r
        cyc = f", {r['s_per_cycle']:.2f} s per cardiac cycle" if "s_per_cycle" in r else ""
        print(f"{name}: {r['nodes']} nodes, dt {r['dt_s'] * 1e6:.1f} us, "
              f"{r['node_updates_per_s'] / 1e6:.1f} M node updates/s{cyc}")
    print(f"(one core, {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"{os.cpu_count()} cores on the machine)")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
