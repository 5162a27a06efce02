"""Lumped (0D) ends on the 3D faces, from :mod:`venosus.lumped` (Eqs. 8.17-8.18, Appendix).

A :class:`LumpedEnd` wraps one lumped block and its state. Within a time step the fluid solver asks
for the coefficients of the face pressure at the new time level, ``P = a + b Q_out`` (``coefficients``,
exact for every block because each step is affine in the flow, :func:`venosus.lumped.linearise`;
the state does not change), and couples them implicitly; once the step has converged, ``accept``
advances the state with the converged flow. Flows are converted between the 3D convention (outward from the fluid domain)
and the block's: into the block for ``Resistance`` / ``Windkessel3`` (outlets), out of the
compartment into the vessel for ``UVCompartment`` (the IUV inlet), Sec. 8.2.2.

``forcing(t)`` gives the block's per-step forcing at time t (reservoir pressure ``p_out`` such as
the IVC pulsation of Eq. 8.22, or the placental inflow ``Q0``; ``None`` for none). ``zc(P, A)``, if
given, returns the characteristic impedance ``Zc* = rho c(P*) / A**`` (Eq. 8.25) that replaces the
series element (``R1`` of a Windkessel, ``Zc`` of the UV compartment) every iteration.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from venosus import lumped


class LumpedEnd:
    def __init__(self, block, state, *, forcing: Callable[[float], float] | None = None,
                 zc: Callable[[float, float], float] | None = None):
        self.block, self.state, self.forcing, self.zc = block, state, forcing, zc
        self.sign = -1.0 if isinstance(block, lumped.UVCompartment) else 1.0

    def _params(self, P3, A):
        if self.zc is None:
            return self.block
        z = self.zc(P3, A)
        field = "Zc" if isinstance(self.block, lumped.UVCompartment) else "R1"
        return dataclasses.replace(self.block, **{field: z})

    def _kw(self, t_new):
        if self.forcing is None:
            return {}
        f = self.forcing(t_new)
        return {"q0_new": f} if isinstance(self.block, lumped.UVCompartment) else {"p_out_new": f}

    def coefficients(self, t_new: float, dt: float, P3: float = 0.0, A: float = 1.0) -> tuple[float, float]:
        """``(a, b)`` with face pressure ``a + b q_out`` at t_new for the outward face flow ``q_out``."""
        a, b = lumped.linearise(self._params(P3, A), self.state, dt, **self._kw(t_new))
        return a, self.sign * b

    def pressure(self, q_out: float, t_new: float, dt: float, P3: float = 0.0, A: float = 1.0) -> float:
        """Face pressure at t_new for the outward face flow ``q_out`` (state unchanged)."""
        params = self._params(P3, A)
        return lumped.step(params, self.state, self.sign * q_out, dt, **self._kw(t_new)).p

    def accept(self, q_out: float, t_new: float, dt: float, P3: float = 0.0, A: float = 1.0) -> float:
        params = self._params(P3, A)
        p, self.state = lumped.step(params, self.state, self.sign * q_out, dt, **self._kw(t_new))
        return p
