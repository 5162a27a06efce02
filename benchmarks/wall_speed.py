"""Speed of the wall fits (not a timed test): all eight Table 6.1 samples and Table 7.1 specimens.

Synthetic data are generated from each parameter set (radius noise 0.005 mm, force noise 0.2 mN),
then refitted. Run on one core:  OMP_NUM_THREADS=1 .venv/bin/python benchmarks/wall_speed.py
Targets of the issue: all eight chapter 6 refits < 2 s together, one chapter 7 specimen < 10 s.
"""

from __future__ import annotations

import csv
import math
import os
import sys
import time
from pathlib import Path

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402

from venosus.fitting import chapter6, chapter7  # noqa: E402
from venosus.fitting.data import MMHG, InflationData  # noqa: E402
from venosus.wall.materials import FiberDispersion, IsoExp  # noqa: E402
from venosus.wall.tube import TubeGeometry, inflate  # noqa: E402

TABLES = Path(__file__).resolve().parents[1] / ".." / "shared" / "spec" / "tables"


def rows(name):
    with open(TABLES / name, encoding="utf-8") as fh:
        return [r for r in csv.DictReader(l for l in fh if not l.startswith("#"))
                if r.get("sample", r.get("specimen")) not in ("mean", "std")]


def main(argv: list[str]) -> int:
    specimens = [a for a in argv if a.isdigit()] or [str(i) for i in range(1, 10)]
    rng = np.random.default_rng(0)
    cases = []
    for r in rows("table_6_1_iuv_dv_parameters.csv"):
        Ri = float(r["Ri_mm"]) * 1e-3
        g = TubeGeometry.from_ratio(Ri, 7.0 if r["vessel"] == "IUV" else 6.7)
        m = IsoExp(a1=float(r["a1_Pa"]), a2=float(r["a2_Pa"]), a3=float(r["a3"]))
        p = np.linspace(12, 0, 13) * MMHG
        ri = inflate(m, g, 1.0, p).ri + rng.normal(0, 0.005e-3, p.size)
        ri[-1] = Ri
        cases.append((r, g, InflationData(p=p, ri=ri)))
    t0 = time.perf_counter()
    fits = [chapter6.fit_direct(d, g) for _, g, d in cases]
    t6 = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _, g, d in cases:
        chapter6.fit_alg1(d, g)
    t6a = time.perf_counter() - t0
    print(f"chapter 6, eight Table 6.1 samples: direct fit {t6:.3f} s, Alg. 1 {t6a:.3f} s (all eight)")
    for (r, _, _), f in zip(cases, fits):
        print(f"  {r['vessel']} {r['sample']}: a1 {f.params['a1']:8.1f} a2 {f.params['a2']:8.1f} "
              f"a3 {f.params['a3']:6.2f}  (thesis {r['a1_Pa']}, {r['a2_Pa']}, {r['a3']}), "
              f"rms {f.rms_pressure_Pa / MMHG:.3f} mmHg")
    times = []
    for r in rows("table_7_1_uvwj_parameters.csv"):
        if r["specimen"] not in specimens:
            continue
        m = FiberDispersion(c1=float(r["c1_kPa"]) * 1e3, k1=float(r["k1_kPa"]) * 1e3, k2=float(r["k2"]),
                            alpha=math.radians(float(r["alpha_deg"])))
        A0, lz = float(r["A0_mm2"]) * 1e-6, float(r["lambda_z"])
        g = TubeGeometry.from_wall_area(float(r["Ri_mm"]) * 1e-3, A0)
        p = np.linspace(11, 0, 12) * MMHG
        s = inflate(m, g, lz, p)
        d = InflationData(p=p, ri=s.ri + rng.normal(0, 0.005e-3, p.size), Fz=s.Fz + rng.normal(0, 0.2e-3, p.size))
        t0 = time.perf_counter()
        f = chapter7.fit_direct(d, lz, A0=A0)
        dt = time.perf_counter() - t0
        times.append(dt)
        print(f"chapter 7, specimen {r['specimen']}: direct fit (4 starts) {dt:.2f} s, eps_r {f.info['eps_r']:.2e}, "
              f"eps_dF {f.info['eps_dF']:.2e}, c1 {f.params['c1']:.0f} k1 {f.params['k1']:.0f} "
              f"k2 {f.params['k2']:.2f} alpha {f.params['alpha_deg']:.1f} deg Ri {f.geometry.Ri * 1e3:.3f} mm")
    if times:
        print(f"chapter 7: mean {np.mean(times):.2f} s, max {np.max(times):.2f} s per specimen")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
