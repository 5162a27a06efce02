"""Compliance, Bramwell-Hill wave speed, exponential law (Eq. 7.3), tabulated law for the 1D solver."""

import math

import numpy as np
import pytest

from venosus.wall.materials import FiberDispersion, IsoExp
from venosus.units import MMHG
from venosus.wall.pressure_area import fit_exponential_law, pressure_area, tabulated_law
from venosus.wall.tube import TubeGeometry, inflate


def _specimen(row):
    m = FiberDispersion(c1=float(row["c1_kPa"]) * 1e3, k1=float(row["k1_kPa"]) * 1e3, k2=float(row["k2"]),
                        alpha=math.radians(float(row["alpha_deg"])))
    g = TubeGeometry.from_wall_area(float(row["Ri_mm"]) * 1e-3, float(row["A0_mm2"]) * 1e-6)
    return m, g, float(row["lambda_z"])


def test_compliance_is_dA_dp():
    m, g = IsoExp(a1=1320.5, a2=702.1, a3=5.55), TubeGeometry.from_ratio(1.82e-3, 7.0)
    p = np.array([200.0, 600.0, 1200.0])
    pa = pressure_area(m, g, 1.0, p)
    h = 1e-3
    A = lambda q: np.pi * inflate(m, g, 1.0, q).ri ** 2
    C_fd = (A(p + h) - A(p - h)) / (2 * h)
    assert np.allclose(pa.C, C_fd, rtol=1e-6)
    # Bramwell-Hill (Eq. 7.2) from the finite-difference compliance and area, not the code's own C
    assert np.allclose(pa.c, np.sqrt(A(p) / (1060.0 * C_fd)), rtol=1e-6)


def test_wave_speed_rises_with_pressure_table_7_1_mean(table71):
    """Fig. 7.7: mean parameters of Table 7.1 at lambda_z = 1."""
    m, g, _ = _specimen(next(r for r in table71 if r["specimen"] == "mean"))
    p = np.linspace(0, 12, 25) * MMHG
    c = pressure_area(m, g, 1.0, p).c
    assert np.all(np.diff(c) > 0)
    assert 0.3 < c[0] < c[-1] < 20.0


def test_exponential_law_fit_recovers_b():
    As, b = 2e-5, 6.3
    A = As * np.linspace(0.6, 1.3, 20)
    p = 5 * MMHG * np.exp(b * (A / As - 1))
    law = fit_exponential_law(p, A)
    assert law.converged and law.b == pytest.approx(b, rel=1e-8) and law.As == pytest.approx(As, rel=1e-8)
    assert np.allclose(law.pressure(A), p) and np.allclose(law.area(p), A)


def test_b_for_every_table_7_1_specimen(table71):
    """Model p-ri curve of each specimen (its lambda_z, 0..11 mmHg) and b of Eq. 7.3 fitted to it."""
    b = []
    for row in table71:
        if row["specimen"] in ("mean", "std"):
            continue
        m, g, lz = _specimen(row)
        p = np.linspace(0, 11, 23) * MMHG
        pa = pressure_area(m, g, lz, p)
        law = fit_exponential_law(p, pa.A)
        assert law.converged and law.b > 0
        assert law.rms_Pa < 1.0 * MMHG  # the exponential law describes the model curve (to < 1 mmHg rms)
        b.append(law.b)
    b = np.array(b)
    assert b.size == 9
    # thesis: b = 8.55 +/- 4.22; docs/wall.md reports the measured 8.97 +/- 2.68
    assert abs(b.mean() - 8.55) < 1.0 and 1.5 < b.std(ddof=1) < 4.22


def test_tabulated_law_consistent_compliance():
    m, g = IsoExp(a1=1320.5, a2=702.1, a3=5.55), TubeGeometry.from_ratio(1.82e-3, 7.0)
    law = tabulated_law(m, g, 1.0, (0.0, 2000.0), n=65)
    assert law.pressure[0] == 0.0 and law.pressure[-1] == 2000.0
    assert np.all(np.diff(law.area) > 0) and np.all(np.diff(law.pressure) > 0)
    from scipy.interpolate import PchipInterpolator
    slope = PchipInterpolator(law.pressure, law.area).derivative()(law.pressure)
    assert np.allclose(slope[1:-1], law.compliance[1:-1], rtol=0.03)
    assert "IsoExp" in law.source
