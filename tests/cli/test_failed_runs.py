"""A failed run keeps what it computed, and its message says exactly what the files hold (issue 9)."""

from __future__ import annotations

import csv
import json
import re
import time

import numpy as np
import pytest
import yaml

from venosus.cli import main


def _network(tmp_path, t0=0.05, **solver):
    law = {"laplace": {"beta": 3.0e5}}
    d = {
        "blood": {"density": 1000.0},
        "solver": solver,
        "vessels": [{"name": "v1", "length": 0.02, "nodes": 11, "area": 1.0e-4, "wall": law},
                    {"name": "v2", "length": 0.02, "nodes": 11, "area": 1.0e-4, "wall": law}],
        "junctions": [["v1.outlet", "v2.inlet"]],
        "boundaries": {"v1.inlet": {"inflow": {"gaussian": {"peak": 5.0e-3, "t0": t0, "sigma": 0.01}}},
                       "v2.outlet": {"reflection": 0.0}},
        "probes": {"P1": "v1@0.5"},
    }
    path = tmp_path / "net.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    return path


def _rows(path):
    with path.open() as fh:
        rows = list(csv.reader(fh))
    return np.array(rows[1:], dtype=float)


def test_periodic_run_that_fails_mid_cycle_keeps_the_rows_of_that_cycle(tmp_path, capsys):
    # 0.04 s cycles, 1 ms output: a whole cycle of rows is one chunk of the run loop; the inflow blows
    # up in the second cycle, so the bug this guards against dropped the rows of that cycle
    net = _network(tmp_path, t0=0.075, cycles=4, period=0.04, output_interval=1e-3)
    out = tmp_path / "out"
    rc = main(["oned", "run", str(net), "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 3 and err.count("\n") == 1
    t = _rows(out / "probes.csv")[:, 0]
    t_fail = float(re.search(r"t = ([0-9.e+-]+) s", err).group(1))
    assert 0.04 < t_fail < 0.08                      # in the second cycle
    assert t_fail - 1e-3 * (1 + 1e-9) <= t[-1] <= t_fail  # every output time before the failure is there
    # the message states the file's true last time and row count
    claimed = re.search(r"rows t = 0 \.\.\. ([0-9.e+-]+) s \((\d+) output times", err)
    assert claimed and float(claimed.group(1)) == float(f"{t[-1]:.6g}") and int(claimed.group(2)) == t.size
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "failed" and s["probes_csv_rows"] == t.size and s["probes_csv_last_t"] == t[-1]


def test_periodicity_not_met_is_a_failed_run_with_results_kept(tmp_path, capsys):
    # a pulse at t0 = 0.05 s in 0.02 s "cycles": cycle-to-cycle changes of order 1 Pa, tolerance 1e-6 Pa
    net = _network(tmp_path, cycles=3, period=0.02, tolerance=1e-6)
    d = yaml.safe_load(net.read_text())
    d["boundaries"]["v1.inlet"]["inflow"]["gaussian"]["peak"] = 1e-6
    net.write_text(yaml.safe_dump(d))
    out = tmp_path / "out"
    rc = main(["oned", "run", str(net), "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 3 and "not periodic after 3 cycles" in err and "solver.tolerance" in err
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "not_periodic" and s["converged"] is False
    assert (out / "probes.png").stat().st_size > 0 and _rows(out / "probes.csv").shape[0] == 61
    # the same run with --cycles on the command line asks for exactly 3 cycles: a success
    rc = main(["oned", "run", str(net), "--out", str(tmp_path / "fixed"), "--cycles", "3", "--no-progress"])
    assert rc == 0


def test_unwritable_out_is_refused_before_computing(tmp_path, capsys):
    net = _network(tmp_path, t_end=0.01)
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    for bad in (blocker, blocker / "sub", "/dev/null"):
        rc = main(["oned", "run", str(net), "--out", str(bad), "--no-progress"])
        err = capsys.readouterr().err
        assert rc == 2 and err.count("\n") == 1 and "--out" in err, err
    (tmp_path / "o" / "summary.json").mkdir(parents=True)
    rc = main(["oned", "run", str(net), "--out", str(tmp_path / "o"), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "summary.json is a folder" in err
    assert not (tmp_path / "o" / "probes.csv").exists()  # nothing was computed


def test_fetal_run_that_is_not_periodic_writes_its_last_cycles_and_exits_3(tmp_path, capsys):
    scen = tmp_path / "short.yaml"
    scen.write_text(yaml.safe_dump({"parameters": {"max_cycles": 2, "tolerance_mmHg": 1e-7}}))
    out = tmp_path / "out"
    rc = main(["fetal", "run", str(scen), "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 3 and err.count("\n") == 1
    assert "no periodic state within 2 cycles" in err and "tolerance_mmHg = 1e-07" in err and str(out) in err
    s = json.loads((out / "summary.json").read_text())
    assert s["periodic"] is False and s["cycles"] == 2
    assert (out / "report.html").stat().st_size > 0 and (out / "histories.csv").stat().st_size > 0


@pytest.mark.parametrize("command", ["fetal run reference", "demo --scenario reference"])
def test_fetal_and_demo_out_is_checked_before_the_run(tmp_path, capsys, command):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    (tmp_path / "o" / "report.html").mkdir(parents=True)
    for bad, expected in ((blocker, "is not a folder"), (tmp_path / "o", "report.html is a folder")):
        t0 = time.perf_counter()
        rc = main([*command.split(), "--out", str(bad), "--no-progress"])
        err = capsys.readouterr().err
        assert rc == 2 and expected in err and err.count("\n") == 1
        assert time.perf_counter() - t0 < 5.0  # refused before the 10-s run
    assert not (tmp_path / "o" / "summary.json").exists()


def test_a_failed_write_at_the_end_keeps_the_data_files(tmp_path, capsys, monkeypatch):
    from venosus.report import plots, write

    def broken(fres, path):
        raise OSError(28, "No space left on device")

    monkeypatch.setitem(write.FIGURES, "dv_velocity.png", broken)
    monkeypatch.setitem(plots.FIGURES, "dv_velocity.png", broken)
    out = tmp_path / "out"
    rc = main(["fetal", "run", "reference", "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 4 and err.count("\n") == 1 and "No space left on device" in err
    assert "histories.csv" in err and "summary.json" in err  # named as written
    assert json.loads((out / "summary.json").read_text())["periodic"] is True


def test_binary_scenario_file_is_a_one_line_error(tmp_path, capsys):
    scen = tmp_path / "s.yaml"
    scen.write_bytes(b"\xff\xfe\x00\x01parameters")
    rc = main(["fetal", "run", str(scen), "--out", str(tmp_path / "o"), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "scenario file is not a text file" in err
