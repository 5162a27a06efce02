"""The fetal venous-return model: inputs from the thesis tables, physics checks, scenarios."""

import csv
from pathlib import Path

import numpy as np
import pytest

from venosus.errors import InputError
from venosus.fetal.case import FetalCase
from venosus.fetal.gestation import scale_case
from venosus.fetal.outputs import last_cycle, thesis_reference
from venosus.fetal.run import run_case
from venosus.fetal.scenarios import builtin_names, load_scenario, scenario_case

TABLES = Path(__file__).resolve().parents[2].parent / "shared" / "spec" / "tables"


@pytest.fixture(scope="module")
def reference():
    return run_case(FetalCase())


@pytest.fixture(scope="module")
def raised_a():
    return run_case(load_scenario("raised_end_diastolic_pressure"))


def test_reference_inputs_match_the_thesis_tables():
    path = TABLES / "table_8_1_to_8_3_dv_model_inputs.csv"
    if not path.exists():
        pytest.skip("spec tables not present")
    rows = {r["name"]: float(r["value"]) for r in csv.DictReader(
        (ln for ln in path.read_text().splitlines() if not ln.startswith("#")))}
    c = FetalCase()
    pairs = {"L0_LPV": c.L_LPV_mm, "L0_DV": c.L_DV_mm, "L0_IUV": c.L_IUV_mm, "D_over_H_LPV": c.DH_LPV,
             "D_over_H_DV_isthmus": c.DH_DVin, "D_over_H_DV_outlet": c.DH_DVout, "D_over_H_IUV": c.DH_IUV,
             "c1_LPV_IUV": c.c1_IUV_Pa, "k1_LPV_IUV": c.k1_IUV_Pa, "k2_LPV_IUV": c.k2_IUV,
             "c1_DV": c.c1_DV_Pa, "k1_DV": c.k1_DV_Pa, "k2_DV": c.k2_DV, "density": c.density_kg_m3,
             "viscosity": c.viscosity_cP, "C_UV": c.C_UV_ml_mmHg, "Rc_IVC": c.Rc_IVC_mmHg_s_ml,
             "C_IVC": c.C_IVC_ml_mmHg, "Rc_HeR": c.Rc_HeR_mmHg_s_ml, "C_HeR": c.C_HeR_ml_mmHg,
             "Q_UV_placenta": c.Q_UV_ml_min, "Q0_UV_star": c.Q0_ml_min, "P0_HeR": c.P0_HeR_mmHg,
             "P0_IVC": c.P0_IVC_mmHg, "cardiac_period": c.period_s, "dL_DV": c.dL_DV_mm,
             "dL_LPV": c.dL_LPV_mm, "dL_IUV": c.dL_IUV_mm}
    for name, value in pairs.items():
        assert value == pytest.approx(rows[name], rel=1e-9), name
    t84 = [r for r in csv.DictReader(ln for ln in (TABLES / "table_8_4_parametric_study.csv").read_text()
                                      .splitlines() if not ln.startswith("#")) if r["case"] == "2"][0]
    for col, value in (("D_DVin_mm", c.D_DVin_mm), ("D_DVout_mm", c.D_DVout_mm), ("D_IUV_mm", c.D_IUV_mm),
                       ("D_LPV_mm", c.D_LPV_mm), ("PA_IVC_mmHg", c.PA_IVC_mmHg), ("h_DVin", c.h_DVin),
                       ("h_IUV", c.h_IUV)):
        assert value == pytest.approx(float(t84[col])), col


def test_reference_case_is_periodic_and_conserves_mass(reference):
    o, r = reference.outputs, reference.result
    assert o["periodic"] and r.summary["converged"]
    assert abs(r.summary["mass_error_relative"]) < 1e-10
    # cycle-mean flows balance at the junction and equal the inflow (Eq. 8.21)
    assert o["Q_IUV_ml_min"] == pytest.approx(FetalCase().Q0_ml_min, rel=1e-3)
    assert o["Q_DVin_ml_min"] + o["Q_LPV_ml_min"] == pytest.approx(o["Q_IUV_ml_min"], rel=1e-3)
    assert o["Q_DVin_ml_min"] == pytest.approx(o["Q_DVout_ml_min"], rel=1e-3)
    # calibrated geometry: the cycle-mean diameters are the Table 8.4 ones
    assert o["D_IUV_mm"] == pytest.approx(6.1, rel=0.01)
    assert o["D_DVout_mm"] == pytest.approx(2.6, rel=0.01)
    assert reference.calibration[-1]["max_diameter_error"] < 5e-3


def test_reference_dv_waveform_has_s_d_a(reference):
    f = reference.features
    assert f["S_cm_s"] > f["D_cm_s"] > f["A_cm_s"] > 0
    T = FetalCase().period_s
    assert f["t_S_s"] < f["t_D_s"] < f["t_A_s"] <= f["t_S_s"] + T


def test_raised_end_diastolic_pressure_deepens_the_a_wave(reference, raised_a):
    assert raised_a.features["A_cm_s"] < reference.features["A_cm_s"] - 5.0
    assert raised_a.outputs["PIV_DVin"] > reference.outputs["PIV_DVin"]


def test_reference_outputs_are_physiological(reference):
    o = reference.outputs
    assert 0.3 < o["Qsplit_DV_IUV"] < 0.7             # thesis 0.56
    assert 30 < o["Vmax_DVin_cm_s"] < 90              # thesis 65; Sec. 2.1.4: 60-85 cm/s
    assert 0.2 < o["PIV_DVin"] < 1.2                  # thesis 0.52
    assert 2.0 < o["portocaval_gradient_mmHg"] < 6.0
    assert 4.0 < o["p_UV_mmHg"] < 9.0                 # Sec. 2.1.2: 6.5 mmHg at term
    assert o["Vmax_DVin_cm_s"] > 3 * o["Vmax_IUV_cm_s"]


def test_ivc_pulsation_raises_piv():
    piv = [run_case(load_scenario(n)).outputs["PIV_DVin"] for n in ("case1", "case3")]
    assert piv[0] < piv[1]


def test_gestational_scaling_reproduces_36_weeks_and_trends():
    ref = FetalCase()
    same = scale_case(ref, 36.0)
    for name in ("L_DV_mm", "D_DVin_mm", "D_DVout_mm", "Q_UV_ml_min", "Q_HeL_ml_min", "C_UV_ml_mmHg"):
        assert getattr(same, name) == pytest.approx(getattr(ref, name), rel=1e-12)
    young = scale_case(ref, 20.0)
    assert young.L_DV_mm < ref.L_DV_mm and young.D_DVin_mm < ref.D_DVin_mm
    assert young.Q_UV_ml_min < ref.Q_UV_ml_min
    # the flow reaching the DV/LPV junction is a larger share of Q_UV at mid gestation (Sec. 2.1.3)
    assert young.Q0_ml_min / young.Q_UV_ml_min > ref.Q0_ml_min / ref.Q_UV_ml_min
    with pytest.raises(InputError, match="outside the scaled range"):
        scale_case(ref, 12.0)


def test_builtin_scenarios_load():
    names = builtin_names()
    for required in ("case1", "case2", "case3", "case6", "hypoxia_dv_dilatation", "raised_liver_resistance",
                     "raised_end_diastolic_pressure", "reversed_a_wave", "ga20", "ga40"):
        assert required in names
    assert load_scenario("case6").D_DVout_mm == 1.6
    assert load_scenario("hypoxia_dv_dilatation").D_DVin_mm == pytest.approx(1.6 * 1.6)


def test_scenario_errors_name_the_parameter(tmp_path):
    with pytest.raises(InputError, match=r"parameters.D_DVout: unknown parameter \(did you mean 'D_DVout_mm'"):
        scenario_case({"parameters": {"D_DVout": 2.0}}, "s.yaml")
    with pytest.raises(InputError, match=r"parameters: D_DVin_mm.*expected > 0"):
        scenario_case({"parameters": {"D_DVin_mm": -1.0}}, "s.yaml")
    with pytest.raises(InputError, match=r"unknown key 'paramters'"):
        scenario_case({"paramters": {}}, "s.yaml")
    with pytest.raises(InputError, match="no such file or built-in scenario"):
        load_scenario("no_such_scenario")


def test_last_cycle_is_one_open_period(reference):
    t, c = last_cycle(reference.result.t, {"p": reference.result.probes["IUV"]["p"]}, 0.43)
    assert t[-1] - t[0] < 0.43 and t[-1] - t[0] > 0.43 - 2e-3


def test_cord_model_delivers_the_same_junction_flow():
    """uv_model: cord — a 1D umbilical vein with the UV&WJ wall and the left-lobe sink."""
    r = run_case(FetalCase(uv_model="cord"))
    o = r.outputs
    assert o["periodic"]
    t, c = last_cycle(r.result.t, {"q": r.result.probes["cord_in"]["q"]}, 0.43)
    assert np.mean(c["q"]) * 60e6 == pytest.approx(205.2, rel=1e-6)
    assert o["Q_IUV_ml_min"] == pytest.approx(96.7, rel=2e-3)
    assert r.features["S_cm_s"] > r.features["D_cm_s"] > r.features["A_cm_s"]


def _spec_table_8_4():
    path = TABLES / "table_8_4_parametric_study.csv"
    if not path.exists():
        pytest.skip("spec tables not present")
    return list(csv.DictReader(ln for ln in path.read_text().splitlines() if not ln.startswith("#")))


def test_thesis_reference_of_case_6_is_the_csv_row():
    row = [r for r in _spec_table_8_4() if r["case"] == "6" and r["model"] == "FSI"][0]
    ref = thesis_reference(load_scenario("case6"))
    assert ref == thesis_reference(FetalCase(thesis_case=6)) == thesis_reference(6)
    assert set(ref) == {"Qsplit_DV_IUV", "Vmax_DVin_cm_s", "Vmax_DVout_cm_s", "Vmean_DVin_cm_s",
                        "Vmean_DVout_cm_s", "PIV_DVin", "PIV_DVout", "DPI_DVin", "DPI_DVout", "h_DVin", "h_IUV"}
    for key, value in ref.items():
        assert value == float(row[key]), key
    # Q_DV/Q_UV = 54.2/205.2 comes from Haugen's flows (Sec. 8.2.2), reported for case 2 only
    assert thesis_reference(2)["Q_DV_over_Q_UV"] == pytest.approx(54.2 / 205.2)
    assert thesis_reference(2) == thesis_reference(FetalCase())
    assert thesis_reference(FetalCase(thesis_case=0)) == {}
    cfd = thesis_reference(6, model="CFD")
    assert cfd["Qsplit_DV_IUV"] == 0.32 and "DPI_DVin" not in cfd  # the CFD rows have no DPI


def test_thesis_case_of_the_scenarios_and_its_range():
    expected = {"reference": 2, "case1": 1, "case2": 2, "case3": 3, "case6": 6, "ga36": 2, "ga20": 0, "ga40": 0,
                "hypoxia_dv_dilatation": 0, "raised_liver_resistance": 0, "raised_end_diastolic_pressure": 0,
                "reversed_a_wave": 0}
    for name, n in expected.items():
        assert load_scenario(name).thesis_case == n, name
    assert FetalCase().thesis_case == 2
    assert scenario_case({"parameters": {"thesis_case": 9}}, "s.yaml").thesis_case == 9
    assert scenario_case({"parameters": {"thesis_case": 0}}, "s.yaml").thesis_case == 0
    for bad in (12, -1, 2.5, True, "6"):
        with pytest.raises(InputError, match=r"s.yaml: parameters: thesis_case: expected an integer 0\.\.9"):
            scenario_case({"parameters": {"thesis_case": bad}}, "s.yaml")


def test_reference_row_regression(reference):
    """Pins the reference-case outputs quoted in docs/fetal.md (within 2 %)."""
    o = reference.outputs
    expected = {"Qsplit_DV_IUV": 0.415, "Vmax_DVin_cm_s": 48.1, "PIV_DVin": 0.662, "p_UV_mmHg": 6.62,
                "D_DVin_mm": 1.60, "D_LPV_mm": 3.5, "D_IUV_mm": 6.1}
    for key, value in expected.items():
        assert o[key] == pytest.approx(value, rel=0.02), key


def test_case_limits_for_periodicity_and_profiles():
    from venosus.fetal.case import check_case

    with pytest.raises(InputError, match=r"max_cycles: expected an integer >= 2"):
        check_case(FetalCase(max_cycles=1), "s.yaml")
    with pytest.raises(InputError, match=r"h_IUV.*expected < 1"):
        check_case(FetalCase(h_IUV=1.0), "s.yaml")
