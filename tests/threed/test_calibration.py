"""The reference-case calibration (venosus.threed.calibration) on circuits solved by hand: the mean-flow
balance recovers the Rc_HeR of a linear circuit exactly, the confirm/secant loop converges on a
nonlinear one and raises with what it measured otherwise; the calibration file round trip."""

import json

import pytest

from venosus.errors import ConvergenceError, InputError
from venosus.threed import calibration as cal
from venosus.units import MMHG, MMHG_S_PER_ML

Q0 = 96.7e-6 / 60                         # m^3/s
P_IVC, P_HER = 2.46 * MMHG, 4.3 * MMHG    # reservoir means (Pa)
RC_IVC = 0.04 * MMHG_S_PER_ML
R3D_DV, R3D_LPV = 2.3 * MMHG_S_PER_ML, 0.25 * MMHG_S_PER_ML


def zc_dv(P):   # a pressure-dependent impedance (Pa s/m^3): 3 + 0.2 P[mmHg] mmHg s/ml
    return (3.0 + 0.2 * P / MMHG) * MMHG_S_PER_ML


def zc_lpv(P):
    return 1.5 * MMHG_S_PER_ML


def circuit(rc_her_mmHg_s_ml, quadratic=0.0):
    """The circuit's cycle-mean state, solved by bisection on the junction pressure (independent of
    cal.predict): DV path P_J - R3D Q (1 + quadratic Q/Q0) = P_IVC + (Rc + Zc(P_DV)) Q, LPV likewise."""
    rc_her = rc_her_mmHg_s_ml * MMHG_S_PER_ML

    def flows(pj):
        def path(p0, rc, zc, r3d):
            lo, hi = 0.0, 10 * Q0
            for _ in range(200):
                q = 0.5 * (lo + hi)
                p_end = p0 + (rc + zc(p0 + rc * q)) * q  # first guess of the end pressure
                for _ in range(50):
                    p_end = p0 + (rc + zc(p_end)) * q
                if p_end + r3d * q * (1 + quadratic * q / Q0) > pj:
                    hi = q
                else:
                    lo = q
            return q, p_end
        return path(P_IVC, RC_IVC, zc_dv, R3D_DV), path(P_HER, rc_her, zc_lpv, R3D_LPV)

    lo, hi = P_HER, 40 * MMHG
    for _ in range(200):
        pj = 0.5 * (lo + hi)
        (qd, pd), (ql, pl) = flows(pj)
        lo, hi = (pj, hi) if qd + ql < Q0 else (lo, pj)
    return cal.MeanState(qd + ql, qd, ql, pj, pd, pl)


def paths(rc):
    return cal.EndPath(P_IVC, RC_IVC, zc_dv), cal.EndPath(P_HER, rc * MMHG_S_PER_ML, zc_lpv)


def test_the_mean_flow_balance_recovers_the_resistance_of_a_linear_circuit():
    truth = 1.7
    target = circuit(truth).split
    first = circuit(0.16)
    assert first.split < target - 0.05  # a real correction is needed
    pred = cal.predict(first, target, *paths(0.16))
    assert pred["Rc_HeR_mmHg_s_ml"] == pytest.approx(truth, rel=1e-6)
    assert pred["R3D_DV_mmHg_s_ml"] == pytest.approx(2.3, rel=1e-6)


def test_the_loop_converges_on_a_nonlinear_circuit_with_the_secant():
    target = 0.56
    first = circuit(0.16, quadratic=1.0)
    runs_made = []

    def run(rc):
        runs_made.append(rc)
        return circuit(rc, quadratic=1.0)

    rc, runs = cal.calibrate(run, first, 0.16, paths, target, tol=0.002, max_runs=5, log=lambda m: None)
    assert abs(circuit(rc, quadratic=1.0).split - target) <= 0.002
    assert len(runs) == len(runs_made) + 1 and runs[0]["Rc_HeR_mmHg_s_ml"] == 0.16
    assert len(runs_made) >= 2  # the linear prediction alone misses a quadratic 3D loss


def test_a_calibration_that_misses_raises_with_every_run():
    with pytest.raises(ConvergenceError, match=r"after 2 runs, target 0.5600") as err:
        cal.calibrate(lambda rc: circuit(rc, quadratic=1.0), circuit(0.16, quadratic=1.0), 0.16, paths, 0.56,
                      tol=1e-6, max_runs=2, log=lambda m: None)
    assert len(err.value.partial) == 2


def test_a_split_the_resistance_cannot_reach_is_refused():
    with pytest.raises(ConvergenceError, match=r"Rc_HeR_mmHg_s_ml cannot reach it"):
        cal.predict(circuit(0.16), 0.05, *paths(0.16))


@pytest.mark.parametrize("bad", [0.0, 1.0, -0.2, float("nan")])
def test_targets_outside_0_1_are_refused(bad):
    with pytest.raises(InputError, match="strictly between 0 and 1"):
        cal.check_target(bad)


def test_the_target_is_haugens_measured_split():
    assert cal.TARGET_SPLIT == pytest.approx(54.2 / 96.7, rel=1e-12)


def test_files_round_trip_and_bad_files_are_refused(tmp_path):
    rec = cal.Calibration(2, 1, 0.56, 1.7, 0.16, "", True, 0.561)
    back = cal.load(cal.write(tmp_path / "ends.json", rec))
    assert back["Rc_HeR_mmHg_s_ml"] == 1.7 and back["source"] == str(tmp_path / "ends.json")
    for change, message in (({"converged": False}, "did not converge"),
                            ({"format": "x"}, "not a venosus ends calibration"),
                            ({"Rc_HeR_mmHg_s_ml": -1}, r"Rc_HeR_mmHg_s_ml = -1: expected a number > 0")):
        data = json.loads((tmp_path / "ends.json").read_text()) | change
        (tmp_path / "bad.json").write_text(json.dumps(data))
        with pytest.raises(InputError, match=message):
            cal.load(tmp_path / "bad.json")
    (tmp_path / "broken.json").write_text("{\n oops")
    with pytest.raises(InputError, match=r"broken.json: line 2: not JSON"):
        cal.load(tmp_path / "broken.json")


def test_the_packaged_reference_calibration_reaches_the_measured_split():
    data = cal.load()
    assert data["case"] == 2 and data["quantity"] == cal.QUANTITY and data["converged"] is True
    assert abs(data["split"] - 54.2 / 96.7) <= cal.TOLERANCE          # Haugen's measured Q_DV / Q0
    assert data["runs"][-1]["split"] == data["split"]
    assert data["table_8_3_Rc_HeR_mmHg_s_ml"] == 0.16 and data["Rc_HeR_mmHg_s_ml"] > 0.16  # Table 8.3
    # the confirming run delivers Haugen's flows themselves (54.2 and 42.5 ml/min) within 1 ml/min
    means = data["runs"][-1]["means"]
    assert abs(means["Q_DV"] * 60e6 - 54.2) < 1.0 and abs(means["Q_LPV"] * 60e6 - 42.5) < 1.0


def test_dv_cfd_takes_the_packaged_calibration_unless_told_otherwise():
    from argparse import Namespace

    from venosus.cli.dv_calibrate import ends_calibration

    def args(**kw):
        return Namespace(**({"ends": "", "uncalibrated": False, "wave_speed": None, "wave_speed_table": ""} | kw))

    assert ends_calibration(args())["Rc_HeR_mmHg_s_ml"] == cal.load()["Rc_HeR_mmHg_s_ml"]
    assert ends_calibration(args(uncalibrated=True)) is None
    assert ends_calibration(args(wave_speed=3.0)) is None  # the packaged one belongs to the tube model's Zc
    with pytest.raises(InputError, match="made with the wave speeds of the tube model; this run uses --wave-speed 3.0"):
        ends_calibration(args(ends=str(cal.resources.files("venosus") / cal.PACKAGED), wave_speed=3.0))
