"""gmsh meshes of the bifurcation: tags, size of grid 1, conforming wall solid."""

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402  (before dolfinx)

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

from venosus.threed import mesh  # noqa: E402
from venosus.threed.geometry import Bifurcation  # noqa: E402


def test_grid1_with_wall_tags_and_size():
    data, facts = mesh.bifurcation_mesh(MPI.COMM_WORLD, Bifurcation.from_case(2), 1, wall=True)
    # grid 1 targets the 4 392 fluid cells of Table 8.5
    assert 2500 < facts["cells"] < 7500
    assert facts["quality_mean"] > 0.3
    assert facts["quality_min"] > 0  # no inverted curved cells (badly curved ones are straightened)
    assert set(np.unique(data.cell_tags.values)) == {mesh.FLUID, mesh.SOLID}
    assert {1, 2, 3, 4, 11, 12, 13, 15} <= set(np.unique(data.facet_tags.values))
    # geometry in metres: the IUV inlet face at x = -35 mm
    assert data.mesh.geometry.x[:, 0].min() == pytest.approx(-35e-3, abs=1e-3)


def test_section_areas_downstream_of_the_notch_are_circles():
    import gmsh

    from venosus.threed import cad

    # case 6: a cone from 1.5 to D_DVout = 1.6 mm; a 0.3 mm notch, whose fillet ends before DVin_1 (a 2 mm one
    # reaches past it)
    g = Bifurcation.from_case(6, D_isthmus=1.5, notch_radius=0.3)
    gmsh.initialize()
    try:
        areas = cad.section_areas(g)
    finally:
        gmsh.finalize()
    # downstream of the notch fillet the cut is the cone's circle
    secs = g.sections()
    for name in ("DVin_1", "DVin_2"):
        s = float(secs[name][0] @ g.dv_direction)
        assert areas[name] == pytest.approx(np.pi * g.dv_radius(s) ** 2, rel=1e-6)
    assert g.dv_radius(g.s_in) == pytest.approx(0.75)
    # the first section, at s_in, is widened by the fillet
    assert areas["DVin_0"] > 1.05 * areas["DVin_1"]


def test_isthmus_calibration_gives_the_sample_volume_diameter():
    from venosus.threed import cad

    geom, info = mesh.calibrated(MPI.COMM_WORLD, Bifurcation.from_case(1))
    assert info["converged"] and 1 < info["iterations"] <= 12
    assert abs(info["residual"]) < 2e-3
    # the widening cone and the notch make the built isthmus narrower than D_DVin
    assert 1.1 < geom.D_isthmus < 1.55  # 1.449 mm with a 0.3 mm notch, 1.250 mm with the 2 mm default
    import gmsh

    gmsh.initialize()
    try:
        d_sv = cad.sample_volume_diameter(geom)
    finally:
        gmsh.finalize()
    assert d_sv == pytest.approx(1.6, rel=2e-3)
    # a set D_isthmus is kept as it is
    same, none = mesh.calibrated(MPI.COMM_WORLD, geom)
    assert same is geom and none is None


@pytest.mark.parametrize("case, radius", [(5, 1.0), (9, 2.0)])
def test_a_notch_the_cad_cannot_fillet_is_a_one_line_input_error(case, radius):
    """Angled or narrow junctions limit the fillet (case 5 fails above 0.5 mm, case 9 at 2 mm): the
    message names notch_radius and the radius that builds every case, instead of an OCC exception."""
    from venosus.errors import InputError

    with pytest.raises(InputError, match=rf"notch fillet of radius {radius} mm failed: .*0.3 mm builds every") as err:
        mesh.calibrated(MPI.COMM_WORLD, Bifurcation.from_case(case, notch_radius=radius))
    assert "\n" not in str(err.value)
