"""The velocity components of the mixed space and the flow matrix without their couplings
(venosus.threed.components), on the Womersley tube.

References: the full-pattern assembly of the same form (DOLFINx's own sparsity); the count of the
dropped entries from the structure of a vector P2 space (each pair of velocity nodes fills a 3 x 3
block, of which the 6 entries off its diagonal couple two components)."""

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402, F401 (before DOLFINx)

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

import numpy as np  # noqa: E402

from tests.threed.tube import COMM  # noqa: E402
from tests.threed.tube import solver as _solver  # noqa: E402
from venosus.threed import components  # noqa: E402


def _swirl(x):
    return np.vstack([0.1 + 20 * x[1], 5 * x[2], -3 * x[1]])


def test_the_index_sets_split_the_owned_dofs(tube):
    ns = _solver(tube, solver="lagged")
    comps, p = components.owned_index_sets(ns.W, COMM)
    imap = ns.W.dofmap.index_map
    sizes = [c.getLocalSize() for c in comps]
    assert sizes[0] == sizes[1] == sizes[2]  # a vector P2 space: the same nodes for each component
    assert sum(sizes) + p.getLocalSize() == imap.size_local
    assert COMM.allreduce(p.getLocalSize()) == ns.Q.dofmap.index_map.size_global
    lo = imap.local_range[0]
    every = np.sort(np.concatenate([c.getIndices() for c in comps] + [p.getIndices()]))
    assert np.array_equal(every, np.arange(lo, lo + imap.size_local))


def test_the_decoupled_matrix_equals_the_full_assembly_with_two_thirds_of_the_velocity_block_dropped(tube):
    """An Oseen (extrapolated convection) form assembled into the decoupled pattern equals its
    full-pattern assembly, for the whole matrix (backward Euler, then BDF2, with a swirling convecting
    velocity and the backflow term), and stores nine-ninths less six-ninths of the velocity block."""
    from dolfinx.fem import petsc

    ns = _solver(tube, solver="lagged", convection="extrapolated")
    assert ns._decoupled
    ns._w_ext.interpolate(_swirl)
    full = petsc.create_matrix(ns.a)
    for alpha in (1.0, 1.5):
        ns._alpha.value = alpha
        A = ns._matrix.assemble(alpha / ns.params.dt).copy()
        full.zeroEntries()
        petsc.assemble_matrix(full, ns.a, bcs=ns.bcs)
        full.assemble()
        A.axpy(-1.0, full)
        assert A.norm() < 1e-13 * full.norm()
    comps, p = components.owned_index_sets(ns.W, COMM)
    u = comps[0].union(comps[1]).union(comps[2])
    nz_uu = full.createSubMatrix(u, u).getInfo()["nz_used"]
    nz_full, nz = full.getInfo()["nz_used"], ns.A.getInfo()["nz_used"]
    assert nz == pytest.approx(nz_full - 6 / 9 * nz_uu, abs=0.5)
    assert nz < 0.5 * nz_full


@pytest.mark.parametrize("convection", ["implicit", "linearised"])
def test_newton_convection_keeps_the_full_pattern(tube, convection):
    ns = _solver(tube, solver="lagged", convection=convection)
    assert not ns._decoupled
    from dolfinx.fem import petsc

    assert ns.A.getInfo()["nz_allocated"] == petsc.create_matrix(ns.a).getInfo()["nz_allocated"]
