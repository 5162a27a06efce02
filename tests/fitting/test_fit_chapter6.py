"""Chapter 6: round trips on every Table 6.1 sample, Alg. 1, bounds, identifiability, population."""

import numpy as np
import pytest

from venosus.errors import InputError
from venosus.fitting.chapter6 import fit_alg1, fit_direct
from venosus.fitting.data import InflationData
from venosus.units import MMHG
from venosus.fitting.population import summarize
from venosus.wall.tube import inflate, tube_state

from venosus.fitting.synthetic import NOISE_R, table61_case


def _samples(table):
    return [r for r in table if r["sample"] not in ("mean", "std")]


def test_round_trip_every_table_6_1_sample(table61):
    for k, row in enumerate(_samples(table61)):
        m, g, d = table61_case(row, seed=k)
        fit = fit_direct(d, g)
        assert fit.converged and fit.params["a1"] >= 100.0
        # refitted curve against the generating one, at the data pressures (radius) ...
        p = d.p[d.p > 0]
        dr = inflate(fit.material, g, 1.0, p).ri - inflate(m, g, 1.0, p).ri
        assert np.max(np.abs(dr)) < 4 * NOISE_R, row
        # ... and in pressure at the true radii of the compliant half of the curve
        ri = inflate(m, g, 1.0, np.linspace(0, 6, 13) * MMHG).ri
        dp = tube_state(fit.material, g, 1.0, ri).p - tube_state(m, g, 1.0, ri).p
        assert np.max(np.abs(dp)) < 0.5 * MMHG, row
        # the residual is about the noise, not the model error
        assert fit.rms_pressure_Pa < 1.0 * MMHG


def test_alg1_reproduces_and_log_mean_equals_direct_fit(table61):
    row = _samples(table61)[0]
    m, g, d = table61_case(row, seed=3)
    direct = fit_direct(d, g)
    a1 = fit_alg1(d, g)  # Eqs. 6.6-6.7 as printed
    a1log = fit_alg1(d, g, mean="log", eps=1e-10)
    assert a1.iterations <= 6 and a1.info["rhat_changes_m"][-1] < 1e-5
    p = np.linspace(1, 12, 12) * MMHG
    r_direct = inflate(direct.material, g, 1.0, p).ri
    assert np.max(np.abs(inflate(a1.material, g, 1.0, p).ri - r_direct)) < 0.01e-3
    # with the average that makes Eq. 6.20 exact the fixed point is the direct fit
    for key in ("a1", "a2", "a3"):
        assert a1log.params[key] == pytest.approx(direct.params[key], rel=2e-3)
    assert a1log.rms_pressure_Pa <= a1.rms_pressure_Pa * 1.0001


def test_lower_bound_and_identifiability_warning(table61):
    """DV samples 2 and 3 end at a1 = 100 Pa in the thesis; the fit says a1 is not determined."""
    row = next(r for r in table61 if r["vessel"] == "DV" and r["sample"] == "2")
    m, g, d = table61_case(row, seed=5)
    fit = fit_direct(d, g, n_boot=30, seed=1)
    u = {p.name: p for p in fit.uncertainty.params}
    assert not u["a1"].determined
    assert any("a1" in w and "not determined" in w for w in fit.uncertainty.warnings)
    assert u["a3"].ci_low < fit.params["a3"] < u["a3"].ci_high
    assert fit.uncertainty.n_boot >= 25
    boot = fit.info["bootstrap"]  # the bookkeeping of the resamples is reported, not hidden
    assert boot["requested"] == 30 and boot["used"] == fit.uncertainty.n_boot
    assert boot["used"] + boot["failed"] + boot["skipped_degenerate"] == 30


def test_well_determined_sample_has_no_a1_warning(table61):
    row = next(r for r in table61 if r["vessel"] == "IUV" and r["sample"] == "1")
    m, g, d = table61_case(row, seed=6)
    fit = fit_direct(d, g)
    u = {p.name: p for p in fit.uncertainty.params}
    assert u["a1"].determined and u["a1"].std < 0.2 * fit.params["a1"]


def test_fewer_points_than_parameters(table61):
    m, g, d = table61_case(_samples(table61)[0])
    with pytest.raises(InputError, match="2 data points for 3 parameters"):
        fit_direct(InflationData(p=d.p[-2:], ri=d.ri[-2:], source="two.csv"), g)


def test_population_summary_reproduces_table_6_1(table61):
    """Table 6.1 mixes estimators: IUV a1-a3 use ddof = 0, IUV Ri and all DV columns ddof = 1."""
    cases = {("IUV", 0): ("a1_Pa", "a2_Pa", "a3"), ("IUV", 1): ("Ri_mm",),
             ("DV", 1): ("Ri_mm", "a1_Pa", "a2_Pa", "a3")}
    for (vessel, ddof), names in cases.items():
        rows = [r for r in table61 if r["vessel"] == vessel]
        s = summarize([r for r in rows if r["sample"] not in ("mean", "std")], names, ddof=ddof)
        mean = next(r for r in rows if r["sample"] == "mean")
        std = next(r for r in rows if r["sample"] == "std")
        for k in s.names:
            assert s.mean[k] == pytest.approx(float(mean[k]), abs=0.02, rel=2e-3)
            assert s.std[k] == pytest.approx(float(std[k]), abs=0.02, rel=2e-3)
        other = summarize([r for r in rows if r["sample"] not in ("mean", "std")], names, ddof=1 - ddof)
        assert all(abs(other.std[k] - float(std[k])) > 0.01 * float(std[k]) for k in names)
