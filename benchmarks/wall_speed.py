"""Speed of the wall fits (not a timed test): all eight Table 6.1 samples and Table 7.1 specimens.

Synthetic data are generated from each parameter set (radius noise 0.005 mm, force noise 0.2 mN),
then refitted. Run on one core:  OMP_NUM_THREADS=1 .venv/bin/python benchmarks/wall_speed.py
Targets of the issue: all eight chapter 6 refits < 2 s together, one chapter 7 specimen < 10 s.
"""

from __future__ import annotations

import csv
import os
import sys
import time
from pathlib import Path

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402

from venosus.fitting import chapter6, chapter7  # noqa: E402
from venosus.fitting.synthetic import table61_case, table71_case  # noqa: E402
from venosus.units import MMHG  # noqa: E402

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
        _, g, d = table61_case(r, rng=rng)
        cases.append((r, g, d))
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
        _, _, lz, A0, d = table71_case(r, rng=rng)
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
