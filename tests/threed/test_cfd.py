"""Bifurcation CFD end to end (slow): summary.json has the Table 8.4 columns, flows balance."""

import csv
import json
import pathlib

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

from venosus.threed import cfd  # noqa: E402

CSV = pathlib.Path(__file__).resolve().parents[3] / "shared/spec/tables/table_8_4_parametric_study.csv"


@pytest.mark.slow
def test_case1_grid1_one_cycle(tmp_path):
    cfg = cfd.CFDConfig(case=1, grid=1, cycles=1, t_ramp=0.2, fields_every=43)  # lagged-LU solver
    res = cfd.run(MPI.COMM_WORLD, cfg, tmp_path, log=lambda m: None)
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    if CSV.exists():
        header = next(csv.reader(l for l in CSV.open() if not l.startswith("#")))
        assert set(header) <= set(on_disk)
    assert on_disk["model"] == "CFD" and on_disk["DPI_DVin"] is None
    # the UV compartment delivers Q0 = 96.7 ml/min on average; what enters leaves
    assert res["extra"]["Q_IUV_ml_min"] == pytest.approx(96.7, rel=0.05)
    assert abs(res["extra"]["mass_balance_rel"]) < 1e-3
    assert 0.2 < res["Qsplit_DV_IUV"] < 0.9
    assert 0.3 < res["h_DVin"] <= 1.0 and 0.3 < res["h_IUV"] < 0.8
    assert res["PIV_DVin"] > 0
    # the calibrated isthmus gives the sample volume the mean diameter D_DVin, measured on the mesh
    assert res["isthmus_calibration"]["converged"] and res["D_isthmus_mm"] < 1.6
    assert res["extra"]["D_DVin_sections_mm"] == pytest.approx(1.6, rel=0.02)
    for name in ("velocity_profiles.png", "histories.png", "history.csv", "fields.xdmf"):
        assert (tmp_path / name).exists(), name
