"""Where is the wall stiff at the 6 mmHg state: I1 - 3 per cell (DG0 projection at the midpoint), the
exponent k2 (I1-3)^2, cell quality; and where does a full Newton step of +0.5 mmHg leave its residual."""
import sys, time
from mpi4py import MPI
from common import DIR, log, wall_of_iteration_2
import numpy as np
import venosus.threed  # noqa
import ufl
from dolfinx import fem, mesh as dmesh
from petsc4py import PETSc
from venosus.units import MMHG, MM

comm, geom, wall = wall_of_iteration_2()
wall.w.x.array[:] = np.load(f"{DIR}/state_6.0.npy"); wall.w.x.scatter_forward()
wall.s.value = 1.0; wall.P.value = 6.0 * MMHG
m = wall.mesh
u = wall.w.sub(0)
F = ufl.Identity(3) + ufl.grad(u)
I1 = ufl.tr(F.T * F)
DG0 = fem.functionspace(m, ("DG", 0))
e = fem.Expression(I1 - 3, DG0.element.interpolation_points)
f = fem.Function(DG0); f.interpolate(e)
x = f.x.array
tags = np.zeros(len(x), int); tags[wall.cell_tags.indices] = wall.cell_tags.values
mid = dmesh.compute_midpoints(m, m.topology.dim, np.arange(len(x), dtype=np.int32))
from dolfinx.cpp.mesh import h as hsize  # noqa
print("materials", {t: mm for t, mm in wall.materials.items()})
for t, mat in wall.materials.items():
    sel = np.flatnonzero(tags == t)
    v = x[sel]
    log(f"tag {t}: I1-3 median {np.median(v):.3f} p99 {np.percentile(v, 99):.3f} max {v.max():.3f}; exponent max {mat.k2 * v.max() ** 2:.1f}")
    top = sel[np.argsort(v)[-8:]]
    for c in top:
        log(f"   cell {c}: I1-3 {x[c]:.3f} at {np.round(mid[c] / MM, 3)} mm")
# a full Newton step to 6.5 mmHg
snes = wall.problem.solver
xv = wall.w.x.petsc_vec
R = xv.duplicate(); J = snes.getJacobian()[0]; a = xv.duplicate()
wall.P.value = 6.5 * MMHG
snes.computeFunction(xv, R); snes.computeJacobian(xv, J)
ksp = PETSc.KSP().create(comm); ksp.setType("preonly"); pc = ksp.getPC(); pc.setType("lu"); pc.setFactorSolverType("mumps")
ksp.setOperators(J); R.scale(-1); ksp.solve(R, a)
V, vmap = wall.W.sub(0).collapse(); vmap = np.asarray(vmap); X = V.tabulate_dof_coordinates()
A = a.getArray()
du = A[vmap].reshape(-1, 3); mag = np.linalg.norm(du, axis=1)
log(f"Newton update: displacement max {mag.max()/MM:.4f} mm, median {np.median(mag)/MM:.4f} mm at {np.round(X[np.argmax(mag)] / MM, 3)}")
xv.axpy(1.0, a); wall.w.x.scatter_forward()
snes.computeFunction(xv, R)
r = R.getArray()[vmap].reshape(-1, 3); rm = np.linalg.norm(r, axis=1)
log(f"residual after the full step {R.norm():.3e}; share of |R_u|^2 in the top 20 nodes {np.sort(rm**2)[-20:].sum() / (rm**2).sum():.3f}")
for i in np.argsort(rm)[-8:]:
    log(f"   node at {np.round(X[i] / MM, 3)} mm: |R| {rm[i]:.2e}, |du| {mag[i]/MM:.4f} mm")
f.interpolate(e); y = f.x.array
log(f"after the step: I1-3 max {y.max():.3f} at {np.round(mid[np.argmax(y)] / MM, 3)} (was {x[np.argmax(y)]:.3f})")
# the structure of the update: mean vector and radial part in bands along x
for lo, hi in ((0, 5), (5, 7), (7, 9), (9, 12), (12, 15), (15, 19), (-30, 0)):
    sel = (X[:, 0] >= lo * MM) & (X[:, 0] < hi * MM)
    if sel.sum() == 0: continue
    d = du[sel]
    mean = d.mean(axis=0)
    log(f"x in [{lo},{hi}) mm: {sel.sum()} nodes, mean du {np.round(mean / MM, 4)} mm, median |du| {np.median(np.linalg.norm(d, axis=1)) / MM:.4f} mm, |du - mean| median {np.median(np.linalg.norm(d - mean, axis=1)) / MM:.4f}")
log(f"node coordinate ranges (mm): {np.round(X.min(axis=0) / MM, 2)} .. {np.round(X.max(axis=0) / MM, 2)}")
