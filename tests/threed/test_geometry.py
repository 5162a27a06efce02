"""Geometry parameters and Table 8.4 cases (no gmsh/DOLFINx needed)."""

import numpy as np
import pytest

from venosus.errors import InputError
from venosus.threed.geometry import Bifurcation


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
