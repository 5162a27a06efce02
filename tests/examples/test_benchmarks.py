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


def _summary(folder, solver, per_cycle, peaks, truncated=False, ksp_rtol=None):
    folder.mkdir()
    timing = {"dofs": 739191, "ranks": len(peaks), "solver": solver, "scheme": "bdf2", "convection": "implicit",
              "steps": 126, "run_s": 600.0, "seconds_per_step": per_cycle / 86,
              "seconds_per_step_after_ramp": per_cycle / 86, "seconds_per_cycle_after_ramp": per_cycle,
              "peak_rss_MiB_per_rank": peaks, "factorisations": 3, "linear_iterations": 100}
    if ksp_rtol is not None:  # summaries from before --ksp-rtol have no such key
        timing["ksp_rtol"] = ksp_rtol
    clinical = {"h_DVin": 0.6, "Qsplit_DV_IUV": 0.55, "PIV_DVin": 0.5, "h_DVout": 0.4, "h_LPV": 0.5}
    (folder / "summary.json").write_text(json.dumps({"grid": 3, "timing": timing, "truncated": truncated,
                                                     **clinical}))


def test_the_table_of_whole_runs_gives_speed_and_memory_against_the_first(tmp_path, capsys):
    _summary(tmp_path / "lu", "lagged", 2000.0, [4096.0, 4096.0])     # 8 GB in all
    _summary(tmp_path / "krylov", "krylov", 500.0, [1024.0, 1024.0], ksp_rtol=1e-6)  # 2 GB in all
    out = tmp_path / "table.json"
    assert _script().tabulate([str(tmp_path / "lu"), str(tmp_path / "krylov")], out) == 0
    rows = capsys.readouterr().out.splitlines()
    assert "| 4.00x | 2.00 | 25% |" in rows[-1]   # 2000 / 500 s per cycle; 2 of 8 GB
    assert "| krylov, bdf2, implicit, 1e-06 |" in rows[-1] and "| lagged, bdf2, implicit |" in rows[-2]
    assert "| 1.00x | 8.00 | 100% |" in rows[-2]
    stored = json.loads(out.read_text())
    assert [r["peak_GB_all_ranks"] for r in stored] == [8.0, 2.0]
    assert [r["alternation_DVin_0"] for r in stored] == [None, None]  # neither summary nor history has it


def test_the_table_without_out_writes_no_file(tmp_path, capsys, monkeypatch):
    """``--summaries`` without ``--out`` prints the table and leaves every results file alone."""
    _summary(tmp_path / "lu", "lagged", 2000.0, [4096.0])
    _summary(tmp_path / "krylov", "krylov", 1000.0, [2048.0])
    monkeypatch.chdir(tmp_path)
    script = _script()
    written = []
    monkeypatch.setattr(script.pathlib.Path, "write_text", lambda self, *a, **k: written.append(self))
    assert script.main(["--summaries", str(tmp_path / "lu"), str(tmp_path / "krylov")]) == 0
    assert "| 2.00x | 2.00 | 50% |" in capsys.readouterr().out.splitlines()[-1]
    assert written == []


def test_the_table_reads_the_alternation_from_the_summary_or_from_the_history(tmp_path, capsys):
    """A summary with ``step_oscillation`` gives its DVin_0 value; one without it (written before the key
    existed) gets it from history.csv's last cycle: a constant Vmax plus 0.1 (-1)^n has second differences
    of 0.4 in magnitude, std 0.4, over 4 x the mean 1.0: 0.1 (the step before the cycle is its start;
    87 samples, so the mean is 1 + 0.1 / 87 and the value 0.1 / 1.00115)."""
    _summary(tmp_path / "new", "krylov", 500.0, [1024.0])
    s = json.loads((tmp_path / "new" / "summary.json").read_text())
    s["step_oscillation"] = {"DVin_0": 0.25}
    (tmp_path / "new" / "summary.json").write_text(json.dumps(s))
    _summary(tmp_path / "old", "krylov", 500.0, [1024.0])
    s = json.loads((tmp_path / "old" / "summary.json").read_text())
    s.update({"dt_s": 0.005, "extra": {"period_s": 0.43}})  # 86 steps a cycle
    (tmp_path / "old" / "summary.json").write_text(json.dumps(s))
    smooth_ramp = ["0.5"] * 40  # the ramp: left out of the last cycle's 87 samples
    cycle = [f"{1.0 + 0.1 * (-1) ** n}" for n in range(87)]
    (tmp_path / "old" / "history.csv").write_text("t_s,DVin_0_Vmax\n" + "".join(
        f"{0.005 * (i + 1)},{v}\n" for i, v in enumerate(smooth_ramp + cycle)))
    assert _script().tabulate([str(tmp_path / "new"), str(tmp_path / "old")], tmp_path / "t.json") == 0
    stored = json.loads((tmp_path / "t.json").read_text())
    assert stored[0]["alternation_DVin_0"] == 0.25
    assert stored[1]["alternation_DVin_0"] == pytest.approx(0.1 / (1 + 0.1 / 87), rel=1e-4)
    assert capsys.readouterr().out.splitlines()[-1].endswith("| 0.0999 |")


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
