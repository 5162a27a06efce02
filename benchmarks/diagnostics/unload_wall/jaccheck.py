"""At the saved 4 mmHg state of the iteration-2 wall: is the Jacobian consistent (finite differences),
are the MUMPS solves accurate, and how does a plain Newton converge for a 0.5 mmHg increment?"""
import sys, time
from mpi4py import MPI
from common import DIR, log, wall_of_iteration_2
import numpy as np
import venosus.threed  # noqa
from petsc4py import PETSc
from venosus.units import MMHG

comm, geom, wall = wall_of_iteration_2()
state = np.load(f"{DIR}/state_4.0.npy")
assert state.shape == wall.w.x.array.shape, (state.shape, wall.w.x.array.shape)
wall.w.x.array[:] = state; wall.w.x.scatter_forward()
wall.s.value = 1.0; wall.P.value = 4.0 * MMHG
snes = wall.problem.solver
x = wall.w.x.petsc_vec
R = x.duplicate(); R2 = x.duplicate(); J = snes.getJacobian()[0]
snes.computeFunction(x, R); log(f"|R| at the saved state {R.norm():.3e}")
snes.computeJacobian(x, J)
ksp = PETSc.KSP().create(comm); ksp.setType("preonly"); pc = ksp.getPC(); pc.setType("lu"); pc.setFactorSolverType("mumps")
ksp.setOperators(J); ksp.setUp()
rng = np.random.default_rng(0)
d = x.duplicate(); d.setArray(rng.standard_normal(d.getLocalSize()) * 1e-6)
Jd = x.duplicate(); J.mult(d, Jd)
x0 = x.copy()
for eps in (1e-2, 1e-3, 1e-4):
    x0.copy(x); x.axpy(eps, d); wall.w.x.scatter_forward(); snes.computeFunction(x, R2)
    x0.copy(x); x.axpy(-eps, d); wall.w.x.scatter_forward(); R3 = x.duplicate(); snes.computeFunction(x, R3)
    R2.axpy(-1.0, R3); R2.scale(1 / (2 * eps))
    R2.axpy(-1.0, Jd); log(f"FD check eps {eps:g}: |dR/de - J d| / |J d| = {R2.norm() / Jd.norm():.3e}")
x0.copy(x); wall.w.x.scatter_forward()
# Newton for 4 -> 4.5 mmHg, full steps, tracing the linear solve's accuracy and the quadratic rate
wall.P.value = 4.5 * MMHG
a = x.duplicate(); r = x.duplicate()
for it in range(12):
    snes.computeFunction(x, R); nr = R.norm()
    log(f"newton {it}: |R| {nr:.3e}")
    if nr < 1e-11: break
    snes.computeJacobian(x, J); ksp.setOperators(J); R.scale(-1); ksp.solve(R, a)
    J.mult(a, r); r.axpy(-1.0, R); log(f"   linear rel. residual {r.norm() / R.norm():.2e}, |a| {a.norm():.3e}, max {a.norm(PETSc.NormType.INFINITY):.3e}")
    x.axpy(1.0, a); wall.w.x.scatter_forward()
