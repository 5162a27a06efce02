"""Closed-form solutions and convergence helpers shared by the lumped-block tests."""

from __future__ import annotations

import numpy as np

from venosus.lumped import simulate


def observed_orders(errors):
    """log2 of successive error ratios for dt halved each time."""
    e = np.asarray(errors, dtype=float)
    return np.log2(e[:-1] / e[1:])


def run_errors(params, state0, q_fun, exact_p, t_end, steps, method, *, p_out_fun=None, q0_fun=None,
               params_fun=None):
    """Max error over the last level of runs with ``steps`` steps each; forcing functions of t.

    ``params_fun(t)`` (optional) gives the parameters at level t (time-varying R1/Zc); the run is then
    stepped one level at a time.
    """
    from venosus.lumped import step
    errors = []
    for n in steps:
        dt = t_end / n
        t = dt * np.arange(1, n + 1)
        po = None if p_out_fun is None else p_out_fun(t)
        q0 = None if q0_fun is None else q0_fun(t)
        if params_fun is None:
            p = simulate(params, state0, q_fun(t), dt, p_out=po, q0=q0, method=method).p
        else:
            s, p = state0, np.empty(n)
            for i, ti in enumerate(t):
                p[i], s = step(params_fun(ti), s, q_fun(ti), dt, method=method)
        errors.append(np.max(np.abs(p - exact_p(t))))
    return np.array(errors)


def fourier_coefficient(t, y, omega, period):
    """Complex amplitude ``y_hat`` of ``Im(y_hat e^{j w t})`` over the whole periods in ``t`` (uniform)."""
    dt = t[1] - t[0]
    n = int(round(period / dt))
    tt, yy = t[-n:], y[-n:]
    # y = a + Im(Y e^{jwt}) = a + (Y e^{jwt} - conj(Y) e^{-jwt}) / (2j); <y e^{-jwt}> = Y/(2j)
    return 2j * np.mean(yy * np.exp(-1j * omega * tt))
