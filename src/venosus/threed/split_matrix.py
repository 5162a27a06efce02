"""A system matrix assembled as a constant part, once, plus a changing part, every iteration.

The flow matrix of :mod:`venosus.threed.fluid` is ``A = A_var(w) + K + c M``: ``A_var`` the convection (and Newton, backflow) terms, which follow the
convecting velocity ``w``; ``K`` the viscous (and, monolithic, divergence) terms and ``M`` the mass,
which never change on a fixed mesh (:meth:`SplitMatrix.reassemble_constant` after a mesh move); ``c = alpha / dt`` of the time scheme. :class:`SplitMatrix` assembles ``K`` and
``M`` once and, per call, only ``A_var``, then adds the others by value (PETSc AXPY on one shared
sparsity pattern, that of ``pattern``: every form over the same spaces inserts full element blocks,
so the patterns agree). Dirichlet rows: ``A_var`` gets them with a unit diagonal, ``K`` and ``M``
with a zero one, so the sum has the rows of ``petsc.assemble_matrix(form, bcs)``.
"""

from __future__ import annotations

import time

from dolfinx.fem import petsc
from petsc4py import PETSc

SAME = PETSc.Mat.Structure.SAME_NONZERO_PATTERN


class SplitMatrix:
    """``A = A_var + K + c M`` (see the module docstring). ``forms``: compiled (var, const, mass);
    ``pattern``: the compiled form whose sparsity all three share; ``bcs``: Dirichlet conditions."""

    def __init__(self, var, const, mass, pattern, bcs=()):
        self.var, self.bcs = var, list(bcs)
        self._const, self._mass = const, mass
        self.A = petsc.create_matrix(pattern)
        self.K, self.M = petsc.create_matrix(pattern), petsc.create_matrix(pattern)
        for mat, form in ((self.K, const), (self.M, mass)):
            petsc.assemble_matrix(mat, form, bcs=self.bcs, diag=0.0)
            mat.assemble()
        #: wall time of the assemblies of ``A_var`` and the additions (s), and their count
        self.seconds = 0.0
        self.count = 0

    def reassemble_constant(self) -> None:
        """Re-assemble ``K`` and ``M`` (after a mesh move: they depend on the geometry)."""
        for mat, form in ((self.K, self._const), (self.M, self._mass)):
            mat.zeroEntries()
            petsc.assemble_matrix(mat, form, bcs=self.bcs, diag=0.0)
            mat.assemble()

    def assemble(self, c: float) -> PETSc.Mat:
        """Assemble ``A_var`` for the current coefficients and return ``A = A_var + K + c M``."""
        t0 = time.perf_counter()
        A = self.A
        A.zeroEntries()
        petsc.assemble_matrix(A, self.var, bcs=self.bcs)
        A.assemble()
        A.axpy(1.0, self.K, structure=SAME)
        A.axpy(c, self.M, structure=SAME)
        self.seconds += time.perf_counter() - t0
        self.count += 1
        return A

    def destroy(self) -> None:
        for mat in (self.A, self.K, self.M):
            mat.destroy()
