"""The notebook-style examples (examples/notebooks/*.py, jupytext percent format): each is a document
(markdown cells that cite the thesis, code cells) and each runs as a script, with the project's Python
in a scratch folder, to its final assertions against an independent reference (closed forms, thesis
tables with stated tolerances); a failing assertion is a non-zero exit here.

Outputs go to a temporary folder (``tempfile.mkdtemp`` under ``TMPDIR``, set to the test's tmp_path);
the repository is never written. Run times measured on the 2-core development machine: wall_fit 2 s,
oned_bifurcation 2-3 s (16 s when the 1D kernels are first compiled), doppler_flow 1 s, fetal_reference
18 s, dv_mesh 32 s (slow; it needs the 3D stack).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import REPO

NOTEBOOKS_DIR = REPO / "examples" / "notebooks"
PYTHON = REPO / ".venv" / "bin" / "python"
PYTHON = PYTHON if PYTHON.exists() else Path(sys.executable)

#: every notebook and how it is run; test_every_notebook_is_run keeps the list complete
NOTEBOOKS = {
    "wall_fit.py": (),
    "oned_bifurcation.py": (),
    "doppler_flow.py": (),
    "fetal_reference.py": (),
    "dv_mesh.py": (pytest.mark.slow,),
}


def test_every_notebook_is_run():
    assert {p.name for p in NOTEBOOKS_DIR.glob("*.py")} == set(NOTEBOOKS)


@pytest.mark.parametrize("name", sorted(NOTEBOOKS))
def test_notebook_reads_as_a_document(name):
    """A jupytext percent notebook: a title, markdown cells between the code that cite thesis equations
    or tables, and a last code cell that asserts."""
    jupytext = pytest.importorskip("jupytext")
    from jupytext.formats import guess_format

    text = (NOTEBOOKS_DIR / name).read_text(encoding="utf-8")
    assert guess_format(text, ".py")[0] == "percent", name
    nb = jupytext.reads(text, fmt="py:percent")
    kinds = [c.cell_type for c in nb.cells]
    assert kinds[0] == "markdown" and nb.cells[0].source.startswith("# "), name  # the title
    markdown = [c.source for c in nb.cells if c.cell_type == "markdown"]
    assert len(markdown) >= 4 and kinds.count("code") >= 3, (name, kinds)
    assert re.search(r"\b(Eqs?|Table|Sec)\. \d", "\n".join(markdown)), name  # cites the thesis
    assert re.search(r"^## Check", markdown[-1], re.M), name  # the check is explained ...
    assert re.search(r"^assert ", nb.cells[-1].source, re.M) and kinds[-1] == "code", name  # ... and made
    assert "tempfile.mkdtemp" in text, name  # outputs go to a temporary folder


def _files_under(folder: Path) -> set[str]:
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*") if "__pycache__" not in p.parts}


@pytest.mark.parametrize("name", [pytest.param(n, marks=list(marks)) for n, marks in sorted(NOTEBOOKS.items())])
def test_notebook_runs_to_its_check(name, tmp_path):
    if name == "dv_mesh.py":
        pytest.importorskip("mpi4py.MPI")  # before dolfinx, which needs the MPI library it loads
        pytest.importorskip("dolfinx")
        pytest.importorskip("gmsh")
    before = _files_under(REPO / "examples")
    env = {**os.environ, "TMPDIR": str(tmp_path), "MPLBACKEND": "Agg"}
    proc = subprocess.run([str(PYTHON), str(NOTEBOOKS_DIR / name)], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=900)
    assert proc.returncode == 0, f"{name} exited {proc.returncode}:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    written = [p for p in tmp_path.iterdir() if p.name.startswith("venosus-")]
    assert len(written) == 1 and any(written[0].iterdir()), f"{name}: expected its outputs in one temporary folder"
    assert _files_under(REPO / "examples") == before, f"{name} wrote into the repository"
