"""The ``krylov`` solver's lower Schur factorisation (venosus.threed.lower_schur) on the Womersley tube.

Reference: PETSc's own PCFIELDSPLIT (Schur, lower factorisation) with the same velocity solver
(block-Jacobi ILU(0) on the whole velocity block) and the same Schur preconditioner, applied to the
same vector. With a decoupled matrix the velocity block is block diagonal in the components, and the
ILU(0) of the whole block is that of each component's block, so the component split must agree."""

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402, F401 (before DOLFINx)

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

import numpy as np  # noqa: E402
from petsc4py import PETSc  # noqa: E402

from tests.threed.tube import COMM  # noqa: E402
from tests.threed.tube import solver as _solver  # noqa: E402
from venosus.threed import components, lower_schur  # noqa: E402


def _krylov(tube, convection):
    ns = _solver(tube, solver="krylov", scheme="bdf2", convection=convection)
    swirl = (lambda x: np.vstack([0.1 + 20 * x[1], 5 * x[2], -3 * x[1]]))
    ns._w_ext.interpolate(swirl)
    ns.u_k.interpolate(swirl)
    ns._alpha.value = 1.5
    ns._matrix.assemble(1.5 / ns.params.dt)
    ns._schur.update()
    return ns


def _without_component_couplings(ns) -> PETSc.Mat:
    """``ns.A`` less its entries between two velocity components: the same forms assembled into the
    decoupled pattern, which drops them (venosus.threed.components)."""
    from dolfinx.fem import petsc

    A = components.decoupled_matrix(ns.W)
    petsc.assemble_matrix(A, ns.a, bcs=ns.bcs)
    A.assemble()
    return A


def _fieldsplit(ns, A=None) -> PETSc.PC:
    A = ns.A if A is None else A
    comps, p = components.owned_index_sets(ns.W, COMM)
    u = comps[0].union(comps[1]).union(comps[2])
    pc = PETSc.PC().create(COMM)
    pc.setOperators(A, A)
    pc.setType("fieldsplit")
    pc.setFieldSplitIS(("u", u), ("p", p))
    pc.setFieldSplitType(PETSc.PC.CompositeType.SCHUR)
    pc.setFieldSplitSchurFactType(PETSc.PC.FieldSplitSchurFactType.LOWER)
    pc.setFieldSplitSchurPreType(PETSc.PC.FieldSplitSchurPreType.A11)
    pc.setUp()
    ku, kp = pc.getFieldSplitSubKSP()
    ku.setType("preonly")
    ku.getPC().setType("bjacobi")
    kp.setType("preonly")
    kp.getPC().setType("python")
    kp.getPC().setPythonContext(ns._schur)
    ku.setUp()
    kp.setUp()
    return pc


def _ours(ns) -> PETSc.PC:
    """The solver's own preconditioner of ``A`` (inside the Woodbury correction of its lumped ends)."""
    pc = ns._kends.split_pc
    assert isinstance(pc.getPythonContext(), lower_schur.LowerSchur)
    pc.setUp()
    return pc


@pytest.mark.parametrize("convection, blocks", [("extrapolated", 3), ("implicit", 1), ("linearised", 3)])
def test_the_lower_schur_factorisation_is_petscs_field_split(tube, convection, blocks):
    """Linearised convection keeps the couplings between velocity components in the matrix, and its
    preconditioner takes each component's diagonal block: PETSc's split of the same matrix without
    those couplings (whose ILU(0) of the velocity block is then that of each component)."""
    ns = _krylov(tube, convection)
    assert ns._decoupled == (convection == "extrapolated")
    ref_matrix = _without_component_couplings(ns) if convection == "linearised" else None
    ours, ref = _ours(ns), _fieldsplit(ns, ref_matrix)
    assert len(ours.getPythonContext().blocks) == blocks
    x = ns.A.createVecRight()
    rng = np.random.default_rng(7 + COMM.rank)
    x.setArray(rng.standard_normal(x.getLocalSize()))
    y_ours, y_ref = x.duplicate(), x.duplicate()
    ours.apply(x, y_ours)
    ref.apply(x, y_ref)
    comps, p = components.owned_index_sets(ns.W, COMM)
    if ref_matrix is not None:  # the whole block's ILU(0) of the coupled matrix is another operator
        y_whole = x.duplicate()
        _fieldsplit(ns).apply(x, y_whole)
        y_whole.axpy(-1.0, y_ref)
        assert y_whole.norm() > 1e-6 * y_ref.norm()
    for iset in (*comps, p):  # each field on its own: velocity and pressure differ in scale
        a, b = y_ours.getSubVector(iset), y_ref.getSubVector(iset)
        d = a.copy()
        d.axpy(-1.0, b)
        assert d.norm() <= 1e-12 * b.norm() and b.norm() > 0
        y_ours.restoreSubVector(iset, a)
        y_ref.restoreSubVector(iset, b)


def test_a_velocity_block_option_reaches_every_component(tube):
    """``-ns_fieldsplit_u_pc_type jacobi`` (the field split's option name) reaches the three blocks."""
    opts = PETSc.Options()
    opts["ns_fieldsplit_u_pc_type"] = "jacobi"
    try:
        ns = _krylov(tube, "extrapolated")
        ctx = _ours(ns).getPythonContext()
    finally:
        opts.delValue("ns_fieldsplit_u_pc_type")
    assert [k.getPC().getType() for k in ctx.ksps] == ["jacobi"] * 3
