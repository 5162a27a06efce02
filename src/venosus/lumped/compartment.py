"""Umbilical-vein (UV) compliance compartment at the IUV inlet (Sec. 8.2.2, Eq. 8.15).

Governing equation (Eq. 8.15)::

    dP/dt = -Zc dQ/dt - Q dZc/dt + (Q0 - Q) / C

i.e. ``P = p_c - Zc Q`` with a compliance ``C dp_c/dt = Q0 - Q``: the placental inflow ``Q0`` fills the
compliance ``C`` of the amniotic UV, and the flow ``Q`` leaves it through the characteristic impedance
``Zc`` of the IUV interface into the 3D domain. Sign convention: ``Q > 0`` flows *out of* the
compartment *into* the vessel (the IUV normal points into the fluid domain, Sec. 8.2.2), hence
``dp_dq < 0``.

Parameters the thesis defines: ``C = 0.3 ml/mmHg`` (Table 8.3; no resistance is given for the UV,
the table's R_C cell is empty), ``Q0 = Q_UV - Q_HeL = 96.7 ml/min`` (Eq. 8.21), and ``Zc`` the IUV
characteristic impedance (Eq. 8.16/8.25), which may change per step like ``R1`` of the
:class:`~venosus.lumped.windkessel.Windkessel3` (pass ``dataclasses.replace(params, Zc=...)``).
``Q0`` is the per-step forcing (``q0_new``), e.g. for the ramp of the initialisation phase.

The compartment is a pure integrator: a steady state exists only for ``Q = Q0`` and then at any
pressure, which is set by the rest of the circuit; an initial pressure must therefore be given.

Backward Euler is exactly Eq. 8.24::

    P^{n+1} = P^n - Zc*(Q* - Q^n) - Q*(Zc* - Zc^n) + (Q0 - Q*) dt / C

The trapezoidal option integrates the capacitor form with ``p_c^n = P^n + Zc^n Q^n``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from venosus.lumped.schemes import BACKWARD_EULER, check_value


@dataclass(frozen=True)
class UVCompartmentState:
    """Values at time level n: pressure ``p`` (Pa), outflow ``q`` (m^3/s), impedance ``zc``
    (Pa s/m^3) and inflow ``q0`` (m^3/s) used at that level."""

    p: float
    q: float
    zc: float
    q0: float

    @property
    def p_c(self) -> float:
        """Compartment (capacitor) pressure ``p + zc q``."""
        return self.p + self.zc * self.q


@dataclass(frozen=True)
class UVCompartment:
    """UV compartment: compliance ``C`` (m^3/Pa, > 0), characteristic impedance ``Zc`` (Pa s/m^3,
    >= 0) and inflow from the placenta ``Q0`` (m^3/s)."""

    C: float
    Zc: float
    Q0: float

    forcing_name = "q0"

    def __post_init__(self):
        object.__setattr__(self, "C", check_value("UVCompartment.C", self.C, lo=0.0, lo_open=True, unit="m^3/Pa"))
        object.__setattr__(self, "Zc", check_value("UVCompartment.Zc", self.Zc, lo=0.0, unit="Pa s/m^3"))
        object.__setattr__(self, "Q0", check_value("UVCompartment.Q0", self.Q0, unit="m^3/s"))

    def input_impedance(self, omega):
        """``p_hat / q_hat = -(Zc + 1 / (j w C))`` for ``q`` counted out of the compartment (w != 0)."""
        w = np.asarray(omega, dtype=float)
        z = -(self.Zc + 1.0 / (1j * w * self.C))
        return complex(z) if np.ndim(z) == 0 else z

    def state_at(self, p: float, q: float | None = None, q0: float | None = None) -> UVCompartmentState:
        """State with interface pressure ``p`` (Pa) and outflow ``q`` (default ``Q0``, i.e. steady)."""
        q0v = self.Q0 if q0 is None else float(q0)
        qv = q0v if q is None else float(q)
        return UVCompartmentState(p=float(p), q=qv, zc=self.Zc, q0=q0v)

    # -- stepping interface (used by venosus.lumped.stepping) ----------------------------------
    def affine(self, state: UVCompartmentState, dt: float, forcing_new: float | None, method: str):
        """``(a, b)`` with ``p_new = a + b q_new`` for one step of ``dt`` (see the module docstring)."""
        z, zn, C = self.Zc, state.zc, self.C
        q0_new = self.Q0 if forcing_new is None else float(forcing_new)
        if method == BACKWARD_EULER:  # Eq. 8.24
            a = state.p + z * state.q + q0_new * dt / C
            b = -(2.0 * z - zn) - dt / C
            return a, b
        pc_n = state.p + zn * state.q
        a = pc_n + dt / (2.0 * C) * (q0_new + state.q0 - state.q)
        b = -z - dt / (2.0 * C)
        return a, b

    def advance(self, state: UVCompartmentState, q_new: float, p_new: float,
                forcing_new: float | None) -> UVCompartmentState:
        q0_new = self.Q0 if forcing_new is None else float(forcing_new)
        return UVCompartmentState(p=float(p_new), q=float(q_new), zc=self.Zc, q0=q0_new)
