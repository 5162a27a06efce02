"""For every Table 7.1 specimen: the model p-ri curve from its parameters and the stiffness b of
the exponential pressure-area law (Eq. 7.3) fitted to it; Fig. 7.7 (wave speed of the mean model).

    .venv/bin/python examples/wall/table71_b_and_pwv.py [out_dir]
"""

import csv
import math
import sys
from pathlib import Path

import numpy as np

from venosus.fitting.population import summarize
from venosus.wall.materials import FiberDispersion
from venosus.wall.plots import plot_pwv
from venosus.units import MMHG
from venosus.wall.pressure_area import fit_exponential_law, pressure_area
from venosus.wall.tube import TubeGeometry

TABLE = Path(__file__).resolve().parents[2] / ".." / "shared" / "spec" / "tables" / "table_7_1_uvwj_parameters.csv"


def model(row):
    m = FiberDispersion(c1=float(row["c1_kPa"]) * 1e3, k1=float(row["k1_kPa"]) * 1e3, k2=float(row["k2"]),
                        alpha=math.radians(float(row["alpha_deg"])))
    return m, TubeGeometry.from_wall_area(float(row["Ri_mm"]) * 1e-3, float(row["A0_mm2"]) * 1e-6)


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with open(TABLE, encoding="utf-8") as fh:
        rows = list(csv.DictReader(l for l in fh if not l.startswith("#")))
    p = np.linspace(0, 11, 23) * MMHG  # the 0..11 mmHg range of the IE tests (Sec. 7.2.2)
    res = []
    for row in rows:
        if row["specimen"] in ("mean", "std"):
            continue
        m, g = model(row)
        rec = {"specimen": row["specimen"]}
        for tag, lz in (("b", float(row["lambda_z"])), ("b_lz1", 1.0)):
            pa = pressure_area(m, g, lz, p)
            law = fit_exponential_law(p, pa.A)
            rec[tag] = law.b
            rec[tag + "_rms_mmHg"] = law.rms_Pa / MMHG
        res.append(rec)
        print(f"specimen {rec['specimen']}: b = {rec['b']:.2f} (lambda_z {row['lambda_z']}), "
              f"{rec['b_lz1']:.2f} (lambda_z 1); law rms {rec['b_rms_mmHg']:.2f} mmHg")
    for ddof in (1, 0):
        s = summarize(res, ("b", "b_lz1"), ddof=ddof)
        print(f"b = {s.mean['b']:.2f} +/- {s.std['b']:.2f} (specimen lambda_z), "
              f"{s.mean['b_lz1']:.2f} +/- {s.std['b_lz1']:.2f} (lambda_z = 1), ddof={ddof}; thesis 8.55 +/- 4.22")
    m, g = model(next(r for r in rows if r["specimen"] == "mean"))
    pa = pressure_area(m, g, 1.0, np.linspace(0, 12, 49) * MMHG)
    print(f"Fig. 7.7 (mean parameters, lambda_z = 1): c = {pa.c[0]:.2f} m/s at 0 mmHg, "
          f"{np.interp(5 * MMHG, pa.p, pa.c):.2f} at 5 mmHg, {pa.c[-1]:.2f} at 12 mmHg")
    plot_pwv(pa, out / "fig_7_7_pwv.png")
    check(res, m, g, pa)


def check(res, m, g, pa) -> None:
    """The results against independent references (the script's final assertion):

    - the mean b over the nine specimens lies within the standard error of the thesis' mean,
      8.55 +/- 4.22 / sqrt(9) = 8.55 +/- 1.41 (Sec. 7.3);
    - Fig. 7.7: the wave speed rises with pressure, and at 5 mmHg it is Bramwell-Hill's
      sqrt(A / (rho dA/dp)) with dA/dp by a central difference (+/- 1 Pa) of the inflated tube, not the
      analytic compliance the table uses (to the O(dp^2) of the difference)."""
    from venosus.wall.tube import inflate

    b = np.array([r["b"] for r in res])
    assert b.size == 9 and abs(b.mean() - 8.55) < 4.22 / 3.0, b.mean()
    assert np.all(np.diff(pa.c) > 0)
    ri = inflate(m, g, 1.0, np.array([-1.0, 0.0, 1.0]) + 5 * MMHG).ri
    area = np.pi * ri ** 2
    c_fd = np.sqrt(area[1] / (1060.0 * (area[2] - area[0]) / 2.0))
    assert abs(np.interp(5 * MMHG, pa.p, pa.c) / c_fd - 1) < 1e-3, (np.interp(5 * MMHG, pa.p, pa.c), c_fd)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("wall-out"))
