"""The quasi-static start (venosus.coupling.quasi_static) against closed forms.

* the linear interface problem x = A x + f b: the start reaches (I - A)^-1 b (numpy.linalg.solve);
* the 1D flexible tube under a constant inlet pressure P0 with its Zc outlet: the steady state of
  the inviscid tube is uniform flow Q with p_out = Zc Q and Bernoulli between inlet and outlet, and
  the ring law r = r0 + r0^2 (p - p_ref) / (E h) (hand-derived below); a time step after the start
  keeps it (a steady state stays steady);
* an interface that never settles raises ConvergenceError with the steps and the last change; a
  solver without rest_at is refused.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.coupling.linear_problem import LinearFluid, LinearSolid, direct, matrix
from venosus.coupling import (IQNILS, AbsoluteNorm, Aitken, Constant, Convergence, CoupledSolver, LeastSquaresModel, Linear,
                              RelativeNorm, TubeFlow, TubeParameters, TubeWall)
from venosus.coupling.quasi_static import QuasiStatic, quasi_static_start
from venosus.errors import ConvergenceError, InputError


class ScaledSolid(LinearSolid):
    """``x = y + f b``, the load fraction ``f`` set by the start."""

    def __init__(self, b, n):
        super().__init__(b, n)
        self.fraction = 0.0
        self.rested = None
        self.x = np.zeros(n)

    def output(self):
        return type(super().output())({"displacement": self.x.copy()})

    def solve(self, y):
        self.x = y["traction"] + self.fraction * self.b(self.t)  # x = A x + f b
        return self.output()

    def rest_at(self, t):
        self.rested = t


class RestFluid(LinearFluid):
    def rest_at(self, t):
        self.rested = t


def test_fractions_rise_smoothly_to_one():
    f = QuasiStatic(load_steps=4).fractions()
    assert f == pytest.approx([0.5 * (1 - math.cos(math.pi * k / 4)) for k in (1, 2, 3, 4)])
    assert f[-1] == 1.0 and np.all(np.diff(f) > 0)


def test_linear_problem_reaches_the_direct_solution():
    n = 6
    A = matrix(np.linspace(-0.6, 0.7, n))
    b = np.random.default_rng(3).normal(size=n)
    fluid, solid = RestFluid(A), ScaledSolid(b, n)
    rep = quasi_static_start(fluid, solid, IQNILS(LeastSquaresModel(q=0)), Linear(),
                             Convergence(RelativeNorm(1e-12) | AbsoluteNorm(1e-13)), QuasiStatic(dt=1.0, load_steps=3, rtol=1e-9),
                             lambda f: setattr(solid, "fraction", f), t_end=0.0)
    assert rep.converged and rep.load_steps == 3 and rep.hold_steps == 1
    assert solid.output()["displacement"] == pytest.approx(direct(A, b), rel=1e-9, abs=1e-12)
    assert rep.residual <= 1e-9 and rep.fractions[-1] == 1.0
    assert fluid.rested == 0.0 and solid.rested == 0.0


def test_tube_reaches_the_steady_bernoulli_state_and_stays():
    P = TubeParameters()
    P0 = 200.0  # Pa above p_ref, constant
    level = {"f": 0.0}
    flow = TubeFlow(P, inlet_pressure=lambda t: P.p_ref + level["f"] * P0)
    wall = TubeWall(P)
    rep = quasi_static_start(flow, wall, IQNILS(LeastSquaresModel(q=0)), Constant(),
                             Convergence(RelativeNorm(1e-10)), QuasiStatic(dt=50.0, load_steps=4, rtol=1e-8),
                             lambda f: level.update(f=f), t_end=0.0)
    assert rep.converged and rep.hold_steps >= 1 and flow.t == 0.0
    # closed form: Q uniform, p_out = Zc Q, p_in + rho/2 (Q/a_in)^2 = p_out + rho/2 (Q/a_out)^2, a(p) by
    # the ring law; solved for Q by bisection on the hand-written residual
    zc = flow.zc

    def area(p):
        return math.pi * (P.r0 + P.r0 ** 2 * p / (P.E * P.h)) ** 2

    def g(Q):
        p_out = zc * Q
        return P0 + 0.5 * P.rho * (Q / area(P0)) ** 2 - p_out - 0.5 * P.rho * (Q / area(p_out)) ** 2

    lo, hi = 0.0, P0 / zc
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(mid) > 0 else (lo, mid)
    Q = 0.5 * (lo + hi)
    q_faces = flow.velocity * np.concatenate([[area(P0)], 0.5 * (flow.area[:-1] + flow.area[1:]), [flow.area[-1]]])
    assert np.ptp(q_faces[1:-1]) <= 1e-6 * Q           # uniform flow (mass)
    assert q_faces[-1] == pytest.approx(Q, rel=2e-2)    # the discrete tube within 2 % of the closed form
    r = np.sqrt(flow.area / math.pi)
    assert r - P.r0 == pytest.approx(P.r0 ** 2 * (flow.pressure - P.p_ref) / (P.E * P.h), rel=1e-9)
    # a physical step from the start changes nothing (a steady state stays steady)
    before = flow.pressure.copy()
    run = CoupledSolver(flow, wall, Aitken(), Constant(), Convergence(RelativeNorm(1e-10) | AbsoluteNorm(1e-12)),
                        dt=1e-4)
    run.initialise(solvers=False)
    run.step()
    assert flow.pressure == pytest.approx(before, rel=1e-7, abs=1e-7 * P0)


def test_an_interface_that_never_settles_raises_with_the_last_change():
    n = 3
    A = matrix([0.1, 0.2, 0.3])
    b = np.ones(n)
    fluid, solid = RestFluid(A), ScaledSolid(b, n)
    drift = iter(np.linspace(1.0, 3.0, 50))

    def load(f):  # full load keeps growing: the interface moves every hold step
        solid.fraction = f * next(drift)

    with pytest.raises(ConvergenceError, match="after 2 steps at full load") as err:
        quasi_static_start(fluid, solid, IQNILS(LeastSquaresModel(q=0)), Linear(), Convergence(RelativeNorm(1e-12) | AbsoluteNorm(1e-13)),
                           QuasiStatic(dt=1.0, load_steps=2, max_holds=2, rtol=1e-9), load)
    assert err.value.iterations == 4 and err.value.residual > 1e-9


def test_a_solver_without_rest_at_is_refused():
    with pytest.raises(InputError, match="has no rest_at"):
        quasi_static_start(LinearFluid(np.zeros((2, 2))), ScaledSolid(np.ones(2), 2), Aitken(), Constant(),
                           Convergence(RelativeNorm(1e-6)), QuasiStatic(), lambda f: None)
