"""Which Table 6.1 parameters are determined by inflation data? Synthetic data from every sample
(13 pressures 0..12 mmHg, radius noise 0.005 mm) are refitted with a bootstrap over data points.

    .venv/bin/python examples/wall/identifiability_table61.py
"""

import csv
from pathlib import Path

import numpy as np

from venosus.fitting.chapter6 import fit_alg1, fit_direct
from venosus.fitting.synthetic import table61_case
from venosus.units import MMHG
from venosus.wall.tube import inflate

TABLE = Path(__file__).resolve().parents[2] / ".." / "shared" / "spec" / "tables" / "table_6_1_iuv_dv_parameters.csv"


def main() -> None:
    with open(TABLE, encoding="utf-8") as fh:
        rows = [r for r in csv.DictReader(l for l in fh if not l.startswith("#")) if r["sample"] not in ("mean", "std")]
    rng = np.random.default_rng(0)
    for r in rows:
        m, g, d = table61_case(r, rng=rng)
        f = fit_direct(d, g, n_boot=200, seed=1)
        a = fit_alg1(d, g)
        pf = np.linspace(0.5, 12, 24) * MMHG
        dr = np.max(np.abs(inflate(f.material, g, 1.0, pf).ri - inflate(m, g, 1.0, pf).ri)) * 1e3
        da = np.max(np.abs(inflate(a.material, g, 1.0, pf).ri - inflate(f.material, g, 1.0, pf).ri)) * 1e3
        verdict = ", ".join(f"{u.name} {'determined' if u.determined else 'NOT determined'} "
                            f"[{u.ci_low:.3g}, {u.ci_high:.3g}]" for u in f.uncertainty.params)
        print(f"{r['vessel']} {r['sample']}: refit curve error {dr:.4f} mm, Alg. 1 vs direct {da:.4f} mm; {verdict}")
        for w in f.uncertainty.warnings:
            print(f"    {w}")


if __name__ == "__main__":
    main()
