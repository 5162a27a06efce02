"""UV compartment (Eqs. 8.15, 8.24), characteristic impedance (Eqs. 8.16, 9.19), Table 8.3 presets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tests.conftest import read_table

from venosus.errors import InputError
from venosus.lumped import (Resistance, UVCompartment, characteristic_impedance,
                            characteristic_impedance_from_compliance, dp_dq, simulate, step)
from venosus.lumped import presets
from venosus.thesis import INPUTS
from venosus.units import ML_PER_MIN, ML_PER_MMHG, MMHG, MMHG_S_PER_ML

UV = presets.uv_compartment(zc=4e6)


def test_uv_compartment_thesis_values_in_si():
    assert UV.C == pytest.approx(0.3e-6 / 133.322387415)
    assert UV.Q0 == pytest.approx(96.7e-6 / 60)            # Eq. 8.21
    assert INPUTS.Q0_ml_min == pytest.approx(205.2 - 108.5)


def test_uv_steady_when_outflow_equals_inflow():
    s = UV.state_at(p=700.0)  # q = Q0
    res = simulate(UV, s, np.full(500, UV.Q0), 5e-3)
    assert np.allclose(res.p, 700.0, rtol=0, atol=1e-9)


def test_uv_mass_balance_linear_ramp():
    """Net inflow Q0 - q constant: pressure rises by (Q0 - q) t / C (both schemes exact)."""
    q = 0.8 * UV.Q0
    for m in ("backward_euler", "trapezoidal"):
        s = UV.state_at(p=500.0, q=q)
        res = simulate(UV, s, np.full(86, q), 5e-3, method=m)
        assert res.p[-1] == pytest.approx(500.0 + (UV.Q0 - q) * 0.43 / UV.C, rel=1e-12)
    assert dp_dq(UV, UV.state_at(p=0.0), 5e-3) == pytest.approx(-UV.Zc - 5e-3 / UV.C)


def test_uv_backward_euler_is_eq_8_24_with_varying_zc():
    rng = np.random.default_rng(2)
    s = UV.state_at(p=600.0)
    for _ in range(20):
        zc, q, q0, dt = 4e6 * (1 + rng.random()), UV.Q0 * (0.5 + rng.random()), UV.Q0 * rng.random(), 5e-3
        params = dataclasses.replace(UV, Zc=zc)
        ref = s.p - zc * (q - s.q) - q * (zc - s.zc) + (q0 - q) / UV.C * dt  # Eq. 8.24 as printed
        p, s_new = step(params, s, q, dt, q0_new=q0)
        assert p == pytest.approx(ref, rel=1e-13)
        assert s_new.zc == zc and s_new.q0 == q0
        s = s_new


def test_characteristic_impedance_closed_form():
    A = np.pi * (1.6e-3) ** 2 / 4
    assert characteristic_impedance(1060.0, 1.2, A) == pytest.approx(1060 * 1.2 / A)
    z = characteristic_impedance(1060.0, np.array([1.0, 2.0]), A)
    assert z.shape == (2,) and z[1] == pytest.approx(2 * z[0])
    # Eq. 9.19: rho c / A = 1 / (C' c) when c^2 = A / (rho C'); by hand: A = 2.0106e-6 m^2,
    # C' = 1e-10 m^2/Pa -> c = sqrt(2.0106e-6 / 1.06e-7) = 4.3552 m/s, 1 / (C' c) = 2.2961e9 Pa s/m^3
    Cp = 1e-10
    c = np.sqrt(A / (1060.0 * Cp))
    assert c == pytest.approx(4.3552, rel=1e-4)
    assert characteristic_impedance_from_compliance(Cp, c) == pytest.approx(2.2961e9, rel=1e-4)
    assert characteristic_impedance(1060.0, c, A) == pytest.approx(2.2961e9, rel=1e-4)


@pytest.mark.parametrize("args", [(0.0, 1.0, 1e-6), (1060.0, -1.0, 1e-6), (1060.0, 1.0, 0.0),
                                  (1060.0, float("nan"), 1e-6)])
def test_characteristic_impedance_rejects_bad_input(args):
    with pytest.raises(InputError):
        characteristic_impedance(*args)


def test_resistance_closed_form():
    r = Resistance(R=5e7, p_out=300.0)
    s = r.steady_state(0.0)
    p, s2 = step(r, s, 2e-6, 1e-3, p_out_new=350.0)
    assert p == pytest.approx(350.0 + 5e7 * 2e-6) and s2.p_out == 350.0
    assert dp_dq(r, s, 1e-3) == 5e7
    with pytest.raises(InputError):
        Resistance(R=-1.0)


def test_presets_match_table_8_3_csv():
    rows = {r["name"]: float(r["value"]) for r in read_table("table_8_1_to_8_3_dv_model_inputs.csv")}
    ivc, her = presets.ivc_windkessel(zc=1e7), presets.her_windkessel(zc=1e7)
    assert ivc.R2 == pytest.approx(rows["Rc_IVC"] * MMHG_S_PER_ML)
    assert ivc.C == pytest.approx(rows["C_IVC"] * ML_PER_MMHG)
    assert her.R2 == pytest.approx(rows["Rc_HeR"] * MMHG_S_PER_ML)
    assert her.C == pytest.approx(rows["C_HeR"] * ML_PER_MMHG)
    assert UV.C == pytest.approx(rows["C_UV"] * ML_PER_MMHG)
    assert ivc.p_out == pytest.approx(rows["P0_IVC"] * MMHG)
    assert her.p_out == pytest.approx(rows["P0_HeR"] * MMHG)
    assert UV.Q0 == pytest.approx(rows["Q0_UV_star"] * ML_PER_MIN)
    # time constants: IVC 0.016 s, HeR 0.48 s (mmHg s/ml x ml/mmHg = s)
    assert ivc.time_constant == pytest.approx(0.016) and her.time_constant == pytest.approx(0.48)
