"""Lumped (0D) blocks used as ends of the 1D (chapter 9) and 3D (chapter 8) models.

Each block is a frozen dataclass of SI parameters; its state at a time level is a separate frozen
dataclass, and :func:`step` advances one implicit step, flow in and pressure out (Eq. 8.17):

>>> from venosus.lumped import Windkessel3, step, dp_dq
>>> wk = Windkessel3(R1=1e7, R2=1e8, C=1e-9)
>>> s = wk.steady_state(q=1e-6)
>>> p, s = step(wk, s, 1e-6, 1e-3)
>>> round(p, 6) == round(wk.steady_pressure(1e-6), 6)
True

Blocks: :class:`Resistance` (Eq. 9.57), :class:`Windkessel3` (Eqs. 8.14, 8.23, 9.60, 9.64),
:class:`UVCompartment` (Eqs. 8.15, 8.24); :func:`characteristic_impedance` (Eqs. 8.16, 8.25, 9.19);
thesis presets in :mod:`venosus.lumped.presets` (Table 8.3); pressure-dependent wave-speed tables c(P) of a
vessel end in :mod:`venosus.lumped.wave_speed`. See docs/lumped.md.
"""

from venosus.lumped.compartment import UVCompartment, UVCompartmentState
from venosus.lumped.impedance import characteristic_impedance, characteristic_impedance_from_compliance
from venosus.lumped.resistance import Resistance, ResistanceState
from venosus.lumped.schemes import BACKWARD_EULER, METHODS, TRAPEZOIDAL
from venosus.lumped.stepping import Simulation, StepResult, dp_dq, linearise, simulate, step
from venosus.lumped.windkessel import Windkessel3, Windkessel3State

__all__ = [
    "BACKWARD_EULER", "TRAPEZOIDAL", "METHODS",
    "Resistance", "ResistanceState", "Windkessel3", "Windkessel3State",
    "UVCompartment", "UVCompartmentState",
    "characteristic_impedance", "characteristic_impedance_from_compliance",
    "step", "dp_dq", "linearise", "simulate", "StepResult", "Simulation",
]
