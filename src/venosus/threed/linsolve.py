"""Linear solvers for the P2-P1 Navier-Stokes (Oseen/Newton) systems of :mod:`venosus.threed.fluid`.

Four interchangeable choices, all checked for convergence on every solve:

* ``"direct"``: MUMPS LU of every matrix. Exact and robust, but its cost grows steeply with the grid
  (see ``shared/notes/3d-stack-probes.md``): on grid 2 (193 k dofs) one factorisation takes 8.6 s
  against 0.17 s for a back-substitution and 1.4 s for the matrix assembly (one rank).
* ``"lagged"``: GMRES on the current matrix, preconditioned by a MUMPS factorisation of an earlier
  one (a lagged LU). The Navier-Stokes matrix of a 5 ms step changes little from one nonlinear
  iteration, or one time step, to the next (the convective velocity moves slowly against the
  ``rho/dt`` mass term), so a factorisation kept for many solves makes GMRES converge in a few
  iterations, each one back-substitution. :class:`~venosus.threed.fluid.NavierStokes` refactorises
  when the time of the GMRES iterations the lag has cost since the last factorisation (all but one
  per solve) exceeds the time of that factorisation (measured, slowest rank), or a solve needed
  more than ``lag_max_it`` iterations, or after ``refactor_every`` steps. So a fine grid, where a
  factorisation is expensive against a back-substitution, keeps its factors longer.
* ``"compressed"``: the lagged LU with a cheaper factorisation: MUMPS in single precision (PETSc's
  ``-pc_precision single``: half the factor memory, the matrix and GMRES in double) with block
  low-rank compression of the fronts (``ICNTL(35) = 2``, dropping tolerance ``CNTL(7) = compression``).
  The factors are a preconditioner only, so their error (about ``compression``) costs GMRES iterations,
  not accuracy: every solve still converges to ``ksp_rtol`` in double precision. Its options prefix is
  ``nsc_`` (``-nsc_mat_mumps_cntl_7``, ``-nsc_pc_precision double`` ...), so that the single-precision
  default reaches no other solver.
* ``"krylov"``: FGMRES right-preconditioned by a lower Schur factorisation
  (:class:`venosus.threed.lower_schur.LowerSchur`): the velocity block by block-Jacobi ILU(0) (one
  block per rank) -- on each velocity component alone when the matrix has no couplings between them
  (extrapolated convection, :mod:`venosus.threed.components`) --, the Schur complement
  ``S = -B F^-1 B^T`` by pressure convection-diffusion (default) or Cahouet-Chabard
  (:mod:`venosus.threed.schur`), each with one GAMG cycle on the pressure Laplacian. The velocity
  preconditioner (and the convection part of the Schur one) is built at the first nonlinear iteration
  of a step and reused for the rest of the step. :class:`~venosus.threed.fluid.NavierStokes` gives it
  the lumped ends inside the operator (``A + U diag(b) F^T``, :mod:`venosus.threed.end_operator`) with
  a Woodbury correction of the split.
  Why ILU and not multigrid on the velocity block: with the 5 ms step the block is dominated by the
  mass term ``rho/dt`` (its condition number is about ``1 + mu dt / (rho h^2)``, i.e. small down
  to h ~ 0.1 mm), so ILU(0) is already spectrally good there (measured on the bifurcation, case 2, BDF2
  with extrapolated convection: 33-36 iterations per solve from grid 1 to grid 4, 40 times the
  unknowns; docs/threed.md); GAMG with its default Chebyshev/Jacobi
  smoother failed on this non-symmetric block (no convergence in 400 iterations on the Womersley
  tube, iteration counts growing step by step) -- it stays available as
  ``-ns_fieldsplit_u_pc_type gamg``.

The options prefix is ``ns_``: any PETSc option can be overridden (``-ns_ksp_rtol``,
``-ns_fieldsplit_u_pc_type`` ...).
"""

from __future__ import annotations

import time

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

from venosus.errors import ConvergenceError, InputError

from venosus.threed.choices import SOLVERS  # noqa: E402
from venosus.threed.components import owned_index_sets  # noqa: E402
from venosus.threed.lower_schur import LowerSchur  # noqa: E402


def check(ksp: PETSc.KSP, what: str) -> int:
    """Raise :class:`ConvergenceError` unless ``ksp`` converged; return its iteration count."""
    reason = ksp.getConvergedReason()
    if reason <= 0:
        raise ConvergenceError(f"{what}: linear solver failed (KSP reason {reason})",
                               iterations=ksp.getIterationNumber(), residual=ksp.getResidualNorm())
    return ksp.getIterationNumber()


class LaggedLU:
    """When to refactorise a lagged LU (the ``"lagged"`` solver). Times are the slowest rank's
    (``comm.allreduce``), so every rank takes the same decision.

    ``factorise()`` refactorises the KSP's current operator and starts a new lag; ``solved(its, t)``
    books one GMRES solve and says whether the next iteration should refactorise: once the
    iterations the lag has cost (all but the one an exact factorisation needs) have taken longer
    than the factorisation, or a solve needed more than ``max_it`` iterations. A solve that fails on a
    lagged (not fresh) factorisation is repeated once on a new one
    (:meth:`venosus.threed.fluid.NavierStokes._linear_solve`)."""

    def __init__(self, ksp: PETSc.KSP, comm, max_it: int):
        self.ksp, self.comm, self.max_it = ksp, comm, max_it
        self.t_factor = self.cost = 0.0
        self.count = 0
        self.fresh = False  # no solve since the last factorisation
        self.base = None    # GMRES iterations of the first solve on the current factorisation

    def _slowest(self, seconds: float) -> float:
        return self.comm.allreduce(seconds, op=MPI.MAX)

    def factorise(self) -> PETSc.PC:
        pc = self.ksp.getPC()
        t0 = time.perf_counter()
        pc.setReusePreconditioner(False)
        pc.setUp()  # (KSP.setUp returns early once set up: it would keep the old factors)
        pc.setReusePreconditioner(True)
        self.t_factor, self.cost = self._slowest(time.perf_counter() - t0), 0.0
        self.count += 1
        self.fresh, self.base = True, None
        return pc

    def solved(self, its: int, seconds: float) -> bool:
        """Book a solve of ``its`` iterations; the lag's cost is the iterations beyond those the first
        solve on this factorisation needed (one for an exact LU, a few for a compressed one)."""
        self.fresh = False
        if self.base is None:
            self.base = max(its, 1)
        self.cost += self._slowest(seconds) * max(its - self.base, 0) / max(its, 1)
        return its > self.max_it or self.cost > self.t_factor


#: the options ``make_ksp`` put into the database itself (a user's option is never overwritten)
_OURS: dict[str, str] = {}


def make_ksp(A: PETSc.Mat, W, kind: str, rtol: float, max_it: int, compression: float = 1e-4,
             decoupled: bool = False, component_blocks: bool = False) -> PETSc.KSP:
    """The KSP for the mixed system matrix ``A`` (not yet assembled); ``krylov`` needs
    :func:`attach_schur` before its first solve. ``compression``: the BLR dropping tolerance of
    ``compressed``; ``decoupled``: ``A`` has no couplings between the velocity components
    (:func:`venosus.threed.components.decoupled_matrix`), so ``krylov`` preconditions each component's
    block on its own (:class:`venosus.threed.lower_schur.LowerSchur`); ``component_blocks``: the same
    velocity preconditioner on a matrix that has such couplings (the diagonal blocks of its velocity
    block, the couplings left to FGMRES: linearised convection)."""
    if kind not in SOLVERS:
        raise InputError(f"linear solver {kind!r}: expected one of {SOLVERS}")
    comm = A.getComm()
    ksp = PETSc.KSP().create(comm)
    ksp.setOperators(A)
    prefix = "nsc_" if kind == "compressed" else "ns_"
    ksp.setOptionsPrefix(prefix)
    pc = ksp.getPC()
    opts = PETSc.Options()
    if kind in ("direct", "lagged", "compressed"):
        ksp.setType("preonly" if kind == "direct" else "gmres")
        pc.setType("lu")
        pc.setFactorSolverType("mumps")
        if kind == "compressed":  # defaults under this solver's own prefix; the options database wins
            for key, value in (("pc_precision", "single"), ("mat_mumps_icntl_35", "2"),
                               ("mat_mumps_cntl_7", f"{compression:.6g}")):
                name = prefix + key
                if not opts.hasName(name) or _OURS.get(name) == opts.getString(name):
                    opts[name] = _OURS[name] = value
        if kind != "direct":
            ksp.setTolerances(rtol=rtol, atol=1e-50, max_it=max_it)
            ksp.setGMRESRestart(50)
            ksp.setInitialGuessNonzero(True)
    else:
        ksp.setType("fgmres")
        ksp.setTolerances(rtol=rtol, atol=1e-50, max_it=max_it)
        ksp.setGMRESRestart(100)
        ksp.setInitialGuessNonzero(True)
        components, pressure = owned_index_sets(W, comm)
        if decoupled or component_blocks:  # a velocity block per component
            velocity = components
        else:
            velocity = [PETSc.IS().createGeneral(np.sort(np.concatenate([c.getIndices() for c in components])),
                                                 comm=comm)]
            for c in components:
                c.destroy()
        pc.setType("python")
        pc.setPythonContext(LowerSchur(velocity, pressure))
    ksp.setFromOptions()
    return ksp


def attach_schur(pc: PETSc.PC, ctx) -> None:
    """Give the Schur preconditioner ``ctx`` (a :class:`venosus.threed.schur.SchurPreconditioner`) to the
    lower Schur factorisation ``pc`` of a ``krylov`` KSP (:class:`venosus.threed.lower_schur.LowerSchur`)."""
    pc.getPythonContext().schur = ctx
