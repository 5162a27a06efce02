"""Terminal resistance: ``(p - p_out) / R = q`` (Eq. 9.57).

A pure resistance has no memory; its state only records the last pressure, flow and reservoir
pressure so that it can be used interchangeably with the other blocks (see :mod:`venosus.lumped.stepping`).
Sign convention: ``q > 0`` flows from the vessel into the block (out of the 1D/3D domain).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from venosus.lumped.schemes import check_value


@dataclass(frozen=True)
class ResistanceState:
    """Values at time level n: interface pressure ``p`` (Pa), flow ``q`` (m^3/s), reservoir pressure
    ``p_out`` (Pa)."""

    p: float
    q: float
    p_out: float


@dataclass(frozen=True)
class Resistance:
    """Resistance ``R`` (Pa s/m^3, >= 0) to a reservoir at pressure ``p_out`` (Pa), Eq. 9.57."""

    R: float
    p_out: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "R", check_value("Resistance.R", self.R, lo=0.0, unit="Pa s/m^3"))
        object.__setattr__(self, "p_out", check_value("Resistance.p_out", self.p_out, unit="Pa"))

    #: name of the per-step forcing value this block accepts (see :func:`venosus.lumped.step`)
    forcing_name = "p_out"

    def steady_pressure(self, Q):
        """Pressure at constant flow ``Q``: ``p_out + R Q``."""
        return self.p_out + self.R * Q

    def input_impedance(self, omega):
        """Input impedance: ``R`` at every angular frequency (complex, broadcast to ``omega``)."""
        return np.full(np.shape(omega), complex(self.R)) if np.ndim(omega) else complex(self.R)

    def steady_state(self, q: float = 0.0, p_out: float | None = None) -> ResistanceState:
        """State at constant flow ``q`` (and reservoir pressure ``p_out``, default ``self.p_out``)."""
        po = self.p_out if p_out is None else float(p_out)
        return ResistanceState(p=po + self.R * q, q=float(q), p_out=po)

    # -- stepping interface (used by venosus.lumped.stepping) ----------------------------------
    def affine(self, state: ResistanceState, dt: float, forcing_new: float | None, method: str):
        """``(a, b)`` with ``p_new = a + b q_new`` (exact for both schemes)."""
        po = self.p_out if forcing_new is None else float(forcing_new)
        return po, self.R

    def advance(self, state: ResistanceState, q_new: float, p_new: float,
                forcing_new: float | None) -> ResistanceState:
        po = self.p_out if forcing_new is None else float(forcing_new)
        return ResistanceState(p=float(p_new), q=float(q_new), p_out=po)
