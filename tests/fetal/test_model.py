"""The fetal venous-return model: inputs from the thesis tables, physics checks, scenarios."""

import numpy as np
import pytest

from tests.conftest import read_table
from tests.fetal.circuit_estimate import estimate
from venosus.errors import InputError
from venosus.fetal.case import FetalCase
from venosus.fetal.ends import UNCALIBRATED
from venosus.fetal.gestation import scale_case
from venosus.fetal.network import tube_law, vessel_specs
from venosus.fetal.outputs import last_cycle, thesis_reference
from venosus.fetal.run import run_case
from venosus.fetal.scenarios import builtin_names, load_scenario, scenario_case



@pytest.fixture(scope="module")
def reference():
    return run_case(FetalCase())


@pytest.fixture(scope="module")
def raised_a():
    return run_case(load_scenario("raised_end_diastolic_pressure"))


def test_reference_inputs_match_the_thesis_tables():
    """Every input is the thesis' (the spec tables); Rc_HeR on the uncalibrated ends only: the default
    case has the reference-case calibration (tests/fetal/test_calibration.py)."""
    rows = {r["name"]: float(r["value"]) for r in read_table("table_8_1_to_8_3_dv_model_inputs.csv")}
    c = FetalCase().with_ends(UNCALIBRATED)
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
    t84 = [r for r in read_table("table_8_4_parametric_study.csv") if r["case"] == "2"][0]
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


#: tolerances of the 1D outputs against the lumped-circuit estimate (tests/fetal/circuit_estimate.py),
#: each from what the estimate leaves out:
#: - means (split, Vmax, pressures): the kinetic (Bernoulli) pressure, 0.06 mmHg of the 4 mmHg gradient
#:   (1.5 %), and the cycle variation of Zc(p) Q (DPI < 1 %): 2 % on the split and Vmax, 0.1 mmHg on
#:   p_UV, 3 % on the gradient. The estimate without the end impedance Zc gives split 0.64, with
#:   Poiseuille friction (gamma = 2) for the blunt DV profile 0.44 (+6 %): such a model breaks them.
#: - PIV: the linear circuit neglects the pressure dependence of Zc over the cycle (c rises 2.7 -> 2.9
#:   m/s over the IVC swing) and the vessels' own compliance; measured 12 % (case 2), 17 % (case 1) and
#:   10 % (case 3) below the 1D model: 20 %. The IVC amplitude doubled (estimate 1.38) breaks it.
CIRCUIT_REL = {"Qsplit_DV_IUV": 0.02, "Vmax_DVin_cm_s": 0.02, "portocaval_gradient_mmHg": 0.03, "PIV_DVin": 0.20}


def test_reference_outputs_match_the_circuit_estimate(reference):
    o = reference.outputs
    est = estimate(FetalCase())
    for key, rel in CIRCUIT_REL.items():
        assert o[key] == pytest.approx(est[key], rel=rel), (key, o[key], est[key])
    assert o["p_UV_mmHg"] == pytest.approx(est["p_UV_mmHg"], abs=0.1)
    # the series impedance of the IVC end: Zc Q_DV, with Zc = rho c / A from the tube's Bramwell-Hill c,
    # docs/fetal.md: 3.4 m/s at the calibrated ends' 7 mmHg, 2.8 m/s at Table 8.3's 5.3 mmHg
    assert est["c_DVout_m_s"] == pytest.approx(3.4, abs=0.1)
    assert estimate(FetalCase().with_ends(UNCALIBRATED))["c_DVout_m_s"] == pytest.approx(2.8, abs=0.1)
    # Sec. 2.1.2 / 7.1: cordocentesis UV pressures 1-11 mmHg, mean 6 (6.5 mmHg at term)
    assert 1.0 < o["p_UV_mmHg"] < 11.0
    # continuity, Eq. 8.7: Vmax_DV / Vmax_IUV = (Q_DV / Q_IUV) (h_IUV / h_DV) (D_IUV / D_DV)^2
    ratio = o["Qsplit_DV_IUV"] * (0.51 / 0.69) * (6.1 / 1.6) ** 2
    assert o["Vmax_DVin_cm_s"] / o["Vmax_IUV_cm_s"] == pytest.approx(ratio, rel=0.02)


def test_ivc_pulsation_raises_piv():
    """Cases 1 and 3 (PA 1.5, 4.5 mmHg): PIV against the circuit estimate, and ordered as in Table 8.4."""
    piv = []
    for name in ("case1", "case3"):
        case = load_scenario(name)
        o = run_case(case).outputs
        est = estimate(case)
        assert o["PIV_DVin"] == pytest.approx(est["PIV_DVin"], rel=CIRCUIT_REL["PIV_DVin"]), name
        assert o["Qsplit_DV_IUV"] == pytest.approx(est["Qsplit_DV_IUV"], rel=CIRCUIT_REL["Qsplit_DV_IUV"]), name
        piv.append(o["PIV_DVin"])
    assert piv[0] < piv[1]  # thesis 0.21 < 0.98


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


def _speed_index(fres) -> float:
    """The largest |v|/c over the last cycle at the isthmus outlet (DV1's last node, probe DVin3), where
    the flow of ga20 and ga24 became supercritical when Rc_HeR scaled with 1/W; c = sqrt(A/rho dp/dA)
    from the run's own DV1 tube law (Bramwell-Hill)."""
    case = fres.case
    law = tube_law(next(s for s in vessel_specs(case) if s.name == "DV1").law_key)
    x = np.linspace(0.3, 6.0, 4000)
    p, dp = law.pressure(x, 1.0), law.dp_dA(x, 1.0)
    t, c = last_cycle(fres.result.t, fres.result.probes["DVin3"], case.period_s)
    ratio = np.interp(c["p"], p, x)
    wave_speed = np.sqrt(ratio * np.interp(ratio, x, dp) / case.density_kg_m3)
    return float(np.max(np.abs(c["q"] / c["A"]) / wave_speed))


@pytest.mark.parametrize("name", ["ga20", "ga40"])
def test_gestation_scenarios_run(name):
    """The youngest and oldest built-in ages run to a periodic state on the packaged ends (held calibration
    increment, docs/fetal.md) with a margin to choking, and meet the independent circuit estimate (its
    neglected kinetic terms weigh more in the 0.5 mm isthmus of 20 weeks: 0.207 against 0.212 there)."""
    case = load_scenario(name)
    r = run_case(case)
    o = r.outputs
    assert o["periodic"]
    est = estimate(case)
    assert o["Qsplit_DV_IUV"] == pytest.approx(est["Qsplit_DV_IUV"], abs=0.01), name
    assert o["Vmax_DVin_cm_s"] == pytest.approx(est["Vmax_DVin_cm_s"], rel=0.03), name
    assert _speed_index(r) < 0.8, name  # measured 0.61 at 20 weeks; 1 is choking
    assert 55.0 < o["Vmax_DVin_cm_s"] < 85.0, name  # Sec. 2.1.4: 60-85 cm/s in the DV (measured 64.9, 58.6)


@pytest.mark.slow
@pytest.mark.parametrize("name", builtin_names())
def test_every_builtin_scenario_runs(name):
    """Every built-in scenario (venosus fetal list) runs to a periodic state (about 4 minutes for all)."""
    r = run_case(load_scenario(name))
    assert r.outputs["periodic"] and 0.0 < r.outputs["Qsplit_DV_IUV"] < 1.0, name
    assert _speed_index(r) < 0.9, name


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
    with pytest.raises(InputError, match=r"parameters: D_DVin_mm: -1 is out of range \(expected >= 0.2\)"):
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
    return read_table("table_8_4_parametric_study.csv")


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
    row2 = [r for r in _spec_table_8_4() if r["case"] == "2" and r["model"] == "FSI"][0]
    assert {k: v for k, v in thesis_reference(2).items() if k != "Q_DV_over_Q_UV"} == \
        {k: float(row2[k]) for k in ref}  # the report's case-2 column is the csv row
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


def test_regression_guard_reference_case(reference):
    """A regression guard, not a validation: pins the reference-case outputs quoted in docs/fetal.md
    (the model's own output on the packaged ends calibration when they were written, within 2 %) so
    that an unintended change shows. The comparison with what the model is meant to meet is
    :func:`test_reference_case_meets_table_8_4_case_2` (thesis Table 8.4, case 2 FSI); the split's
    independent reference is the calibration target (tests/fetal/test_calibration.py)."""
    o = reference.outputs
    expected = {"Qsplit_DV_IUV": 0.559, "Vmax_DVin_cm_s": 65.6, "PIV_DVin": 0.432, "p_UV_mmHg": 8.92,
                "portocaval_gradient_mmHg": 6.46, "D_DVin_mm": 1.60, "D_LPV_mm": 3.5, "D_IUV_mm": 6.1}
    for key, value in expected.items():
        assert o[key] == pytest.approx(value, rel=0.02), key


def test_regression_guard_uncalibrated_reference_case():
    """A regression guard, not a validation: the reference case on Table 8.3's raw ends (Rc_HeR 0.16
    mmHg s/ml, ``--uncalibrated``) still gives what docs/fetal.md quotes for it (within 2 %)."""
    case = FetalCase().with_ends(UNCALIBRATED)
    assert case.Rc_HeR_mmHg_s_ml == 0.16 and case.ends_calibration == "uncalibrated"
    o = run_case(case).outputs
    expected = {"Qsplit_DV_IUV": 0.415, "Vmax_DVin_cm_s": 48.5, "PIV_DVin": 0.660, "p_UV_mmHg": 6.64}
    for key, value in expected.items():
        assert o[key] == pytest.approx(value, rel=0.02), key


# -- the thesis' numbers the model is meant to meet: Table 8.4, case 2 (3D FSI) ------------------------
#: Tolerances from the thesis itself: an output of a different model of the same case may differ from
#: the FSI row by as much as the thesis' own two 3D models do, i.e. the largest |FSI - CFD| of Table 8.4
#: over its paired cases 1, 6, 9 (split 0.06, Vmax_DVin 4, Vmax_DVout 2, Vmean_DVin 3, Vmean_DVout 1 cm/s,
#: PIV_DVin 0.05, PIV_DVout 0.09). The CFD rows have no DPI: for the DPI the case-to-case standard
#: deviation of Sec. 8.3 (inlet 0.06 +/- 0.03, outlet 0.07 +/- 0.01). Q_DV/Q_UV = 54.2/205.2 (Haugen,
#: Sec. 8.2.2) gets the split's 0.06 times Q0/Q_UV = 96.7/205.2. The h coefficients are inputs of the
#: 1D model (Vmax = Vmean/h), not compared here.
THESIS_TOLERANCE = {"Qsplit_DV_IUV": 0.06, "Q_DV_over_Q_UV": 0.06 * 96.7 / 205.2, "Vmax_DVin_cm_s": 4.0,
                    "Vmax_DVout_cm_s": 2.0, "Vmean_DVin_cm_s": 3.0, "Vmean_DVout_cm_s": 1.0, "PIV_DVin": 0.05,
                    "PIV_DVout": 0.09, "DPI_DVin": 0.03, "DPI_DVout": 0.01}
#: measured on the reference case (run_case(FetalCase()), the packaged ends calibration, this checkout):
#: model vs thesis. The calibration closed the split, Q_DV/Q_UV and the four DV velocities (54.1 ml/min
#: through the DV: Vmax_DVin 65.6, Vmax_DVout 50.0, Vmean_DVin 45.2, Vmean_DVout 17.0 cm/s); it opened
#: PIV_DVout (0.651 on Table 8.3's ends, within 0.61 +/- 0.09).
GAPS = {"PIV_DVin": "PIV_DVin 0.432 vs 0.52 +/- 0.05: the IVC pulsation's flow through the DV's Zc (c 3.4 m/s at "
                    "the calibrated 7 mmHg) over the calibrated mean flow; the constructed IVC waveform (Fig. 8.7 "
                    "lost); docs/fetal.md",
        "PIV_DVout": "PIV_DVout 0.426 vs 0.61 +/- 0.09: as PIV_DVin (the 1D DV carries the same flow pulsation to "
                     "its outlet); docs/fetal.md",
        "DPI_DVin": "DPI_DVin 0.0065 vs 0.07 +/- 0.03: the Table 8.2 DV tube law is stiff at 7-8 mmHg; the "
                    "FSI wall is a 3D shell with end constraints (docs/fetal.md)",
        "DPI_DVout": "DPI_DVout 0.0062 vs 0.07 +/- 0.01: the stiff DV tube law (docs/fetal.md)"}


@pytest.mark.parametrize("key", [pytest.param(k, marks=pytest.mark.xfail(strict=True, reason=GAPS[k]))
                                 if k in GAPS else k for k in THESIS_TOLERANCE])
def test_reference_case_meets_table_8_4_case_2(reference, key):
    """The validation the regression guard is not: the 1D reference case against thesis Table 8.4
    case 2 (FSI), read from the spec table, with the thesis tolerances above (never loosened to pass;
    the known gaps are strict xfails: closing one makes its test XPASS and fail until the mark goes)."""
    row = next(r for r in _spec_table_8_4() if r["case"] == "2" and r["model"] == "FSI")
    want = 54.2 / 205.2 if key == "Q_DV_over_Q_UV" else float(row[key])
    assert reference.outputs[key] == pytest.approx(want, abs=THESIS_TOLERANCE[key])


def test_case_limits_for_periodicity_and_profiles():
    from venosus.fetal.case import check_case

    with pytest.raises(InputError, match=r"max_cycles: expected an integer 2\.\.500"):
        check_case(FetalCase(max_cycles=1), "s.yaml")
    with pytest.raises(InputError, match=r"h_IUV.*expected < 1"):
        check_case(FetalCase(h_IUV=1.0), "s.yaml")


@pytest.mark.parametrize("field, value, expected", [
    ("gestational_age_weeks", 10.0, "expected >= 20"), ("DH_DVin", 0.01, "expected >= 2"),
    ("nodes_per_mm", 1e-6, "expected >= 0.5"), ("nodes_per_mm", 1e6, "expected <= 40"),
    ("tolerance_mmHg", 1e9, "expected <= 0.5"), ("L_IUV_mm", 1e9, "expected <= 300"),
    ("period_s", 1e6, "expected <= 2"), ("D_DVin_mm", 1e300, "expected <= 8"),
    ("D_DVin_mm", float("nan"), "finite"), ("max_cycles", 10**6, "2..500"),
])
def test_case_fields_have_physical_ranges(field, value, expected):
    """Issue 9: nonsense is refused where it is parsed, naming the field and the range."""
    from venosus.fetal.case import check_case

    with pytest.raises(InputError, match=rf"s.yaml: {field}: .*{expected}"):
        check_case(FetalCase(**{field: value}), "s.yaml")


def test_a_5000_digit_integer_is_named_by_its_size():
    from venosus.fetal.case import check_case

    with pytest.raises(InputError, match=r"max_cycles: expected an integer 2\.\.500, got an integer of about 5000 digits"):
        check_case(FetalCase(max_cycles=10**4999), "s.yaml")


def test_gestational_age_in_parameters_would_only_relabel():
    with pytest.raises(InputError, match="would only relabel.*top-level gestational_age_weeks"):
        scenario_case({"parameters": {"gestational_age_weeks": 24}}, "s.yaml")
    assert scenario_case({"gestational_age_weeks": 24}, "s.yaml").gestational_age_weeks == 24
