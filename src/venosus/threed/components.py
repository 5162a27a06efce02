"""The velocity components of the P2-P1 mixed space, and a flow matrix without the couplings between them.

With the convecting velocity given (extrapolated convection, or a Picard iteration) every term of the
flow form of :mod:`venosus.threed.fluid` acts on each velocity component alone: the mass
``(u, v)``, the viscous ``(grad u, grad v)``, the convection ``((w . grad) u, v)`` and the backflow
``(u, v)_ds``; only the divergence couples them, through the pressure. Yet DOLFINx's sparsity
pattern of the mixed space holds every pair of a cell's dofs, so nine velocity blocks where three
are nonzero: on grid 1 of the bifurcation 2.93 M stored entries, 1.61 M of them exact zeros between
two velocity components. Only Newton's linearisation of the convection, ``((u . grad) u^k, v)``,
couples the components.

:func:`decoupled_matrix` makes a matrix with the pattern of the mixed space less those couplings
(velocity component ``i`` against component ``j != i``), from the cells' dofs; the assemblers still
insert whole element blocks, and PETSc is told to drop entries outside the pattern
(``MAT_NEW_NONZERO_LOCATIONS = False``), which for such a form are zeros. Its products and its
factorisations then read half the entries, and the velocity block of the ``krylov`` solver's
preconditioner is three scalar blocks (:mod:`venosus.threed.lower_schur`), each a ninth of the
vector block. :func:`owned_index_sets` gives the global indices of each component's and the
pressure's owned dofs, in increasing order (the rows of a ``createSubMatrix``).
"""

from __future__ import annotations

import numpy as np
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


def _cell_blocks(W) -> list[np.ndarray]:
    """For each velocity component ``c``: per cell, the component's and the pressure's dofs of the cell
    (local numbering), the index sets of the blocks the pattern keeps."""
    p = W.sub(1).dofmap.list
    return [np.ascontiguousarray(np.hstack([W.sub(0).sub(c).dofmap.list, p]), dtype=np.int32)
            for c in range(W.mesh.geometry.dim)]


def decoupled_matrix(W) -> PETSc.Mat:
    """An assembled matrix (zeros) on ``W x W`` with the sparsity pattern of the mixed space less the
    entries between two different velocity components -- for each cell and each component ``c``, the
    pairs among that component's and the pressure's dofs of the cell -- and with the local-to-global
    maps the DOLFINx assemblers use. Entries assembled outside the pattern are dropped afterwards, so
    the forms assembled into it must have none there (no Newton convection). Its duplicates share
    all of this."""
    from dolfinx.cpp.la import SparsityPattern
    from dolfinx.cpp.la.petsc import create_matrix

    imap, bs = W.dofmap.index_map, W.dofmap.index_map_bs
    comm = W.mesh.comm
    blocks = _cell_blocks(W)
    pattern = SparsityPattern(comm, [imap, imap], [bs, bs])
    for cells in blocks:
        for dofs in cells:
            pattern.insert(dofs, dofs)
    pattern.finalize()
    A = create_matrix(comm, pattern)  # preallocated: the entries exist once set
    for cells in blocks:
        zeros = np.zeros(cells.shape[1] ** 2, dtype=PETSc.ScalarType)
        for dofs in cells:
            A.setValuesLocal(dofs, dofs, zeros, addv=PETSc.InsertMode.ADD_VALUES)
    A.assemble()
    # from now on drop what falls outside the pattern, and skip added zeros before looking for their
    # place (the assemblers add whole element blocks, two thirds of whose velocity entries are zeros:
    # without this, an assembly on 2 ranks took 40 % longer than into the full pattern)
    A.setOption(PETSc.Mat.Option.NEW_NONZERO_LOCATIONS, False)
    A.setOption(PETSc.Mat.Option.IGNORE_ZERO_ENTRIES, True)
    return A
