"""``venosus dv`` beyond ``dv pipe`` (tests/threed/test_mpi.py): ``dv mesh`` of a Table 8.4 case checked
against the thesis diameters, and bad arguments refused with one line and exit status 2 before any
meshing or solving."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402  (before dolfinx)

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

from venosus.cli import main  # noqa: E402


def one_line_error(capsys, argv, status=2):
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == status, (argv, rc, err)
    assert len(err.strip().splitlines()) == 1 and err.startswith("venosus dv: error: "), err
    assert "Traceback" not in err
    return err


@pytest.fixture
def no_meshing(monkeypatch):
    """Any meshing, isthmus calibration or CFD run fails the test: errors must come before them."""
    from venosus.threed import cfd, mesh

    def refuse(*args, **kwargs):
        raise AssertionError("reached meshing / solving: the argument was not checked first")

    for mod, name in ((mesh, "calibrated"), (mesh, "bifurcation_mesh"), (cfd, "run")):
        monkeypatch.setattr(mod, name, refuse)


# -- dv mesh ------------------------------------------------------------------------------------------

def test_mesh_case_2_grid_1_tags_and_faces(tmp_path, capsys):
    """Case 2 on grid 1 with a given isthmus (the calibration is tests/threed/test_mesh.py's): the file
    holds the cells mesh.json reports, the four facet tags, and the inlet/outlet faces are the circles of
    the Table 8.4 diameters (IUV 6.1, DV outlet 2.6, LPV 3.5 mm): pi D^2 / 4 = 29.2247, 5.3093, 9.6211 mm^2,
    to the O(h^4) error of the quadratic geometry (measured 6e-5; 1e-3)."""
    import dolfinx
    import ufl
    from dolfinx.io import XDMFFile

    from venosus.threed.mesh import TAGS

    out = tmp_path / "m"
    assert main(["dv", "mesh", "--case", "2", "--grid", "1", "--set", "D_isthmus=1.45", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    facts = json.loads((out / "mesh.json").read_text())
    assert facts["case"] == 2 and facts["grid"] == 1 and facts["isthmus_calibration"] is None
    assert facts["D_isthmus_mm"] == 1.45 and facts["quality_min"] > 0
    assert f"case 2 grid 1: {facts['cells']} cells (fluid)" in text
    with XDMFFile(MPI.COMM_WORLD, str(out / "case2_grid1_bifurcation.xdmf"), "r") as f:
        m = f.read_mesh(name="mesh")
        m.topology.create_connectivity(2, 3)
        ft = f.read_meshtags(m, name="facet_tags")
    assert m.topology.index_map(3).size_global == facts["cells"]
    assert set(np.unique(ft.values)) == set(TAGS.values()) == {1, 2, 3, 4}
    ds = ufl.Measure("ds", domain=m, subdomain_data=ft)
    one = dolfinx.fem.Constant(m, 1.0)
    for face, d_mm in (("IUV", 6.1), ("DV", 2.6), ("LPV", 3.5)):
        area = dolfinx.fem.assemble_scalar(dolfinx.fem.form(one * ds(TAGS[face])))
        assert area == pytest.approx(math.pi * (d_mm * 1e-3) ** 2 / 4, rel=1e-3), face
    # the wall is the rest of the boundary: far larger than the three faces
    wall = dolfinx.fem.assemble_scalar(dolfinx.fem.form(one * ds(TAGS["wall"])))
    assert wall > 10 * math.pi * (6.1e-3) ** 2 / 4


@pytest.mark.parametrize("item, match", [
    ("notch_radius", r"--set 'notch_radius': expected NAME=VALUE"),
    ("notch_radus=0.5", r"--set notch_radus: unknown geometry parameter \(did you mean 'notch_radius'\?\)"),
    ("notch_radius=abc", r"--set notch_radius=abc: 'abc' is not a number"),
    ("notch_radius=nan", r"--set notch_radius=nan: expected a finite number in \[0, 5\]"),
    ("notch_radius=inf", r"--set notch_radius=inf: expected a finite number"),
    ("notch_radius=-1", r"--set notch_radius=-1: out of range"),
    ("D_DVin=0", r"--set D_DVin=0: out of range"),
])
@pytest.mark.parametrize("command", ["mesh", "cfd"])
def test_bad_set_values_and_names_are_one_line_errors(tmp_path, capsys, no_meshing, command, item, match):
    err = one_line_error(capsys, ["dv", command, "--set", item, "--out", str(tmp_path / "o")])
    assert re.search(match, err), err
    assert not (tmp_path / "o" / "mesh.json").exists()


@pytest.mark.parametrize("command", ["mesh", "cfd"])
def test_unknown_case_is_a_one_line_error(tmp_path, capsys, no_meshing, command):
    err = one_line_error(capsys, ["dv", command, "--case", "10", "--out", str(tmp_path / "o")])
    assert "case 10" in err and "Table 8.4" in err


# -- dv cfd: refused before meshing ----------------------------------------------------------------

def test_cfd_bad_ivc_waveform_file_exits_2_before_meshing(tmp_path, capsys, no_meshing):
    bad = tmp_path / "pw.csv"
    bad.write_text("t_over_T,PW\n0.0,0.0\n0.5,nope\n")
    err = one_line_error(capsys, ["dv", "cfd", "--ivc-waveform", str(bad), "--out", str(tmp_path / "o")])
    assert str(bad) in err and "line 3" in err and "0.5,nope" in err
    missing = tmp_path / "absent.csv"
    err = one_line_error(capsys, ["dv", "cfd", "--ivc-waveform", str(missing), "--out", str(tmp_path / "o")])
    assert str(missing) in err and "No such file" in err


def test_cfd_negative_a_wave_extra_exits_2_before_meshing(tmp_path, capsys, no_meshing):
    err = one_line_error(capsys, ["dv", "cfd", "--a-wave-extra-mmhg", "-1", "--out", str(tmp_path / "o")])
    assert "--a-wave-extra-mmhg" in err and "-1" in err and ">= 0" in err


@pytest.mark.parametrize("argv, needle", [
    (["--cycles", "0"], "--cycles 0"), (["--cycles", "51"], "--cycles 51"), (["--ramp", "-0.1"], "--ramp"),
    (["--fields-every", "-1"], "--fields-every -1"), (["--wave-speed", "0"], "--wave-speed"),
    (["--wave-speed", "nan"], "--wave-speed"), (["--steps", "3"], "--steps 3"),
    (["--ksp-rtol", "0.1"], "--ksp-rtol"), (["--ksp-rtol", "0"], "--ksp-rtol"),
])
def test_cfd_bad_numbers_exit_2_before_meshing(tmp_path, capsys, no_meshing, argv, needle):
    err = one_line_error(capsys, ["dv", "cfd", *argv, "--out", str(tmp_path / "o")])
    assert needle in err


def test_cfd_out_that_is_a_file_exits_before_meshing(tmp_path, capsys, no_meshing):
    f = tmp_path / "afile"
    f.write_text("x")
    err = one_line_error(capsys, ["dv", "cfd", "--out", str(f)])
    assert str(f) in err and "not a folder" in err


@pytest.mark.parametrize("command", ["cfd", "mesh"])
def test_unknown_grid_exits_2_before_meshing(tmp_path, capsys, no_meshing, command):
    err = one_line_error(capsys, ["dv", command, "--grid", "0", "--out", str(tmp_path / "o")])
    assert "--grid 0" in err and "1-4" in err
    assert not (tmp_path / "o").exists()  # a refused run leaves no folder behind


def test_pipe_bad_numbers_and_no_subcommand(tmp_path, capsys):
    err = one_line_error(capsys, ["dv", "pipe", "--womersley", "--mesh-size-mm", "0", "--out", str(tmp_path / "o")])
    assert "--mesh-size-mm" in err and "0.05" in err
    err = one_line_error(capsys, ["dv", "pipe", "--womersley", "--steps-per-period", "2", "--out", str(tmp_path)])
    assert "--steps-per-period 2" in err
    assert main(["dv"]) == 2  # no subcommand: the help, status 2
    assert "mesh" in capsys.readouterr().out


@pytest.mark.parametrize("argv, needle", [
    (["--pressures-mmhg", "1:20:1"], "--pressures-mmhg: the first pressure is 1 mmHg; expected 0"),
    (["--pressures-mmhg", "0,2,1"], "--pressures-mmhg: the pressures must increase"),
    (["--pressures-mmhg", "0:x"], "--pressures-mmhg '0:x': expected START:STOP:STEP"),
    (["--pressures-mmhg", "0,10,80"], "above the 60 mmHg"),
    (["--grid", "7"], "--grid 7: expected a grid level 1-4"),
])
def test_wall_static_bad_arguments_exit_2_before_meshing(tmp_path, capsys, no_meshing, argv, needle):
    err = one_line_error(capsys, ["dv", "wall-static", *argv, "--out", str(tmp_path / "o")])
    assert needle in err, err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("argv, needle", [
    (["--target-split", "1.3"], "--target-split 1.3: expected a flow split Q_DV/Q_IUV strictly between 0 and 1"),
    (["--target-split", "0"], "strictly between 0 and 1"),
    (["--from", "/nonexistent/run"], "--from /nonexistent/run: no readable summary.json"),
    (["--wave-speed-table", "/nonexistent"], "--wave-speed-table /nonexistent: not a folder"),
])
def test_calibrate_bad_arguments_exit_2_before_any_run(tmp_path, capsys, no_meshing, argv, needle):
    err = one_line_error(capsys, ["dv", "calibrate", *argv, "--out", str(tmp_path / "o")])
    assert needle in err, err


@pytest.mark.parametrize("argv, needle", [
    (["--ends", "/nonexistent/ends.json"], "--ends /nonexistent/ends.json: cannot read it"),
    (["--ends", "x.json", "--uncalibrated"], "give --ends FILE or --uncalibrated, not both"),
    (["--wave-speed-table", "/nonexistent"], "--wave-speed-table /nonexistent: not a folder"),
])
def test_cfd_bad_ends_exit_2_before_meshing(tmp_path, capsys, no_meshing, argv, needle):
    err = one_line_error(capsys, ["dv", "cfd", *argv, "--out", str(tmp_path / "o")])
    assert needle in err, err


def test_calibrate_from_a_run_of_another_case_is_refused(tmp_path, capsys, no_meshing):
    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text(json.dumps({"config": {"case": 3, "grid": 1}}))
    err = one_line_error(capsys, ["dv", "calibrate", "--from", str(run), "--out", str(tmp_path / "o")])
    assert "its run has case = 3; the calibration needs 2" in err


# -- dv fsi -------------------------------------------------------------------------------------------


@pytest.mark.parametrize("argv, needle", [
    (["--cycles", "0"], "--cycles 0"), (["--steps", "0"], "--steps 0"), (["--tolerance", "1"], "--tolerance"),
    (["--max-iterations", "0"], "--max-iterations 0"), (["--rho-inf", "1.5"], "--rho-inf"),
    (["--coupling", "aitken", "--reuse", "4"], "--reuse 4"), (["--checkpoint-every", "-2"], "--checkpoint-every -2"),
    (["--case", "12"], "case"), (["--ends", "nope.json"], "nope.json"),
    (["--static-steps", "4"], "--static-steps 4: only with --start steady"),
    (["--start", "steady", "--static-steps", "0"], "--static-steps 0"),
    (["--delta-l-mm", "1.6,1.6"], "--delta-l-mm '1.6,1.6': expected three lengths"),
    (["--delta-l-mm", "1.6,-1,0.6"], "--delta-l-mm: DV = -1.0 mm, expected 0 ... 5 mm"),
])
def test_fsi_bad_arguments_exit_2_before_meshing(tmp_path, capsys, no_meshing, argv, needle):
    err = one_line_error(capsys, ["dv", "fsi", *argv, "--out", str(tmp_path / "o")])
    assert needle in err and not (tmp_path / "o").exists()


def test_fsi_resume_without_a_checkpoint_exits_2_before_meshing(tmp_path, capsys, no_meshing):
    err = one_line_error(capsys, ["dv", "fsi", "--resume", "--out", str(tmp_path / "o")])
    assert "--resume" in err and "rank0of1.pkl does not exist" in err and not (tmp_path / "o").exists()


def test_fsi_has_no_fields_flag(tmp_path, capsys):
    """The flow fields on the moving mesh are not written (wall.xdmf is): the flag is not offered."""
    with pytest.raises(SystemExit) as exc:
        main(["dv", "fsi", "--fields-every", "2", "--out", str(tmp_path / "o")])
    assert exc.value.code == 2 and "--fields-every" in capsys.readouterr().err
