"""One abstract test run for every lumped-block family (CoCoNuT style).

Each family supplies parameters, an initial state, per-step forcing and a closed-form solution; the
same tests then check convergence orders, exact ``dp_dq``, immutability, error handling and the
input impedance of a simulated harmonic run.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tests.lumped.lumped_analytic import fourier_coefficient, observed_orders, run_errors
from venosus.errors import InputError
from venosus.lumped import (Resistance, UVCompartment, Windkessel3, dp_dq, linearise, simulate, step)

W = 2 * np.pi / 0.43  # the thesis' cardiac period, Fig. 8.7


class BlockContract:
    """Subclasses define the family; the tests below are shared."""

    forcing_key = "p_out_new"
    exact_in_time = False  # True if both schemes are exact (no memory)

    def params(self):  # pragma: no cover - abstract
        raise NotImplementedError

    def state0(self, params):  # pragma: no cover - abstract
        raise NotImplementedError

    def q(self, t):  # pragma: no cover - abstract
        raise NotImplementedError

    def forcing(self, t):  # pragma: no cover - abstract
        raise NotImplementedError

    def exact_p(self, t):  # pragma: no cover - abstract
        raise NotImplementedError

    def impedance(self, params, omega):
        return params.input_impedance(omega)

    # -- shared tests --------------------------------------------------------------------------
    def _kw(self, value):
        return {self.forcing_key: value}

    @pytest.mark.parametrize("method", ["backward_euler", "trapezoidal"])
    def test_convergence_order(self, method):
        p = self.params()
        fk = {"p_out_fun": self.forcing} if self.forcing_key == "p_out_new" else {"q0_fun": self.forcing}
        errs = run_errors(p, self.state0(p), self.q, self.exact_p, 0.43, [50, 100, 200, 400], method, **fk)
        scale = np.max(np.abs(self.exact_p(np.linspace(0, 0.43, 101))))
        if self.exact_in_time:
            assert np.all(errs <= 1e-12 * scale)
            return
        orders = observed_orders(errs)
        expected = 1.0 if method == "backward_euler" else 2.0
        assert np.all(np.abs(orders - expected) < 0.1), (errs, orders)
        assert errs[-1] < 1e-2 * scale

    @pytest.mark.parametrize("method", ["backward_euler", "trapezoidal"])
    def test_dp_dq_matches_finite_difference(self, method):
        p = self.params()
        s = self.state0(p)
        dt, q = 5e-3, self.q(5e-3)
        eps = 1e-6 * max(abs(q), 1e-9)
        kw = self._kw(self.forcing(dt))
        p_plus = step(p, s, q + eps, dt, method=method, **kw).p
        p_minus = step(p, s, q - eps, dt, method=method, **kw).p
        fd = (p_plus - p_minus) / (2 * eps)
        exact = dp_dq(p, s, dt, method=method)
        assert exact == pytest.approx(fd, rel=1e-6, abs=1e-9 * abs(exact))
        a, b = linearise(p, s, dt, method=method, **kw)
        assert b == exact
        assert a + b * q == pytest.approx(step(p, s, q, dt, method=method, **kw).p, rel=1e-13, abs=1e-9)

    def test_step_leaves_input_state_and_returns_frozen_state(self):
        p = self.params()
        s = self.state0(p)
        before = dataclasses.asdict(s)
        p_new, s_new = step(p, s, self.q(1e-3), 1e-3, **self._kw(self.forcing(1e-3)))
        assert dataclasses.asdict(s) == before
        assert np.isfinite(p_new) and s_new.p == p_new and s_new.q == pytest.approx(self.q(1e-3))
        with pytest.raises(dataclasses.FrozenInstanceError):
            s_new.p = 0.0  # type: ignore[misc]
        with pytest.raises(dataclasses.FrozenInstanceError):
            p.C = 1.0  # type: ignore[misc]

    @pytest.mark.parametrize("bad", [{"dt": 0.0}, {"dt": -1e-3}, {"dt": float("nan")},
                                     {"method": "rk4"}, {"q_new": float("inf")}])
    def test_bad_step_input_raises(self, bad):
        p = self.params()
        args = {"q_new": 1e-7, "dt": 1e-3, "method": "backward_euler"} | bad
        with pytest.raises(InputError):
            step(p, self.state0(p), args["q_new"], args["dt"], method=args["method"])

    def test_wrong_forcing_is_rejected(self):
        p = self.params()
        other = "q0_new" if self.forcing_key == "p_out_new" else "p_out_new"
        with pytest.raises(InputError, match=self.forcing_key):
            step(p, self.state0(p), 1e-7, 1e-3, **{other: 1.0})

    @pytest.mark.parametrize("harmonic", [1, 2, 5])
    def test_simulated_input_impedance(self, harmonic):
        """A harmonic flow run (trapezoidal, 400 steps per period) recovers the block's impedance."""
        p = self.params()
        omega, period = harmonic * W, 0.43 / harmonic
        n_per, cycles = 400, 30
        dt = period / n_per
        t = dt * np.arange(1, n_per * cycles + 1)
        qa = 1e-6
        q = qa * np.sin(omega * t)
        kw = {"p_out": None} if self.forcing_key == "p_out_new" else {"q0": np.zeros_like(t)}
        s0 = self.rest_state(p)
        pr = simulate(p, s0, q, dt, method="trapezoidal", **kw).p
        z_num = fourier_coefficient(t, pr, omega, period) / qa
        z_ref = self.impedance(p, omega)
        assert abs(z_num - z_ref) / abs(z_ref) < 1e-4, (z_num, z_ref)

    def rest_state(self, params):
        return self.state0(params)


class TestResistanceContract(BlockContract):
    exact_in_time = True

    def params(self):
        return Resistance(R=3e7, p_out=200.0)

    def state0(self, params):
        return params.steady_state(q=self.q(0.0), p_out=self.forcing(0.0))

    def q(self, t):
        return 2e-6 + 1e-6 * np.sin(W * np.asarray(t))

    def forcing(self, t):
        return 200.0 + 50.0 * np.sin(2 * W * np.asarray(t))

    def exact_p(self, t):
        return self.forcing(t) + 3e7 * self.q(t)

    def rest_state(self, params):
        return params.steady_state(0.0)


class TestWindkessel3Contract(BlockContract):
    R1, R2, C, P0, PA, Q0, QA = 2e7, 1e8, 2e-9, 190.0, 400.0, 2e-6, 1e-6

    def params(self):
        return Windkessel3(R1=self.R1, R2=self.R2, C=self.C, p_out=self.P0)

    def q(self, t):
        return self.Q0 + self.QA * np.sin(W * np.asarray(t))

    def forcing(self, t):  # Eq. 8.22 with a sinusoidal PW(t)
        return self.P0 + self.PA * np.sin(W * np.asarray(t))

    def _pc(self, t):
        tau = self.R2 * self.C
        x = (self.R2 * self.QA + self.PA) / (1 + 1j * W * tau)
        return self.P0 + self.R2 * self.Q0 + np.imag(x * np.exp(1j * W * np.asarray(t)))

    def exact_p(self, t):
        return self.R1 * self.q(t) + self._pc(t)

    def state0(self, params):
        return params.state_at(p_c=self._pc(0.0), q=self.q(0.0), p_out=self.forcing(0.0))

    def rest_state(self, params):
        return params.steady_state(0.0)


class TestUVCompartmentContract(BlockContract):
    forcing_key = "q0_new"
    C, ZC, Q0, QA, QB, P_INIT = 2.25e-9, 4e6, 1.61e-6, 4e-7, 1e-7, 600.0

    def params(self):
        return UVCompartment(C=self.C, Zc=self.ZC, Q0=self.Q0)

    def q(self, t):
        return self.Q0 + self.QA * np.sin(W * np.asarray(t))

    def forcing(self, t):
        return self.Q0 + self.QB * np.sin(W * np.asarray(t))

    def exact_p(self, t):
        t = np.asarray(t)
        pc = self.P_INIT + self.ZC * self.Q0 + (self.QB - self.QA) * (1 - np.cos(W * t)) / (W * self.C)
        return pc - self.ZC * self.q(t)

    def state0(self, params):
        return params.state_at(p=self.P_INIT, q=self.q(0.0), q0=self.forcing(0.0))

    def rest_state(self, params):
        return params.state_at(p=self.P_INIT, q=0.0, q0=0.0)
