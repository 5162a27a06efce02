"""Trace every bordered Newton iteration of the displacement-controlled load of the iteration-2 wall."""
import os, sys, time
from mpi4py import MPI
from common import DIR, log, wall_of_iteration_2
import numpy as np
import venosus.threed  # noqa
from venosus.threed import solid_control as sc
from venosus.threed.solid import SolidConfig
from venosus.errors import ConvergenceError
from venosus.units import MMHG

os.makedirs(DIR, exist_ok=True)
comm, geom, wall = wall_of_iteration_2(SolidConfig(control=os.environ.get("CONTROL", "auto")))
wall.log = log
orig_assemble, orig_solve = sc.DisplacementControl._assemble, sc.DisplacementControl.solve
def _assemble(self, P):
    t = time.perf_counter(); orig_assemble(self, P)
    log(f"      iter P {P:9.3f} |R| {self.R.norm():.3e} c {self.control()*1e6:9.3f} um  (assembly {time.perf_counter()-t:.2f} s)")
def solve(self, target):
    t = time.perf_counter()
    try:
        s = orig_solve(self, target)
    except ConvergenceError as e:
        log(f"    control {target*1e6:.3f} um FAILED ({time.perf_counter()-t:.0f} s): {e}"); raise
    log(f"    control {target*1e6:.3f} um -> P {s.pressure:.2f} Pa in {s.iterations} its ({time.perf_counter()-t:.0f} s), rate {self.rate:.3e}")
    return s
sc.DisplacementControl._assemble, sc.DisplacementControl.solve = _assemble, solve
wall.stretch(); log("stretched")
for P in (2.0, 4.0, 5.0, 6.0, 7.41, 9.65, 9.84):
    t1 = time.perf_counter()
    try:
        wall.load(P * MMHG)
    except ConvergenceError as err:
        log(f"FAILED at {P}: {err}"); break
    np.save(f"{DIR}/state_{P}.npy", wall.w.x.array)
    log(f"P {P} mmHg: {time.perf_counter() - t1:.0f} s; " + ", ".join(f"{e.name} {np.sqrt(wall.lumen_area(e.name) / (np.pi * e.radius ** 2)):.3f}" for e in wall.ends))
