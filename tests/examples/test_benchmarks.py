"""The benchmark scripts' table of finished runs (``benchmarks/threed_speed.py --summaries``): read from
hand-made summaries, so the ratios are checked against hand arithmetic, not against a run."""

from __future__ import annotations

import importlib.util
import json

import pytest

from tests.conftest import REPO


def _script():
    spec = importlib.util.spec_from_file_location("threed_speed", REPO / "benchmarks" / "threed_speed.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _summary(folder, solver, per_cycle, peaks, truncated=False):
    folder.mkdir()
    timing = {"dofs": 739191, "ranks": len(peaks), "solver": solver, "scheme": "bdf2", "convection": "implicit",
              "steps": 126, "run_s": 600.0, "seconds_per_step": per_cycle / 86,
              "seconds_per_step_after_ramp": per_cycle / 86, "seconds_per_cycle_after_ramp": per_cycle,
              "peak_rss_MiB_per_rank": peaks, "factorisations": 3, "linear_iterations": 100}
    clinical = {"h_DVin": 0.6, "Qsplit_DV_IUV": 0.55, "PIV_DVin": 0.5, "h_DVout": 0.4, "h_LPV": 0.5}
    (folder / "summary.json").write_text(json.dumps({"grid": 3, "timing": timing, "truncated": truncated,
                                                     **clinical}))


def test_the_table_of_whole_runs_gives_speed_and_memory_against_the_first(tmp_path, capsys):
    _summary(tmp_path / "lu", "lagged", 2000.0, [4096.0, 4096.0])     # 8 GB in all
    _summary(tmp_path / "krylov", "krylov", 500.0, [1024.0, 1024.0])  # 2 GB in all
    out = tmp_path / "table.json"
    assert _script().tabulate([str(tmp_path / "lu"), str(tmp_path / "krylov")], out) == 0
    rows = capsys.readouterr().out.splitlines()
    assert "| 4.00x | 2.00 | 25% |" in rows[-1]   # 2000 / 500 s per cycle; 2 of 8 GB
    assert "| 1.00x | 8.00 | 100% |" in rows[-2]
    stored = json.loads(out.read_text())
    assert [r["peak_GB_all_ranks"] for r in stored] == [8.0, 2.0]


@pytest.mark.parametrize("case", ["missing", "truncated"])
def test_a_folder_without_a_whole_run_is_a_one_line_error(tmp_path, capsys, case):
    folder = tmp_path / "run"
    if case == "truncated":
        _summary(folder, "krylov", 500.0, [1024.0], truncated=True)
    assert _script().tabulate([str(folder)], tmp_path / "t.json") == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(folder / "summary.json") in err
    assert ("does not exist" if case == "missing" else "stopped by --steps") in err
    assert not (tmp_path / "t.json").exists()
