"""The velocity components of the P2-P1 mixed space, and a flow matrix without the couplings between them.

With the convecting velocity given (extrapolated convection, or a Picard iteration) every term of the
flow form of :mod:`venosus.threed.fluid` acts on each velocity component alone: the mass
``(u, v)``, the viscous ``(grad u, grad v)``, the convection ``((w . grad) u, v)`` and the backflow
``(u, v)_ds``; only the divergence couples them, through the pressure. Yet DOLFINx's sparsity
pattern of the mixed space holds every pair of a cell's dofs, so nine velocity blocks where three
are nonzero: on grid 1 of the bifurcation 2.93 M stored entries, 1.61 M of them exact zeros between
two velocity components. Only Newton's linearisation of the convection, ``((u . grad) u^k, v)``,
couples the components.

:func:`decoupled_matrix` makes the matrix of a form with the pattern of the mixed space less those
couplings (velocity component ``i`` against component ``j != i``); the assemblers still insert whole
element blocks, and PETSc is told to drop entries outside the pattern
(``MAT_NEW_NONZERO_LOCATIONS = False``), which for such a form are zeros. Its products and its
factorisations then read half the entries, and the velocity block of the ``krylov`` solver's
preconditioner is three scalar blocks (:mod:`venosus.threed.lower_schur`), each a ninth of the
vector block. :func:`owned_index_sets` gives the global indices of each component's and the
pressure's owned dofs, in increasing order (the rows of a ``createSubMatrix``).
"""

from __future__ import annotations

import numpy as np
from dolfinx.fem import petsc
from petsc4py import PETSc


def component_codes(W) -> np.ndarray:
    """For each local (owned, then ghost) dof of the mixed space ``W``: its velocity component
    ``0 .. gdim-1``, or ``gdim`` for a pressure dof."""
    imap, bs = W.dofmap.index_map, W.dofmap.index_map_bs
    gdim = W.mesh.geometry.dim
    codes = np.full((imap.size_local + imap.num_ghosts) * bs, gdim, dtype=np.int8)
    for c in range(gdim):
        _, local = W.sub(0).sub(c).collapse()
        codes[np.asarray(local, dtype=np.int64)] = c
    return codes


def owned_index_sets(W, comm) -> tuple[list[PETSc.IS], PETSc.IS]:
    """The owned dofs of each velocity component and of the pressure, as global PETSc indices in
    increasing order: (``[IS_u0, IS_u1, IS_u2]``, ``IS_p``)."""
    imap, bs = W.dofmap.index_map, W.dofmap.index_map_bs
    codes = component_codes(W)[: imap.size_local * bs]
    start = imap.local_range[0] * bs
    gdim = W.mesh.geometry.dim

    def index_set(code: int) -> PETSc.IS:
        return PETSc.IS().createGeneral((np.flatnonzero(codes == code) + start).astype(PETSc.IntType), comm=comm)

    return [index_set(c) for c in range(gdim)], index_set(gdim)


def _codes_of(owned: np.ndarray, columns: np.ndarray, comm) -> np.ndarray:
    """The codes of the global dofs ``columns`` from each rank's ``owned`` codes: an owned row's columns
    include dofs this rank neither owns nor ghosts (the other ranks' cells add to the row)."""
    g = PETSc.Vec().createMPI((owned.size, None), comm=comm)
    g.setArray(owned.astype(PETSc.ScalarType))
    need = np.unique(columns)
    seq = PETSc.Vec().createSeq(need.size, comm=PETSc.COMM_SELF)
    where = PETSc.IS().createGeneral(need.astype(PETSc.IntType), comm=PETSc.COMM_SELF)
    scatter = PETSc.Scatter().create(g, where, seq, None)
    scatter.scatter(g, seq, PETSc.InsertMode.INSERT_VALUES, PETSc.ScatterMode.FORWARD)
    out = np.rint(seq.getArray(readonly=True)).astype(np.int8)[np.searchsorted(need, columns)]
    for obj in (g, seq, where, scatter):
        obj.destroy()
    return out


def decoupled_matrix(form, W) -> PETSc.Mat:
    """A matrix for the compiled bilinear ``form`` on ``W x W`` with the sparsity pattern of the mixed
    space less the entries between two different velocity components; entries assembled there are
    dropped (so ``form`` must have none: no Newton convection). Its local-to-global maps are those
    of ``petsc.create_matrix(form)``, so the DOLFINx assemblers fill it."""
    full = petsc.assemble_matrix(form)  # every element block inserted, zeros too: the whole pattern
    full.assemble()
    ai, aj, _ = full.getValuesCSR()
    imap, bs = W.dofmap.index_map, W.dofmap.index_map_bs
    codes = component_codes(W)
    gdim = W.mesh.geometry.dim
    col = _codes_of(codes[: imap.size_local * bs], aj, full.getComm())
    m = ai.size - 1  # the owned rows, in the order of the owned dofs
    rows = np.repeat(np.arange(m), np.diff(ai))
    row = codes[rows]
    keep = ~((row < gdim) & (col < gdim) & (row != col))
    indptr = np.concatenate([[0], np.cumsum(np.bincount(rows[keep], minlength=m))])
    A = PETSc.Mat().createAIJ(full.getSizes(), csr=(indptr.astype(PETSc.IntType), aj[keep].astype(PETSc.IntType)),
                              comm=full.getComm())
    A.setLGMap(*full.getLGMap())
    A.setOption(PETSc.Mat.Option.NEW_NONZERO_LOCATIONS, False)  # drop what falls outside the pattern
    full.destroy()
    return A
