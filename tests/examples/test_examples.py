"""Every script in examples/ runs, as a subprocess with the project's Python in a scratch folder, and
ends in its own assertion against an independent reference (thesis tables, closed forms); a failing
assertion is a non-zero exit here.

Run times measured on the 2-core development machine: fetal/scenario_table.py ~2 min (slow),
wall/identifiability_table61.py ~17 s, wall/table71_b_and_pwv.py ~3 s, threed/cfd_tables.py: a real
run of one case on grid 1 takes minutes (slow); its tables are also built, in under a second, from
the stored summaries of benchmarks/results/cfd/ (not slow).
"""

from __future__ import annotations

import importlib.util
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import REPO, SHARED, TABLES, read_table

EXAMPLES = REPO / "examples"
PYTHON = REPO / ".venv" / "bin" / "python"
PYTHON = PYTHON if PYTHON.exists() else Path(sys.executable)
STORED_CFD = REPO / "benchmarks" / "results" / "cfd"


def run_script(rel: str, *args: str, cwd: Path, timeout: float = 900) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(PYTHON), str(EXAMPLES / rel), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, f"{rel} exited {proc.returncode}:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc


def needs(*tables: str) -> None:
    for t in tables:
        if not (TABLES / t).exists():
            pytest.skip(f"{t} not found at {TABLES}: the example reads the shared spec tables")


def mpirun() -> Path:
    pytest.importorskip("mpi4py.MPI")  # before dolfinx, which needs the MPI library it loads
    pytest.importorskip("dolfinx")
    pytest.importorskip("gmsh")
    for name in ("mpirun", "venosus"):
        if not (PYTHON.parent / name).exists():
            pytest.skip(f"{PYTHON.parent / name} not found: cfd_tables.py runs it")
    return PYTHON.parent / "mpirun"


#: every script and how it is run here; test_every_example_is_run keeps the list complete
SCRIPTS = {
    "fetal/scenario_table.py": pytest.mark.slow,
    "wall/table71_b_and_pwv.py": None,
    "wall/identifiability_table61.py": None,
    "threed/cfd_tables.py": pytest.mark.slow,
    "threed/fsi_table.py": None,
}


def test_every_example_is_run():
    found = {p.relative_to(EXAMPLES).as_posix() for p in EXAMPLES.rglob("*.py")
             if p.relative_to(EXAMPLES).parts[0] != "notebooks"}  # tests/examples/test_notebooks.py runs those
    assert found == set(SCRIPTS)
    for rel in found:  # each ends in its own check of its result
        assert re.search(r"^\s+check\(", (EXAMPLES / rel).read_text(), re.M), rel


@pytest.mark.slow
def test_scenario_table(tmp_path):
    proc = run_script("fetal/scenario_table.py", cwd=tmp_path, timeout=1200)
    rows = [ln for ln in proc.stdout.splitlines() if ln.startswith("| ")]
    names = [r.split("|")[1].strip() for r in rows[1:]]  # after the header
    assert names[0] == "thesis case 2 (3D FSI)" and {"reference", "case1", "case6", "ga20"} <= set(names)
    from venosus.fetal.scenarios import builtin_names

    assert names[1:] == builtin_names()  # the thesis row, then every built-in scenario


def test_table71_b_and_pwv(tmp_path):
    needs("table_7_1_uvwj_parameters.csv")
    proc = run_script("wall/table71_b_and_pwv.py", str(tmp_path / "out"), cwd=tmp_path)
    assert len(re.findall(r"^specimen \d: b = ", proc.stdout, re.M)) == 9
    png = tmp_path / "out" / "fig_7_7_pwv.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_identifiability_table61(tmp_path):
    needs("table_6_1_iuv_dv_parameters.csv")
    proc = run_script("wall/identifiability_table61.py", cwd=tmp_path)
    lines = [ln for ln in proc.stdout.splitlines() if re.match(r"(IUV|DV) \d: refit curve error", ln)]
    assert len(lines) == 8  # the eight Table 6.1 samples


@pytest.mark.slow
def test_cfd_tables_smallest_real_run(tmp_path):
    """One case-2 run on grid 1, one cycle, one rank: the smallest arguments the driver takes."""
    mpirun()
    out = tmp_path / "runs"
    run_script("threed/cfd_tables.py", "--out", str(out), "--only", "grids", "--grids", "1", "--cycles", "1",
               "--ranks", "1", cwd=tmp_path, timeout=1800)
    summary = json.loads((out / "case2_grid1_notch0.3_cycles1" / "summary.json").read_text())
    assert summary["case"] == 2 and summary["grid"] == 1 and summary["cycles"] == 1
    assert "| 1 | " in (out / "tables.md").read_text()


# -- cfd_tables.py on the stored runs (no solver: every summary.json exists) ------------------------------

@pytest.fixture(scope="module")
def stored_runs(tmp_path_factory):
    stored = sorted(STORED_CFD.glob("case*_grid*_notch*_cycles*.json"))
    if not stored:
        pytest.skip(f"no stored CFD summaries in {STORED_CFD}")
    out = tmp_path_factory.mktemp("cfd-stored")
    for f in stored:
        (out / f.stem).mkdir()
        shutil.copy(f, out / f.stem / "summary.json")
    return out


def test_cfd_tables_from_the_stored_runs(stored_runs, tmp_path):
    """The default sets (cases, notch radii, grids 1-3) all exist: the script builds its tables and runs
    its final check without starting a solver. The stored tables.md is what it makes from them (a
    regression guard of the documented tables, not a validation); the validation is that the thesis
    numbers it prints are those of the spec: Table 8.4's CFD rows (read here from the csv) and
    Table 8.5 (read here from the thesis text)."""
    proc = run_script("threed/cfd_tables.py", "--out", str(stored_runs), cwd=tmp_path, timeout=120)
    assert "running" not in proc.stdout  # nothing was run
    text = (stored_runs / "tables.md").read_text()
    assert text == (STORED_CFD / "tables.md").read_text()
    # the cases table: "value (thesis)" per quantity, thesis from Table 8.4's CFD rows (the ref. column)
    cfd_rows = {int(r["case"]): r for r in read_table("table_8_4_parametric_study.csv") if r["model"] == "CFD"}
    keys = ("h_DVin", "Qsplit_DV_IUV", "PIV_DVin", "PIV_DVout", "h_DVout", "h_LPV", "h_IUV")
    section = text.split("## Cases 1, 6, 9")[1].split("##")[0]
    lines = [ln for ln in section.splitlines() if re.match(r"\| \d \| \d \|", ln)]
    assert len(lines) == 3  # cases 1, 6, 9
    for line in lines:
        cells = [c.strip() for c in line.strip("|").split("|")]
        case = int(cells[0])
        assert cells[2] == "CFD", case
        thesis = [float(re.search(r"\(([\d.]+)\)", c).group(1)) for c in cells[3:3 + len(keys)]]
        assert thesis == [float(cfd_rows[case][k]) for k in keys], case
    # the grids table's thesis column is Table 8.5 of the thesis text
    thesis_md = SHARED / "spec" / "thesis.md"
    if not thesis_md.exists():
        pytest.skip(f"{thesis_md} not found")
    spec = thesis_md.read_text(encoding="utf-8").split("**Table 8.5**")[1].split("# 8.3.5")[0]
    rows = {int(m.group(1)): (int(m.group(2).replace(" ", "")), *map(float, m.group(3).split()))
            for m in re.finditer(r"^(\d)\t([\d ]+)\t[\d *]+\t([\d.\t]+)$", spec, re.M)}
    assert len(rows) == 4
    grid_lines = [m for m in (re.match(r"\| (\d) \|.*\| (\d+); ([\d.]+), ([\d.]+), ([\d.]+), ([\d.]+) \|$", ln)
                              for ln in text.split("like Table 8.5")[1].splitlines()) if m]
    assert [int(m.group(1)) for m in grid_lines] == [1, 2, 3]
    for m in grid_lines:
        assert (int(m.group(2)), *map(float, m.group(3, 4, 5, 6))) == rows[int(m.group(1))], m.group(1)


def test_cfd_tables_functions_mark_missing_values():
    spec = importlib.util.spec_from_file_location("cfd_tables", EXAMPLES / "threed" / "cfd_tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    s = json.loads((STORED_CFD / "case1_grid1_notch0.3_cycles3.json").read_text()) \
        if (STORED_CFD / "case1_grid1_notch0.3_cycles3.json").exists() else pytest.skip("no stored run")
    s = {**s, "h_DVin": None}
    line = mod.cases_table({1: s})[2]
    assert line.startswith("| 1 | 1 | CFD | — (0.70) |")  # a missing value shows as a dash, the thesis value stays

    assert mod.notch_table({0.3: s})[2].startswith("| 0.3 | 1.449 | — |")


def test_cfd_tables_set_a_case_without_cfd_row_beside_its_fsi_row():
    """Case 2 has no CFD row in Table 8.4: its thesis column is the FSI row (read here from the csv)."""
    fsi2 = next(r for r in read_table("table_8_4_parametric_study.csv") if r["model"] == "FSI" and int(r["case"]) == 2)
    spec = importlib.util.spec_from_file_location("cfd_tables", EXAMPLES / "threed" / "cfd_tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    stored = STORED_CFD / "calibrated" / "case2_grid1_notch0.3_cycles3.json"
    s = json.loads(stored.read_text())
    line = mod.cases_table({2: s})[2]
    assert line.startswith(f"| 2 | 1 | FSI | {s['h_DVin']:.3f} ({float(fsi2['h_DVin']):.2f}) |")


def test_fsi_table_of_a_hand_made_summary(tmp_path):
    """fsi_table.py sets an FSI summary beside the rigid run of its case and the thesis' FSI row (the
    thesis column read here from the csv), with FSI - CFD worked out by hand; a summary without a
    finished cycle is left out with a message."""
    fsi2 = next(r for r in read_table("table_8_4_parametric_study.csv") if r["model"] == "FSI" and int(r["case"]) == 2)
    keys = ("h_DVin", "Qsplit_DV_IUV", "PIV_DVin", "PIV_DVout", "DPI_DVin", "DPI_DVout", "h_DVout", "h_LPV",
            "h_IUV", "Vmax_DVin_cm_s")
    fsi = {k: 0.5 for k in keys} | {"case": 2, "grid": 1, "status": "ok", "converged": True,
                                     "mean_coupling_iterations": 4.5, "Q_IUV_vs_Q0_relative": 0.001,
                                     "periodicity": {"max_abs_relative_change": 0.002},
                                     "extra": {"mass_balance_rel": 1e-4}, "DPI_DVin": 0.05, "DPI_DVout": 0.06}
    cfd = {k: 0.4 for k in keys}
    (tmp_path / "fsi").mkdir()
    (tmp_path / "fsi" / "summary.json").write_text(json.dumps(fsi))
    (tmp_path / "cut").mkdir()
    (tmp_path / "cut" / "summary.json").write_text(json.dumps({"status": "failed", "steps": 12}))
    (tmp_path / "cfd").mkdir()
    (tmp_path / "cfd" / "case2_grid1_notch0.3_cycles3.json").write_text(json.dumps(cfd))
    proc = run_script("threed/fsi_table.py", str(tmp_path / "fsi"), str(tmp_path / "cut"), "--cfd",
                      str(tmp_path / "cfd"), cwd=tmp_path, timeout=60)
    assert "cut/summary.json: not a finished cycle (status failed, 12 steps); left out" in proc.stderr
    line = next(ln for ln in proc.stdout.splitlines() if ln.startswith("| 2 | 1 |"))
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[2] == f"0.500 / 0.400 ({float(fsi2['h_DVin']):.2f})"
    assert cells[3] == f"0.500 / 0.400 ({float(fsi2['Qsplit_DV_IUV']):.2f})"
    assert cells[6] == f"0.050 / 0.400 ({float(fsi2['DPI_DVin']):.2f})"
    assert "case 2: h_DVin +0.100" in proc.stdout  # 0.5 - 0.4


def test_cfd_tables_cuts_a_shorter_run_from_a_longer_one(tmp_path):
    """A 1-cycle run is the first 126 steps of a 3-cycle run (the schedule differs only in where it
    stops), so cfd_tables.first_cycles builds its summary from the longer run's history. Checked
    against an independent reduction: cut to all 3 cycles, it gives back the stored run's own summary
    (written by dv cfd from its in-memory history) to the csv's precision; cut to 1 cycle it is a
    1-cycle summary (no periodicity, the source named) whose window is the first cycle."""
    src = STORED_CFD / "dv_resolved" / "case2_grid1_notch0.3_dv2_cycles3"
    if not (src / "history.csv").exists():
        pytest.skip(f"{src} not stored")
    spec = importlib.util.spec_from_file_location("cfd_tables", EXAMPLES / "threed" / "cfd_tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    full = json.loads((src / "summary.json").read_text())
    s3 = mod.first_cycles(src, 3, tmp_path / "three")
    for k in ("h_DVin", "h_DVout", "h_LPV", "h_IUV", "Qsplit_DV_IUV", "PIV_DVin", "PIV_DVout", "Vmax_DVin_cm_s"):
        assert s3[k] == pytest.approx(full[k], rel=1e-8), k
    assert s3["periodicity"]["max_abs_relative_change"] == pytest.approx(
        full["periodicity"]["max_abs_relative_change"], rel=1e-6)
    shutil.copytree(src, tmp_path / src.name)
    s1 = mod.run(tmp_path, 2, 1, 0.3, 1, 1, dv=2)  # found in the longer run: nothing is started
    assert s1["cycles"] == 1 and s1["periodicity"] is None and s1["cut_from"] == src.name
    t_ramp, period = full["t_ramp_s"], full["extra"]["period_s"]
    assert s1["extra"]["window_s"] == pytest.approx([t_ramp, t_ramp + period], abs=1e-9)
    assert json.loads((tmp_path / "case2_grid1_notch0.3_dv2_cycles1" / "summary.json").read_text())["cycles"] == 1


def test_the_stored_dv_resolved_family(tmp_path):
    """The DV-resolved family of case 2 and cases 1-9 on 4 cells across the DV radius
    (benchmarks/results/cfd/dv_resolved/, one cycle; longer runs cut to their first): cfd_tables
    rebuilds its stored tables.md without running anything, the thesis column is Table 8.4's, and the
    acceptance of the fidelity issue holds on it: at least 8 P2 cells across the isthmus radius on the
    finest grid, and h_DVin converging monotonically with a fine-grid index below 3 % (recomputed here
    from the summaries with the refinement ratios of the DV cell sizes, r = N_fine / N_coarse)."""
    src = STORED_CFD / "dv_resolved"
    if not (src / "tables.md").exists():
        pytest.skip(f"no stored DV-resolved runs in {src}")
    out = tmp_path / "dv"
    shutil.copytree(src, out)
    proc = run_script("threed/cfd_tables.py", "--out", str(out), "--only", "cases", "dvgrids", "--cases",
                      *"123456789", "--dv-cells", "4", "--cycles", "1", cwd=tmp_path, timeout=120)
    assert "running" not in proc.stdout
    text = (out / "tables.md").read_text()
    assert text == (src / "tables.md").read_text()
    # the nine cases, each beside Table 8.4's CFD row (cases 1, 6, 9) or FSI row, read here from the csv
    table = {(int(r["case"]), r["model"]): r for r in read_table("table_8_4_parametric_study.csv")}
    lines = [ln for ln in text.split("## Cases")[1].split("##")[0].splitlines() if re.match(r"\| \d \| 1 \|", ln)]
    assert len(lines) == 9
    for line in lines:
        cells = [c.strip() for c in line.strip("|").split("|")]
        case, model = int(cells[0]), cells[2]
        assert model == ("CFD" if case in (1, 6, 9) else "FSI"), case
        assert float(re.search(r"\(([\d.]+)\)", cells[3]).group(1)) == float(table[case, model]["h_DVin"]), case
    from venosus.threed.grid_study import gci

    runs = {n: json.loads((out / f"case2_grid1_notch0.3_dv{n}_cycles1" / "summary.json").read_text()) for n in (4, 6, 8)}
    assert runs[8]["dv_cells_across"] == 8 and all(s["cycles"] == 1 for s in runs.values())
    g = gci(runs[8]["h_DVin"], runs[6]["h_DVin"], runs[4]["h_DVin"], 8 / 6, 6 / 4)
    assert g.kind == "monotonic" and g.gci_fine < 0.03
