"""Three-element Windkessel: closed-form step response, steady state, Eq. 9.64, Eq. 8.23 as printed."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tests.lumped.lumped_analytic import fourier_coefficient, observed_orders, run_errors
from venosus.errors import InputError
from venosus.lumped import Windkessel3, Windkessel3State, dp_dq, simulate, step

R1, R2, C, P0 = 2e7, 1e8, 2e-9, 190.0
TAU = R2 * C
WK = Windkessel3(R1=R1, R2=R2, C=C, p_out=P0)


def test_properties_closed_form():
    assert WK.time_constant == pytest.approx(0.2)
    assert WK.steady_pressure(3e-6) == pytest.approx(P0 + 3e-6 * (R1 + R2))
    assert WK.input_impedance(0.0) == pytest.approx(R1 + R2)
    assert abs(WK.input_impedance(1e9) - R1) < 1e-6 * R1  # high frequency: pure resistance R1
    w = 1.0 / TAU  # corner frequency: R1 + R2 (1 - j) / 2
    assert WK.input_impedance(w) == pytest.approx(R1 + R2 * (1 - 1j) / 2)
    z = WK.input_impedance(np.array([0.0, w]))
    assert z.shape == (2,) and z[1] == pytest.approx(R1 + R2 * (1 - 1j) / 2)


@pytest.mark.parametrize("kw", [{"R2": 0.0}, {"C": 0.0}, {"R1": -1.0}, {"C": float("nan")}, {"R2": "x"}])
def test_invalid_parameters_raise(kw):
    with pytest.raises(InputError):
        Windkessel3(**({"R1": R1, "R2": R2, "C": C} | kw))


@pytest.mark.parametrize("method,order", [("backward_euler", 1.0), ("trapezoidal", 2.0)])
def test_step_response_order(method, order):
    """Flow step 0 -> Q at t = 0+: p = p0 + R1 Q + R2 Q (1 - exp(-t/tau))."""
    Q = 2e-6
    s0 = WK.state_at(p_c=P0, q=Q)  # capacitor still at rest, flow already switched on
    exact = lambda t: P0 + R1 * Q + R2 * Q * (1 - np.exp(-t / TAU))
    errs = run_errors(WK, s0, lambda t: np.full_like(np.asarray(t, float), Q), exact, 0.43,
                      [25, 50, 100, 200, 400], method)
    orders = observed_orders(errs)
    assert np.all(np.abs(orders - order) < 0.1), (errs, orders)


def test_steady_state_after_many_time_constants():
    Q = 1.5e-6
    res = simulate(WK, WK.steady_state(0.0), np.full(2000, Q), 5e-3)  # 10 s = 50 tau
    assert res.p[-1] == pytest.approx(WK.steady_pressure(Q), rel=1e-12)
    assert res.state.p_c == pytest.approx(P0 + R2 * Q, rel=1e-12)
    # the steady state is a fixed point of both schemes
    s = WK.steady_state(Q)
    for m in ("backward_euler", "trapezoidal"):
        p, s2 = step(WK, s, Q, 1e-3, method=m)
        assert p == pytest.approx(WK.steady_pressure(Q), rel=1e-14)


def test_time_varying_pout_passed_per_step():
    """Constant flow, pulsating reservoir (Eq. 8.22): p_c follows P0(t) through 1/(1 + j w tau)."""
    w, pa, Q = 2 * np.pi / 0.43, 400.0, 1e-6
    x = pa / (1 + 1j * w * TAU)
    exact = lambda t: R1 * Q + R2 * Q + P0 + np.imag(x * np.exp(1j * w * t))
    s0 = WK.state_at(p_c=P0 + R2 * Q + np.imag(x), q=Q)
    for method, order in (("backward_euler", 1.0), ("trapezoidal", 2.0)):
        errs = run_errors(WK, s0, lambda t: np.full_like(np.asarray(t, float), Q), exact, 0.43,
                          [50, 100, 200, 400], method, p_out_fun=lambda t: P0 + pa * np.sin(w * t))
        assert np.all(np.abs(observed_orders(errs) - order) < 0.1), errs


def _eq_8_23(p_n, q_n, zc_n, q_star, zc_star, p0, dt, Rc, Cc):
    """Eq. 8.23 exactly as printed in the thesis' Appendix."""
    tau = Rc * Cc
    p_hat = zc_star * (q_star - q_n) + q_star * (zc_star - zc_n) + q_star * (1 / Cc + zc_star / tau) * dt
    return (p_n + p_hat + p0 * dt / tau) / (1 + dt / tau)


def test_backward_euler_is_eq_8_23_with_varying_zc():
    rng = np.random.default_rng(1)
    s = WK.steady_state(1e-6)
    for _ in range(20):
        zc, q, p0, dt = R1 * (1 + 0.5 * rng.random()), 1e-6 * (1 + rng.random()), P0 + 100 * rng.random(), 5e-3
        params = dataclasses.replace(WK, R1=zc)
        ref = _eq_8_23(s.p, s.q, s.r1, q, zc, p0, dt, R2, C)
        p, s_new = step(params, s, q, dt, p0)
        assert p == pytest.approx(ref, rel=1e-13)
        fd = (step(params, s, q * (1 + 1e-6), dt, p0).p - p) / (q * 1e-6)
        assert dp_dq(params, s, dt) == pytest.approx(fd, rel=1e-5)
        s = s_new


@pytest.mark.parametrize("method,order", [("backward_euler", 1.0), ("trapezoidal", 2.0)])
def test_varying_characteristic_impedance_order(method, order):
    """R1(t) = Zc(t) changing each step (Eq. 8.25): exact p = R1(t) q(t) + p_c(t), p_c independent of R1."""
    w, Q0, QA = 2 * np.pi / 0.43, 2e-6, 1e-6
    x = R2 * QA / (1 + 1j * w * TAU)
    r1 = lambda t: R1 * (1 + 0.3 * np.sin(2 * w * t))
    qf = lambda t: Q0 + QA * np.sin(w * t)
    pc = lambda t: P0 + R2 * Q0 + np.imag(x * np.exp(1j * w * t))
    s0 = WK.state_at(p_c=pc(0.0), q=qf(0.0))
    errs = run_errors(WK, s0, qf, lambda t: r1(t) * qf(t) + pc(t), 0.43, [50, 100, 200, 400], method,
                      params_fun=lambda t: dataclasses.replace(WK, R1=r1(t)))
    assert np.all(np.abs(observed_orders(errs) - order) < 0.15), errs


@pytest.mark.parametrize("harmonic", [1, 3, 10])
def test_backward_euler_impedance_converges_to_eq_9_64(harmonic):
    """BE's numerical impedance approaches Eq. 9.64 at first order in dt."""
    w, period = harmonic * 2 * np.pi / 0.43, 0.43 / harmonic
    errs = []
    for n_per in (100, 200, 400):
        dt = period / n_per
        t = dt * np.arange(1, n_per * 20 + 1)
        p = simulate(WK, WK.steady_state(0.0), 1e-6 * np.sin(w * t), dt).p
        z = fourier_coefficient(t, p, w, period) / 1e-6
        errs.append(abs(z - WK.input_impedance(w)) / abs(WK.input_impedance(w)))
    assert errs[-1] < 0.02
    assert np.all(np.abs(observed_orders(errs) - 1.0) < 0.15), errs


def test_backward_euler_matches_eq_9_63_riemann_form():
    """The 1D terminal WK (Eq. 9.63, Riemann increments with Eqs. 9.27-9.28) is the same backward-Euler
    step: for a steady reference state, the (p, q) it implies is what ``step`` returns for that q."""
    rng = np.random.default_rng(4)
    dt, tau = 1e-3, TAU
    q_ref = 1e-6
    p_ref = WK.steady_pressure(q_ref)
    for _ in range(10):
        z1, z2 = 3e7 * (1 + rng.random()), 3e7 * (1 + rng.random())
        w1n, w2n, w1 = 1e-7 * rng.standard_normal(3)
        dp0 = 50.0 * rng.standard_normal()
        a1 = -(tau / dt + 1) * (R1 - z1) - R2
        a2 = (tau / dt + 1) * (R1 + z2) + R2
        b1 = tau / dt * (R1 - z1)
        b2 = tau / dt * (R1 + z2)
        w2 = (b2 * w2n + a1 * w1 + b1 * w1n - dp0) / a2
        p_n, q_n = p_ref + z1 * w1n - z2 * w2n, q_ref + w1n + w2n
        p_new, q_new = p_ref + z1 * w1 - z2 * w2, q_ref + w1 + w2
        s = Windkessel3State(p=p_n, q=q_n, r1=R1, p_out=P0)
        assert step(WK, s, q_new, dt, P0 + dp0).p == pytest.approx(p_new, rel=1e-12)
