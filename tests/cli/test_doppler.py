"""``venosus doppler flow`` through the dispatcher (venosus.cli.main)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from venosus.cli import main

T = 0.43
DT = 0.005


def run_json(capsys, *argv):
    rc = main(["doppler", "flow", *argv, "--json"])
    out = capsys.readouterr().out
    assert rc == 0, out
    return json.loads(out)


def write_trace(path, header, t, y):
    path.write_text(header + "\n" + "".join(f"{a:.6f},{b:.6f}\n" for a, b in zip(t, y)))
    return str(path)


def test_haugen_dv_example_json(capsys):
    res = run_json(capsys, "--vmax-cm-s", "65", "--diameter-mm", "1.6", "--h", "0.69")
    assert res["Q_ml_min"] == pytest.approx(54.1, abs=0.05)  # Haugen et al.: 54.2 ml/min at 36 weeks
    # first-order sd with the defaults h_sd = 0.02, diameter_sd = 0.1 mm
    rel = np.hypot(0.02 / 0.69, 2 * 0.1 / 1.6)
    assert res["Q_sd_ml_min"] == pytest.approx(res["Q_ml_min"] * rel, rel=1e-9)
    assert res["PIV"] is None and res["DPI"] is None
    assert res["h_sd"] == 0.02 and res["diameter_sd_mm"] == 0.1


def test_haugen_dv_example_table(capsys):
    rc = main(["doppler", "flow", "--vmax-cm-s", "65", "--diameter-mm", "1.6", "--h", "0.69"])
    out = capsys.readouterr().out
    assert rc == 0 and "Q (ml/min)" in out and "54.1" in out and "6.9" in out


def test_monte_carlo_agrees_with_first_order(capsys):
    res = run_json(capsys, "--vmax-cm-s", "65", "--diameter-mm", "1.6", "--h", "0.69",
                   "--monte-carlo", "40000", "--seed", "3")
    mc = res["monte_carlo"]
    assert mc["Q_mean_ml_min"] == pytest.approx(res["Q_ml_min"], rel=0.01)
    assert mc["Q_sd_ml_min"] == pytest.approx(res["Q_sd_ml_min"], rel=0.03)
    assert mc["Q_p2_5_ml_min"] < res["Q_ml_min"] < mc["Q_p97_5_ml_min"]


def test_traces_give_piv_dpi_and_mean_area(tmp_path, capsys):
    t = np.arange(0.0, T, DT)
    w = 2 * np.pi / T
    v = write_trace(tmp_path / "v.csv", "t_s,vmax_cm_s", t, 65 + 17 * np.sin(w * t))
    d = write_trace(tmp_path / "d.csv", "t_s,d_mm", t, 1.6 * (1 + 0.035 * np.sin(w * t + 0.5)))
    res = run_json(capsys, "--vmax-trace", v, "--diameter-trace", d, "--h", "0.69", "--period-s", str(T))
    assert res["vmax_mean_cm_s"] == pytest.approx(65, rel=1e-5)
    assert res["PIV"] == pytest.approx(34 / 65, rel=1e-4)
    assert res["DPI"] == pytest.approx(1.035 / 0.965 - 1, rel=1e-4)
    a_mean = np.pi / 4 * 1.6 ** 2 * (1 + 0.035 ** 2 / 2)  # mean of pi D(t)^2 / 4, mm^2
    assert res["A_mean_mm2"] == pytest.approx(a_mean, rel=1e-5)
    assert res["Q_ml_min"] == pytest.approx(0.69 * 65e-2 * a_mean * 1e-6 * 6e7, rel=1e-5)


def test_trace_record_without_period(tmp_path, capsys):
    t = np.linspace(0.0, T, 87)
    v = write_trace(tmp_path / "v.csv", "t_s,vmax_cm_s", t, 60 + 10 * np.cos(2 * np.pi * t / T))
    res = run_json(capsys, "--vmax-trace", v, "--diameter-mm", "1.6", "--h", "0.69")
    assert res["PIV"] == pytest.approx(20 / 60, rel=1e-4)


def bad(tmp_path, capsys, name, text, kind="vmax"):
    p = tmp_path / name
    p.write_text(text)
    opt = ["--vmax-trace", str(p), "--diameter-mm", "1.6"] if kind == "vmax" else \
        ["--vmax-cm-s", "65", "--diameter-trace", str(p)]
    rc = main(["doppler", "flow", *opt, "--h", "0.69"])
    cap = capsys.readouterr()
    assert rc == 2
    assert "Traceback" not in cap.err and str(p) in cap.err
    return cap.err


GOOD_ROWS = "".join(f"{0.005 * i:.3f},{60 + i}\n" for i in range(10))


def test_non_monotone_time(tmp_path, capsys):
    err = bad(tmp_path, capsys, "v.csv", "t_s,vmax_cm_s\n0.000,60\n0.005,61\n0.010,62\n0.008,63\n0.015,64\n")
    assert "line 5" in err and "'t_s'" in err and "'0.008'" in err and "strictly increasing" in err


def test_gap_in_time(tmp_path, capsys):
    rows = "".join(f"{0.005 * i:.3f},60\n" for i in range(6)) + "".join(f"{0.1 + 0.005 * i:.3f},60\n" for i in range(6))
    err = bad(tmp_path, capsys, "v.csv", "t_s,vmax_cm_s\n" + rows)
    assert "gap" in err and "lines 7-8" in err and "'t_s'" in err and "0.025" in err


def test_negative_diameter(tmp_path, capsys):
    err = bad(tmp_path, capsys, "d.csv", "t_s,d_mm\n0.000,1.6\n0.005,1.61\n0.010,-0.3\n0.015,1.6\n0.020,1.6\n",
              kind="d")
    assert "line 4" in err and "'d_mm'" in err and "'-0.3'" in err and "> 0" in err


def test_bad_header_and_values(tmp_path, capsys):
    err = bad(tmp_path, capsys, "v.csv", "t,vmax_cm_s\n" + GOOD_ROWS)
    assert "line 1" in err and "header" in err and "t_s,vmax_cm_s" in err
    err = bad(tmp_path, capsys, "v.csv", "t_s,vmax_cm_s\n0.0,60\n0.005,6o\n" + GOOD_ROWS)
    assert "line 3" in err and "'vmax_cm_s'" in err and "'6o'" in err and "not a number" in err
    err = bad(tmp_path, capsys, "v.csv", "t_s,vmax_cm_s\n0.0,60,1\n" + GOOD_ROWS)
    assert "line 2" in err and "expected 2" in err
    err = bad(tmp_path, capsys, "v.csv", "# exported\nt_s,vmax_cm_s\n0.0,60\n0.005,nan\n")
    assert "line 4" in err and "not finite" in err
    err = bad(tmp_path, capsys, "v.csv", "t_s,vmax_cm_s\n0.0,60\n0.005,61\n")
    assert "2 samples" in err and "at least 4" in err


def test_missing_file_and_bad_numbers(tmp_path, capsys):
    missing = tmp_path / "nope.csv"
    assert main(["doppler", "flow", "--vmax-trace", str(missing), "--diameter-mm", "1.6", "--h", "0.69"]) == 2
    assert "cannot read the trace" in (err := capsys.readouterr().err) and "No such file" in err
    for argv, needle in ((["--h", "0"], "--h"), (["--h", "0.69", "--h-sd", "-1"], "--h-sd"),
                         (["--h", "0.69", "--monte-carlo", "1"], "--monte-carlo")):
        assert main(["doppler", "flow", "--vmax-cm-s", "65", "--diameter-mm", "1.6", *argv]) == 2
        err = capsys.readouterr().err
        assert needle in err and "Traceback" not in err
    assert main(["doppler", "flow", "--vmax-cm-s", "65", "--diameter-mm", "-1.6", "--h", "0.69"]) == 2
    assert "--diameter-mm -1.6" in capsys.readouterr().err
