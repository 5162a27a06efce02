"""From the saved 4 and 5 mmHg states: Newton to 6 mmHg from (a) the 5 mmHg state, (b) the secant in P,
(c) the secant in log P; full steps and SNES (bt line search) each; iterations and residual history."""
import sys, time
from mpi4py import MPI
from common import DIR, log, wall_of_iteration_2
import numpy as np
import venosus.threed  # noqa
from petsc4py import PETSc
from venosus.units import MMHG

comm, geom, wall = wall_of_iteration_2()
s4, s5 = np.load(f"{DIR}/state_4.0.npy"), np.load(f"{DIR}/state_5.0.npy")
P4, P5, P6 = 4.0, 5.0, float(sys.argv[1]) if len(sys.argv) > 1 else 6.0
wall.s.value = 1.0
snes = wall.problem.solver
snes.setTolerances(max_it=40)
for name, start in (("secant log P", s5 + (s5 - s4) * np.log(P6 / P5) / np.log(P5 / P4)),
                    ("secant P", s5 + (s5 - s4) * (P6 - P5) / (P5 - P4)),
                    ("last state", s5)):
    wall.w.x.array[:] = start; wall.w.x.scatter_forward(); wall.P.value = P6 * MMHG
    hist = []
    snes.setMonitor(lambda s, it, r: hist.append(r))
    t = time.perf_counter()
    wall.problem.solve()
    snes.cancelMonitor()
    log(f"{name}: reason {snes.getConvergedReason()}, {snes.getIterationNumber()} its, {time.perf_counter()-t:.0f} s; |R| " + " ".join(f"{r:.1e}" for r in hist))
    if name == "secant log P":
        np.save(f"{DIR}/state_{P6}_check.npy", wall.w.x.array)
