"""The coupling's wall solver (venosus.threed.fsi_solvers.SolidSolver) on a stand-in wall: every
coupling iteration restores the step's start, and all but the first start the wall's Newton solve
from the last iteration's solution (a warm start); a new time step starts cold."""

from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("mpi4py")
from mpi4py import MPI  # noqa: E402

pytest.importorskip("dolfinx")

import venosus.threed  # noqa: E402,F401  (h5py before dolfinx)


class _Wall:
    """Just enough of an AlphaWall: a state ``w`` that a step sets to the load, and the starts seen."""

    def __init__(self, Q):
        self.Q, self.t, self.starts = Q, 0.0, []
        self.w = SimpleNamespace(x=SimpleNamespace(array=np.zeros(3)))
        self.u_n = SimpleNamespace(x=SimpleNamespace(array=np.zeros(3)))

    def checkpoint(self):
        return (self.t, self.w.x.array.copy())

    def restore(self, state):
        self.t, self.w.x.array[:] = state[0], state[1]

    def step(self, dt, P, start=None):
        self.starts.append(None if start is None else start.copy())
        self.w.x.array[:] = float(P.x.array.mean())  # "the solution": the mean load, everywhere
        return SimpleNamespace(iterations=1)


class _Nodes:
    def scatter(self, values, target):
        target[:] = values[0]

    def gather(self, values):
        return np.asarray(values, float).copy()


def test_coupling_iterations_after_the_first_start_from_the_last_solution():
    from dolfinx import fem, mesh

    from venosus.threed.fsi_solvers import SolidSolver

    Q = fem.functionspace(mesh.create_unit_cube(MPI.COMM_SELF, 1, 1, 1), ("Lagrange", 1))
    wall = _Wall(Q)
    solver = SolidSolver(wall, _Nodes(), _Nodes())
    solver.initialise()
    solver.initialise_step(0.005)
    for load in (2.0, 3.0, 5.0):  # three coupling iterations of one step
        solver.solve({"pressure": np.array([load])})
    assert wall.starts[0] is None  # the first from the wall's own predictor
    assert np.array_equal(wall.starts[1], [2.0, 2.0, 2.0]) and np.array_equal(wall.starts[2], [3.0, 3.0, 3.0])
    solver.initialise_step(0.010)  # a new time step: cold again
    solver.solve({"pressure": np.array([7.0])})
    assert wall.starts[3] is None
    solver.solve({"pressure": np.array([7.5])})
    solver.restore_checkpoint(solver.save_checkpoint())  # a restart forgets the warm start
    solver.solve({"pressure": np.array([8.0])})
    assert wall.starts[-1] is None
