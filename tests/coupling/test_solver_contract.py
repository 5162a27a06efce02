"""Every solver of the package (and the tests' linear pair) keeps the Solver protocol: within a step
``solve`` is a function of its input alone, and a checkpoint restores the finished step exactly."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from tests.coupling.linear_problem import LinearFluid, LinearSolid, matrix
from venosus.coupling import Interface, Solver, TubeFlow, TubeParameters, TubeWall, check_solver

P = TubeParameters(cells=12)
SOLVERS = {
    "tube flow": (lambda: TubeFlow(P), lambda s: Interface({"displacement": s * 1e-5 * np.sin(P.z / P.length * 3)})),
    "tube wall": (lambda: TubeWall(P), lambda s: Interface({"pressure": s * 100.0 * np.cos(P.z / P.length)})),
    "linear fluid": (lambda: LinearFluid(matrix(np.linspace(-1, 0.5, 5))),
                     lambda s: Interface({"displacement": s * np.arange(5.0)})),
    "linear solid": (lambda: LinearSolid(lambda t: np.ones(5) * t, 5), lambda s: Interface({"traction": s * np.ones(5)})),
}


@pytest.mark.parametrize("name", SOLVERS)
def test_the_solver_protocol(name):
    make, inp = SOLVERS[name]
    solver = make()
    assert isinstance(solver, Solver) and check_solver("s", solver) is solver
    solver.initialise()
    assert isinstance(solver.output(), Interface)
    dt = 1e-4
    solver.initialise_step(dt)
    a = solver.solve(inp(1.0))
    solver.solve(inp(2.0))
    assert solver.solve(inp(1.0)) == a  # no memory of the other iterations of the step
    solver.finalise_step()
    state = pickle.loads(pickle.dumps(solver.save_checkpoint()))
    solver.initialise_step(2 * dt)
    b = solver.solve(inp(3.0))
    other = make()
    other.initialise()
    other.restore_checkpoint(state)
    other.initialise_step(2 * dt)
    assert other.solve(inp(3.0)) == b  # the second step, bit for bit
    other.finalise_step()
    other.finalise()
