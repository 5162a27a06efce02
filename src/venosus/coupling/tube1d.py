"""The 1D flexible tube: the test case of partitioned coupling codes, as a fluid and a solid solver.

A straight tube of length ``L`` and rest radius ``r0`` filled with an inviscid incompressible fluid of
density ``rho`` (Degroote, Bruggeman, Haelterman and Vierendeels 2008, "Stability of a coupling
technique for partitioned solvers in FSI applications", Comput. Struct. 86; the ``tube_flow`` and
``tube_ringmodel`` solvers of CoCoNuT). Unknowns per cell: area ``a``, velocity ``u``, pressure ``p``.

:class:`TubeFlow` (the fluid, ``F``) takes the radial wall displacement ``{"displacement": (m,)}``
and solves mass and momentum (Degroote et al. 2008, Eqs. 1-2)::

    da/dt + d(a u)/dz = 0,        d(a u)/dt + d(a u^2)/dz + (a / rho) dp/dz = 0

on a staggered grid (``p``, ``a`` at the ``m`` cell centres, ``u`` at the ``m + 1`` faces), backward
Euler in time (the fluid solver's scheme in chapter 8), by Newton's method with the exact Jacobian
(banded LU). Ends: the inlet pressure ``p_in(t)`` on the inlet face; at the outlet face a resistance
equal to the characteristic impedance ``Zc = rho c / A0`` (Eq. 8.16), ``p = p_ref + Zc Q``, which
absorbs an outgoing linear wave. It gives the wall pressure ``{"pressure": (m,)}``, the normal
traction on the wall.

:class:`TubeWall` (the solid, ``S``) is the ring model without inertia: independent thin-walled
linear-elastic rings (Laplace's law at small strain), ``p - p_ref = (E h / r0^2) (r - r0)``, so that
``dr = r0^2 (p - p_ref) / (E h)``. Linearised together they give waves of the Moens-Korteweg speed
``c = sqrt(E h / (2 rho r0))`` (``c^2 = A / (rho dA/dp)`` at ``p_ref``).

Default numbers (:class:`TubeParameters`): ``L = 0.05 m``, ``r0 = 5 mm``, ``h = 1 mm``, ``E = 3e5 Pa``,
``rho = 1000 kg/m^3`` and ``m = 100`` cells, those of CoCoNuT's tube examples (the geometry and wall of
the 3D pressure-wave tube of Formaggia et al. 2001, a common FSI benchmark), so ``c = sqrt(30) = 5.477
m/s``; the inlet pulse (:class:`PressurePulse`) is that benchmark's 10 mmHg for 3 ms, here ``sin^2``-shaped.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_banded

from venosus.coupling._checks import count, positive
from venosus.coupling.interface import Interface
from venosus.errors import ConvergenceError, InputError, StabilityError
from venosus.lumped import characteristic_impedance
from venosus.units import MMHG


@dataclass(frozen=True)
class TubeParameters:
    """Geometry and materials of the tube (SI units); see the module docstring for their sources.

    Attributes:
        length: m. r0: rest radius, m. h: wall thickness, m. E: Young's modulus, Pa.
        rho: fluid density, kg/m^3. cells: number of cells ``m``. p_ref: pressure at rest, Pa.
    """

    length: float = 0.05
    r0: float = 0.005
    h: float = 1.0e-3
    E: float = 3.0e5
    rho: float = 1000.0
    cells: int = 100
    p_ref: float = 0.0

    def __post_init__(self):
        for name, unit in (("length", "m"), ("r0", "m"), ("h", "m"), ("E", "Pa"), ("rho", "kg/m^3")):
            object.__setattr__(self, name, positive(f"TubeParameters.{name}", getattr(self, name), unit=unit))
        object.__setattr__(self, "cells", count("TubeParameters.cells", self.cells, lo=2))
        if not math.isfinite(float(self.p_ref)):
            raise InputError(f"TubeParameters.p_ref = {self.p_ref!r} Pa: expected a finite number")

    @property
    def wave_speed(self) -> float:
        """Moens-Korteweg speed ``c = sqrt(E h / (2 rho r0))``, m/s."""
        return math.sqrt(self.E * self.h / (2.0 * self.rho * self.r0))

    @property
    def area0(self) -> float:
        """Rest area ``pi r0^2``, m^2."""
        return math.pi * self.r0 ** 2

    @property
    def dz(self) -> float:
        """Cell length ``L / m``, m."""
        return self.length / self.cells

    @property
    def z(self) -> np.ndarray:
        """Cell-centre positions, m (the interface points of both solvers)."""
        return (np.arange(self.cells) + 0.5) * self.dz


@dataclass(frozen=True)
class PressurePulse:
    """Inlet pressure ``p_ref + amplitude sin^2(pi t / duration)`` for ``0 <= t <= duration``, else ``p_ref``.

    Attributes:
        amplitude: Pa (default 10 mmHg). duration: s (default 3 ms). p_ref: Pa.
    """

    amplitude: float = 10.0 * MMHG
    duration: float = 3.0e-3
    p_ref: float = 0.0

    def __call__(self, t: float) -> float:
        if 0.0 <= t <= self.duration:
            return self.p_ref + self.amplitude * math.sin(math.pi * t / self.duration) ** 2
        return self.p_ref


class TubeWall:
    """The solid: independent linear-elastic rings, ``dr = r0^2 (p - p_ref) / (E h)``; no inertia, no state.

    Input ``{"pressure": (m,)}`` (Pa), output ``{"displacement": (m,)}`` (radial, m).
    """

    def __init__(self, params: TubeParameters | None = None):
        self.params = TubeParameters() if params is None else params
        self._dr = np.zeros(self.params.cells)

    def initialise(self) -> None:
        """At rest: zero displacement."""
        self._dr = np.zeros(self.params.cells)

    def output(self) -> Interface:
        """The last displacement (zero at rest)."""
        return Interface({"displacement": self._dr})

    def initialise_step(self, t: float) -> None:
        """Nothing depends on time."""

    def solve(self, x: Interface) -> Interface:
        """The ring law for the wall pressure ``x["pressure"]``."""
        p = _block(x, "pressure", self.params.cells)
        P = self.params
        self._dr = P.r0 ** 2 * (p - P.p_ref) / (P.E * P.h)
        return Interface({"displacement": self._dr})

    def finalise_step(self) -> None:
        """Nothing to keep."""

    def rest_at(self, t: float) -> None:
        """Nothing depends on time (:func:`~venosus.coupling.quasi_static.quasi_static_start`)."""

    def save_checkpoint(self) -> dict:
        """The last displacement."""
        return {"dr": self._dr.copy()}

    def restore_checkpoint(self, state: dict) -> None:
        """Restore the last displacement."""
        self._dr = np.array(state["dr"], dtype=float)

    def finalise(self) -> None:
        """Nothing to release."""


class TubeFlow:
    """The fluid: 1D unsteady incompressible flow in the tube for a given wall displacement.

    Args:
        params: the tube.
        inlet_pressure: ``p_in(t)`` in Pa (default :class:`PressurePulse`).
        newton_tol: Newton stops when ``max|du| <= tol c`` and ``max|dp| <= tol rho c^2``.
        newton_max: Newton iterations before :class:`~venosus.errors.ConvergenceError`.

    Input ``{"displacement": (m,)}`` (radial, m); output ``{"pressure": (m,)}`` (Pa). After
    :meth:`finalise_step`, :attr:`pressure`, :attr:`velocity` (faces) and :attr:`area` are the step's.
    """

    def __init__(self, params: TubeParameters | None = None, inlet_pressure: Callable[[float], float] | None = None,
                 newton_tol: float = 1e-10,
                 newton_max: int = 20):
        self.params = P = TubeParameters() if params is None else params
        self.inlet_pressure = PressurePulse(p_ref=P.p_ref) if inlet_pressure is None else inlet_pressure
        if not callable(self.inlet_pressure):
            raise InputError(f"inlet_pressure = {inlet_pressure!r}: expected a function of t (s) giving Pa")
        self.newton_tol = positive("newton_tol", newton_tol)
        self.newton_max = count("newton_max", newton_max, lo=1)
        self.zc = characteristic_impedance(P.rho, P.wave_speed, P.area0)  # Eq. 8.16, Pa s/m^3
        self.initialise()

    # -- state ---------------------------------------------------------------------------------
    def initialise(self) -> None:
        """At rest: ``u = 0``, ``p = p_ref``, ``a = pi r0^2``, ``t = 0``."""
        P = self.params
        self.t = 0.0
        self.velocity = np.zeros(P.cells + 1)
        self.pressure = np.full(P.cells, float(P.p_ref))
        self.area = np.full(P.cells, P.area0)
        self._t_new: float | None = None
        self._pending: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def output(self) -> Interface:
        """The wall pressure of the current state."""
        return Interface({"pressure": self.pressure})

    def initialise_step(self, t: float) -> None:
        """Begin the step from :attr:`t` to ``t`` (``dt = t - self.t > 0``)."""
        if not t > self.t:
            raise InputError(f"TubeFlow.initialise_step(t = {t!r} s): expected a time after {self.t!r} s")
        self._t_new = float(t)
        self._pending = None

    def solve(self, x: Interface) -> Interface:
        """Newton's method on mass and momentum for the displacement ``x``, from the level-n state."""
        if self._t_new is None:
            raise InputError("TubeFlow.solve: call initialise_step(t) first")
        P = self.params
        a = math.pi * (P.r0 + _block(x, "displacement", P.cells)) ** 2
        if not np.all(np.isfinite(a)) or np.any(a <= 0.0):
            raise StabilityError(f"TubeFlow at t = {self._t_new:.6g} s: a displacement below -r0 or not finite "
                                 "(non-positive area); the coupling iteration diverged")
        dt = self._t_new - self.t
        c = P.wave_speed
        u, pi = self.velocity.copy(), (self.pressure - P.p_ref) / P.rho
        pi_in = (self.inlet_pressure(self._t_new) - P.p_ref) / P.rho
        for _ in range(self.newton_max):
            res, band = self._system(a, u, pi, pi_in, dt)
            dz = solve_banded((2, 2), band, -res, check_finite=False)
            u += dz[0::2]
            pi += dz[1::2]
            if np.max(np.abs(dz[0::2])) <= self.newton_tol * c and np.max(np.abs(dz[1::2])) <= self.newton_tol * c * c:
                break
        else:
            raise ConvergenceError(f"TubeFlow: Newton did not converge in {self.newton_max} iterations at "
                                   f"t = {self._t_new:.6g} s", iterations=self.newton_max,
                                   residual=float(np.linalg.norm(res)))
        p = P.p_ref + P.rho * pi
        self._pending = (u, p, a)
        return Interface({"pressure": p})

    def _system(self, a, u, pi, pi_in, dt):
        """Residual and banded Jacobian (``scipy.linalg.solve_banded`` form, 2 bands each side).

        Unknowns interleaved ``(u_0, pi_1, u_1, ..., pi_m, u_m)``, ``pi = (p - p_ref) / rho``; rows
        ``2 f``: momentum on face ``f`` (control volume between the centres of cells ``f`` and ``f + 1``,
        ghost cells at both ends); rows ``2 i - 1``: mass in cell ``i``. Ghost pressures: inlet
        ``pi_0 = 2 pi_in - pi_1`` (the face value is ``p_in``), outlet ``pi_{m+1} = 2 Zc Q / rho - pi_m``
        (the face value is ``Zc Q``, ``Q`` the outlet flow).
        """
        P = self.params
        m, dz = P.cells, P.dz
        a_ext = np.concatenate([a[:1], a, a[-1:]])
        af = 0.5 * (a_ext[:-1] + a_ext[1:])  # face areas, m + 1
        an_ext = np.concatenate([self.area[:1], self.area, self.area[-1:]])
        afn = 0.5 * (an_ext[:-1] + an_ext[1:])
        k = self.zc / P.rho
        pi_ext = np.concatenate([[2.0 * pi_in - pi[0]], pi, [2.0 * k * af[m] * u[m] - pi[-1]]])
        ubar = np.concatenate([u[:1], 0.5 * (u[:-1] + u[1:]), u[-1:]])  # cell-centre velocities, m + 2
        flux = a_ext * ubar ** 2
        res = np.empty(2 * m + 1)
        res[0::2] = dz / dt * (af * u - afn * self.velocity) + np.diff(flux) + af * np.diff(pi_ext)
        res[1::2] = dz / dt * (a - self.area) + np.diff(af * u)
        g = 2.0 * a_ext * ubar  # d(a ubar^2)/d ubar at the cell centres (ghosts included)
        band = np.zeros((5, 2 * m + 1))  # band[2 + i - j, j] = J[i, j]
        diag = dz / dt * af  # momentum rows 2 f, column u_f: time, convection, outlet
        diag[:-1] += 0.5 * g[1:m + 1]
        diag[1:] -= 0.5 * g[1:m + 1]
        diag[0] -= g[0]
        diag[m] += g[m + 1] + 2.0 * k * af[m] ** 2
        band[2, 0::2] = diag
        band[0, 2::2] = 0.5 * g[1:m + 1]  # d/du_{f+1}
        band[4, 0:2 * m - 1:2] = -0.5 * g[1:m + 1]  # d/du_{f-1}
        band[1, 1::2] = np.concatenate([[2.0 * af[0]], af[1:m]])  # d/dpi_{f+1} (inlet ghost: twice)
        band[3, 1::2] = np.concatenate([-af[1:m], [-2.0 * af[m]]])  # d/dpi_f (outlet ghost: twice)
        band[1, 2::2] = af[1:]  # mass rows 2 i - 1: d/du_i
        band[3, 0:2 * m - 1:2] = -af[:-1]  # d/du_{i-1}
        return res, band

    def finalise_step(self) -> None:
        """Accept the last solve as level n+1."""
        if self._pending is None or self._t_new is None:
            raise InputError("TubeFlow.finalise_step: no solve in this step")
        self.velocity, self.pressure, self.area = self._pending
        self.t, self._t_new, self._pending = self._t_new, None, None

    def rest_at(self, t: float) -> None:
        """Continue from the current state at time ``t`` (backward Euler keeps no rates;
        :func:`~venosus.coupling.quasi_static.quasi_static_start`)."""
        if self._pending is not None:
            raise InputError("TubeFlow.rest_at: a step is in progress (call finalise_step first)")
        self.t = float(t)

    def save_checkpoint(self) -> dict:
        """Time, velocity, pressure and area of the finished step (copies)."""
        return {"t": self.t, "u": self.velocity.copy(), "p": self.pressure.copy(), "a": self.area.copy()}

    def restore_checkpoint(self, state: dict) -> None:
        """Continue from :meth:`save_checkpoint`'s ``state``."""
        self.initialise()
        self.t = float(state["t"])
        self.velocity = np.array(state["u"], dtype=float)
        self.pressure = np.array(state["p"], dtype=float)
        self.area = np.array(state["a"], dtype=float)

    def finalise(self) -> None:
        """Nothing to release."""


def _block(x: Interface, name: str, size: int) -> np.ndarray:
    if not isinstance(x, Interface):
        raise InputError(f"x = {type(x).__name__}: expected an Interface with block {name!r} of shape ({size},)")
    if name not in x or x[name].shape != (size,):
        raise InputError(f"x has blocks {x.shapes}: expected block {name!r} of shape ({size},)")
    return np.asarray(x[name], dtype=float)
