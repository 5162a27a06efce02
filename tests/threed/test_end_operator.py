"""The lumped ends inside the Krylov solver's operator (venosus.threed.end_operator), on small PETSc
matrices whose inverse is known: the low-rank product, the Woodbury correction with exact and with
inexact inner preconditioners. Reference: dense numpy algebra."""

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")
from petsc4py import PETSc  # noqa: E402

from venosus.threed.end_operator import EndOperator, Woodbury  # noqa: E402

pytestmark = pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="serial dense references")
N, K = 60, 3


def _problem(seed=3):
    rng = np.random.default_rng(seed)
    A = np.diag(4.0 + rng.random(N)) + 0.3 * rng.standard_normal((N, N)) * (rng.random((N, N)) < 0.1)
    F = np.zeros((N, K))
    for j in range(K):  # each face vector lives on its own dofs, as a face's
        rows = rng.choice(N, 8, replace=False)
        F[rows, j] = rng.random(8)
    Ap = PETSc.Mat().createAIJ((N, N), comm=PETSc.COMM_SELF)
    Ap.setUp()
    for i in range(N):
        cols = np.nonzero(A[i])[0].astype(PETSc.IntType)
        Ap.setValues([i], cols, A[i, cols])
    Ap.assemble()
    fvecs = [PETSc.Vec().createWithArray(F[:, j].copy(), comm=PETSc.COMM_SELF) for j in range(K)]
    return A, F, Ap, fvecs


def _vec(a):
    return PETSc.Vec().createWithArray(np.array(a, dtype=float), comm=PETSc.COMM_SELF)


def _inner(Ap, kind):
    pc = PETSc.PC().create(PETSc.COMM_SELF)
    pc.setOperators(Ap, Ap)
    pc.setType(kind)
    pc.setUp()
    return pc


def _responses(A, F):
    """y_k = A^-1 (-f_k) and G = F^T y (dense)."""
    y = np.linalg.solve(A, -F)
    return y, F.T @ y


def test_the_operator_is_a_plus_the_rank_k_term_of_the_face_slopes():
    A, F, Ap, fvecs = _problem()
    op = EndOperator(Ap, fvecs, [])
    c = np.array([2.0, 0.0, 7.5])
    op.set_slopes(c)
    x = np.random.default_rng(1).standard_normal(N)
    out = _vec(np.zeros(N))
    op.mat.mult(_vec(x), out)
    assert out.getArray() == pytest.approx(A @ x + F @ (c * (F.T @ x)), rel=1e-12)


def test_with_an_exact_inner_preconditioner_and_exact_responses_woodbury_inverts_the_operator():
    A, F, Ap, fvecs = _problem()
    op = EndOperator(Ap, fvecs, [])
    c = np.array([3.0, 40.0, 0.5])
    op.set_slopes(c)
    y, G = _responses(A, F)
    wb = Woodbury(_inner(Ap, "lu"), op)
    wb.set_responses([_vec(y[:, j]) for j in range(K)], G)
    rhs = np.random.default_rng(2).standard_normal(N)
    out = _vec(np.zeros(N))
    wb.apply(None, _vec(rhs), out)
    exact = np.linalg.solve(A + F @ np.diag(c) @ F.T, rhs)
    assert out.getArray() == pytest.approx(exact, rel=1e-10, abs=1e-12)


def _fgmres_iterations(op_mat, pc_ctx, Ap, rhs):
    ksp = PETSc.KSP().create(PETSc.COMM_SELF)
    ksp.setOperators(op_mat, Ap)
    ksp.setType("fgmres")
    ksp.setTolerances(rtol=1e-10, atol=1e-50, max_it=500)
    ksp.setGMRESRestart(500)
    pc = ksp.getPC()
    pc.setType("python")
    pc.setPythonContext(pc_ctx)
    x = _vec(np.zeros(N))
    ksp.solve(_vec(rhs), x)
    assert ksp.getConvergedReason() > 0
    return ksp.getIterationNumber(), x.getArray().copy()


class _Plain:
    """The inner preconditioner alone (no correction for the ends)."""

    def __init__(self, inner):
        self.inner = inner

    def apply(self, pc, x, y):
        self.inner.apply(x, y)


def test_the_correction_keeps_the_iterations_of_the_matrix_without_the_ends():
    """With an inexact inner preconditioner (Jacobi) and exact responses the preconditioned coupled
    operator is the preconditioned A itself (N P_N^-1 = A P^-1), so FGMRES needs the iterations of A;
    without the correction the stiff face slopes cost more."""
    A, F, Ap, fvecs = _problem()
    op = EndOperator(Ap, fvecs, [])
    c = np.array([300.0, 2000.0, 800.0])  # slopes far above the matrix entries, as on the bifurcation
    op.set_slopes(c)
    y, G = _responses(A, F)
    inner = _inner(Ap, "jacobi")
    wb = Woodbury(inner, op)
    wb.set_responses([_vec(y[:, j]) for j in range(K)], G)
    rhs = np.random.default_rng(4).standard_normal(N)
    its_n, x = _fgmres_iterations(op.mat, wb, Ap, rhs)
    its_a, _ = _fgmres_iterations(Ap, _Plain(inner), Ap, rhs)
    its_plain, _ = _fgmres_iterations(op.mat, _Plain(inner), Ap, rhs)
    assert x == pytest.approx(np.linalg.solve(A + F @ np.diag(c) @ F.T, rhs), rel=1e-7, abs=1e-9)
    assert its_n <= its_a + 1
    assert its_plain >= its_n + 2  # measured: 12, 12 and 15


def test_new_face_vectors_replace_the_old_and_dirichlet_rows_stay_out_of_u():
    """After a mesh move the face vectors change (set_vectors); U leaves out the Dirichlet dofs, F not."""
    from dolfinx import fem, mesh as dmesh

    msh = dmesh.create_unit_interval(MPI.COMM_SELF, N - 1)
    V = fem.functionspace(msh, ("Lagrange", 1))
    bc = fem.dirichletbc(fem.Function(V), np.array([0, 5], dtype=np.int32))
    A, F, Ap, fvecs = _problem()
    F[0, 0] = F[5, 0] = 1.0
    fvecs[0].setArray(F[:, 0])
    op = EndOperator(Ap, fvecs, [bc])
    U = op.U.getDenseArray()
    assert U[0, 0] == 0.0 and U[5, 0] == 0.0 and op.F.getDenseArray()[5, 0] == 1.0
    G2 = 2.0 * F
    op.set_vectors([_vec(G2[:, j]) for j in range(K)])
    assert op.F.getDenseArray() == pytest.approx(G2)
    assert op.fvecs[1].getArray() == pytest.approx(G2[:, 1])
