"""Geometry parameters and Table 8.4 cases (no gmsh/DOLFINx needed)."""

import csv
import pathlib

import numpy as np
import pytest

from venosus.errors import InputError
from venosus.threed.cases import case_inputs
from venosus.threed.geometry import Bifurcation

CSV = pathlib.Path(__file__).resolve().parents[3] / "shared/spec/tables/table_8_4_parametric_study.csv"


@pytest.mark.skipif(not CSV.exists(), reason="spec tables not available")
def test_cases_match_table_8_4():
    rows = [r for r in csv.DictReader(l for l in CSV.open() if not l.startswith("#")) if r["model"] == "FSI"]
    assert len(rows) == 9
    for r in rows:
        got = case_inputs(int(r["case"]))
        for k, v in got.items():
            assert v == pytest.approx(float(r[k])), (r["case"], k)


def test_case_geometry_and_overrides():
    g = Bifurcation.from_case(6, notch_radius=0.5)
    assert (g.D_DVin, g.D_DVout, g.D_IUV, g.notch_radius) == (1.6, 1.6, 6.1, 0.5)
    with pytest.raises(InputError):
        Bifurcation.from_case(10)
    with pytest.raises(InputError):
        Bifurcation.from_case(1, no_such=1.0)


def test_isthmus_and_faces():
    g = Bifurcation.from_case(2)
    # the isthmus circle lies outside the IUV lumen from s_in on, not before
    assert 3.0 < g.s_in < 12.0
    d = g.dv_direction
    assert not g.inside_main(np.array([(g.s_in + 0.01) * d])).any()
    assert g.inside_main(np.array([0.5 * g.s_in * d])).all()
    f = g.faces()
    assert np.linalg.norm(f["DV"][0]) == pytest.approx(g.s_in + g.L_DV)
    assert f["LPV"][1] @ np.array([np.cos(np.radians(75)), np.sin(np.radians(75)), 0]) == pytest.approx(1)
    # a steeper DV (case 5) leaves the IUV sooner
    assert Bifurcation.from_case(5).s_in < g.s_in
    secs = g.sections()
    assert set(secs) == {"DVin_0", "DVin_1", "DVin_2", "DVout", "IUV", "LPV"}
    assert np.linalg.norm(secs["DVin_2"][0] - secs["DVin_0"][0]) == pytest.approx(2.0)
