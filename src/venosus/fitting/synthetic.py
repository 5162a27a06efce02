"""Synthetic inflation(-extension) data generated from thesis parameter sets (Tables 6.1, 7.1).

Used by the round-trip tests, the fit benchmark and the identifiability example: the exact tube
response of a table row plus Gaussian measurement noise (radius 0.005 mm, axial force 0.2 mN).
``rng`` lets several cases draw from one stream; otherwise each case seeds its own with ``seed``.
"""

import math

import numpy as np

from venosus.fitting.data import InflationData
from venosus.units import MMHG
from venosus.wall.materials import FiberDispersion, IsoExp
from venosus.wall.tube import TubeGeometry, inflate

NOISE_R = 0.005e-3  # m, ultrasound radius noise
NOISE_F = 0.2e-3  # N


def table61_case(row, seed=0, n=13, p_max_mmHg=12.0, rng=None):
    """(material, geometry, data) for a Table 6.1 row: 0..p_max, decreasing steps, Ri at p = 0."""
    Ri = float(row["Ri_mm"]) * 1e-3
    g = TubeGeometry.from_ratio(Ri, 7.0 if row["vessel"] == "IUV" else 6.7)
    m = IsoExp(a1=float(row["a1_Pa"]), a2=float(row["a2_Pa"]), a3=float(row["a3"]))
    p = np.linspace(p_max_mmHg, 0.0, n) * MMHG  # decreasing steps, as in the experiments
    rng = rng if rng is not None else np.random.default_rng(seed)
    ri = inflate(m, g, 1.0, p).ri + rng.normal(0.0, NOISE_R, n)
    ri[-1] = Ri  # Ri is the radius at zero pressure (Sec. 6.2.1)
    return m, g, InflationData(p=p, ri=ri, source=f"synthetic {row['vessel']} {row['sample']}")


def table71_case(row, seed=0, n=12, p_max_mmHg=11.0, rng=None):
    """(material, geometry, lambda_z, A0, data) for a Table 7.1 specimen, with reduced axial force."""
    m = FiberDispersion(c1=float(row["c1_kPa"]) * 1e3, k1=float(row["k1_kPa"]) * 1e3, k2=float(row["k2"]),
                        alpha=math.radians(float(row["alpha_deg"])))
    A0, lz = float(row["A0_mm2"]) * 1e-6, float(row["lambda_z"])
    g = TubeGeometry.from_wall_area(float(row["Ri_mm"]) * 1e-3, A0)
    p = np.linspace(p_max_mmHg, 0.0, n) * MMHG
    s = inflate(m, g, lz, p)
    rng = rng if rng is not None else np.random.default_rng(seed)
    d = InflationData(p=p, ri=s.ri + rng.normal(0, NOISE_R, n), Fz=s.Fz + rng.normal(0, NOISE_F, n),
                      source=f"synthetic UV&WJ {row['specimen']}")
    return m, g, lz, A0, d
