"""A timing run of the bifurcation CFD (``dv cfd --steps N``): it stops after N steps, writes the same
summary.json as a full run (marked truncated), and its ``timing`` splits a step and reports memory."""

import json
import pathlib

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

from venosus.errors import InputError  # noqa: E402
from venosus.threed import cfd  # noqa: E402


@pytest.fixture(scope="module")
def three_steps(tmp_path_factory):
    out = tmp_path_factory.mktemp("cfd-steps")
    # D_isthmus given (case 2's calibrated value, docs/threed.md): no isthmus calibration, a cheaper setup
    cfg = cfd.CFDConfig(case=2, grid=1, cycles=1, t_ramp=0.01, max_steps=5, fields_every=0, scheme="bdf2",
                        convection="extrapolated", geometry={"D_isthmus": 1.449})
    return cfd.run(MPI.COMM_WORLD, cfg, out, log=lambda m: None), out


def test_steps_stop_the_run_and_write_the_summary(three_steps):
    summary, out = three_steps
    assert summary["truncated"] is True and summary["timing"]["steps"] == 5
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["truncated"] is True
    for key in ("h_DVin", "Qsplit_DV_IUV", "PIV_DVin", "periodicity", "config"):
        assert key in on_disk, key
    assert on_disk["config"]["scheme"] == "bdf2" and on_disk["config"]["convection"] == "extrapolated"
    assert (out / "history.csv").read_text().count("\n") == 1 + 5  # header and one row per step


def test_timing_splits_a_step_and_reports_peak_memory(three_steps):
    t = three_steps[0]["timing"]
    split = t["s_per_step"]
    parts = sum(v for k, v in split.items() if k != "total")
    assert parts == pytest.approx(split["total"], rel=1e-9)  # 'other' closes the sum by construction ...
    assert split["other"] < 0.5 * split["total"]  # ... and the named parts are most of a step
    assert split["assembly"] > 0 and split["solve"] + split["factorisation"] > 0 and split["output"] > 0
    rss = t["peak_rss_MiB_per_rank"]
    assert len(rss) == MPI.COMM_WORLD.size and all(100 < m < 64 * 1024 for m in rss)
    assert t["solver"] == "lagged" and t["scheme"] == "bdf2" and t["ksp_rtol"] == 1e-8


def test_bad_config_values_are_refused():
    with pytest.raises(InputError, match="solver 'ipcs'"):
        cfd.CFDConfig(solver="ipcs")
    with pytest.raises(InputError, match="max_steps must be >= 1"):
        cfd.CFDConfig(max_steps=0)
    # a CFD run's summary splines the last steps: fewer than 4 are refused before any meshing
    with pytest.raises(InputError, match="max_steps must be >= 4"):
        cfd.run(MPI.COMM_WORLD, cfd.CFDConfig(max_steps=3), pathlib.Path("never-written"))
    with pytest.raises(InputError, match="convection 'newton'"):
        cfd.CFDConfig(convection="newton")
    with pytest.raises(InputError, match="schur 'lsc': expected one of pcd, cc"):
        cfd.CFDConfig(schur="lsc")
    with pytest.raises(InputError, match=r"ksp_rtol must be in \[1e-14, 1e-3\], got 0.01"):
        cfd.CFDConfig(ksp_rtol=1e-2)
