"""Outputs of a fetal run (venosus.report.write, venosus.report.plots) and ``venosus demo``.

The reference case is run once for the module; every test reads what write_outputs wrote. Case 6 is run
once more to check that a report compares with its own thesis Table 8.4 row (``thesis_case``).
"""

from __future__ import annotations

import base64
import csv
import dataclasses
import json
import math
import re
import subprocess
import sys
import time

import numpy as np
import pytest

from tests.fetal.circuit_estimate import estimate
from venosus.fetal.network import DV_SEGMENTS

from venosus.cli import main
from venosus.fetal.case import FetalCase
from venosus.fetal.outputs import last_cycle, thesis_reference
from venosus.report.plots import FIGURES, MODEL_COLOUR, THESIS_COLOUR, flow_distribution, path_pressures
from venosus.report.write import write_outputs
from venosus.report.data import comparison_rows, ivc_end_drop, reference_source
from venosus.fetal.run import RunProgress, run_case
from venosus.fetal.scenarios import load_scenario

REFERENCE_CASE2 = thesis_reference(FetalCase())  # thesis Table 8.4 case 2 (FSI) and Haugen's shunt

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
#: the output columns of thesis Table 8.4 (table_8_4_parametric_study.csv) that the 1D model computes
TABLE_8_4_OUTPUTS = ("Qsplit_DV_IUV", "h_LPV", "h_DVin", "h_DVout", "h_IUV", "Vmax_DVin_cm_s",
                     "Vmax_DVout_cm_s", "Vmean_DVin_cm_s", "Vmean_DVout_cm_s", "PIV_DVin", "PIV_DVout",
                     "DPI_DVin", "DPI_DVout")
FEATURES = ("S_cm_s", "t_S_s", "D_cm_s", "t_D_s", "A_cm_s", "t_A_s")


@pytest.fixture(scope="module")
def fres():
    return run_case(FetalCase())


@pytest.fixture(scope="module")
def written(fres, tmp_path_factory):
    out = tmp_path_factory.mktemp("fetal-report")
    return out, write_outputs(fres, out)


@pytest.fixture(scope="module")
def summary(written):
    return json.loads((written[0] / "summary.json").read_text())


def test_all_files_written_and_non_empty(written):
    out, paths = written
    names = {p.name for p in paths.values()}
    assert names == {"summary.json", "histories.csv", "report.html", *FIGURES}
    for p in paths.values():
        assert p.parent == out and p.stat().st_size > 0, p


def test_summary_has_the_table_8_4_columns_as_finite_numbers(summary, fres):
    for key in (*TABLE_8_4_OUTPUTS, *REFERENCE_CASE2, *FEATURES, "portocaval_gradient_mmHg",
                "Q_DVin_ml_min", "Q_LPV_ml_min", "Q_IUV_ml_min"):
        v = summary[key]
        assert isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v), key
        assert v == pytest.approx(fres.outputs.get(key, fres.features.get(key)), rel=1e-12), key
    # the 1D model assumes Vmax = Vmean / h per instant (Eq. 8.4, h = 0.69 at the DV inlet); its h of
    # Eq. 8.5, Q_bar / (Vmax_bar A_bar), differs from that only through the area pulsation, a second-order
    # effect bounded by the DPI: |h_bar / h - 1| <= 2 DPI
    assert abs(summary["h_DVin"] / 0.69 - 1) <= 2 * summary["DPI_DVin"] and summary["DPI_DVin"] > 0
    # Fig. 2.3a shape of the normal DV waveform: S peak above the D peak above the A nadir, forward flow
    assert summary["S_cm_s"] > summary["D_cm_s"] > summary["A_cm_s"] > 0
    T = summary["case"]["period_s"]
    t_end = summary["run"]["solver"]["t_end"]
    assert t_end - T < summary["t_S_s"] < summary["t_D_s"] < summary["t_A_s"] <= t_end


def test_summary_case_calibration_run_and_reference(summary, fres):
    assert summary["case"] == dataclasses.asdict(fres.case)
    assert summary["changed_from_reference"] == {}
    assert [c["iteration"] for c in summary["calibration"]] == list(range(1, len(fres.calibration) + 1))
    assert summary["calibration"][-1]["max_diameter_error"] < 5e-3
    assert summary["run"]["solver"]["converged"] is True
    assert summary["run"]["wall_time_s"] > 0 and summary["run"]["venosus_version"]
    assert summary["reference"]["values"] == thesis_reference(FetalCase())
    assert summary["reference"]["thesis_case"] == 2 and summary["reference"]["input_differences"] == {}
    assert "Table 8.4, case 2" in summary["reference"]["source"]
    assert set(summary["files"]) == {"summary.json", "histories.csv", "report.html", *FIGURES}


def test_histories_csv_in_clinical_units_matches_the_summary(written, summary, fres):
    with (written[0] / "histories.csv").open() as fh:
        rows = list(csv.reader(fh))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert header[0] == "t_s"
    assert all(re.search(r"_(ml_min|cm_s|mm|mmHg)$", h) for h in header[1:]), header
    assert data.shape == (len(fres.result.t), len(header)) and np.all(np.isfinite(data))
    col = {h: data[:, i] for i, h in enumerate(header)}
    T = fres.case.period_s
    _, c = last_cycle(col["t_s"], col, T)
    for site in ("DVin", "DVout", "IUV", "LPV"):
        assert np.mean(c[f"Q_{site}_ml_min"]) == pytest.approx(summary[f"Q_{site}_ml_min"], rel=2e-3), site
        assert np.mean(c[f"D_{site}_mm"]) == pytest.approx(summary[f"D_{site}_mm"], rel=1e-3), site
    assert np.max(c["Vmax_DVin_cm_s"]) == pytest.approx(summary["S_cm_s"], rel=5e-3)
    # the IVC pressure P0W = P0 + PA PW(t) with PW normalised to [0, 1] (Eq. 8.22)
    assert np.min(c["p_IVC_P0W_mmHg"]) == pytest.approx(fres.case.P0_IVC_mmHg, abs=0.02)
    assert np.ptp(c["p_IVC_P0W_mmHg"]) == pytest.approx(fres.case.PA_IVC_mmHg, abs=0.05)


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == PNG_MAGIC and data[12:16] == b"IHDR"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


@pytest.mark.parametrize("name", list(FIGURES))
def test_figures_are_valid_non_blank_pngs(written, name):
    from matplotlib.image import imread

    path = written[0] / name
    w, h = _png_size(path.read_bytes())
    assert w >= 900 and h >= 500, (w, h)
    img = imread(path)[..., :3]
    assert img.shape[:2] == (h, w)
    # a plot, not a blank canvas: a good share of non-white pixels, and the model's data drawn in its colour
    assert np.mean(np.any(img < 0.9, axis=-1)) > 0.02
    blue = np.array([int(MODEL_COLOUR[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    assert np.count_nonzero(np.all(np.abs(img - blue) < 0.05, axis=-1)) > 500


def test_figure_data_pressure_paths_and_flows(fres):
    """Figure data against independent numbers: the lumped-circuit estimate of the case
    (tests/fetal/circuit_estimate.py, tolerances of tests/fetal/test_model.py::CIRCUIT_REL), the
    Sec. 8.2.2 reservoir pressures and Haugen's measured flows (Table 8.1-8.3 rows Q_DV_measured,
    Q_LPV_measured), which the thesis' case-2 split reproduces (Sec. 8.4: 0.56, "the same as reported")."""
    est = estimate(fres.case)
    paths = path_pressures(fres)
    dv, lpv = paths
    assert [v[0] for v in dv["vessels"]] == ["IUV"] + [f"DV{k + 1}" for k in range(DV_SEGMENTS)]
    assert [v[0] for v in lpv["vessels"]] == ["IUV", "LPV"]
    assert dv["probes"][0] == "IUV_in" and "DVin1" in dv["probes"] and dv["probes"][-1] == "DVout"
    assert np.all(np.diff(dv["x_mm"]) > 0)
    assert np.all(dv["min"] <= dv["mean"]) and np.all(dv["mean"] <= dv["max"])
    # flow runs down the pressure: UV highest, the IVC end lowest
    assert dv["mean"][0] == pytest.approx(est["p_UV_mmHg"], abs=0.1)
    assert dv["mean"][0] == max(dv["mean"]) and dv["mean"][-1] > dv["end"]["mean"]
    # the IVC reservoir's cycle mean P0 + PA <PW> (Eq. 8.22): 1.4 + 3 x 0.3536 mmHg
    assert dv["end"]["mean"] == pytest.approx(est["p_IVC_mmHg"], rel=1e-6)
    assert dv["end"]["mean"] == pytest.approx(2.461, abs=1e-3)
    assert lpv["end"]["mean"] == pytest.approx(4.3, rel=1e-12)  # P0_HeR, Sec. 8.2.2
    q = flow_distribution(fres)
    m, th = q["model"], q["thesis"]
    assert m["Q_DV"] + m["Q_LPV"] == pytest.approx(m["Q_IUV"], rel=2e-3)  # mass at the junction
    assert m["Q_IUV"] == pytest.approx(205.2 - 108.5, rel=2e-3)  # Eq. 8.21: Q0 = 96.7 ml/min
    assert m["Q_DV"] == pytest.approx(est["Q_DV_ml_min"], rel=0.02)
    # the thesis bars: the case-2 split 0.56 of Q0 is Haugen's measured DV and LPV flows, within the
    # split's rounding (0.005 x 96.7 = 0.48 ml/min)
    assert th["Q_IUV"] == pytest.approx(96.7, rel=1e-12)
    assert th["Q_DV"] == pytest.approx(54.2, abs=0.49) and th["Q_LPV"] == pytest.approx(42.5, abs=0.49)
    assert (th["Q_UV"], th["Q_HeL"]) == pytest.approx((205.2, 108.5), rel=1e-12)
    # the mean drop across the IVC end: Rc_IVC Q_DV (Table 8.3: 0.04 mmHg s/ml) plus Zc Q_DV, Zc = rho c / A
    # of the outlet with the tube's Bramwell-Hill c (the estimate: 4.21 mmHg s/ml, 2.81 mmHg)
    drop = ivc_end_drop(fres)
    q_dv_ml_s = est["Q_DV_ml_min"] / 60.0
    assert drop["R2_part_mmHg"] == pytest.approx(0.04 * q_dv_ml_s, rel=0.02)
    assert drop["series_impedance_part_mmHg"] == pytest.approx(est["Zc_DVout_mmHg_s_ml"] * q_dv_ml_s, rel=0.02)
    assert drop["drop_mmHg"] == pytest.approx(est["p_DVout_mmHg"] - est["p_IVC_mmHg"], rel=0.02)


def test_report_html_is_self_contained_with_figures_and_table(written, fres):
    out, _ = written
    text = (out / "report.html").read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and text.rstrip().endswith("</html>")
    imgs = re.findall(r'<img src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)
    assert len(imgs) == len(FIGURES)
    assert sorted(base64.b64decode(s) for s in imgs) == sorted((out / n).read_bytes() for n in FIGURES)
    # offline: nothing fetched from anywhere
    assert not re.search(r'(src|href)\s*=\s*"(https?:|//)', text) and "<script" not in text
    assert "@import" not in text and "url(" not in text
    # the comparison table: every reference key with model and thesis values
    table = text[text.index('id="comparison"'):text.index('id="figures"')]
    for key, ref in REFERENCE_CASE2.items():
        row = re.search(rf"<tr><td class=\"l\"><code>{key}</code></td>(.*?)</tr>", table)
        assert row, key
        cells = re.findall(r"<td>(.*?)</td>", row.group(1))
        assert any(c == f"{ref:.1f}" or c == f"{ref:.2f}" or c == f"{ref:.3f}" for c in cells), (key, cells)
    assert f"{fres.outputs['Qsplit_DV_IUV']:.2f}" in table
    for section in ("Why the 1D model differs", "Scenario parameters", "How to reproduce", "venosus demo"):
        assert section in text
    assert "&rho;c/A" in text and "vena contracta" in text


def test_demo_cli_writes_the_report_and_prints_the_table(fres, tmp_path, monkeypatch, capsys):
    import venosus.fetal.run as run_mod

    seen = []

    def fake_run_case(case, progress=None, calibrate=True):
        seen.append(case)
        return fres  # the module's reference run: the demo's wiring without a second run

    monkeypatch.setattr(run_mod, "run_case", fake_run_case)
    rc = main(["demo", "--out", str(tmp_path / "d"), "--no-progress"])
    out = capsys.readouterr().out
    assert rc == 0
    assert seen == [FetalCase()]  # the built-in 'reference' scenario is the 36-week reference case
    assert "Qsplit_DV_IUV" in out and f"{REFERENCE_CASE2['Qsplit_DV_IUV']:.2f}" in out
    assert f"{fres.outputs['Vmax_DVin_cm_s']:.1f}" in out and "report.html" in out
    assert {p.name for p in (tmp_path / "d").iterdir()} == {"summary.json", "histories.csv", "report.html",
                                                           *FIGURES}
    import venosus.report.write as report_mod

    written_for = []
    monkeypatch.setattr(report_mod, "write_outputs",
                        lambda res, out, scenario=None: written_for.append(scenario) or {"report": out})
    rc = main(["demo", "--out", str(tmp_path / "e"), "--no-progress", "--scenario", "case6"])
    assert rc == 0 and seen[-1].D_DVout_mm == 1.6 and seen[-1].D_DVin_mm == 1.6
    assert written_for == ["case6"]


def test_demo_unknown_scenario_is_a_one_line_error(tmp_path, capsys):
    rc = main(["demo", "--out", str(tmp_path), "--scenario", "no-such-scenario"])
    err = capsys.readouterr().err
    assert rc == 2 and "no-such-scenario" in err and "reference" in err and len(err.strip().splitlines()) == 1
    assert not any(tmp_path.iterdir())


@pytest.mark.slow
def test_demo_end_to_end_well_under_a_minute(tmp_path):
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "venosus.cli", "demo", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=120)
    wall = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr
    assert wall < 45, f"venosus demo took {wall:.1f} s"
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["periodic"] is True and math.isfinite(summary["Qsplit_DV_IUV"])
    assert (tmp_path / "report.html").stat().st_size > 100_000


# -- the thesis row follows the scenario (thesis_case) --------------------------------------------------
@pytest.fixture(scope="module")
def case6(tmp_path_factory):
    seen = []
    res = run_case(load_scenario("case6"), progress=seen.append)
    out = tmp_path_factory.mktemp("fetal-report-case6")
    write_outputs(res, out, scenario="case6")
    return res, out, seen


def _table_cells(text, key):
    table = text[text.index('id="comparison"'):text.index('id="figures"')]
    row = re.search(rf"<tr><td class=\"l\"><code>{key}</code></td>(.*?)</tr>", table)
    return re.findall(r"<td>(.*?)</td>", row.group(1)) if row else None


def test_case6_report_compares_with_table_8_4_case_6(case6):
    res, out, _ = case6
    assert res.case.thesis_case == 6
    ref = thesis_reference(res.case)
    assert ref["Qsplit_DV_IUV"] == 0.31 and ref["Vmax_DVin_cm_s"] == 39.0 and "Q_DV_over_Q_UV" not in ref
    rows = comparison_rows(res)
    assert [r["key"] for r in rows] and {r["key"] for r in rows} == set(ref)
    for r in rows:
        assert r["thesis"] == ref[r["key"]] and r["model"] == pytest.approx(res.outputs[r["key"]])
        assert r["thesis"] != REFERENCE_CASE2[r["key"]] or r["key"] in ("h_IUV",), r["key"]
    # h_DVin of the scenario (0.69) is not that of row 6 (0.64): a difference, not a shared input
    h = {r["key"]: r for r in rows}
    assert not h["h_DVin"]["shared_input"] and h["h_IUV"]["shared_input"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["reference"]["thesis_case"] == 6 and summary["reference"]["values"] == ref
    assert "case 6" in summary["reference"]["source"] and "D_DVout = 1.6 mm" in summary["reference"]["source"]
    assert summary["changed_from_reference"] == {"D_DVout_mm": 1.6}  # thesis_case labels, is no input
    text = (out / "report.html").read_text(encoding="utf-8")
    assert "Table 8.4 case 6" in text and "Table 8.4 case 2)" not in text.split('id="differences"')[0]
    for key, value in ref.items():
        cells = _table_cells(text, key)
        assert cells and any(c in (f"{value:.1f}", f"{value:.2f}", f"{value:.3f}") for c in cells), (key, cells)
    assert _table_cells(text, "Q_DV_over_Q_UV") is None  # Haugen's 0.26 belongs to case 2 only
    # Table 8.4 row 6's split of Q0 (Eq. 8.21), by hand: 0.31 x 96.7 = 29.977 ml/min
    assert flow_distribution(res)["thesis"]["Q_DV"] == pytest.approx(29.977, abs=1e-3)


def test_run_case_reports_pass_and_cycle_not_a_fraction(case6):
    res, _, seen = case6
    assert seen and all(isinstance(p, RunProgress) for p in seen)
    last = seen[-1]
    assert last.calibration_pass == len(res.calibration)
    assert last.cycle == res.calibration[-1]["cycles"] < last.max_cycles == res.case.max_cycles
    assert len(last.passes_done) == len(res.calibration) - 1
    text = last.describe()
    assert f"calibration pass {last.calibration_pass}, cycle {last.cycle}" in text
    assert f"periodic at change < {res.case.tolerance_mmHg:g} mmHg" in text and len(text) <= 66
    cycles = [p.cycle for p in seen if p.calibration_pass == 1]
    assert cycles == sorted(cycles) and cycles[0] >= 1


def test_thesis_case_0_gives_a_report_without_comparison(fres, tmp_path):
    from venosus.cli.demo import summary_table
    from rich.console import Console

    none = dataclasses.replace(fres, case=fres.case.replace(thesis_case=0, name="not a Table 8.4 case"))
    assert thesis_reference(none.case) == {} and comparison_rows(none) == []
    assert flow_distribution(none)["thesis"] is None
    assert "no thesis Table 8.4 row" in reference_source(none.case)
    paths = write_outputs(none, tmp_path, scenario="x.yaml")
    summary = json.loads(paths["summary"].read_text())
    assert summary["reference"]["values"] == {} and summary["reference"]["thesis_case"] == 0
    text = paths["report"].read_text(encoding="utf-8")
    assert "no thesis row to compare with" in text and "difference<br>" not in text
    cells = _table_cells(text, "Qsplit_DV_IUV")
    assert cells == ["-", f"{fres.outputs['Qsplit_DV_IUV']:.2f}"]  # unit, model; no thesis value
    from matplotlib.image import imread

    orange = np.array([int(THESIS_COLOUR[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    for name in ("comparison.png", "flow_distribution.png"):
        img = imread(tmp_path / name)[..., :3]
        assert np.count_nonzero(np.all(np.abs(img - orange) < 0.05, axis=-1)) < 50, name  # no thesis bars
    console = Console(width=120, record=True)
    console.print(summary_table(none))
    out = console.export_text()
    assert "no thesis Table 8.4 row" in out and "Qsplit_DV_IUV" in out


def test_fetal_run_cli_passes_the_scenario_to_the_report(fres, tmp_path, monkeypatch):
    import venosus.report.write as report_mod
    import venosus.fetal.run as run_mod

    monkeypatch.setattr(run_mod, "run_case", lambda case, progress=None, calibrate=True: fres)
    written_for = []
    monkeypatch.setattr(report_mod, "write_outputs",
                        lambda res, out, scenario=None: written_for.append(scenario) or {"report": out})
    assert main(["fetal", "run", "case6", "--out", str(tmp_path), "--no-progress"]) == 0
    assert written_for == ["case6"]
