"""``mpirun -n 2 venosus dv pipe``: the distributed solve gives the serial answer."""

import json
import pathlib
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

from venosus.threed import pipe  # noqa: E402

BIN = pathlib.Path(sys.executable).parent
MPIRUN = BIN / "mpirun" if (BIN / "mpirun").exists() else shutil.which("mpirun")


@pytest.mark.skipif(MPIRUN is None or not (BIN / "venosus").exists(), reason="mpirun / venosus script not found")
@pytest.mark.parametrize("solver", ["direct", "lagged", "compressed", "krylov"])
def test_pipe_womersley_on_two_ranks_matches_serial(tmp_path, solver):
    args = ["dv", "pipe", "--womersley", "--mesh-size-mm", "0.7", "--steps-per-period", "40", "--periods", "0.1",
            "--solver", solver, "--out", str(tmp_path)]
    run = subprocess.run([str(MPIRUN), "-n", "2", str(BIN / "venosus"), *args],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    par = json.loads((tmp_path / "summary.json").read_text())
    ser = pipe.run_womersley(MPI.COMM_SELF, pipe.PipeCase(h=0.7e-3), 40, 0.1, solver="direct")
    assert par["cells"] == ser["cells"]
    for key in ("dp_Pa", "h"):
        assert par[key] == pytest.approx(ser[key], rel=1e-5), key
    # section sampling assigns points on cell faces to either side: equal to sampling accuracy
    assert par["err_Q"] == pytest.approx(ser["err_Q"], abs=1e-5)


@pytest.mark.skipif(MPIRUN is None, reason="mpirun not found")
def test_the_schur_preconditioner_on_two_ranks(tmp_path):
    """tests/threed/test_schur.py's matrix checks under ``mpirun -n 2``: there the collapsed pressure
    space owns other dofs than the mixed space, which the permutation into the field split's order must
    follow (the matrices built on Q against the same ones cut from W, after an update and a mesh move);
    and its steady tube with both Schur approximations (Hagen-Poiseuille within 1 %)."""
    here = pathlib.Path(__file__).parent
    run = subprocess.run([str(MPIRUN), "-n", "2", sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                          str(here / "test_schur.py"), "-k", "pressure_matrices or update_follows or negative or steady_tube"],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert run.stdout.count("5 passed") == 2, run.stdout[-3000:]


@pytest.mark.skipif(MPIRUN is None, reason="mpirun not found")
def test_the_decoupled_matrix_and_the_lower_schur_split_on_two_ranks(tmp_path):
    """tests/threed/test_components.py and test_lower_schur.py under ``mpirun -n 2``: an owned row's
    columns include dofs its rank neither owns nor ghosts, and the split must still equal PETSc's."""
    here = pathlib.Path(__file__).parent
    run = subprocess.run([str(MPIRUN), "-n", "2", sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                          str(here / "test_components.py"), str(here / "test_lower_schur.py")],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert run.stdout.count("8 passed") == 2, run.stdout[-3000:]
