"""The Schur complement preconditioners of the ``krylov`` solver (venosus.threed.schur) on the Womersley tube.

References: the same pressure matrices assembled independently on the mixed space and cut out by the
field split's own index set (``components.owned_index_sets``); the pressure convection-diffusion formula
``y = -(a z + mu M^-1 x + M^-1 N z)``, ``z = K^-1 x``, evaluated here by hand with those matrices."""

import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
pytest.importorskip("gmsh")

import numpy as np  # noqa: E402

from venosus.errors import InputError  # noqa: E402
from venosus.threed import components, fluid, linsolve, pipe, schur  # noqa: E402

CASE = pipe.PipeCase(h=0.7e-3)
COMM = MPI.COMM_WORLD
RHO_DT = 1060.0 * 1.5 / 5e-3


@pytest.fixture(scope="module")
def ns():
    tube = pipe.pipe_mesh(COMM, CASE)
    solver = fluid.NavierStokes(tube.mesh, tube.facet_tags, {"in": pipe.TAG_IN, "out": pipe.TAG_OUT}, pipe.TAG_WALL,
                              fluid.FluidParams(rho=CASE.rho, mu=CASE.mu, solver="krylov"), outlets=("out",),
                              no_tangential=("in", "out"))
    solver.test_facets = np.concatenate([tube.facet_tags.find(t) for t in (pipe.TAG_IN, pipe.TAG_OUT)])
    return solver


def _mixed_pressure_blocks(ns, w):
    """K (zero on the faces), the diagonal of M and N(w), assembled on the mixed space W and cut to its
    pressure dofs in the field split's order: the reference for the matrices built on Q."""
    import ufl
    from dolfinx import fem
    from dolfinx.fem import petsc

    W = ns.W
    fdim = ns.mesh.topology.dim - 1
    p, q = ufl.TrialFunctions(W)[1], ufl.TestFunctions(W)[1]
    dx = ufl.Measure("dx", domain=ns.mesh, metadata={"quadrature_degree": 4})
    facets = ns.test_facets
    Qc, _ = W.sub(1).collapse()
    dofs = fem.locate_dofs_topological((W.sub(1), Qc), fdim, facets)
    bc = fem.dirichletbc(fem.Function(Qc), dofs, W.sub(1))
    isp = components.owned_index_sets(W, COMM)[1]
    out = []
    for form, bcs, diag in ((ufl.inner(ufl.grad(p), ufl.grad(q)) * dx, [bc], 1.0), (p * q * dx, [], 1.0),
                            (CASE.rho * ufl.dot(w, ufl.grad(p)) * q * dx, [bc], 0.0)):
        A = petsc.assemble_matrix(fem.form(form), bcs=bcs, diag=diag)
        A.assemble()
        out.append(A.createSubMatrix(isp, isp))
    K, M, N = out
    return K, M.getDiagonal(), N


def _preconditioner(ns, kind, w):
    from dolfinx import fem

    fdim = ns.mesh.topology.dim - 1
    faces = fem.locate_dofs_topological(ns.Q, fdim, ns.test_facets)
    pc = schur.SchurPreconditioner(kind, ns.Q, ns._p_map, ns.W, faces, w, CASE.rho, CASE.mu, lambda: RHO_DT)
    pc.update()
    return pc


def _swirl(ns):
    from dolfinx import fem

    w = fem.Function(ns.V)
    w.interpolate(lambda x: np.vstack([0.3 + 40 * x[1], -20 * x[2], 10 * x[1]]))
    return w


def _assert_blocks_match(ns, pc, w):
    K, mdiag, N = _mixed_pressure_blocks(ns, w)
    x = K.createVecRight()
    x.setArray(np.random.default_rng(1).standard_normal(x.getLocalSize()))
    for ours, ref in ((pc.K, K), (pc._N, N)):
        a, b = ours.createVecLeft(), ref.createVecLeft()
        ours.mult(x, a), ref.mult(x, b)
        assert b.norm() > 0
        a.axpy(-1.0, b)
        assert a.norm() < 1e-12 * b.norm()
    minv = mdiag.copy()
    minv.reciprocal()
    minv.axpy(-1.0, pc.minv)
    assert minv.norm() < 1e-12 * pc.minv.norm()


def test_the_pressure_matrices_built_on_q_are_the_field_splits_pressure_block(ns):
    w = _swirl(ns)
    pc = _preconditioner(ns, "pcd", w)
    _assert_blocks_match(ns, pc, w)


def test_an_update_follows_a_new_convecting_velocity_and_a_moved_mesh(ns):
    w = _swirl(ns)
    pc = _preconditioner(ns, "pcd", w)
    minv_before = pc.minv.norm()
    x = ns.mesh.geometry.x
    try:
        w.interpolate(lambda X: np.vstack([-0.2 + 10 * X[2], 30 * X[1], -5 * X[0]]))
        x[:, 1:] *= 1.2  # the tube widened by 20 %: K_p and M_p change
        pc.mesh_moved()
        pc.update()
        assert pc.updates == 2
        assert pc.minv.norm() < 0.8 * minv_before  # the cells' volume grew by 1.44
        _assert_blocks_match(ns, pc, w)
    finally:
        x[:, 1:] /= 1.2


def test_the_schur_preconditioner_is_negative_definite_as_s_is(ns):
    """S = -B F^-1 B^T is negative (semi-)definite for the symmetric part of F; so is Cahouet-Chabard's
    -(a K^-1 + mu M^-1) with one symmetric GAMG cycle for K^-1: x . y < 0 for any x."""
    from dolfinx import fem

    cc = _preconditioner(ns, "cc", fem.Function(ns.V))
    x = cc.K.createVecRight()
    for seed in range(3):
        x.setArray(np.random.default_rng(seed).standard_normal(x.getLocalSize()))
        y = x.duplicate()
        cc.apply(None, x, y)
        assert x.dot(y) < 0


def _both_applied(ns, w, seed):
    """x (random) and the pcd and cc preconditioners applied to it, for the convecting velocity w."""
    pcd, cc = _preconditioner(ns, "pcd", w), _preconditioner(ns, "cc", w)
    x = pcd.K.createVecRight()
    x.setArray(np.random.default_rng(seed).standard_normal(x.getLocalSize()))
    y_pcd, y_cc = x.duplicate(), x.duplicate()
    pcd.apply(None, x, y_pcd)
    cc.apply(None, x, y_cc)
    return cc, x, y_pcd, y_cc


def test_pcd_is_cahouet_chabard_plus_the_convection_of_the_pressure(ns):
    w = _swirl(ns)
    cc, x, y_pcd, y_cc = _both_applied(ns, w, 2)
    # by hand: z = K^-1 x (the same GAMG cycle), y_cc = -(a z + mu M^-1 x), y_pcd - y_cc = -M^-1 N z
    K, mdiag, N = _mixed_pressure_blocks(ns, w)
    z, Nz, ref = x.duplicate(), x.duplicate(), x.duplicate()
    cc.kK.solve(x, z)
    ref.pointwiseDivide(x, mdiag)
    ref.scale(-CASE.mu)
    ref.axpy(-RHO_DT, z)
    ref.axpy(-1.0, y_cc)
    assert ref.norm() < 1e-12 * y_cc.norm()
    N.mult(z, Nz)
    Nz.pointwiseDivide(Nz, mdiag)
    diff = y_pcd.copy()
    diff.axpy(-1.0, y_cc)
    assert Nz.norm() > 1e-3 * y_cc.norm()  # the convection is not negligible in this test
    diff.axpy(1.0, Nz)
    assert diff.norm() < 1e-12 * Nz.norm()


def test_without_convection_pcd_is_cahouet_chabard(ns):
    from dolfinx import fem

    _, _, a, b = _both_applied(ns, fem.Function(ns.V), 3)
    a.axpy(-1.0, b)
    assert a.norm() < 1e-14 * b.norm()


def test_an_unknown_schur_approximation_is_refused():
    with pytest.raises(InputError, match="schur 'lsc'"):
        fluid.FluidParams(solver="krylov", schur="lsc")


@pytest.fixture(scope="module")
def womersley_lu():
    return pipe.run_womersley(COMM, CASE, steps_per_period=40, periods=0.25, solver="direct")


@pytest.mark.parametrize("kind", ["pcd", "cc"])
def test_both_schur_approximations_give_the_womersley_answer_of_the_lu(kind, womersley_lu):
    ref = womersley_lu
    res = pipe.run_womersley(COMM, CASE, steps_per_period=40, periods=0.25, solver="krylov", schur=kind)
    for key in ("err_Q", "err_dp", "err_h"):
        assert res[key] == pytest.approx(ref[key], rel=1e-3, abs=1e-6)


@pytest.mark.parametrize("kind", ["pcd", "cc"])
def test_the_steady_tube_converges_with_both_schur_approximations(kind):
    """The Stokes-like steady march (dt = 1 s, so the viscous part of the approximation dominates): the
    Hagen-Poiseuille pressure drop with the lumped outlet within 1 % (closed form, pipe.run_steady);
    with the row-sum lumped pressure mass GMRES stalled here. On 2 ranks (tests/threed/test_mpi.py) the
    first step's preconditioner, of the Stokes matrix at rest, failed on its Newton matrices until a
    failed solve on a preconditioner of an earlier iteration was repeated on a new one."""
    res = pipe.run_steady(COMM, pipe.PipeCase(h=0.6e-3), solver="krylov", schur=kind)
    assert res["err_dp"] < 0.01 and res["err_Q"] < 0.01
