"""Three-element Windkessel (3WK): ``R1`` in series with ``R2`` parallel to ``C`` (Fig. 9.4).

Governing equation (Eq. 9.60; Eq. 8.14 with ``R1 = Zc``, ``R2 = Rc``, ``tau = R2 C``)::

    dp/dt + (p - p_out) / tau = d(R1 q)/dt + q (1/C + R1/tau)

Equivalently ``p = R1 q + p_c`` with the capacitor pressure ``C dp_c/dt = q - (p_c - p_out) / R2``.
Input impedance (Eq. 9.64): ``Z(w) = R1 + R2 / (1 + j w tau)``. ``q > 0`` flows into the block.

Time-varying ``R1``: in the 3D model ``R1 = Zc* = rho c(P*) / A**`` changes every iteration
(Eq. 8.25). Pass ``dataclasses.replace(params, R1=zc_new)`` to the step; the state remembers the
previous ``R1`` (``state.r1``), which is what Eq. 8.23's ``Z_c^n`` needs.

Time discretisation (both affine in ``q_new``, so ``dp_dq`` is exact):

* backward Euler, exactly Eq. 8.23::

      P^{n+1} = (P^n + P_hat + P0^{n+1} dt/tau) / (1 + dt/tau)
      P_hat   = Zc*(Q* - Q^n) + Q*(Zc* - Zc^n) + Q*(1/C + Zc*/tau) dt

  The product rule ``Zc dQ + Q dZc`` is taken with ``Q*`` in the second term, so with a varying
  ``Zc`` it differs from the exact difference ``Zc* Q* - Zc^n Q^n`` by ``(Q* - Q^n)(Zc* - Zc^n)``
  (second order per step, i.e. still a first-order scheme). For constant ``R1`` it equals backward
  Euler on the capacitor form.
* trapezoidal (not in the thesis): Crank-Nicolson on the capacitor form with
  ``p_c^n = P^n - R1^n Q^n``, second order also for varying ``R1``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from venosus.lumped.schemes import BACKWARD_EULER, check_value


@dataclass(frozen=True)
class Windkessel3State:
    """Values at time level n: pressure ``p`` (Pa) and flow ``q`` (m^3/s) at the interface, the
    series resistance ``r1`` (Pa s/m^3) used at that level, and the reservoir pressure ``p_out`` (Pa)."""

    p: float
    q: float
    r1: float
    p_out: float

    @property
    def p_c(self) -> float:
        """Capacitor (distal) pressure ``p - r1 q``."""
        return self.p - self.r1 * self.q


@dataclass(frozen=True)
class Windkessel3:
    """Three-element Windkessel; SI units: ``R1, R2`` in Pa s/m^3, ``C`` in m^3/Pa, ``p_out`` in Pa."""

    R1: float
    R2: float
    C: float
    p_out: float = 0.0

    forcing_name = "p_out"

    def __post_init__(self):
        object.__setattr__(self, "R1", check_value("Windkessel3.R1", self.R1, lo=0.0, unit="Pa s/m^3"))
        object.__setattr__(self, "R2", check_value("Windkessel3.R2", self.R2, lo=0.0, lo_open=True,
                                                   unit="Pa s/m^3"))
        object.__setattr__(self, "C", check_value("Windkessel3.C", self.C, lo=0.0, lo_open=True, unit="m^3/Pa"))
        object.__setattr__(self, "p_out", check_value("Windkessel3.p_out", self.p_out, unit="Pa"))

    @property
    def time_constant(self) -> float:
        """``tau = R2 C`` in s."""
        return self.R2 * self.C

    def input_impedance(self, omega):
        """``Z(w) = R1 + R2 / (1 + j w tau)`` (Eq. 9.64), complex; ``omega`` in rad/s, scalar or array."""
        z = self.R1 + self.R2 / (1.0 + 1j * np.asarray(omega, dtype=float) * self.time_constant)
        return complex(z) if np.ndim(z) == 0 else z

    def steady_pressure(self, Q):
        """Pressure at constant flow ``Q``: ``p_out + Q (R1 + R2)``."""
        return self.p_out + Q * (self.R1 + self.R2)

    def steady_state(self, q: float = 0.0, p_out: float | None = None) -> Windkessel3State:
        """State of the block after a long time at constant flow ``q`` and reservoir pressure ``p_out``."""
        po = self.p_out if p_out is None else float(p_out)
        return Windkessel3State(p=po + q * (self.R1 + self.R2), q=float(q), r1=self.R1, p_out=po)

    def state_at(self, p_c: float, q: float, p_out: float | None = None) -> Windkessel3State:
        """State with capacitor pressure ``p_c`` (Pa) and flow ``q`` at level n."""
        po = self.p_out if p_out is None else float(p_out)
        return Windkessel3State(p=float(p_c) + self.R1 * q, q=float(q), r1=self.R1, p_out=po)

    # -- stepping interface (used by venosus.lumped.stepping) ----------------------------------
    def affine(self, state: Windkessel3State, dt: float, forcing_new: float | None, method: str):
        """``(a, b)`` with ``p_new = a + b q_new`` for one step of ``dt`` (see the module docstring)."""
        tau, C, z, zn = self.time_constant, self.C, self.R1, state.r1
        po_new = self.p_out if forcing_new is None else float(forcing_new)
        if method == BACKWARD_EULER:  # Eq. 8.23
            den = 1.0 + dt / tau
            a = (state.p - z * state.q + po_new * dt / tau) / den
            b = (2.0 * z - zn + (1.0 / C + z / tau) * dt) / den
            return a, b
        k = dt / (2.0 * tau)  # trapezoidal on the capacitor form
        den = 1.0 + k
        pc_n = state.p - zn * state.q
        a = (pc_n * (1.0 - k) + dt / (2.0 * C) * state.q + k * (po_new + state.p_out)) / den
        b = z + dt / (2.0 * C) / den
        return a, b

    def advance(self, state: Windkessel3State, q_new: float, p_new: float,
                forcing_new: float | None) -> Windkessel3State:
        po_new = self.p_out if forcing_new is None else float(forcing_new)
        return Windkessel3State(p=float(p_new), q=float(q_new), r1=self.R1, p_out=po_new)
