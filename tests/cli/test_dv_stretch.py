"""``venosus dv stretch`` (venosus.cli.dv_stretch) with the static analysis replaced by a linear
stand-in of known root: the file it writes, its resume, and its refusals before any meshing."""

import json

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402,F401  (before dolfinx)

pytest.importorskip("dolfinx")

from venosus.cli import main  # noqa: E402
from venosus.threed import end_stretch as es  # noqa: E402

A = np.array([[0.5, -0.2, 0.7], [0.1, 0.8, -0.3], [0.0, 0.2, 0.3]])
ROOT = np.array([2.0, 1.1, 0.9])


@pytest.fixture
def stand_in(monkeypatch):
    from venosus.threed import mesh as mesh_mod

    calls = []

    def evaluation(comm, geom, grid, pressures, log=None):
        def evaluate(dL):
            calls.append(dict(dL))
            e = np.array([dL[k] for k in es.ENDS]) - ROOT
            return {"shift_mm": list(A @ e + 0.05 * e ** 2), "ratio": {"D_DVin": 1.4}}
        return evaluate

    monkeypatch.setattr(mesh_mod, "calibrated", lambda comm, g: (g, None))
    monkeypatch.setattr(es, "static_evaluation", evaluation)
    return calls


def test_dv_stretch_writes_the_calibrated_delta_l_and_resumes_from_its_file(tmp_path, stand_in, capsys):
    rc = main(["dv", "stretch", "--pressures-mmhg", "9.8,9.6,7.4", "--tol-mm", "1e-4", "--max-iter", "12",
               "--out", str(tmp_path / "a")])
    assert rc == 0
    rec = json.loads((tmp_path / "a" / "end_stretch.json").read_text())
    assert rec["converged"] and rec["residual_mm"] <= 1e-4
    assert [rec["delta_L_mm"][k] for k in es.ENDS] == pytest.approx(list(ROOT), abs=1e-3)
    assert rec["design_pressures_mmHg"] == pytest.approx({"P_IUV": 9.8, "P_LPV": 9.6, "P_DV": 7.4})
    assert len(rec["history"]) == len(stand_in) == 4 + rec["iterations"]
    assert "--delta-l-mm " in capsys.readouterr().out
    n = len(stand_in)
    rc = main(["dv", "stretch", "--pressures-mmhg", "9.8,9.6,7.4", "--tol-mm", "1e-4", "--max-iter", "12",
               "--resume", str(tmp_path / "a" / "end_stretch.json"), "--out", str(tmp_path / "b")])
    again = json.loads((tmp_path / "b" / "end_stretch.json").read_text())
    assert rc == 0 and len(stand_in) == n and again["delta_L_mm"] == rec["delta_L_mm"]  # all replayed
    rc = main(["dv", "stretch", "--pressures-mmhg", "9.8,9.6,7.0", "--resume", str(tmp_path / "a" / "end_stretch.json"),
               "--out", str(tmp_path / "c")])
    assert rc != 0 and "made at P_DV = 7.4" in capsys.readouterr().err and not (tmp_path / "c").exists()


def test_a_calibration_short_of_steps_keeps_its_analyses(tmp_path, stand_in, capsys):
    rc = main(["dv", "stretch", "--pressures-mmhg", "9.8,9.6,7.4", "--tol-mm", "1e-9", "--max-iter", "1",
               "--out", str(tmp_path / "a")])
    err = capsys.readouterr().err
    rec = json.loads((tmp_path / "a" / "end_stretch.json").read_text())
    assert rc != 0 and "after 1 steps" in err and "converged: false" in err and len(err.strip().splitlines()) == 1
    assert rec["converged"] is False and len(rec["history"]) == 5


@pytest.mark.parametrize("flags, message", [
    (["--delta-l-mm", "1,2"], "--delta-l-mm '1,2': expected three lengths IUV,DV,LPV in mm"),
    (["--delta-l-mm", "1,2,9"], "--delta-l-mm: LPV = 9.0 mm"),
    (["--tol-mm", "0"], "--tol-mm"),
    (["--max-iter", "0"], "--max-iter 0"),
    (["--pressures-mmhg", "9,8"], "expected P_IUV,P_LPV,P_DV"),
])
def test_bad_flags_are_refused_before_any_analysis(tmp_path, stand_in, capsys, flags, message):
    rc = main(["dv", "stretch", *flags, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc != 0 and message in err and len(err.strip().splitlines()) == 1
    assert stand_in == [] and not (tmp_path / "o").exists()
