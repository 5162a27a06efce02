"""Boundary conditions of a vessel end, in the characteristic form of Sec. 9.2.6.

At an end the Riemann variable leaving the vessel is extrapolated (Eqs. 9.44-9.45,
:func:`~venosus.oned.kernels.outgoing_increment`) and the one entering is set by the boundary model;
the end state is then updated with du = R dw (Eq. 9.39). The models:

- ``Inflow``: prescribed forward flow g(t) into the vessel, absorbing (Eq. 9.48-9.50) or with a
  reflection coefficient (Eqs. 9.54-9.56). With Gamma = 1 the net flow equals g exactly.
- ``Pressure``: prescribed pressure p = g(t).
- ``Reflection``: terminal reflection coefficient Gamma (Eqs. 9.51-9.53).
- ``Resistance``: p = p0(t) + R q_out (Eq. 9.57); the closed form is Eq. 9.58 written on the total
  rather than incremental variables, so a state off the law (e.g. the initial one) is pulled onto it
  instead of being carried along.
- ``CompartmentEnd``: the UV compliance compartment of Eq. 8.15 (inflow Q0, compliance C, Zc).
- ``Windkessel``: three-element Windkessel (Eq. 9.60, R1 in series, R2 parallel to C). Its capacitor
  pressure Pc is integrated with the trapezoidal rule; the new end pressure is then affine in the new
  outflow, p = a + (R1 + k) q_out, and the entering Riemann variable follows as for a resistance.
  This is the discretisation of Eq. 9.60 behind Eq. 9.63, on the total variables (it cannot drift).

The block parameters are the :mod:`venosus.lumped` objects shared with the 3D model; the compiled
update lives here because it is the characteristic coupling of the block to a 1D vessel end.
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from venosus.lumped import Resistance, UVCompartment, Windkessel3
from venosus.oned.signals import Signal

INFLOW, PRESSURE, REFLECTION, RESISTANCE, WINDKESSEL, COMPARTMENT = 0, 1, 2, 3, 4, 5


@dataclass(frozen=True)
class Inflow:
    """Prescribed flow g(t) into the vessel (m^3/s), with reflection coefficient ``reflection``."""

    signal: Signal
    reflection: float = 0.0


@dataclass(frozen=True)
class Pressure:
    """Prescribed lumen pressure g(t) (Pa)."""

    signal: Signal


@dataclass(frozen=True)
class Reflection:
    """Terminal reflection coefficient Gamma in [-1, 1]."""

    gamma: float


@dataclass(frozen=True)
class ResistanceEnd:
    """A :class:`venosus.lumped.Resistance` block to a reservoir at p0(t) (Pa)."""

    block: Resistance
    p0: Signal


@dataclass(frozen=True)
class WindkesselEnd:
    """A :class:`venosus.lumped.Windkessel3` block, R1 + (R2 || C), to a reservoir at p0(t) (Pa).

    ``matched``: R1 is the end's characteristic impedance rho c(p)/A at every step (Eq. 8.16), as in
    the thesis' 3WK of Eq. 8.14, instead of ``block.R1``.
    """

    block: Windkessel3
    p0: Signal
    matched: bool = False


@dataclass(frozen=True)
class CompartmentEnd:
    """The umbilical-vein compliance compartment of Eq. 8.15 feeding a vessel end with Q0(t) (m^3/s):
    C dPc/dt = Q0 - q_in, p_end = Pc - Zc q_in, with Zc the end's rho c(p)/A (Eq. 8.16) unless given."""

    block: UVCompartment
    q0: Signal
    matched: bool = True


Boundary = Inflow | Pressure | Reflection | ResistanceEnd | WindkesselEnd | CompartmentEnd


@njit(cache=True, error_model="numpy")
def incoming_increment(kind, side, par, state, g_new, dt, p, q, Z1, Z2, dw_out):
    """The entering Riemann variable's increment for one end (closed forms of Sec. 9.2.6).

    ``side`` 0 is a vessel inlet (entering omega_1), 1 an outlet (entering omega_2); ``p, q`` the end
    state at the previous step; ``dw_out`` the extrapolated leaving increment; ``g_new`` the
    boundary signal at the new time. Returns the entering increment.
    """
    if kind == INFLOW:
        gamma = par[0]
        into = g_new - state[0]  # forward flow still to inject: g(t) - g already injected
        if gamma == 1.0:  # net flow equals the signal exactly
            into = g_new - (q if side == 0 else -q)
        if side == 0:
            return into - gamma * dw_out
        return -into - gamma * dw_out
    if kind == PRESSURE:
        dp = g_new - p
        if side == 0:
            return (dp + Z2 * dw_out) / Z1
        return (Z1 * dw_out - dp) / Z2
    if kind == REFLECTION:
        return -par[0] * dw_out
    # the lumped blocks: p_end = p0 + R q_out, affine in the outflow at the new time
    p0, R = affine_end(kind, par, state, g_new, dt, q if side == 1 else -q, 2.0 * Z1 * Z2 / (Z1 + Z2))
    if side == 1:
        return (p - p0 - R * q + (Z1 - R) * dw_out) / (Z2 + R)
    return (p0 - p - R * q + (Z2 - R) * dw_out) / (Z1 + R)


@njit(cache=True, error_model="numpy")
def affine_end(kind, par, state, g_new, dt, qout_old, zc):
    """(p0, R) with p_end = p0 + R q_out at the new time for a resistance, Windkessel or compartment.

    ``zc`` is the end's characteristic impedance rho c / A (Eq. 8.16), used where a series
    resistance is given as -1 ("matched", R1 = Zc as in Eqs. 8.14-8.15).
    Windkessel: trapezoidal step of C dPc/dt = q_out - (Pc - p0)/R2, p_end = Pc + R1 q_out.
    Compartment (Eq. 8.15): C dPc/dt = Q0 - q_in, p_end = Pc - Zc q_in with q_in = -q_out.
    """
    if kind == RESISTANCE:
        return g_new, par[0]
    Pc = state[1]
    if kind == WINDKESSEL:
        R1 = par[0] if par[0] >= 0.0 else zc
        R2, C = par[1], par[2]
        h = 0.5 * dt / (R2 * C)
        k = 0.5 * dt / C / (1.0 + h)
        a = (Pc * (1.0 - h) + 0.5 * dt / C * (qout_old + (g_new + state[2]) / R2)) / (1.0 + h)
        return a, R1 + k
    C = par[0]
    Zc = par[1] if par[1] >= 0.0 else zc
    k = 0.5 * dt / C
    return Pc + k * (state[2] + qout_old + g_new), Zc + k


@njit(cache=True, error_model="numpy")
def commit_state(kind, par, state, g_new, dt, qout_old, qout_new, zc):
    """Advance a boundary's own state once the end's new flow is known."""
    if kind == INFLOW:
        state[0] = g_new
    elif kind == WINDKESSEL or kind == COMPARTMENT:
        a, R = affine_end(kind, par, state, g_new, dt, qout_old, zc)
        series = par[0] if kind == WINDKESSEL else par[1]
        if series < 0.0:
            series = zc
        state[1] = a + (R - series) * qout_new  # the capacitor pressure
        state[2] = g_new
