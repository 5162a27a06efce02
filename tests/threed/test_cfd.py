"""Bifurcation CFD end to end (slow): summary.json has the Table 8.4 columns, flows balance, and the
results meet independent estimates (the lumped circuit of the ends, Poiseuille in the IUV); the gaps
to the thesis' CFD row of case 1 are strict xfails."""

import json

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

from tests.conftest import TABLES, read_table  # noqa: E402
from tests.fetal.circuit_estimate import estimate  # noqa: E402
from venosus.fetal.case import FetalCase  # noqa: E402
from venosus.threed import cfd, report  # noqa: E402

CSV = TABLES / "table_8_4_parametric_study.csv"

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def case1(tmp_path_factory):
    out = tmp_path_factory.mktemp("cfd-case1")
    cfg = cfd.CFDConfig(case=1, grid=1, cycles=1, t_ramp=0.2, fields_every=43)  # lagged-LU solver
    return cfd.run(MPI.COMM_WORLD, cfg, out, log=lambda m: None), out


def rigid_circuit(pa_mmHg):
    """The lumped circuit (tests/fetal/circuit_estimate.py) with the 3D model's choices: the ends' tube
    model without pre-stretch and with the outlet D/H = 18 (threed/ends.py), Poiseuille friction
    (h = 0.5) in vessels of the Table 8.4 diameters."""
    return estimate(FetalCase(PA_IVC_mmHg=pa_mmHg, h_DVin=0.5, h_LPV=0.5, h_IUV=0.5, dL_DV_mm=0.0,
                              dL_LPV_mm=0.0, dL_IUV_mm=0.0, DH_DVin=18.0))


def test_case1_grid1_one_cycle(case1):
    res, out = case1
    on_disk = json.loads((out / "summary.json").read_text())
    if CSV.exists():
        header = list(read_table(CSV.name)[0])
        assert set(header) <= set(on_disk)
    assert on_disk["model"] == "CFD" and on_disk["DPI_DVin"] is None
    assert on_disk["periodicity"] is None  # one cycle: nothing to compare
    # implicit convection: no step-to-step alternation of Vmax (a sine resolved at w dt = 0.073 gives
    # 9.4e-4 times its relative amplitude, report.step_oscillation; the bound leaves room for harmonics)
    assert on_disk["oscillating"] == [] and set(on_disk["step_oscillation"]) == set(report.SECTIONS)
    assert max(on_disk["step_oscillation"].values()) < 0.01
    # the UV compartment delivers Q0 = 96.7 ml/min on average (Eq. 8.21); one cycle after a 0.2 s ramp
    # the UV compliance (0.3 ml/mmHg, time constant ~0.5 s with the network) has not settled: 5 %
    assert res["extra"]["Q_IUV_ml_min"] == pytest.approx(96.7, rel=0.05)
    assert abs(res["extra"]["mass_balance_rel"]) < 1e-3
    # the split against the lumped circuit of the same ends with Poiseuille friction (0.474 for case 1):
    # the 3D DV loses more than Poiseuille in a tube of D_DVin (its calibrated isthmus is narrower,
    # 1.45 mm, and the inflow develops), so the split lies below the estimate; not below 85 % of it,
    # which would take DV losses of 2.7 times Poiseuille's (twice Poiseuille's gives 91 % in the circuit)
    est = rigid_circuit(1.5)["Qsplit_DV_IUV"]
    assert 0.85 * est < res["Qsplit_DV_IUV"] < 1.02 * est, (res["Qsplit_DV_IUV"], est)
    # the IUV is a straight tube: Poiseuille, h = 0.5; Table 8.5's grid-1 error of h_IUV is 0.03
    # (0.537 against 0.507 on grid 4)
    assert res["h_IUV"] == pytest.approx(0.5, abs=0.03)
    assert 0.5 - 0.03 < res["h_DVin"] <= 1.0  # at least parabolic at the isthmus, within that error
    assert res["PIV_DVin"] > 0
    # the calibrated isthmus gives the sample volume the mean diameter D_DVin, measured on the mesh
    assert res["isthmus_calibration"]["converged"] and res["D_isthmus_mm"] < 1.6
    assert res["extra"]["D_DVin_sections_mm"] == pytest.approx(1.6, rel=0.02)
    for name in ("velocity_profiles.png", "histories.png", "history.csv", "fields.xdmf"):
        assert (out / name).exists(), name


#: Thesis Table 8.4, case 1 (CFD); tolerance: Table 8.5's grid-1 error of h_DVin (0.743 against 0.688 on
#: grid 4: 0.055) and, for the split, the largest difference between the thesis' two 3D models (0.06)
THESIS_CFD_TOLERANCE = {"h_DVin": 0.055, "Qsplit_DV_IUV": 0.06}
CFD_GAPS = {"h_DVin": "h_DVin 0.53 vs 0.70 +/- 0.055 (grid 1; 0.52 on grid 2): the isthmus jet is "
                      "nearly parabolic in our geometry (benchmarks/results/cfd/tables.md)",
            "Qsplit_DV_IUV": "split 0.44 vs 0.54 +/- 0.06 (grid 1 and 2): the series impedance rho c/A of "
                             "the lumped ends sets it, as in 1D (docs/fetal.md); issue 11"}


@pytest.mark.parametrize("key", [pytest.param(k, marks=pytest.mark.xfail(strict=True, reason=CFD_GAPS[k]))
                                 for k in THESIS_CFD_TOLERANCE])
def test_case1_grid1_against_the_thesis_cfd_row(case1, key):
    row = next(r for r in read_table(CSV.name) if r["case"] == "1" and r["model"] == "CFD")
    assert case1[0][key] == pytest.approx(float(row[key]), abs=THESIS_CFD_TOLERANCE[key])


@pytest.fixture(scope="module")
def case2_three_cycles(tmp_path_factory):
    out = tmp_path_factory.mktemp("cfd-case2")
    lines = []
    cfg = cfd.CFDConfig(case=2, grid=1, cycles=3, fields_every=0)  # the default run of `venosus dv cfd`
    return cfd.run(MPI.COMM_WORLD, cfg, out, log=lines.append), out, lines


def test_case2_grid1_three_cycles_deliver_q0_periodically(case2_three_cycles):
    """The initialisation (threed/ends.py: constant parts ramped, the IVC pressure to its cycle mean, the
    pulsation started from there) leaves the UV compartment delivering Q0 = 96.7 ml/min (Eq. 8.21) over
    the third cycle to 0.5 %: its compliance (0.3 ml/mmHg) turns a pressure drift of 0.012 mmHg per
    cycle into 0.5 % of Q0, which the old ramp into the pulsation missed by 3.2 % (99.8 ml/min)."""
    res, out, lines = case2_three_cycles
    assert abs(res["Q_IUV_mean_ml_min"] - 96.7) / 96.7 < 0.005, res["Q_IUV_mean_ml_min"]
    assert res["Q_IUV_vs_Q0_relative"] == pytest.approx((res["Q_IUV_mean_ml_min"] - 96.7) / 96.7)
    assert res["Q_IUV_mean_ml_min"] == pytest.approx(res["extra"]["Q_IUV_ml_min"], rel=1e-12)
    per = json.loads((out / "summary.json").read_text())["periodicity"]
    assert per["cycles"] == [2, 3] and set(per["relative_change"]) == {"Q_IUV", "Q_DV", "Q_LPV", "h_DVin"}
    assert per["max_abs_relative_change"] < 0.005
    assert any(line.startswith("mean Q_IUV") and "cycle 2 -> 3" in line for line in lines)
