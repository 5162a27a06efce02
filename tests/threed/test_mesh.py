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
