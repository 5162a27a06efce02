"""At the saved states: the tangent response du/dP (J b = -dR/dP): its out-of-plane (z) mean over the DV
band and the inflation rate; and the inertia of the symmetric tangent (extra negative pivots)."""
import sys, time, os
from mpi4py import MPI
from common import DIR, log, wall_of_iteration_2
import numpy as np
import venosus.threed  # noqa
from petsc4py import PETSc
from dolfinx.fem import petsc
from venosus.units import MMHG, MM

comm, geom, wall = wall_of_iteration_2()
snes = wall.problem.solver
x = wall.w.x.petsc_vec
R = x.duplicate(); J = snes.getJacobian()[0]; b = x.duplicate(); rP = x.duplicate()
V, vmap = wall.W.sub(0).collapse(); vmap = np.asarray(vmap); X = V.tabulate_dof_coordinates()
Q, _ = wall.W.sub(1).collapse(); n_p = Q.dofmap.index_map.size_global
band = (X[:, 0] >= 9 * MM) & (X[:, 0] < 12 * MM)
wall.s.value = 1.0
for P in [float(a) for a in sys.argv[1:]]:
    wall.w.x.array[:] = np.load(f"{DIR}/state_{P}.npy"); wall.w.x.scatter_forward(); wall.P.value = P * MMHG
    snes.computeFunction(x, R); snes.computeJacobian(x, J)
    with rP.localForm() as l: l.set(0.0)
    petsc.assemble_vector(rP, wall.unit_load_form); rP.ghostUpdate(addv=PETSc.InsertMode.ADD_VALUES, mode=PETSc.ScatterMode.REVERSE)
    ksp = PETSc.KSP().create(comm); ksp.setType("preonly"); pc = ksp.getPC(); pc.setType("lu"); pc.setFactorSolverType("mumps")
    ksp.setOperators(J); ksp.solve(rP, b); b.scale(-1.0)
    du = b.getArray()[vmap].reshape(-1, 3)
    S = J.copy(); S.axpy(1.0, J.copy().transpose()); S.scale(0.5)
    k2 = PETSc.KSP().create(comm); k2.setOptionsPrefix("stab_"); k2.setOperators(S); k2.setType("preonly")
    pc2 = k2.getPC(); pc2.setType("cholesky"); pc2.setFactorSolverType("mumps")
    PETSc.Options()["stab_mat_mumps_icntl_24"] = 1; PETSc.Options()["stab_mat_mumps_icntl_13"] = 1
    k2.setFromOptions(); k2.setUp()
    neg, zero, pos = pc2.getFactorMatrix().getInertia()
    log(f"P {P} mmHg: |R| {R.norm():.1e}; du/dP over x 9-12 mm: mean z {du[band, 2].mean() / MM * MMHG:.4f} mm/mmHg, mean |du| {np.linalg.norm(du[band], axis=1).mean() / MM * MMHG:.4f} mm/mmHg; extra negative pivots {neg - n_p}, zero {zero}")
    for o in (ksp, k2, S): o.destroy()
