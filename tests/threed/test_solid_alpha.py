"""The generalised-alpha method of venosus.threed.solid_alpha on the linear oscillator m u'' + k u = 0,
whose exact solution is u = cos(w t) (w^2 = k / m, u(0) = 1, v(0) = 0): the step is solved in closed form
with the module's parameters and Newmark updates (the walls' forms use the same three functions), and
checked against the properties Chung and Hulbert (1993) prove for the method: second-order accuracy for
every rho_inf, the spectral radius of the step's amplification matrix tending to rho_inf as w dt grows,
and, for rho_inf = 1, the trapezoidal rule's exact conservation of the energy of a linear system."""

import numpy as np
import pytest

from venosus.errors import InputError
from venosus.threed.solid_alpha import alpha_parameters, new_acceleration, new_velocity

M, K = 2.0, 8.0  # w = 2 rad/s
W = np.sqrt(K / M)


def _step(u0, v0, a0, dt, rho_inf):
    """One step: ``M a_{n+1-am} + K u_{n+1-af} = 0``, linear in ``u1`` (solved from two evaluations)."""
    am, af, gamma, beta = alpha_parameters(rho_inf)

    def balance(u1):
        a1 = new_acceleration(u1, u0, v0, a0, dt, beta)
        return M * ((1 - am) * a1 + am * a0) + K * ((1 - af) * u1 + af * u0)

    r0 = balance(0.0)
    u1 = -r0 / (balance(1.0) - r0)
    a1 = new_acceleration(u1, u0, v0, a0, dt, beta)
    return u1, new_velocity(v0, a0, a1, dt, gamma), a1


def _run(dt, n, rho_inf):
    u, v, a = 1.0, 0.0, -K / M  # consistent initial acceleration
    out = [(u, v)]
    for _ in range(n):
        u, v, a = _step(u, v, a, dt, rho_inf)
        out.append((u, v))
    return np.array(out)


def test_the_parameters_of_the_limits():
    assert alpha_parameters(1.0) == (0.5, 0.5, 0.5, 0.25)  # the trapezoidal rule
    am, af, gamma, beta = alpha_parameters(0.0)
    assert (am, af, gamma, beta) == (-1.0, 0.0, 1.5, 1.0)  # asymptotic annihilation
    with pytest.raises(InputError, match="rho_inf must lie in"):
        alpha_parameters(1.2)


@pytest.mark.parametrize("rho_inf", [1.0, 0.8, 0.5, 0.0])
def test_the_method_is_second_order_for_every_rho_inf(rho_inf):
    T = 2.0  # about 0.64 periods
    errors = []
    for n in (160, 320, 640):
        u = _run(T / n, n, rho_inf)[-1, 0]
        errors.append(abs(u - np.cos(W * T)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert orders == pytest.approx([2.0, 2.0], abs=0.03), orders


@pytest.mark.parametrize("rho_inf", [1.0, 0.8, 0.5, 0.0])
def test_the_high_frequency_spectral_radius_is_rho_inf(rho_inf):
    """The amplification matrix of (u, v dt, a dt^2) over one step at w dt = 1e6: its spectral radius is
    rho_inf within 2e-4 (measured: the limit is approached as about (w dt)^(-2/3); 1.7e-3 off at 1e4)."""
    dt = 1e6 / W
    scale = np.array([1.0, dt, dt ** 2])  # (u, v, a) -> (u, v dt, a dt^2)
    A = np.column_stack([np.array(_step(*(e / scale), dt, rho_inf)) * scale for e in np.eye(3)])
    assert max(abs(np.linalg.eigvals(A))) == pytest.approx(rho_inf, abs=2e-4)


def test_rho_inf_1_conserves_the_energy_and_rho_inf_below_1_dissipates_it():
    """The energy m v^2 / 2 + k u^2 / 2 after 200 steps of w dt = 0.6 (19 periods)."""
    def energy(uv):
        return 0.5 * M * uv[:, 1] ** 2 + 0.5 * K * uv[:, 0] ** 2

    e = energy(_run(0.3, 200, 1.0))
    assert np.abs(e / e[0] - 1).max() < 1e-12
    # below 1 the step damps the oscillation (w dt = 0.6 here), the more the lower rho_inf
    kept = [energy(_run(0.3, 200, r))[-1] / e[0] for r in (0.8, 0.5, 0.0)]
    assert 1.0 > kept[0] > kept[1] > kept[2] > 0.0, kept
