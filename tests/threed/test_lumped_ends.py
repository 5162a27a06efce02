"""Lumped ends of the bifurcation, IVC waveform and Fig. 8.8 instants (no DOLFINx needed)."""

import dataclasses

import numpy as np
import pytest

from venosus import lumped
from venosus.lumped import thesis
from venosus.threed import ends, ivc, report
from venosus.threed.coupling import LumpedEnd


def test_ivc_waveform_normalisation_and_features():
    t = np.linspace(0, ivc.PERIOD, 2001)
    p = ivc.pw(t)
    assert p.min() == pytest.approx(0.0, abs=1e-3) and p.max() == pytest.approx(1.0, abs=1e-3)
    from venosus.fetal.outputs import ivc_signal  # the 1D fetal model's forcing is the same
    from venosus.fetal.case import FetalCase

    c = FetalCase()
    one_d = ivc_signal(c)(t) / thesis.MMHG
    assert np.allclose(one_d, c.P0_IVC_mmHg + c.PA_IVC_mmHg * p, atol=1e-9)
    assert p[0] == pytest.approx(p[-1])  # periodic
    phase = t / ivc.PERIOD
    # the deepest nadir at S (x descent), the highest peak at A (atrial contraction)
    assert abs(phase[np.argmin(p)] - ivc.FEATURES["S"][0]) < 0.05
    assert abs(phase[np.argmax(p)] - ivc.FEATURES["A"][0]) < 0.05
    assert ivc.ramp(0.0, 0.2) == 0.0 and ivc.ramp(0.1, 0.2) == pytest.approx(0.5) and ivc.ramp(1.0, 0.2) == 1.0


@pytest.mark.parametrize("block, state", [
    (lumped.Windkessel3(R1=1e8, R2=5e8, C=3e-9, p_out=500.0), None),
    (thesis.uv_compartment(2e8), lumped.UVCompartmentState(p=600.0, q=1e-6, zc=2e8, q0=1.6e-6)),
])
def test_coefficients_are_exactly_the_lumped_step(block, state):
    state = state or block.steady_state(1e-6)
    end = LumpedEnd(block, state, zc=lambda P, A: 1e8 + 1e5 * P)
    a, b = end.coefficients(0.01, 5e-3, P3=600.0, A=1e-5)
    for q_out in (-2e-6, 0.0, 1.3e-6):
        assert a + b * q_out == pytest.approx(end.pressure(q_out, 0.01, 5e-3, 600.0, 1e-5), rel=1e-12)
    assert b > 0  # more outflow, higher face pressure, for the inlet compartment too


def test_bifurcation_ends_presets_impedance_and_ramp():
    radii = {"IUV": 3.05e-3, "LPV": 1.75e-3, "DV": 1.3e-3}
    areas = {k: np.pi * r**2 for k, r in radii.items()}
    e = ends.bifurcation_ends(ends.EndsConfig(PA_IVC_mmHg=1.5, t_ramp=0.2), radii, areas)
    # Table 8.3 compliances are scaled down during the quasi-static ramp, restored by release()
    assert e["LPV"].block.C == pytest.approx(3.0 * thesis.ML_PER_MMHG * ends.RAMP_COMPLIANCE_FACTOR)
    ends.release(e)
    assert e["LPV"].block.C == pytest.approx(3.0 * thesis.ML_PER_MMHG)
    assert e["DV"].block.R2 == pytest.approx(0.04 * thesis.MMHG_S_PER_ML)
    # Zc = rho c(P) / A with the Table 8.2 tube model: positive and stiffening with pressure
    z = e["DV"].zc
    assert 0 < z(1 * thesis.MMHG, areas["DV"]) < z(6 * thesis.MMHG, areas["DV"])
    c = z.wave_speed(4 * thesis.MMHG)
    assert 0.5 < c < 10.0
    # forcing: Q0 and the IVC pulsation after the ramp (Eq. 8.22, PA = 1.5 mmHg)
    assert e["IUV"].forcing(1.0) == pytest.approx(96.7 * thesis.ML_PER_MIN)
    ts = 0.2 + np.linspace(0, ivc.PERIOD, 400, endpoint=False)
    p = np.array([e["DV"].forcing(t) for t in ts]) / thesis.MMHG
    # PW in [0, 1]: P0 = 1.4 mmHg is the minimum, PA = 1.5 mmHg the peak-to-peak amplitude
    assert p.min() == pytest.approx(1.4, abs=1e-2) and p.max() - p.min() == pytest.approx(1.5, abs=0.01)
    const = ends.bifurcation_ends(dataclasses.replace(ends.EndsConfig(), wave_speed_m_s=2.0), radii, areas)
    assert const["IUV"].zc(0.0, areas["IUV"]) == pytest.approx(1060 * 2.0 / areas["IUV"])


def test_instants_of_a_double_humped_trace():
    t = np.linspace(0, 0.43, 87)
    ph = t / 0.43
    v = 0.6 + 0.2 * np.exp(-((ph - 0.3) / 0.08) ** 2) + 0.12 * np.exp(-((ph - 0.62) / 0.08) ** 2) \
        - 0.3 * np.exp(-((ph - 0.9) / 0.05) ** 2)
    inst = report.instants(t, v)
    assert inst["t1"] / 0.43 == pytest.approx(0.9, abs=0.02)   # A nadir
    assert inst["t2"] / 0.43 == pytest.approx(0.3, abs=0.02)   # S peak
    assert inst["t4"] / 0.43 == pytest.approx(0.62, abs=0.02)  # D peak
    assert 0.3 < inst["t3"] / 0.43 < 0.62                      # ES nadir between
