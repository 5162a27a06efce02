"""The reference-case calibration of the 1D model's lumped ends (Sec. 8.2.2, "Lumped models"):
venosus.fetal.calibration, the packaged file venosus.fetal.ends reads, and how runs use it.

The independent reference of the calibrated split is its target, Haugen's measured flows (54.2 of
96.7 ml/min, read here from the spec table), within the calibration's stated tolerance 0.005."""

from __future__ import annotations

import json
import math
from importlib import resources

import pytest

from tests.conftest import read_table
from venosus.errors import ConvergenceError, InputError
from venosus.fetal import calibration as cal
from venosus.fetal.case import FetalCase, case_from_mapping
from venosus.fetal.ends import (PACKAGED, PACKAGED_SOURCE, REFERENCE, UNCALIBRATED, choose_ends, load_ends,
                                parse_ends)
from venosus.fetal.gestation import scale_case, weight_g
from venosus.fetal.run import run_case
from venosus.fetal.scenarios import load_scenario, scenario_case


def haugen_split() -> float:
    rows = {r["name"]: float(r["value"]) for r in read_table("table_8_1_to_8_3_dv_model_inputs.csv")}
    return rows["Q_DV_measured"] / rows["Q0_UV_star"]


@pytest.fixture(scope="module")
def record():
    """The calibration as the command makes it (two runs, about 10 s)."""
    return cal.calibrate()


@pytest.fixture(scope="module")
def reference():
    return run_case(FetalCase())


def test_the_target_is_haugens_split_and_the_3d_calibrations():
    assert cal.TARGET_SPLIT == pytest.approx(haugen_split(), rel=1e-12)
    assert cal.TARGET_SPLIT == pytest.approx(54.2 / 96.7, rel=1e-12)
    threed = pytest.importorskip("venosus.threed.calibration")
    assert (cal.TARGET_SPLIT, cal.TOLERANCE, cal.QUANTITY) == (threed.TARGET_SPLIT, threed.TOLERANCE,
                                                               threed.QUANTITY)


def test_calibration_converges_to_the_target(record):
    """Converged within its tolerance, every run reported (Rc, split), Table 8.3's value first."""
    assert record.converged and record.iterations == len(record.runs) <= cal.MAX_RUNS
    assert record.split == pytest.approx(haugen_split(), abs=cal.TOLERANCE)
    assert record.residual == pytest.approx(abs(record.split - haugen_split()), abs=1e-12)
    first = record.runs[0]
    assert first["Rc_HeR_mmHg_s_ml"] == record.table_8_3_Rc_HeR_mmHg_s_ml == 0.16
    assert all(r["periodic"] and {"Rc_HeR_mmHg_s_ml", "split", "outputs", "prediction"} <= set(r)
               for r in record.runs)
    assert record.runs[-1]["Rc_HeR_mmHg_s_ml"] == record.Rc_HeR_mmHg_s_ml
    # the split rises with Rc_HeR (more resistance on the LPV side sends more through the DV)
    assert record.Rc_HeR_mmHg_s_ml > 0.16 and record.split > first["split"]


def test_the_calibrated_case_measured_again_meets_the_target(record):
    """The split measured from a fresh run of the calibrated Rc, against the target."""
    o = run_case(FetalCase(Rc_HeR_mmHg_s_ml=record.Rc_HeR_mmHg_s_ml)).outputs
    assert o["Qsplit_DV_IUV"] == pytest.approx(haugen_split(), abs=cal.TOLERANCE)
    # Eq. 8.21: the DV then carries Haugen's 54.2 ml/min of the 96.7 ml/min (to the split's tolerance)
    assert o["Q_DVin_ml_min"] == pytest.approx(54.2, abs=cal.TOLERANCE * 96.7)


def test_the_packaged_file_is_what_the_command_makes(record):
    """The shipped file is reproduced by the calibration (the command runs calibrate()), within its
    tolerance on the split and 2 % on Rc_HeR."""
    shipped = json.loads(resources.files("venosus").joinpath(PACKAGED).read_text())
    assert shipped["converged"] is True and shipped["command"] == cal.COMMAND
    assert "venosus fetal calibrate --out src/venosus/data/calibration/fetal_ends_reference.json" == cal.COMMAND
    assert shipped["target_split"] == pytest.approx(record.target_split, rel=1e-12)
    assert shipped["split"] == pytest.approx(record.split, abs=cal.TOLERANCE)
    assert shipped["Rc_HeR_mmHg_s_ml"] == pytest.approx(record.Rc_HeR_mmHg_s_ml, rel=0.02)
    assert [r["Rc_HeR_mmHg_s_ml"] for r in shipped["runs"]][0] == 0.16
    assert "3D" in shipped["note"] and "Zc" in shipped["note"]  # why it is not the 3D's 4.769


def test_the_default_case_runs_on_the_packaged_calibration(reference):
    assert REFERENCE.source == PACKAGED_SOURCE == FetalCase().ends_calibration
    assert FetalCase().Rc_HeR_mmHg_s_ml == REFERENCE.Rc_HeR_mmHg_s_ml != 0.16
    assert reference.outputs["Qsplit_DV_IUV"] == pytest.approx(haugen_split(), abs=cal.TOLERANCE)
    assert load_scenario("reference") == FetalCase().replace(name=load_scenario("reference").name)


def test_scenarios_scale_the_calibrated_value_and_keep_an_explicit_one():
    rc = REFERENCE.Rc_HeR_mmHg_s_ml
    assert load_scenario("raised_liver_resistance").Rc_HeR_mmHg_s_ml == pytest.approx(4.0 * rc)
    ga20 = load_scenario("ga20")  # the held calibration increment: Table 8.3's part / W, the rest kept
    assert ga20.Rc_HeR_mmHg_s_ml == pytest.approx(0.16 * weight_g(36.0) / weight_g(20.0) + (rc - 0.16))
    assert ga20.ends_calibration == REFERENCE.source
    assert scale_case(FetalCase().with_ends(UNCALIBRATED), 20.0).Rc_HeR_mmHg_s_ml == \
        pytest.approx(0.16 * weight_g(36.0) / weight_g(20.0))
    own = scenario_case({"parameters": {"Rc_HeR_mmHg_s_ml": 0.5}}, "s.yaml")
    assert own.Rc_HeR_mmHg_s_ml == 0.5
    assert scenario_case({"parameters": {"Rc_HeR_mmHg_s_ml": 0.5}}, "s.yaml",
                         base=FetalCase().with_ends(UNCALIBRATED)).Rc_HeR_mmHg_s_ml == 0.5
    base = FetalCase().with_ends(UNCALIBRATED)
    assert load_scenario("case6", base).Rc_HeR_mmHg_s_ml == 0.16
    assert load_scenario("case6", base).ends_calibration == "uncalibrated"
    with pytest.raises(InputError, match=r"parameters.ends_calibration: not a scenario parameter.*--ends FILE"):
        case_from_mapping({"ends_calibration": "x.json"}, "s.yaml")


def test_gestational_scaling_of_rc_her_by_hand():
    """The held calibration increment (venosus.fetal.gestation.scaled_rc_her, docs/fetal.md "Gestational
    age"): Table 8.3's Rc_HeR scales with 1/W, the calibration's excess over it does not. By hand, Hadlock's
    ln W = 0.578 + 0.332 GA - 0.00354 GA^2 gives ln W = 5.802 at 20 weeks, 7.94216 at 36 and 8.194 at 40."""
    table = {r["name"]: float(r["value"]) for r in read_table("table_8_1_to_8_3_dv_model_inputs.csv")}["Rc_HeR"]
    assert table == 0.16
    rc = REFERENCE.Rc_HeR_mmHg_s_ml
    w20, w40 = math.exp(5.802 - 7.94216), math.exp(8.194 - 7.94216)  # 0.11764, 1.28640
    assert w20 == pytest.approx(weight_g(20.0) / weight_g(36.0), rel=1e-12)
    assert w40 == pytest.approx(weight_g(40.0) / weight_g(36.0), rel=1e-12)
    by_hand = {20: table / w20 + (rc - table), 40: table / w40 + (rc - table)}  # 1.3601 + 3.3366, 0.1244 + 3.3366
    assert by_hand[20] == pytest.approx(4.697, abs=2e-3) and by_hand[40] == pytest.approx(3.461, abs=2e-3)
    for ga, name in ((20, "ga20"), (40, "ga40")):
        assert load_scenario(name).Rc_HeR_mmHg_s_ml == pytest.approx(by_hand[ga], rel=1e-9), name
        assert scale_case(FetalCase(), float(ga)).Rc_HeR_mmHg_s_ml == pytest.approx(by_hand[ga], rel=1e-9)
    assert load_scenario("ga20").Rc_HeR_mmHg_s_ml < rc / w20 / 6  # not R / W (29.7, which chokes the isthmus)
    assert scale_case(FetalCase(), 36.0).Rc_HeR_mmHg_s_ml == rc  # the reference case itself
    # on Table 8.3's ends, and below them, the whole value scales with 1/W like every lumped resistance
    assert scale_case(FetalCase().with_ends(UNCALIBRATED), 20.0).Rc_HeR_mmHg_s_ml == pytest.approx(table / w20)
    assert scale_case(FetalCase(Rc_HeR_mmHg_s_ml=0.08), 40.0).Rc_HeR_mmHg_s_ml == pytest.approx(0.08 / w40)
    # Rc_IVC has no calibration: 1/W
    assert scale_case(FetalCase(), 20.0).Rc_IVC_mmHg_s_ml == pytest.approx(FetalCase().Rc_IVC_mmHg_s_ml / w20)


def test_ends_files_are_checked(tmp_path):
    good = json.loads(resources.files("venosus").joinpath(PACKAGED).read_text())
    path = tmp_path / "ends.json"
    path.write_text(json.dumps(good))
    ends = load_ends(path)
    assert ends.source == str(path) and ends.Rc_HeR_mmHg_s_ml == good["Rc_HeR_mmHg_s_ml"]
    assert choose_ends(str(path)) == ends and choose_ends() == REFERENCE and choose_ends(uncalibrated=True) == UNCALIBRATED
    with pytest.raises(InputError, match=r"^--ends .*missing.json: cannot read it \(No such file or directory\)"):
        load_ends(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(InputError, match=r"^--ends .*bad.json: line 1: not JSON"):
        load_ends(bad)
    threed = tmp_path / "dv.json"
    threed.write_text(json.dumps({"format": "venosus-dv-ends", "Rc_HeR_mmHg_s_ml": 4.769}))
    with pytest.raises(InputError, match=r"a calibration of the 3D model .*its own calibration"):
        load_ends(threed)
    for change, message in (({"Rc_HeR_mmHg_s_ml": -1.0}, r"Rc_HeR_mmHg_s_ml = -1.0: expected a number > 0"),
                            ({"Rc_HeR_mmHg_s_ml": "3"}, r"Rc_HeR_mmHg_s_ml = '3': expected a number"),
                            ({"Rc_HeR_mmHg_s_ml": 1e9}, r"expected a number > 0 and <= 100"),
                            ({"converged": False}, r"did not converge .*rerun 'venosus fetal calibrate'"),
                            ({"target_split": 1.5}, r"target_split = 1.5: expected a flow split"),
                            ({"format": "other"}, r"not a venosus fetal ends calibration"),
                            ({"format_version": 7}, r"format_version 7: expected 1")):
        with pytest.raises(InputError, match=message):
            parse_ends({**good, **change}, "f.json")
    with pytest.raises(InputError, match=r"give one of them, not both"):
        choose_ends(str(path), uncalibrated=True)


@pytest.mark.parametrize("target", [0.0, 1.0, 1.5, -0.2, float("nan"), float("inf"), True, "0.5"])
def test_a_target_outside_0_1_is_refused(target):
    with pytest.raises(InputError, match=r"^--target-split .*: expected a flow split Q_DV/Q_IUV strictly between 0 and 1"):
        cal.check_target(target)
    with pytest.raises(InputError):
        cal.calibrate(target=target)


def test_non_convergence_raises_with_the_runs_so_far():
    """Two runs with a tolerance no run meets: ConvergenceError, the runs kept in ``partial``."""
    with pytest.raises(ConvergenceError, match=r"fetal calibration: split 0\.\d+ after 2 runs") as info:
        cal.calibrate(tol=1e-9, max_runs=2)
    err = info.value
    rec = err.partial
    assert err.iterations == 2 and err.residual == pytest.approx(rec.residual)
    assert rec.converged is False and rec.Rc_HeR_mmHg_s_ml is None and len(rec.runs) == 2
    assert rec.as_dict()["runs"][0]["Rc_HeR_mmHg_s_ml"] == 0.16
    with pytest.raises(InputError, match="did not converge"):
        parse_ends({**rec.as_dict()}, "partial.json")  # a partial record is not a calibration to use


# -- the command line: venosus fetal calibrate, and --ends / --uncalibrated of fetal run and demo ----------

def _main(argv):
    from venosus.cli import main

    return main(argv)


def test_fetal_calibrate_command_writes_the_shipped_calibration(tmp_path, capsys):
    """The command of the packaged file's "command" field, into a scratch file: the same calibration."""
    out = tmp_path / "ends.json"
    assert _main(["fetal", "calibrate", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.count("fetal calibration: run ") >= 2 and "calibrated: Rc_HeR = " in text
    made = json.loads(out.read_text())
    shipped = json.loads(resources.files("venosus").joinpath(PACKAGED).read_text())
    assert made["converged"] and made["split"] == pytest.approx(haugen_split(), abs=cal.TOLERANCE)
    assert made["Rc_HeR_mmHg_s_ml"] == pytest.approx(shipped["Rc_HeR_mmHg_s_ml"], rel=0.02)
    assert load_ends(out).Rc_HeR_mmHg_s_ml == made["Rc_HeR_mmHg_s_ml"]  # loadable with --ends


def test_fetal_calibrate_that_does_not_converge_writes_its_runs_and_exits_3(tmp_path, capsys, monkeypatch):
    def fails(**kwargs):
        rec = cal.EndsRecord(cal.TARGET_SPLIT, cal.TOLERANCE, None, 0.16, False, 0.41, 1, 0.15,
                             ({"Rc_HeR_mmHg_s_ml": 0.16, "split": 0.41},))
        err = ConvergenceError("fetal calibration: split 0.4100 after 1 runs", iterations=1, residual=0.15)
        err.partial = rec
        raise err

    monkeypatch.setattr(cal, "calibrate", fails)
    out = tmp_path / "ends.json"
    assert _main(["fetal", "calibrate", "--out", str(out)]) == 3
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and f"every run measured is in {out}" in err and '"converged": false' in err
    partial = json.loads(out.read_text())
    assert partial["converged"] is False and partial["runs"][0]["split"] == 0.41


@pytest.mark.parametrize("argv, message", [
    (["fetal", "calibrate", "--target-split", "1.5"], r"--target-split 1\.5: expected a flow split Q_DV/Q_IUV strictly between 0 and 1"),
    (["fetal", "calibrate", "--target-split", "0"], r"--target-split 0\.0: expected a flow split"),
    (["fetal", "run", "reference", "--ends", "MISSING", "--out", "OUT"], r"--ends .*missing.json: cannot read it"),
    (["demo", "--ends", "MISSING", "--out", "OUT"], r"--ends .*missing.json: cannot read it"),
    (["fetal", "run", "reference", "--ends", "BAD", "--out", "OUT"], r"--ends .*bad.json: line 1: not JSON"),
    (["demo", "--ends", "BAD", "--uncalibrated", "--out", "OUT"], r"--uncalibrated: give one of them, not both"),
])
def test_bad_calibration_input_is_a_one_line_error(tmp_path, capsys, argv, message):
    (tmp_path / "bad.json").write_text("{oops")
    subst = {"MISSING": str(tmp_path / "missing.json"), "BAD": str(tmp_path / "bad.json"), "OUT": str(tmp_path / "o")}
    assert _main([subst.get(a, a) for a in argv] + ["--no-progress"] * (argv[0] == "demo" or argv[1] == "run")) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and re_search(message, err), err
    assert not (tmp_path / "o").exists()  # refused before any run or output folder


def re_search(pattern, text):
    import re

    return re.search(pattern, text)


def test_fetal_run_uncalibrated_gives_table_8_3s_split_and_says_so(tmp_path, capsys):
    """``--uncalibrated``: Table 8.3's Rc_HeR and the split quoted for it (a regression guard: 0.415, 2 %);
    summary.json names the ends."""
    out = tmp_path / "o"
    assert _main(["fetal", "run", "reference", "--uncalibrated", "--out", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "lumped ends: Rc_HeR = 0.16 mmHg s/ml (Table 8.3, uncalibrated)" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["case"]["ends_calibration"] == "uncalibrated" and summary["case"]["Rc_HeR_mmHg_s_ml"] == 0.16
    assert summary["changed_from_reference"]["Rc_HeR_mmHg_s_ml"] == 0.16
    assert summary["Qsplit_DV_IUV"] == pytest.approx(0.415, rel=0.02)


def test_demo_with_another_calibration_file(tmp_path, capsys):
    """``--ends FILE``: that file's Rc_HeR, named in summary.json and on the terminal."""
    data = json.loads(resources.files("venosus").joinpath(PACKAGED).read_text())
    data["Rc_HeR_mmHg_s_ml"] = 2.0
    ends = tmp_path / "mine.json"
    ends.write_text(json.dumps(data))
    out = tmp_path / "o"
    assert _main(["demo", "--ends", str(ends), "--out", str(out), "--no-progress"]) == 0
    shown = "".join(capsys.readouterr().out.split())  # the console wraps long lines
    assert "".join(f"lumped ends: Rc_HeR = 2 mmHg s/ml (calibrated, {ends})".split()) in shown
    summary = json.loads((out / "summary.json").read_text())
    assert summary["case"]["ends_calibration"] == str(ends) and summary["case"]["Rc_HeR_mmHg_s_ml"] == 2.0
    # between Table 8.3's split and the calibrated one, as Rc_HeR is
    assert 0.42 < summary["Qsplit_DV_IUV"] < haugen_split() - cal.TOLERANCE
