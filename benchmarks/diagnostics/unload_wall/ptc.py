"""Pseudo-transient continuation (J + sigma M) du = -R, sigma by SER, from a saved state to a target pressure."""
import sys, time
from mpi4py import MPI
from common import DIR, log, wall_of_iteration_2
import numpy as np
import venosus.threed  # noqa
import ufl
from dolfinx import fem
from dolfinx.fem import petsc
from petsc4py import PETSc
from venosus.units import MMHG, MM

comm, geom, wall = wall_of_iteration_2()
MODE = sys.argv[4]
Pfrom, Pto, gamma = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
wall.w.x.array[:] = np.load(f"{DIR}/state_{Pfrom}.npy"); wall.w.x.scatter_forward()
wall.s.value = 1.0; wall.P.value = Pto * MMHG
snes = wall.problem.solver
x = wall.w.x.petsc_vec
R = x.duplicate(); J = snes.getJacobian()[0]; a = x.duplicate()
tr, te = ufl.TrialFunction(wall.W), ufl.TestFunction(wall.W)
du, _ = ufl.split(tr); v, _ = ufl.split(te)
M = petsc.assemble_matrix(fem.form(ufl.inner(du, v) * ufl.dx(metadata={"quadrature_degree": 4})))
M.assemble()
snes.computeJacobian(x, J)
dJ, dM = J.getDiagonal(), M.getDiagonal()
V, vmap = wall.W.sub(0).collapse(); vmap = np.asarray(vmap)
ratio = np.mean(np.abs(dJ.getArray()[vmap])) / np.mean(np.abs(dM.getArray()[vmap]))
sigma0 = gamma * ratio
log(f"diag ratio {ratio:.3e}, sigma0 {sigma0:.3e}")
ksp = PETSc.KSP().create(comm); ksp.setType("preonly"); pc = ksp.getPC(); pc.setType("lu"); pc.setFactorSolverType("mumps")
snes.computeFunction(x, R); r0 = R.norm(); rk = r0; sigma = sigma0
for it in range(60):
    snes.computeJacobian(x, J)
    A = J.copy(); A.axpy(sigma, M, structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
    ksp.setOperators(A); R.scale(-1.0); ksp.solve(R, a)
    x0 = x.copy(); x.axpy(1.0, a); wall.w.x.scatter_forward()
    snes.computeFunction(x, R); rn = R.norm()
    dmax = np.linalg.norm(a.getArray()[vmap].reshape(-1, 3), axis=1).max()
    if not np.isfinite(rn) or (MODE != 'ser' and rn > rk):
        x0.copy(x); wall.w.x.scatter_forward(); snes.computeFunction(x, R)
        log(f"it {it}: sigma {sigma:.2e} rejected (|R| {rn:.2e}), max |du| {dmax/MM:.4f} mm"); sigma *= 10; continue
    log(f"it {it}: sigma {sigma:.2e} |R| {rk:.2e} -> {rn:.2e}, max |du| {dmax/MM:.4f} mm")
    sigma = sigma * rn / rk if MODE == 'ser' else (sigma / 10 if rn < rk else sigma); rk = rn
    if rn < 1e-10: break
log(f"done: " + ", ".join(f"{e.name} {np.sqrt(wall.lumen_area(e.name) / (np.pi * e.radius ** 2)):.3f}" for e in wall.ends))
np.save(f"{DIR}/state_{Pto}_ptc.npy", wall.w.x.array)
