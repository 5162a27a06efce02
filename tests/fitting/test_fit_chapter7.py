"""Chapter 7: omega (Eq. 7.31), round trips on three Table 7.1 specimens with Fz, Alg. 2, population."""

import math

import numpy as np
import pytest

from venosus.errors import InputError
from venosus.fitting.chapter7 import FiberProblem, fit_alg2, fit_direct, polynomial_omega
from venosus.fitting.data import InflationData
from venosus.units import MMHG
from venosus.fitting.population import summarize
from venosus.wall.tube import inflate

from venosus.fitting.synthetic import NOISE_F, NOISE_R, table71_case


def _row(table, spec):
    return next(r for r in table if r["specimen"] == spec)


def test_omega_from_polynomial_fits():
    p = np.linspace(0, 1500, 12)
    rng = np.random.default_rng(0)
    ri = 1e-3 * (1.2 + 0.3 * np.tanh(p / 400)) + rng.normal(0, 2e-6, p.size)
    Fz = 1e-2 * (1 - p / 1500) + rng.normal(0, 3e-4, p.size)
    d = InflationData(p=p, ri=ri, Fz=Fz)
    w, er2, ef2 = polynomial_omega(d)
    assert w == pytest.approx(ef2 / (er2 + ef2)) and 0.5 < w < 1.0  # force is the noisier signal
    with pytest.raises(InputError, match="at least 6"):
        polynomial_omega(InflationData(p=p[:5], ri=ri[:5], Fz=Fz[:5]))


def test_jacobian_matches_finite_differences(table71):
    m, g, lz, A0, d = table71_case(_row(table71, "3"))
    prob = FiberProblem(d, lz, A0=A0)
    z = np.array([300.0, 1500.0, 10.0, math.radians(12.0), 3.2e-3])
    J = prob.jacobian(z)
    for k in range(z.size):
        h = 1e-6 * abs(z[k])
        zp, zm = z.copy(), z.copy()
        zp[k] += h
        zm[k] -= h
        fd = (prob.residual(zp) - prob.residual(zm)) / (2 * h)
        assert np.allclose(J[:, k], fd, rtol=1e-4, atol=1e-6 * np.max(np.abs(J[:, k])))


@pytest.mark.parametrize("spec", ["1", "3", pytest.param("8", marks=pytest.mark.slow)])
def test_round_trip_table_7_1_specimen(table71, spec):
    m, g, lz, A0, d = table71_case(_row(table71, spec), seed=int(spec))
    fit = fit_direct(d, lz, A0=A0, n_starts=3)
    assert fit.converged and fit.params["alpha_deg"] >= 0.0
    assert abs(fit.geometry.wall_area - A0) < 1e-12 * A0  # Eq. 7.32 constraint
    p = np.linspace(0, 11, 23) * MMHG
    s_fit, s_true = inflate(fit.material, fit.geometry, lz, p), inflate(m, g, lz, p)
    assert np.max(np.abs(s_fit.ri - s_true.ri)) < 3 * NOISE_R
    dF = (s_fit.Fz - s_fit.Fz.mean()) - (s_true.Fz - s_true.Fz.mean())
    assert np.max(np.abs(dF)) < 2 * NOISE_F
    # the fit is at least as good as the generating parameters on the noisy data
    prob = FiberProblem(d, lz, A0=A0)
    z_true = [m.c1, m.k1, m.k2, m.alpha, g.Ri]
    assert fit.objective <= prob.errors(z_true)[2] * (1 + 1e-9)
    assert 0.05 < fit.info["eps_r"] ** 2 / max(prob.errors(z_true)[0], 1e-300) < 20


@pytest.mark.slow
def test_alg2_reaches_a_fit_no_better_than_direct(table71):
    m, g, lz, A0, d = table71_case(_row(table71, "3"), seed=3)
    a2 = fit_alg2(d, lz, A0)
    direct = fit_direct(d, lz, A0=A0, n_starts=3)
    assert a2.converged and a2.info["loops"] >= 2
    assert direct.objective <= a2.objective * (1 + 1e-6)
    assert abs(a2.geometry.wall_area - A0) < 1e-9 * A0


def test_fewer_points_than_parameters():
    d = InflationData(p=[0.0, 500.0, 1000.0, 1500.0], ri=[1e-3, 1.2e-3, 1.3e-3, 1.35e-3])
    with pytest.raises(InputError, match="4 data points for 5 parameters"):
        fit_direct(d, 1.1, A0=2e-5)


def test_population_summary_reproduces_table_7_1(table71):
    rows = [r for r in table71 if r["specimen"] not in ("mean", "std")]
    names = ("lambda_z", "A0_mm2", "Ri_mm", "c1_kPa", "k1_kPa", "k2", "alpha_deg")
    s = summarize(rows, names, ddof=0)  # Table 7.1 uses the population formula
    for k in names:
        assert s.mean[k] == pytest.approx(float(_row(table71, "mean")[k]), rel=1e-2, abs=0.006)
        assert s.std[k] == pytest.approx(float(_row(table71, "std")[k]), rel=1e-2, abs=0.006)


def test_radius_only_data_with_fixed_geometry_recovers_parameters(table71):
    """Without an Fz column omega = 1 (radius only); exact data with the true geometry."""
    m, g, lz, A0, d = table71_case(_row(table71, "3"))
    s = inflate(m, g, lz, d.p)
    fit = fit_direct(InflationData(p=d.p, ri=s.ri), lz, geometry=g, n_starts=2)
    assert fit.info["omega"] == 1.0 and fit.info["eps_r"] < 1e-9
    for k, v in (("c1", m.c1), ("k1", m.k1), ("k2", m.k2), ("alpha_deg", math.degrees(m.alpha))):
        assert fit.params[k] == pytest.approx(v, rel=1e-5)
