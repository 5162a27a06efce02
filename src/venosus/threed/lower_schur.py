"""The ``krylov`` solver's preconditioner: a lower Schur factorisation of the P2-P1 flow matrix whose
velocity block may be split into its components.

For ``A = [[F, B^T], [B, 0]]`` (velocity rows first in the notation, the mixed space's own order in
the vectors) the lower factorisation ``[[F, 0], [B, S]]`` is applied as ::

    y_u = F~^-1 x_u,        y_p = S~^-1 (x_p - B y_u)

with ``S~^-1`` the Schur complement approximation of :mod:`venosus.threed.schur` (pressure
convection-diffusion or Cahouet-Chabard) and ``F~^-1`` one sweep of block-Jacobi ILU(0) (a block
per rank) on the velocity block: on each velocity component's block ``F_ii`` when the matrix has no
couplings between components (:func:`venosus.threed.components.decoupled_matrix`, every step of
extrapolated convection), then ``F`` is block diagonal and this is exactly the ILU(0) of ``F`` in
the mixed order, at a ninth of its entries per block; with linearised convection on each
component's diagonal block of the coupled matrix (Newton's couplings between the components left to
FGMRES); on the whole velocity block with implicit Newton convection. It is what PETSc's ``PCFIELDSPLIT`` (Schur, lower) did before, without the copies it
makes of ``F``, ``B`` and ``B^T``: only the blocks that are factorised and the pressure rows ``[B, 0]``
are extracted (``createSubMatrix``, refreshed in place by :meth:`LowerSchur.setUp`). Measured on the
bifurcation's grid 1 (case 2): the stored entries of the preconditioner 5.34 M -> 1.87 M
(docs/threed.md, "Flow solvers and time schemes").

The velocity blocks' solvers take the options prefix ``ns_fieldsplit_u_`` of the field split they
replace (``-ns_fieldsplit_u_pc_type``, ``-ns_fieldsplit_u_sub_pc_factor_levels`` ...), one KSP per
block.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from petsc4py import PETSc

#: the options prefix of the velocity blocks' solvers (that of PCFIELDSPLIT's "u" split)
VELOCITY_PREFIX = "ns_fieldsplit_u_"


class LowerSchur:
    """A ``PCPYTHON`` context: the lower Schur factorisation above on the PC's ``Pmat``. ``velocity``:
    the index sets of the velocity blocks (one per component, or one of all velocity dofs);
    ``pressure``: that of the pressure dofs; ``schur``: the Schur complement's ``PCPYTHON`` context
    (:class:`venosus.threed.schur.SchurPreconditioner`, set by :func:`venosus.threed.linsolve.attach_schur`
    before the first set-up)."""

    def __init__(self, velocity: Sequence[PETSc.IS], pressure: PETSc.IS, schur=None):
        self.velocity, self.pressure, self.schur = list(velocity), pressure, schur
        self.blocks: list[PETSc.Mat | None] = [None] * len(self.velocity)
        self.ksps: list[PETSc.KSP] = []
        self.rows = None  # the pressure rows [B, 0] of the matrix
        self._all = None  # the owned rows, as an index set (the columns of ``rows``)
        self._r = self._yp = None  # pressure work vectors: x_p - B y_u, and y_p
        self._local: list[np.ndarray] = []  # the velocity blocks' rows, as local (owned) positions
        self._p_local = None  # the pressure rows, as local positions
        self._work: list[tuple[PETSc.Vec, PETSc.Vec]] = []  # each velocity block's x and y

    def setUp(self, pc) -> None:  # noqa: N802 (petsc4py's name)
        if self.schur is None:
            raise RuntimeError("LowerSchur: no Schur complement preconditioner attached")
        A = pc.getOperators()[1]
        comm = A.getComm()
        if self._all is None:
            lo, hi = A.getOwnershipRange()
            self._all = PETSc.IS().createStride(hi - lo, first=lo, step=1, comm=comm)
        for j, rows in enumerate(self.velocity):
            self.blocks[j] = A.createSubMatrix(rows, rows, submat=self.blocks[j])
        self.rows = A.createSubMatrix(self.pressure, self._all, submat=self.rows)
        if not self.ksps:
            for block in self.blocks:
                ksp = PETSc.KSP().create(comm)
                ksp.setOptionsPrefix(VELOCITY_PREFIX)
                ksp.setType("preonly")
                ksp.getPC().setType("bjacobi")
                ksp.setOperators(block)
                ksp.setFromOptions()
                self.ksps.append(ksp)
            self._r, self._yp = self.rows.createVecLeft(), self.rows.createVecLeft()
            lo, hi = A.getOwnershipRange()
            self._local = [_positions(rows, lo, hi) for rows in self.velocity]
            self._p_local = _positions(self.pressure, lo, hi)
            self._work = [block.createVecs() for block in self.blocks]
        for ksp, block in zip(self.ksps, self.blocks):
            ksp.setOperators(block)
            ksp.setUp()

    def apply(self, pc, x: PETSc.Vec, y: PETSc.Vec) -> None:
        # the blocks' rows are owned, so their parts of x and y are gathered and put back by local
        # indexing: Vec.getSubVector of a general index set built a new scatter graph at every call
        # (grid 2: 6.2 s of a solve's 25.7 s)
        xa = x.getArray(readonly=True)
        with y as ya:
            ya[self._p_local] = 0.0
            for idx, ksp, (bx, by) in zip(self._local, self.ksps, self._work):
                with bx as b:
                    b[:] = xa[idx]
                ksp.solve(bx, by)
                ya[idx] = by.getArray(readonly=True)
        self.rows.mult(y, self._r)  # B y_u (the pressure part of y is zero)
        with self._r as r:
            np.subtract(xa[self._p_local], r, out=r)  # x_p - B y_u
        self.schur.apply(None, self._r, self._yp)
        with y as ya:
            ya[self._p_local] = self._yp.getArray(readonly=True)

    def destroy(self, pc=None) -> None:  # (petsc4py calls it with the PC when the PC is destroyed)
        for obj in (*self.blocks, *self.ksps, self.rows, self._all, self._r, self._yp,
                    *(v for pair in self._work for v in pair)):
            if obj is not None:
                obj.destroy()
        self.blocks, self.ksps, self._work = [None] * len(self.velocity), [], []


def _positions(rows: PETSc.IS, lo: int, hi: int) -> np.ndarray:
    """The local positions of the owned global ``rows`` (``lo <= rows < hi``) in an owned array."""
    idx = rows.getIndices().astype(np.intp) - lo
    if idx.size and (idx.min() < 0 or idx.max() >= hi - lo):
        raise RuntimeError("LowerSchur: a block's rows are not all owned by this rank")
    return idx
