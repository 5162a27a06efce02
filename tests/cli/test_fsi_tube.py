"""``venosus fsi tube``: the 3D flexible tube from the command line, through venosus.cli.main: the
refusals (exit 2, one line naming the flag), a short run with its files and a resume, and a coupling
that hits its cap (exit 3, the steps done kept)."""

import csv
import json
import math

import pytest

from venosus.cli import main
from venosus.cli.fsi_tube import GRIDS


def _run(tmp_path, *flags, name="out"):
    out = tmp_path / name
    try:
        return main(["fsi", "tube", *flags, "--out", str(out)]), out
    except SystemExit as exc:
        return exc.code, out


def _history(out):
    with open(out / "history.csv") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def test_the_cli_grids_are_the_models():
    pytest.importorskip("gmsh")
    from venosus.threed.fsi_tube import GRIDS as MODEL_GRIDS

    assert GRIDS == tuple(MODEL_GRIDS)


@pytest.mark.parametrize("flags, named", [
    (("--coupling", "aitken", "--reuse", "3"), "--reuse 3"),
    (("--steps", "0"), "--steps"),
    (("--tolerance", "1.5"), "--tolerance"),
    (("--checkpoint-every", "-1"), "--checkpoint-every"),
    (("--omega", "0"), "--omega"),
])
def test_bad_flags_exit_2_naming_the_flag(tmp_path, capsys, flags, named):
    rc, out = _run(tmp_path, *flags)
    err = capsys.readouterr().err.strip()
    assert rc == 2 and named in err and len(err.splitlines()) == 1
    assert not (out / "summary.json").exists()


def test_resume_without_a_checkpoint_exits_2(tmp_path, capsys):
    pytest.importorskip("mpi4py")
    rc, out = _run(tmp_path, "--resume")
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "--resume" in err and "rank0of1.pkl" in err and len(err.splitlines()) == 1


@pytest.mark.slow  # 20 s; the restart itself is tests/threed/test_fsi_tube.py's 4 = 2 + 2, the files tests/io
def test_a_short_run_and_its_resume(tmp_path, capsys):
    pytest.importorskip("dolfinx")
    pytest.importorskip("gmsh")
    rc, out = _run(tmp_path, "--steps", "1", "--checkpoint-every", "1")
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "ok" and s["converged"] is True and s["steps"] == 1
    assert s["moens_korteweg_m_s"] == pytest.approx(math.sqrt(30.0), rel=1e-12)
    assert s["wave_speed_m_s"] is None  # the front reaches L/4 after about 2.3 ms
    assert s["mean_coupling_iterations"] >= 2 and s["max_coupling_iterations"] <= 100
    assert (out / "wall.xdmf").is_file() and (out / "fsi_tube.png").stat().st_size > 10_000
    head, rows = _history(out)
    assert head[:3] == ["t_s", "step", "coupling_iterations"] and len(rows) == 1
    assert float(rows[0][0]) == pytest.approx(1e-4)
    assert float(rows[0][head.index("p_inlet_mmHg")]) == pytest.approx(1333.2 / 133.322, rel=1e-4)
    # resume from the checkpoint after step 1 and go one step further: the first row stays
    rc = main(["fsi", "tube", "--steps", "2", "--checkpoint-every", "1", "--resume", "--out", str(out)])
    assert rc == 0 and "resumed after step 1" in capsys.readouterr().out
    head2, rows2 = _history(out)
    assert head2 == head and rows2[:1] == rows and len(rows2) == 2
    assert float(rows2[1][0]) == pytest.approx(2e-4)
    # other settings than the checkpoint's are refused
    rc, _ = _run(tmp_path, "--steps", "3", "--coupling", "aitken", "--resume", "--checkpoint-every", "1")
    assert rc == 2 and "other settings" in capsys.readouterr().err


def test_a_coupling_at_its_cap_exits_3_and_keeps_the_files(tmp_path, capsys):
    pytest.importorskip("dolfinx")
    pytest.importorskip("gmsh")
    # the first step needs about 10 iterations (the IQN-ILS model starts empty): a cap of 2 fails it
    rc, out = _run(tmp_path, "--steps", "3", "--max-iterations", "2")
    err = capsys.readouterr().err.strip()
    assert rc == 3 and len(err.splitlines()) == 1 and "failed at step 1 of 3" in err
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "failed" and s["converged"] is False and s["steps"] == 0
    head, rows = _history(out)
    assert rows == [] and head[0] == "t_s"
