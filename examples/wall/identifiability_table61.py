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
    fits = {}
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
        fits[(r["vessel"], r["sample"])] = (m, g, f, da)
    check(fits)


def check(fits) -> None:
    """The refits against independent references (the script's final assertion):

    - Sec. 6.3: the lower bound a1 = 100 Pa "proved necessary ... for DV samples 2 and 3": their fits end
      on it, and the bootstrap says a1 is not determined;
    - Alg. 1 (Eqs. 6.6-6.7) reaches the direct fit within the thesis' tolerance eps = 0.01 mm (Sec. 6.3);
    - every refit reproduces its generating material where the data are informative, in pressure at the
      true radii of the compliant half (0-6 mmHg): within 0.5 mmHg, ten times the pressure the radius
      noise (0.005 mm) maps to there. (In radius the error can be larger where ri(p) is steep.)"""
    from venosus.wall.tube import tube_state

    for key in (("DV", "2"), ("DV", "3")):
        f = fits[key][2]
        u = {p.name: p for p in f.uncertainty.params}
        assert abs(f.params["a1"] / 100.0 - 1) < 1e-3 and not u["a1"].determined, (key, f.params["a1"])
    for key, (m, g, f, da) in fits.items():
        assert da < 0.01, (key, da)
        ri = inflate(m, g, 1.0, np.linspace(0, 6, 13) * MMHG).ri
        dp = tube_state(f.material, g, 1.0, ri).p - tube_state(m, g, 1.0, ri).p
        assert np.max(np.abs(dp)) < 0.5 * MMHG, (key, np.max(np.abs(dp)) / MMHG)


if __name__ == "__main__":
    main()
