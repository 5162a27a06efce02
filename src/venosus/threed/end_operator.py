"""The lumped ends inside the linear operator: ``A + U diag(b) F^T``, for the Krylov flow solver.

Each lumped end gives, for one step, its face pressure as ``P_k = a_k + b_k Q_k``
(:func:`venosus.threed.interface_solve.linearised`), with ``Q_k = f_k . x`` the outward flow through
face k of the mixed vector ``x`` and ``-f_k`` the load of a unit pressure on face k
(:mod:`venosus.threed.fluid`). Putting the relation into the flow equations,
``A x + sum_k f_k (a_k + b_k f_k . x) = b``, gives the coupled system ::

    (A + U diag(b) F^T) x = b - sum_k a_k f_k,     U = F with the Dirichlet rows zeroed,

whose extra term has rank = the number of faces (three on the bifurcation). It is not formed: PETSc's
``MATLRC`` applies it with each product (two tall-skinny products). So one linear solve gives the face
flows and pressures of the step together: no unit-pressure responses, no interface iteration for a
linear lumped model (the interface Jacobian ``G`` of :mod:`venosus.threed.interface_solve` is not
needed). The Dirichlet rows of ``U`` are zero so that the rows of the wall's velocity condition stay
those of the identity (the face vectors reach the wall dofs on the faces' rims).

The preconditioner (:class:`Woodbury`) is the field split ``P`` of ``A`` (built from the KSP's
``Pmat = A``) corrected for the extra term by the Sherman-Morrison-Woodbury formula, written with the
unit-pressure responses ``y_k = A^-1 (-U_k)`` and their face flows ``G = F^T y`` (the interface
Jacobian of :mod:`venosus.threed.interface_solve`) ::

    N^-1 ~ P^-1 + y C (I - G C)^-1 F^T P^-1,       C = diag(b)

(the form without ``C^-1``, so a prescribed pressure, ``b = 0``, is allowed). With exact responses the
preconditioned coupled operator is the preconditioned ``A`` itself, ``N P_N^-1 = A P^-1``: the ends
cost no iterations. The responses are solved now and then (``FluidParams.jacobian_every`` steps) and
kept in between, when they are a close approximation. Two cheaper choices were measured and rejected
(case 2, grid 1): ``P^-1`` alone, which left three outlying eigenvalues of size ``b |f|^2`` against
the matrix entries (110-170 FGMRES iterations per step's first solve against 35 for a solve with the
face pressures given), and ``y ~ P^-1 (-U)`` from the preconditioner itself, whose face flows are 400
times the true ``G`` (the lower Schur factorisation leaves the velocity of a face load without its
pressure correction).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from dolfinx.fem import petsc
from petsc4py import PETSc

from venosus.threed import linsolve


class EndOperator:
    """``N = A + U diag(b) F^T`` for the face vectors ``fvecs`` (PETSc vectors of ``A``'s row layout)
    and the Dirichlet conditions ``bcs`` (whose dofs ``U`` leaves out); ``N.mat`` is the operator."""

    def __init__(self, A: PETSc.Mat, fvecs: Sequence[PETSc.Vec], bcs):
        self.A, self.bcs = A, list(bcs)
        k = len(fvecs)
        comm = A.getComm()
        (m, M), _ = A.getSizes()
        self.F = PETSc.Mat().createDense(((m, M), (None, k)), comm=comm)
        self.U = PETSc.Mat().createDense(((m, M), (None, k)), comm=comm)
        for mat in (self.F, self.U):
            mat.setUp()
        self.c = PETSc.Vec().createSeq(k, comm=PETSc.COMM_SELF)  # the same values on every rank
        self.c.set(0.0)
        self.fvecs = list(fvecs)  # F's columns
        self.ucols = [f.duplicate() for f in fvecs]  # U's columns
        self.set_vectors(fvecs)
        self.mat = PETSc.Mat().createLRC(A, self.U, self.c, self.F)

    def set_vectors(self, fvecs: Sequence[PETSc.Vec]) -> None:
        """Copy the face vectors into ``F`` and, without their Dirichlet entries, ``U`` (after a mesh
        move: the faces' vectors change with the geometry)."""
        Fa, Ua = self.F.getDenseArray(), self.U.getDenseArray()
        for j, (f, u) in enumerate(zip(fvecs, self.ucols)):
            if f is not self.fvecs[j]:
                f.copy(self.fvecs[j])
            Fa[:, j] = f.getArray(readonly=True)
            f.copy(u)
            petsc.set_bc(u, self.bcs, alpha=0.0)
            Ua[:, j] = u.getArray(readonly=True)
        for mat in (self.F, self.U):
            mat.assemble()

    def set_slopes(self, b: np.ndarray) -> None:
        """The face slopes ``b_k`` (Pa s/m^3) of ``P_k = a_k + b_k Q_k`` for the next solve."""
        self.c.setArray(np.asarray(b, dtype=PETSc.ScalarType))
        self.mat.assemble()  # a new diagonal: the product is unchanged in structure

    @property
    def slopes(self) -> np.ndarray:
        return self.c.getArray(readonly=True)

    def destroy(self) -> None:
        for obj in (self.mat, self.F, self.U, self.c, *self.ucols):
            obj.destroy()


class Woodbury:
    """A ``PCPYTHON`` context: the preconditioner ``P`` of ``A`` (``inner``, a PC on ``A``) corrected for
    the rank-k term of ``op`` (an :class:`EndOperator`) with the unit-pressure responses ``y_k ~ A^-1
    (-U_k)`` and ``G = F^T y`` (:meth:`set_responses`; the module docstring). :meth:`rebuild` sets ``P``
    up again for a new ``A``; between rebuilds it is kept."""

    def __init__(self, inner: PETSc.PC, op: EndOperator):
        self.inner, self.op = inner, op
        self.y: list[PETSc.Vec] = []
        self.G = None  # F^T y (m^3/s per Pa); None: no responses yet

    def rebuild(self) -> None:
        self.inner.setReusePreconditioner(False)
        self.inner.setUp()
        self.inner.setReusePreconditioner(True)

    def set_responses(self, y: Sequence[PETSc.Vec], G: np.ndarray) -> None:
        """Use the responses ``y`` (the caller's vectors, not copied) and ``G = F^T y``."""
        self.y, self.G = list(y), np.asarray(G, dtype=float)

    def setUp(self, pc) -> None:  # noqa: N802 (petsc4py's name); the inner PC is set up by rebuild()
        pass

    def apply(self, pc, x: PETSc.Vec, out: PETSc.Vec) -> None:
        self.inner.apply(x, out)
        c = np.array(self.op.slopes)
        if self.G is None or not np.any(c):
            return
        w = np.array([f.dot(out) for f in self.op.fvecs])
        t = np.linalg.solve(np.eye(len(c)) - self.G * c[None, :], w)
        out.maxpy(list(c * t), self.y)


class KrylovEnds:
    """The Krylov solver's lumped ends: the coupled operator (:class:`EndOperator`) on the KSP ``ksp`` of
    ``A`` (whose PC, the field split, becomes the inner PC of the :class:`Woodbury` correction), and the
    unit-pressure responses ``y`` with their face flows ``G`` and their errors against the current ``A``.
    ``fvecs``: face name -> face-flow vector; ``bcs``: the Dirichlet conditions."""

    def __init__(self, ksp: PETSc.KSP, A: PETSc.Mat, fvecs: dict, bcs):
        self.ksp, self.A, self.names = ksp, A, list(fvecs)
        self.op = EndOperator(A, [fvecs[k] for k in self.names], bcs)
        self.split_pc = ksp.getPC()
        self.woodbury = Woodbury(self.split_pc, self.op)
        outer = PETSc.PC().create(A.getComm())
        outer.setType("python")
        outer.setPythonContext(self.woodbury)
        ksp.setPC(outer)
        ksp.setOperators(self.op.mat, A)
        self.split_pc.setOperators(A, A)
        self.y = {k: f.duplicate() for k, f in fvecs.items()}
        for v in self.y.values():
            v.set(0.0)
        self.G = None  # G_ji = f_j . y_i (m^3/s per Pa); None: no responses yet
        self.errors = np.zeros(len(self.names))  # |A y_k + U_k|

    def responses(self, rtol: float, where: str) -> int:
        """Solve ``y_k = A^-1 (-U_k)`` with the KSP itself, the face slopes at zero (so that its operator
        is ``A`` and the correction is off), to the relative tolerance ``rtol``, from the previous
        responses; the KSP's tolerance is put back. Takes ``G`` and hands both to the correction.
        Returns the Krylov iterations."""
        ksp = self.ksp
        rtol_before = ksp.getTolerances()[0]
        self.op.set_slopes(np.zeros(len(self.names)))
        ksp.setTolerances(rtol=rtol)
        rhs, its = self.y[self.names[0]].duplicate(), 0
        try:
            for k, u in zip(self.names, self.op.ucols):
                u.copy(rhs)
                rhs.scale(-1.0)
                ksp.solve(rhs, self.y[k])
                its += linsolve.check(ksp, f"{where}unit-pressure response of face {k} (krylov)")
        finally:
            ksp.setTolerances(rtol=rtol_before)
            rhs.destroy()
        self.G = np.array([[f.dot(self.y[i]) for i in self.names] for f in self.op.fvecs])
        self.woodbury.set_responses([self.y[k] for k in self.names], self.G)
        return its

    def measure_errors(self) -> None:
        """``errors_k = |A y_k + U_k|``: how far each response is from one of the current ``A`` (they are
        kept for several steps), the price of a move along it (:meth:`move`)."""
        r = self.op.ucols[0].duplicate()
        for j, k in enumerate(self.names):
            self.A.mult(self.y[k], r)
            r.axpy(1.0, self.op.ucols[j])
            self.errors[j] = r.norm()
        r.destroy()

    def move(self, x: PETSc.Vec, dP: np.ndarray) -> float:
        """``x += sum_k dP_k y_k`` (the solution for face pressures changed by ``dP``, Pa); returns the most
        it can add to the residual of the linear system, ``sum |dP_k| errors_k``."""
        for k, d in zip(self.names, dP):
            x.axpy(float(d), self.y[k])
        return float(np.dot(np.abs(dP), self.errors))
