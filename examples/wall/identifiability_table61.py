"""Which Table 6.1 parameters are determined by inflation data? Synthetic data from every sample
(13 pressures 0..12 mmHg, radius noise 0.005 mm) are refitted with a bootstrap over data points.

    .venv/bin/python examples/wall/identifiability_table61.py
"""

import csv
from pathlib import Path

import numpy as np

from venosus.fitting.chapter6 import fit_alg1, fit_direct
from venosus.fitting.data import MMHG, InflationData
from venosus.wall.materials import IsoExp
from venosus.wall.tube import TubeGeometry, inflate

TABLE = Path(__file__).resolve().parents[2] / ".." / "shared" / "spec" / "tables" / "table_6_1_iuv_dv_parameters.csv"


def main() -> None:
    with open(TABLE, encoding="utf-8") as fh:
        rows = [r for r in csv.DictReader(l for l in fh if not l.startswith("#")) if r["sample"] not in ("mean", "std")]
    rng = np.random.default_rng(0)
    for r in rows:
        Ri = float(r["Ri_mm"]) * 1e-3
        g = TubeGeometry.from_ratio(Ri, 7.0 if r["vessel"] == "IUV" else 6.7)
        m = IsoExp(a1=float(r["a1_Pa"]), a2=float(r["a2_Pa"]), a3=float(r["a3"]))
        p = np.linspace(12, 0, 13) * MMHG
        ri = inflate(m, g, 1.0, p).ri + rng.normal(0, 0.005e-3, p.size)
        ri[-1] = Ri
        d = InflationData(p=p, ri=ri)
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
