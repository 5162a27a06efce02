"""Lumped ends of the bifurcation, IVC waveform and Fig. 8.8 instants (no DOLFINx needed)."""

import dataclasses

import numpy as np
import pytest

from tests.fetal.circuit_estimate import bramwell_hill
from venosus import lumped
from venosus.lumped import presets
from venosus.lumped import forcing
from venosus.threed import ends, report
from venosus.units import ML_PER_MIN, ML_PER_MMHG, MMHG, MMHG_S_PER_ML
from venosus.threed.coupling import LumpedEnd


def test_3d_ivc_forcing_is_the_1d_forcing_with_the_scenario_options(tmp_path):
    """Eq. 8.22 in 3D honours a waveform file and a raised A wave exactly as the 1D case does."""
    from venosus.fetal.case import FetalCase

    table = tmp_path / "pw.csv"
    table.write_text("t_over_T,PW\n0.0,0.0\n0.25,1.0\n0.5,0.5\n0.75,0.25\n")
    radii = {"IUV": 3.05e-3, "LPV": 1.75e-3, "DV": 1.3e-3}
    areas = {k: np.pi * r**2 for k, r in radii.items()}
    cfg = ends.EndsConfig(PA_IVC_mmHg=2.0, t_ramp=0.2, ivc_waveform=str(table), A_wave_extra_mmHg=1.5)
    e = ends.bifurcation_ends(cfg, radii, areas)
    one_d = FetalCase(PA_IVC_mmHg=2.0, ivc_waveform=str(table), A_wave_extra_mmHg=1.5).ivc_forcing()
    for t in (0.0, 0.05, 0.1075, 0.3, 0.42):
        assert e["DV"].forcing(0.2 + t) == pytest.approx(float(one_d(t)), rel=1e-12)
    # hand value: t/T = 0.125 lies halfway between the nodes 0 and 0.25 (PW 0 and 1, A-wave shape
    # a(0) and a(0.25)) -> P0 + PA/2 + extra (a(0) + a(0.25))/2
    from venosus.lumped.forcing import a_wave

    want = (1.4 + 2.0 * 0.5 + 1.5 * 0.5 * float(a_wave(0.0) + a_wave(0.25))) * MMHG
    assert e["DV"].forcing(0.2 + 0.125 * 0.43) == pytest.approx(want, rel=1e-9)
    assert e["DV"].forcing(0.1) == pytest.approx(0.5 * float(one_d(-0.1)), rel=1e-12)  # ramped


@pytest.mark.parametrize("block, state", [
    (lumped.Windkessel3(R1=1e8, R2=5e8, C=3e-9, p_out=500.0), None),
    (presets.uv_compartment(2e8), lumped.UVCompartmentState(p=600.0, q=1e-6, zc=2e8, q0=1.6e-6)),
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
    assert e["LPV"].block.C == pytest.approx(3.0 * ML_PER_MMHG * ends.RAMP_COMPLIANCE_FACTOR)
    ends.release(e)
    assert e["LPV"].block.C == pytest.approx(3.0 * ML_PER_MMHG)
    assert e["DV"].block.R2 == pytest.approx(0.04 * MMHG_S_PER_ML)
    # Zc = rho c(P) / A with the Table 8.2 tube model: positive and stiffening with pressure
    z = e["DV"].zc
    assert 0 < z(1 * MMHG, areas["DV"]) < z(6 * MMHG, areas["DV"])
    # c(P) against Bramwell-Hill by hand: sqrt(A / (rho dA/dp)), dA/dp by central differences of the
    # inflated Table 8.2 DV tube (c1 374.4 Pa, k1 1128.9 Pa, k2 6.2; D/H = 18 of the outlet, Sec. 8.2.2,
    # lambda_z = 1). 4 mmHg is a node of the 0.25 mmHg table: agreement to the O(dp^2) of the difference.
    for p_mmHg in (1.0, 4.0, 8.0):
        c_bh = bramwell_hill(374.4, 1128.9, 6.2, 9.0, 1.0, p_mmHg * MMHG, 1060.0)
        assert z.wave_speed(p_mmHg * MMHG) == pytest.approx(c_bh, rel=1e-4), p_mmHg
        assert z(p_mmHg * MMHG, areas["DV"]) == pytest.approx(1060.0 * c_bh / areas["DV"], rel=1e-4)
    # and between nodes the linear interpolation of a smooth c(P): second-order small (4.125 mmHg)
    c_mid = bramwell_hill(374.4, 1128.9, 6.2, 9.0, 1.0, 4.125 * MMHG, 1060.0)
    assert z.wave_speed(4.125 * MMHG) == pytest.approx(c_mid, rel=2e-3)
    # forcing: Q0 and the IVC pulsation after the ramp (Eq. 8.22, PA = 1.5 mmHg)
    assert e["IUV"].forcing(1.0) == pytest.approx(96.7 * ML_PER_MIN)
    ts = 0.2 + np.linspace(0, 0.43, 400, endpoint=False)
    p = np.array([e["DV"].forcing(t) for t in ts]) / MMHG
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
