"""``venosus oned check`` and ``venosus oned run`` on small networks.

``run`` writes DIR/probes.csv (t, then NAME.p, NAME.q, NAME.A per probe, SI, a row at least every
1 ms), DIR/summary.json and PNG plots; ``--t-end``/``--cycles`` override the file; a run that becomes
unstable exits 2 with a one-line message, and the rows written before stay readable.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from tests.conftest import BENCHMARKS, REPO as ROOT, require
from venosus.cli import main

IBIF = BENCHMARKS / "boileau2015" / "ibif" / "ibif.yaml"
SUMMARY_KEYS = ("steps", "dt", "wall_time_s", "node_updates_per_s", "volume_in_m3", "volume_out_m3",
                "stored_volume_change_m3", "cycles", "converged")


def tiny(**solver) -> dict:
    """Two vessels of 11 nodes, v1 -> v2, a small steady inflow, a non-reflecting outlet."""
    law = {"laplace": {"beta": 3.0e5}}
    return {
        "blood": {"density": 1000.0},
        "solver": {"t_end": 0.05, **solver},
        "vessels": [
            {"name": "v1", "length": 0.02, "nodes": 11, "area": 1.0e-4, "wall": law},
            {"name": "v2", "length": 0.02, "nodes": 11, "area": 1.0e-4, "wall": law},
        ],
        "junctions": [["v1.outlet", "v2.inlet"]],
        "boundaries": {"v1.inlet": {"inflow": {"gaussian": {"peak": 1.0e-6, "t0": 0.01, "sigma": 0.003}}},
                       "v2.outlet": {"reflection": 0.0}},
        "probes": {"P1": "v1@0.5", "out": "v2@1"},
    }


def write(tmp_path: Path, data: dict, name: str = "tiny.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def read_probes(path: Path) -> tuple[list[str], np.ndarray]:
    with path.open() as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float).reshape(-1, len(rows[0]))


def run(capsys, *argv) -> tuple[int, str, str]:
    rc = main(["oned", "run", *map(str, argv), "--no-progress"])
    out = capsys.readouterr()
    return rc, out.out, out.err


# -- check --------------------------------------------------------------------------------------------

def test_check_ok(tmp_path, capsys):
    path = write(tmp_path, tiny())
    assert main(["oned", "check", str(path)]) == 0
    out = capsys.readouterr()
    assert out.err == ""
    assert out.out.strip() == f"{path}: ok: 2 vessels, 22 nodes, 1 junction, 2 boundaries, 2 probes"


def test_check_writes_nothing(tmp_path, capsys):
    path = write(tmp_path, tiny())
    before = set(tmp_path.iterdir())
    assert main(["oned", "check", str(path)]) == 0
    assert set(tmp_path.iterdir()) == before


@pytest.mark.parametrize("path", [IBIF, ROOT / "examples" / "oned" / "bifurcation.yaml"], ids=["ibif", "bifurcation"])
def test_check_shipped_networks(capsys, path):
    require(path)
    assert main(["oned", "check", str(path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{path}: ok: 3 vessels")


def test_check_error_exit_status(tmp_path, capsys):
    d = tiny()
    d["vessels"][0]["length"] = -1.0
    path = write(tmp_path, d)
    assert main(["oned", "check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "vessels[0].length" in err and "-1" in err


# -- run ----------------------------------------------------------------------------------------------

def test_run_outputs(tmp_path, capsys):
    path = write(tmp_path, tiny())
    out = tmp_path / "res"
    rc, stdout, err = run(capsys, path, "--out", out)
    assert rc == 0, err
    assert str(out) in stdout
    header, data = read_probes(out / "probes.csv")
    assert header == ["t", "P1.p", "P1.q", "P1.A", "out.p", "out.q", "out.A"]
    t = data[:, 0]
    assert t[0] == 0.0 and t[-1] == pytest.approx(0.05, abs=1e-12)
    assert np.all(np.diff(t) > 0) and np.max(np.diff(t)) <= 1e-3 * (1 + 1e-9)
    assert np.all(np.isfinite(data))
    # SI: areas near the 1e-4 m^2 reference, pressures in Pa, flows in m^3/s
    assert np.allclose(data[:, 3], 1e-4, rtol=0.05) and np.allclose(data[:, 6], 1e-4, rtol=0.05)
    assert data[0, 1] == 0.0 and np.max(data[:, 1]) > 0.1
    assert 0.3e-6 < np.max(data[:, 2]) < 3e-6  # the 1e-6 m^3/s pulse passes P1
    # the pulse (volume sqrt(2 pi) sigma peak) has left through the non-reflecting outlet by t = 0.05 s
    s = json.loads((out / "summary.json").read_text())
    for key in SUMMARY_KEYS:
        assert key in s, key
    assert s["steps"] > 0 and s["dt"] > 0 and s["steps"] * s["dt"] >= 0.05 * (1 - 1e-9)  # the mean step
    assert s["wall_time_s"] > 0 and s["node_updates_per_s"] > 0
    pulse = math.sqrt(2 * math.pi) * 0.003 * 1e-6
    assert s["volume_in_m3"] == pytest.approx(pulse, rel=0.02)
    assert s["volume_in_m3"] - s["volume_out_m3"] == pytest.approx(s["stored_volume_change_m3"],
                                                                   rel=1e-6, abs=1e-15)
    assert s["cycles"] is None and s["converged"] is None
    pngs = sorted(out.glob("*.png"))
    assert pngs
    for png in pngs:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 1000


def test_run_t_end_override(tmp_path, capsys):
    path = write(tmp_path, tiny())
    out = tmp_path / "short"
    rc, _, err = run(capsys, path, "--out", out, "--t-end", 0.0123)
    assert rc == 0, err
    _, data = read_probes(out / "probes.csv")
    assert data[-1, 0] == pytest.approx(0.0123, abs=1e-12)
    assert np.max(np.diff(data[:, 0])) <= 1e-3 * (1 + 1e-9)
    assert json.loads((out / "summary.json").read_text())["t_end"] == pytest.approx(0.0123)


def test_run_cycles_override(tmp_path, capsys):
    d = tiny()
    d["solver"] = {"cycles": 5}
    d["boundaries"]["v1.inlet"] = {"inflow": {"fourier": {"period": 0.01, "mean": 1e-6, "sin": [5e-7]}}}
    path = write(tmp_path, d)
    out = tmp_path / "cyc"
    rc, _, err = run(capsys, path, "--out", out, "--cycles", 2)
    assert rc == 0, err
    _, data = read_probes(out / "probes.csv")
    assert data[-1, 0] == pytest.approx(0.02, abs=1e-12)
    s = json.loads((out / "summary.json").read_text())
    assert s["cycles"] == 2


def test_run_bad_overrides(tmp_path, capsys):
    path = write(tmp_path, tiny())
    for extra in (["--t-end", "0"], ["--t-end", "-1"], ["--cycles", "0"], ["--cycles", "2", "--t-end", "0.1"]):
        rc, _, err = run(capsys, path, "--out", tmp_path / "x", *extra)
        assert rc == 2 and err.count("\n") == 1, (extra, err)
        assert ("--t-end" in err) or ("--cycles" in err)


def test_run_bad_file_is_one_line(tmp_path, capsys):
    d = tiny()
    d["probes"]["P3"] = "v3@0.5"
    rc, _, err = run(capsys, write(tmp_path, d), "--out", tmp_path / "x")
    assert rc == 2 and err.count("\n") == 1 and "probes.P3" in err and "'v3'" in err


def _unstable(capsys, tmp_path, d):
    out = tmp_path / "bad"
    rc, _, err = run(capsys, write(tmp_path, d), "--out", out)
    assert rc == 3  # a failed computation (README, "Exit status")
    assert err.count("\n") == 1 and "Traceback" not in err
    header, data = read_probes(out / "probes.csv")  # what was written stays readable
    assert header[0] == "t" and len(header) == 7
    assert np.all(np.isfinite(data))
    return err, data, out


def test_run_cfl_above_one_stops(tmp_path, capsys):
    d = tiny(dt=1e-3)  # dz = 0.1 mm, c ~ 1.2 m/s: CFL ~ 12
    for v in d["vessels"]:
        v["nodes"] = 201
    err, data, _ = _unstable(capsys, tmp_path, d)
    assert "CFL" in err and "> 1" in err and "t = 0" in err and "dt = 0.001" in err
    assert data.shape[0] >= 1 and data[0, 0] == 0.0


def test_run_cfl_message_names_vessel_and_node(tmp_path, capsys):
    d = tiny(dt=1e-3)
    for v in d["vessels"]:
        v["nodes"] = 201
    err, _, _ = _unstable(capsys, tmp_path, d)
    assert "vessel 'v" in err and "node" in err


def test_run_huge_inflow_stops_with_rows_kept(tmp_path, capsys):
    d = tiny()
    d["boundaries"]["v1.inlet"] = {"inflow": {"gaussian": {"peak": 5.0e-3, "t0": 0.04, "sigma": 0.01}}}
    err, data, out = _unstable(capsys, tmp_path, d)
    assert "vessel 'v1'" in err and "node" in err and "t = " in err
    t_fail = float(err.split("t = ")[1].split()[0])
    assert 0.001 < t_fail < 0.05
    # every row up to the failure is in the file, 1 ms apart, none after it
    t = data[:, 0]
    assert t[0] == 0.0 and t[-1] <= t_fail and t_fail - t[-1] <= 1e-3 * (1 + 1e-9)
    assert np.max(np.diff(t)) <= 1e-3 * (1 + 1e-9)
    assert data[-1, 2] > 1e-5  # the inflow had grown well past the steady level before it failed
    s = json.loads((out / "summary.json").read_text())
    assert s.get("status") == "failed" and s.get("t_reached") == pytest.approx(t_fail, rel=1e-5)


def test_run_suction_stops(tmp_path, capsys):
    d = tiny()
    d["boundaries"]["v1.inlet"] = {"inflow": {"gaussian": {"peak": -5.0e-3, "t0": 0.04, "sigma": 0.01}}}
    err, data, _ = _unstable(capsys, tmp_path, d)
    assert "vessel 'v1'" in err and "node" in err and "t = " in err
    assert data[-1, 3] < 1e-4  # the area had fallen before the run stopped


def test_run_with_added_probe_writes_its_columns(tmp_path, capsys):
    """--probe NAME=VESSEL@FRACTION adds a probe; at a node it equals the node's own probe."""
    path = write(tmp_path, tiny())
    out = tmp_path / "o"
    assert main(["oned", "run", str(path), "--out", str(out), "--no-progress", "--probe", "end=v2@1.0"]) == 0
    header, data = read_probes(out / "probes.csv")
    assert "end.p" in header and "out.p" in header
    # 'out' is v2@1 in the file: the same node, so the same values
    assert np.array_equal(data[:, header.index("end.p")], data[:, header.index("out.p")])
    assert main(["oned", "run", str(path), "--out", str(out), "--no-progress", "--probe", "x=nope@0.5"]) == 2
    assert "--probe" in capsys.readouterr().err
