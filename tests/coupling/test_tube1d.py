"""The 1D flexible tube: its physics against closed forms, and the coupling algorithms on it.

References (independent of the code): the Moens-Korteweg speed ``c = sqrt(E h / (2 rho r0))``; a
forward linear wave has ``p = rho c u``; a resistance equal to ``Zc = rho c / A0`` (Eq. 8.16) at the
outlet absorbs it; a steady inviscid flow driven by ``P0`` through that resistance carries
``Q = P0 / Zc``.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from venosus.coupling import (
    IQNILS,
    AbsoluteNorm,
    Aitken,
    Convergence,
    CoupledSolver,
    GaussSeidel,
    Interface,
    LeastSquaresModel,
    Linear,
    PressurePulse,
    Quadratic,
    RelativeNorm,
    TubeFlow,
    TubeParameters,
    TubeWall,
)
from venosus.errors import ComputationError, InputError
from venosus.units import MMHG

P = TubeParameters()  # L = 5 cm, r0 = 5 mm, h = 1 mm, E = 300 kPa, rho = 1000: c = sqrt(30) m/s
DT = 1e-4
#: the criterion of every tube run: 1e-6 of the step's first residual; the absolute floor 1e-13 m (norm over
#: 100 cells) lies above the round-off of the area pi (r0 + dr)^2 amplified by the coupling (about 1e-14 m)
CRITERION = RelativeNorm(1e-6) | AbsoluteNorm(1e-13)
#: a linear pulse (0.1 mmHg, 1/100 of the benchmark's): u / c = p / (rho c^2) < 5e-4, so the nonlinear
#: speed-up u + c(p) - c is below 0.1 %
SMALL = 0.1 * MMHG


def coupled(algorithm, inlet=None, predictor=None, cap=100, params=P):
    run = CoupledSolver(TubeFlow(params, inlet_pressure=inlet), TubeWall(params), algorithm, predictor or Linear(),
                        Convergence(CRITERION, max_iterations=cap), dt=DT)
    run.initialise()
    return run


def test_the_default_wave_speed_is_moens_korteweg():
    assert P.wave_speed == pytest.approx(math.sqrt(3e5 * 1e-3 / (2 * 1000 * 5e-3)), rel=1e-15)
    assert P.wave_speed == pytest.approx(math.sqrt(30.0), rel=1e-15)


def test_the_wall_law_gives_the_moens_korteweg_speed():
    """``c^2 = A / (rho dA/dp)`` at rest from the ring model's response (central difference)."""
    wall = TubeWall(P)
    dp = 1e-3
    area = [math.pi * (P.r0 + wall.solve(Interface({"pressure": np.full(P.cells, s * dp)}))["displacement"][0]) ** 2
            for s in (-1.0, 1.0)]
    dadp = (area[1] - area[0]) / (2 * dp)
    assert math.sqrt(P.area0 / (P.rho * dadp)) == pytest.approx(P.wave_speed, rel=1e-9)


def test_the_flow_jacobian_is_exact():
    """Newton's Jacobian against central differences of the residual (random state, 10 cells)."""
    params = TubeParameters(cells=10)
    flow = TubeFlow(params)
    rng = np.random.default_rng(0)
    flow.velocity = 0.1 * rng.normal(size=11)
    a = params.area0 * (1 + 0.05 * rng.normal(size=10))
    z = np.empty(21)
    z[0::2], z[1::2] = 0.2 * rng.normal(size=11), rng.normal(size=10)
    res = lambda zz: flow._system(a, zz[0::2], zz[1::2], 0.3, DT)
    band = res(z)[1]
    jac = np.zeros((21, 21))
    for j in range(21):
        for i in range(max(0, j - 2), min(21, j + 3)):
            jac[i, j] = band[2 + i - j, j]
    fd = np.zeros_like(jac)
    for k in range(21):
        e = np.zeros(21)
        e[k] = 1e-7
        fd[:, k] = (res(z + e)[0] - res(z - e)[0]) / 2e-7
    assert np.max(np.abs(jac - fd)) < 1e-8 * np.max(np.abs(jac))


@pytest.fixture(scope="module")
def pulse():
    """A 0.1 mmHg, 3 ms pulse for 20 ms (IQN-ILS, q = 10): pressure and velocity at z = 12.25 and 37.25 mm."""
    run = coupled(IQNILS(LeastSquaresModel(q=10)), inlet=PressurePulse(amplitude=SMALL))
    i1, i2 = 24, 74
    rows = []

    def probe(r, _rec):
        f = r.fluid
        rows.append((r.time, f.pressure[i1], f.pressure[i2], 0.5 * (f.velocity[i1] + f.velocity[i1 + 1])))

    run.run(200, probe)
    t, p1, p2, u1 = np.array(rows).T
    return {"run": run, "t": t, "p1": p1, "p2": p2, "u1": u1, "dz": P.z[i2] - P.z[i1]}


def test_the_pressure_wave_travels_at_the_moens_korteweg_speed(pulse):
    """Arrival time of the pulse's centroid in time at two probes 25 mm apart.

    Tolerance 0.2 %: the centroid delay between two probes is the group delay of the discrete scheme at
    zero frequency, and the scheme (central differences on the staggered grid, backward Euler) is
    consistent there (``c cos(k dz / 2) -> c``, ``(1 - exp(-i w dt)) / dt -> i w``), so its O(dz^2) and O(dt)
    errors do not shift it; what is left is the pulse's nonlinearity (< 0.1 %) and the end effects.
    Measured: 5.4803 m/s against 5.4772 m/s (+0.06 %). The peak, which backward Euler's damping does shift,
    gives +0.32 % at dt = 0.1 ms and +0.06 % at 0.05 ms (docs/coupling.md): within 1 % here.
    """
    t, p1, p2, dz = pulse["t"], pulse["p1"], pulse["p2"], pulse["dz"]
    centroid = lambda p: np.sum(t * p) / np.sum(p)
    c_centroid = dz / (centroid(p2) - centroid(p1))
    assert c_centroid == pytest.approx(P.wave_speed, rel=2e-3)

    def peak(p):  # parabola through the largest sample and its neighbours
        k = int(np.argmax(p))
        y0, y1, y2 = p[k - 1:k + 2]
        return t[k] + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2) * DT

    assert dz / (peak(p2) - peak(p1)) == pytest.approx(P.wave_speed, rel=1e-2)


def test_a_forward_wave_has_p_equal_rho_c_u(pulse):
    p1, u1 = pulse["p1"], pulse["u1"]
    assert np.max(np.abs(p1 - P.rho * P.wave_speed * u1)) < 5e-3 * SMALL


def test_the_characteristic_impedance_outlet_absorbs_the_wave(pulse):
    """At 20 ms the pulse (3 ms long, 9.1 ms to cross) has left; what stays is a reflection."""
    assert np.max(np.abs(pulse["run"].fluid.pressure)) < 1e-3 * SMALL
    assert all(r.converged for r in pulse["run"].records)


def test_steady_flow_through_the_outlet_resistance():
    """A constant 1 mmHg at the inlet: after the front has left, ``Q = P0 / Zc``.

    Tolerance 0.5 %: the steady inviscid flow keeps ``p + rho u^2 / 2`` (Bernoulli) and the wall is dilated by
    ``2 r0 P0 / (E h) = 0.44 %``, while ``Zc`` is taken at the rest area.
    """
    P0 = 1.0 * MMHG
    run = coupled(IQNILS(LeastSquaresModel(q=10)), inlet=lambda t: P0)
    run.run(150)
    f = run.fluid
    a_face = np.concatenate([f.area[:1], 0.5 * (f.area[1:] + f.area[:-1]), f.area[-1:]])
    Q = f.velocity * a_face
    zc = P.rho * P.wave_speed / P.area0
    np.testing.assert_allclose(Q, P0 / zc, rtol=5e-3)
    np.testing.assert_allclose(f.pressure, P0, rtol=5e-3)


# -- the coupling algorithms on the tube (the benchmark pulse, 10 mmHg for 3 ms) ------------------

def mean_iterations(algorithm, steps, cap=100):
    run = coupled(algorithm, cap=cap)
    run.run(steps)
    assert all(r.converged for r in run.records)
    return run.mean_iterations


def test_reuse_of_previous_steps_reduces_the_iterations():
    q0 = mean_iterations(IQNILS(LeastSquaresModel(q=0)), 20)
    q5 = mean_iterations(IQNILS(LeastSquaresModel(q=5)), 20)
    assert q5 < 0.6 * q0, (q0, q5)


def test_iqn_ils_needs_fewer_iterations_than_aitken():
    iqn = mean_iterations(IQNILS(LeastSquaresModel(q=0)), 6)
    aitken = mean_iterations(Aitken(omega_initial=0.01, omega_max=1.0), 6, cap=1000)
    assert iqn < aitken / 2, (iqn, aitken)


def test_gauss_seidel_without_relaxation_diverges_on_the_tube():
    """The incompressible fluid on a wall without inertia: the coupling's eigenvalues reach about -860."""
    run = coupled(GaussSeidel(1.0), cap=50)
    with pytest.raises(ComputationError) as info:
        run.step()
    assert info.value.partial == []


def test_restart_of_the_tube_is_bit_for_bit():
    def build():
        return coupled(IQNILS(LeastSquaresModel(q=5)), predictor=Quadratic())

    full = build()
    full.run(4)
    first = build()
    first.run(2)
    second = build()
    second.restore_checkpoint(pickle.loads(pickle.dumps(first.save_checkpoint())))
    second.run(2)
    for (x, y), (x2, y2) in zip(full.history, first.history + second.history, strict=True):
        assert x == x2 and y == y2
    np.testing.assert_array_equal(full.fluid.velocity, second.fluid.velocity)
    assert [r.iterations for r in full.records] == [r.iterations for r in first.records + second.records]


@pytest.mark.parametrize("x,match", [
    (Interface({"pressure": np.zeros(100)}), "expected block 'displacement'"),
    (Interface({"displacement": np.zeros(99)}), r"shape \(100,\)"),
])
def test_the_flow_checks_its_input(x, match):
    flow = TubeFlow(P)
    flow.initialise_step(DT)
    with pytest.raises(InputError, match=match):
        flow.solve(x)


@pytest.mark.parametrize("kwargs,name", [({"E": -1.0}, "TubeParameters.E = -1.0"),
                                         ({"cells": 1}, "TubeParameters.cells = 1"),
                                         ({"r0": float("inf")}, "TubeParameters.r0 = inf")])
def test_bad_tube_parameters_are_input_errors(kwargs, name):
    with pytest.raises(InputError) as info:
        TubeParameters(**kwargs)
    assert str(info.value).startswith(name)
