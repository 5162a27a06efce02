"""Approximations of the pressure Schur complement for the ``krylov`` solver of :mod:`venosus.threed.linsolve`.

The mixed matrix of one Oseen step is ``[[F, B^T], [B, 0]]`` with ``F = (alpha rho/dt) M_u + mu K_u +
rho N_u(w)`` (mass, viscous and convection-by-``w`` blocks) and ``B = -div``. Its Schur complement
``S = -B F^-1 B^T`` is dense; the field split needs a cheap ``S^-1``. Two are built here, both from P1
pressure matrices assembled on the collapsed pressure space ``Q``:

* ``"cc"``, Cahouet-Chabard (unsteady Stokes): ``S^-1 ~ -(alpha rho/dt K_p^-1 + mu M_p^-1)``. Exact in
  the limits of pure mass and pure viscosity; it ignores the convection.
* ``"pcd"``, pressure convection-diffusion (Kay, Loghin and Wathen 2002; Elman, Silvester and Wathen,
  *Finite elements and fast iterative solvers*, ch. 9): ``S^-1 ~ -M_p^-1 F_p K_p^-1`` with the same operator on the
  pressure space, ``F_p = (alpha rho/dt) M_p + mu K_p + rho N_p(w)``, ``N_p(w) = (w . grad p, q)``.
  It follows from assuming that the convection-diffusion operator commutes with the gradient; without
  convection it is Cahouet-Chabard, which is how it is applied:
  ``y = -(alpha rho/dt z + mu M_p^-1 x + M_p^-1 N_p z)``, ``z = K_p^-1 x``.

``K_p`` is the P1 Laplacian with ``p = 0`` on the pressure faces (the traction condition fixes the pressure
level there), applied by one GAMG cycle (options prefix ``ns_cc_K_``); ``M_p^-1`` is the inverse of the
mass matrix's diagonal (the row-sum lumped mass, 2.5 times larger for P1, measured worse: the Stokes-like
steady tube of ``dv pipe --steady`` then stalled in GMRES); ``N_p`` is re-assembled by :meth:`SchurPreconditioner.update` when the velocity block
changes (zero rows and columns at the face dofs, where the approximation stays Cahouet-Chabard), and
``K_p``, ``M_p`` too after a mesh move (:meth:`SchurPreconditioner.mesh_moved`).

The Schur split works on the pressure dofs of the mixed space ``W`` in their global order; the matrices
assembled on ``Q`` are brought into that order by :func:`pressure_permutation` (``Q``'s own numbering
differs), so none of them needs the mixed space's sparsity pattern.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc
from petsc4py import PETSc

from venosus.errors import InputError
from venosus.threed.choices import SCHUR_CHOICES


def pressure_permutation(W, Q, p_map, comm) -> PETSc.IS:
    """For the owned pressure dofs of ``W`` in increasing global order (the field split's index set), the
    global index in ``Q`` of each: the rows of a ``Q`` matrix that give its ``W``-ordered pressure block
    (``createSubMatrix``). ``Q``'s ownership may differ from ``W``'s (a dof owned in ``W`` can be a ghost
    in the collapsed ``Q``), so the rows asked for need not be local."""
    imap_w, bs = W.dofmap.index_map, W.dofmap.index_map_bs
    w_local = np.asarray(p_map, dtype=np.int64).ravel()  # (collapse() gives it as a list of one array)
    owned = np.flatnonzero(w_local < imap_w.size_local * bs)  # Q local dofs owned in W
    order = np.argsort(w_local[owned], kind="stable")
    q_global = Q.dofmap.index_map.local_to_global(owned[order].astype(np.int32))
    return PETSc.IS().createGeneral(np.asarray(q_global).astype(PETSc.IntType), comm=comm)


def _assembled(form, bcs, diag: float) -> PETSc.Mat:
    mat = petsc.assemble_matrix(form, bcs=bcs, diag=diag)
    mat.assemble()
    return mat


class SchurPreconditioner:
    """PETSc ``python`` preconditioner of the Schur split: Cahouet-Chabard (``kind = "cc"``) or pressure
    convection-diffusion (``"pcd"``, convecting velocity ``w``, a UFL expression); ``rho_dt()``: the
    current ``alpha rho / dt``. ``face_dofs``: the ``Q`` dofs on the pressure faces."""

    def __init__(self, kind: str, Q, p_map, W, face_dofs, w, rho: float, mu: float, rho_dt, quadrature_degree=4):
        if kind not in SCHUR_CHOICES:
            raise InputError(f"Schur approximation {kind!r}: expected one of {SCHUR_CHOICES}")
        self.kind, self.rho_dt, self.mu = kind, rho_dt, mu
        comm = Q.mesh.comm
        p, q = ufl.TrialFunction(Q), ufl.TestFunction(Q)
        dx = ufl.Measure("dx", domain=Q.mesh, metadata={"quadrature_degree": quadrature_degree})
        self._bc = [fem.dirichletbc(fem.Function(Q), face_dofs)]
        self._perm = pressure_permutation(W, Q, p_map, comm)
        self._k_form = fem.form(ufl.inner(ufl.grad(p), ufl.grad(q)) * dx)
        self._m_form = fem.form(p * q * dx)
        self.K = self.minv = None
        self.kK = PETSc.KSP().create(comm)
        self.kK.setType("preonly")
        self.kK.getPC().setType("gamg")
        self.kK.setOptionsPrefix("ns_cc_K_")
        self._geometry()
        self.kK.setFromOptions()
        self.z, self.tmp = self.minv.duplicate(), self.minv.duplicate()
        self._N = self._Nq = None
        if kind == "pcd":
            self._n_form = fem.form(rho * ufl.dot(w, ufl.grad(p)) * q * dx)
            self._Nq = petsc.create_matrix(self._n_form)
        self._moved = False
        self.updates = 0

    def _geometry(self) -> None:
        """Assemble ``K_p`` and ``M_p^-1`` on the current geometry (in the field split's order)."""
        perm = self._perm
        K = _assembled(self._k_form, self._bc, 1.0)
        if self.K is None:
            self.K = K.createSubMatrix(perm, perm)
        else:
            K.createSubMatrix(perm, perm, submat=self.K)
        K.destroy()
        M = _assembled(self._m_form, [], 1.0)
        diag = M.getDiagonal()
        M.destroy()
        sub = diag.getSubVector(perm)
        if self.minv is None:
            self.minv = sub.copy()
        else:
            sub.copy(self.minv)
        diag.restoreSubVector(perm, sub)
        diag.destroy()
        self.minv.reciprocal()
        self.kK.setOperators(self.K)  # (GAMG is set up again on the new K)

    def mesh_moved(self) -> None:
        """The mesh moved (ALE): ``K_p`` and ``M_p`` are assembled again at the next :meth:`update`."""
        self._moved = True

    def update(self) -> None:
        """At a new velocity preconditioner: ``K_p`` and ``M_p`` again if the mesh moved, and the
        convection ``N_p(w)`` for the current ``w`` (``"pcd"``)."""
        if self._moved:
            self._geometry()
            self._moved = False
        if self._Nq is None:
            return
        self._Nq.zeroEntries()
        petsc.assemble_matrix(self._Nq, self._n_form, bcs=self._bc, diag=0.0)
        self._Nq.assemble()
        if self._N is None:
            self._N = self._Nq.createSubMatrix(self._perm, self._perm)
        else:
            self._Nq.createSubMatrix(self._perm, self._perm, submat=self._N)
        self.updates += 1

    def apply(self, pc, x, y):
        self.kK.solve(x, self.z)  # z = K_p^-1 x
        rho_dt = float(self.rho_dt())
        y.pointwiseMult(self.minv, x)  # mu M_p^-1 x
        y.scale(self.mu)
        y.axpy(rho_dt, self.z)
        if self._N is not None:
            self._N.mult(self.z, self.tmp)
            self.tmp.pointwiseMult(self.minv, self.tmp)
            y.axpy(1.0, self.tmp)
        y.scale(-1.0)

    def destroy(self, pc=None) -> None:  # (petsc4py calls it with the PC when the PC is destroyed)
        for obj in (self.K, self.kK, self._N, self._Nq, self.minv, self.z, self.tmp, self._perm):
            if obj is not None:
                obj.destroy()
