"""A system matrix assembled as a constant part, once, plus a changing part, every iteration.

The flow matrix of :mod:`venosus.threed.fluid` is ``A = A_var(w) + K + c M``: ``A_var`` the convection (and
Newton, backflow) terms, which follow the convecting velocity ``w``; ``K`` the viscous (and, monolithic,
divergence) terms and ``M`` the mass, which never change on a fixed mesh; ``c = alpha / dt`` of the time
scheme. :class:`SplitMatrix` keeps the constant part ``C = K + c M`` as one matrix, assembled again only
when ``c`` changes (backward Euler to BDF2, a new step size) or the mesh moved
(:meth:`SplitMatrix.reassemble_constant`), and per call assembles only ``A_var`` and adds ``C`` by value
(PETSc AXPY on one shared sparsity pattern, that of ``pattern``: every form over the same spaces inserts
full element blocks, so the patterns agree). Two matrices of the mixed space's pattern, not three: ``M`` is
assembled into ``A`` itself while ``C`` is formed. Dirichlet rows: ``A_var`` gets them with a unit
diagonal, ``K`` and ``M`` with a zero one, so the sum has the rows of ``petsc.assemble_matrix(form, bcs)``.
Both matrices are made by ``create`` (``petsc.create_matrix``, or
:func:`venosus.threed.components.decoupled_matrix` for forms without couplings between the velocity
components), so they share one pattern.
"""

from __future__ import annotations

import time

from dolfinx.fem import petsc
from petsc4py import PETSc

SAME = PETSc.Mat.Structure.SAME_NONZERO_PATTERN


class SplitMatrix:
    """``A = A_var + K + c M`` (see the module docstring). ``forms``: compiled (var, const, mass);
    ``pattern``: the compiled form whose sparsity all three share; ``bcs``: Dirichlet conditions;
    ``create``: makes a matrix for ``pattern``."""

    def __init__(self, var, const, mass, pattern, bcs=(), create=petsc.create_matrix):
        self.var, self.bcs = var, list(bcs)
        self._const, self._mass = const, mass
        self.A = create(pattern)
        self.C = create(pattern)
        self._c = None  # the c of C (None: C to be formed)
        #: wall time of the assemblies of ``A_var`` and the additions (s), and their count
        self.seconds = 0.0
        self.count = 0
        #: how many times ``C`` was formed (a change of c or a mesh move)
        self.constant_assemblies = 0

    def reassemble_constant(self) -> None:
        """After a mesh move: ``K`` and ``M`` depend on the geometry; ``C`` is formed again at the next
        :meth:`assemble`."""
        self._c = None

    def _form_constant(self, c: float) -> None:
        C, A = self.C, self.A
        for mat, form in ((C, self._const), (A, self._mass)):
            mat.zeroEntries()
            petsc.assemble_matrix(mat, form, bcs=self.bcs, diag=0.0)
            mat.assemble()
        C.axpy(c, A, structure=SAME)
        self._c = c
        self.constant_assemblies += 1

    def assemble(self, c: float) -> PETSc.Mat:
        """Assemble ``A_var`` for the current coefficients and return ``A = A_var + K + c M``."""
        t0 = time.perf_counter()
        if self._c != c:
            self._form_constant(c)
        A = self.A
        A.zeroEntries()
        petsc.assemble_matrix(A, self.var, bcs=self.bcs)
        A.assemble()
        A.axpy(1.0, self.C, structure=SAME)
        self.seconds += time.perf_counter() - t0
        self.count += 1
        return A

    def destroy(self) -> None:
        for mat in (self.A, self.C):
            mat.destroy()
