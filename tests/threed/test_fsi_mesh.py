"""venosus.threed.fsi_mesh.split: the two parts of a conforming mesh keep their facet tags.

A unit cube of 4 x 4 x 4 boxes, 6 tetrahedra each, split at x = 1/2 into cell tags 1 (x < 1/2) and
2: every plane face of the grid holds 2 * 4 * 4 = 32 triangles, so each part gets 32 facets of the
face x = 0 (tag 1) or x = 1 (tag 2), both get the 32 interface facets at x = 1/2 (tag 3), and the
face y = 0 (tag 4: 32 triangles across both parts) splits 16 / 16."""

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")

import venosus.threed  # noqa: E402,F401
from dolfinx import mesh as dmesh  # noqa: E402

from venosus.threed.fsi_mesh import split  # noqa: E402

COMM = MPI.COMM_WORLD


def count(tags, value):
    """Owned facets of ``tags`` with ``value``, summed over the ranks."""
    m = tags.topology.index_map(2).size_local
    return COMM.allreduce(int(np.sum((tags.values == value) & (tags.indices < m))))


@pytest.fixture(scope="module")
def cube():
    mesh = dmesh.create_unit_cube(COMM, 4, 4, 4, dmesh.CellType.tetrahedron)
    mesh.topology.create_connectivity(2, 3)
    n_cells = mesh.topology.index_map(3).size_local + mesh.topology.index_map(3).num_ghosts
    mid = dmesh.compute_midpoints(mesh, 3, np.arange(n_cells, dtype=np.int32))
    cells = dmesh.meshtags(mesh, 3, np.arange(n_cells, dtype=np.int32), np.where(mid[:, 0] < 0.5, 1, 2).astype(np.int32))
    groups = [(1, lambda x: np.isclose(x[0], 0.0)), (2, lambda x: np.isclose(x[0], 1.0)),
              (3, lambda x: np.isclose(x[0], 0.5)), (4, lambda x: np.isclose(x[1], 0.0))]
    idx, val = [], []
    for v, where in groups:
        f = dmesh.locate_entities(mesh, 2, where)
        idx.append(f)
        val.append(np.full(len(f), v, np.int32))
    idx, val = np.concatenate(idx), np.concatenate(val)
    idx, first = np.unique(idx, return_index=True)
    return mesh, cells, dmesh.meshtags(mesh, 2, idx.astype(np.int32), val[first])


def test_split_carries_the_facet_tags(cube):
    mesh, cells, facets = cube
    left, lt = split(mesh, cells, facets, 1)
    right, rt = split(mesh, cells, facets, 2)
    assert COMM.allreduce(left.topology.index_map(3).size_local) == 6 * 32
    assert COMM.allreduce(right.topology.index_map(3).size_local) == 6 * 32
    assert [count(lt, v) for v in (1, 2, 3, 4)] == [32, 0, 32, 16]
    assert [count(rt, v) for v in (1, 2, 3, 4)] == [0, 32, 32, 16]
    # the carried facets are where their tags say: the interface facets of the left part at x = 1/2
    lt_mid = dmesh.compute_midpoints(left, 2, lt.find(3))
    assert np.allclose(lt_mid[:, 0], 0.5)


def test_keep_limits_the_tags(cube):
    mesh, cells, facets = cube
    _, lt = split(mesh, cells, facets, 1, keep=(3,))
    assert set(np.unique(lt.values).tolist()) <= {3} and count(lt, 3) == 32
