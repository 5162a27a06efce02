"""The network graph of a 1D model: blood, vessels, junctions, boundary conditions, probes.

All objects are frozen and in SI units; they are built by the readers (:mod:`venosus.oned.config` for
venosus' own YAML, :mod:`venosus.oned.openbf` for openBF's) and checked here for the graph rules
every reader shares: every vessel end is used exactly once, by one junction or one boundary.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from venosus.errors import InputError
from venosus.oned.boundaries import Boundary
from venosus.oned.wall_laws import WallLaw

SIDES = ("inlet", "outlet")


@dataclass(frozen=True)
class Blood:
    """Density (kg/m^3), dynamic viscosity (Pa s) and the default velocity profile.

    ``gamma`` is the power-law exponent of Eq. 9.4 (2 = Poiseuille); ``None`` is a flat profile
    (delta = 1, no wall friction, which requires zero viscosity).
    """

    density: float = 1060.0
    viscosity: float = 0.0
    gamma: float | None = None


def profile_constants(gamma: float | None, blood: Blood) -> tuple[float, float]:
    """(delta, K) of Eqs. 9.5-9.6: momentum-flux factor and friction coefficient, f = -K q/A."""
    if gamma is None:
        return 1.0, 0.0
    delta = (gamma + 2.0) / (gamma + 1.0)
    return delta, 2.0 * np.pi * (gamma + 2.0) * blood.viscosity / blood.density


@dataclass(frozen=True)
class Vessel:
    """A compliant vessel: reference area tapering linearly in radius from inlet to outlet."""

    name: str
    length: float
    nodes: int
    area_inlet: float
    area_outlet: float
    wall: WallLaw
    external_pressure: float = 0.0
    gamma: float | None = None  #: velocity profile of this vessel (None: the blood's default)
    profile_set: bool = False   #: True when ``gamma`` overrides the blood's profile

    @property
    def dz(self) -> float:
        return self.length / (self.nodes - 1)

    def z(self) -> np.ndarray:
        return np.linspace(0.0, self.length, self.nodes)

    def reference_area(self) -> np.ndarray:
        r_in, r_out = np.sqrt(self.area_inlet / np.pi), np.sqrt(self.area_outlet / np.pi)
        r = r_in + (r_out - r_in) * self.z() / self.length
        return np.pi * r * r


@dataclass(frozen=True)
class End:
    vessel: str
    side: str  # "inlet" or "outlet"

    def __str__(self) -> str:
        return f"{self.vessel}.{self.side}"


@dataclass(frozen=True)
class Probe:
    name: str
    vessel: str
    fraction: float  # 0 = inlet node, 1 = outlet node


@dataclass(frozen=True)
class Network:
    blood: Blood
    vessels: tuple[Vessel, ...]
    junctions: tuple[tuple[End, ...], ...]
    boundaries: tuple[tuple[End, Boundary], ...]
    probes: tuple[Probe, ...]
    source: str = "network"

    def vessel_index(self) -> dict[str, int]:
        return {v.name: k for k, v in enumerate(self.vessels)}

    def validate(self) -> Network:
        """Check the graph rules; raise :class:`InputError` naming the offending item."""
        names = [v.name for v in self.vessels]
        if not names:
            raise InputError(f"{self.source}: vessels: the network has no vessels")
        seen = set()
        for n in names:
            if n in seen:
                raise InputError(f"{self.source}: vessels: the name '{n}' is used twice")
            seen.add(n)
        for v in self.vessels:  # e.g. a radius of 1e-200 m squares to an area of 0
            for where, a in (("inlet", v.area_inlet), ("outlet", v.area_outlet)):
                if not 0.0 < a < float("inf"):
                    raise InputError(f"{self.source}: vessel '{v.name}': reference area at the {where} "
                                     f"is {a:g} m^2 (expected a finite area > 0)")
        used: dict[End, str] = {}

        def use(end: End, by: str) -> None:
            if end.vessel not in seen:
                from venosus.io.schema import suggest

                raise InputError(f"{self.source}: {by}: no vessel named '{end.vessel}'"
                                 f"{suggest(end.vessel, names)}")
            if end in used:
                raise InputError(f"{self.source}: {by}: the vessel end {end} is already used by {used[end]}")
            used[end] = by

        for k, junction in enumerate(self.junctions):
            if len(junction) < 2:
                raise InputError(f"{self.source}: junctions[{k}]: a junction needs at least two vessel ends")
            for end in junction:
                use(end, f"junctions[{k}]")
        for end, _ in self.boundaries:
            use(end, f"boundaries.{end}")
        for v in self.vessels:
            for side in SIDES:
                if End(v.name, side) not in used:
                    raise InputError(f"{self.source}: the vessel end {v.name}.{side} is not connected: "
                                     f"give it a boundary condition or put it in a junction")
        for probe in self.probes:
            if probe.vessel not in seen:
                from venosus.io.schema import suggest

                raise InputError(f"{self.source}: probes.{probe.name}: no vessel named '{probe.vessel}'"
                                 f"{suggest(probe.vessel, names)}")
        return self


@dataclass(frozen=True)
class SolverOptions:
    """Time integration and run control.

    ``cfl``: Courant number of the adaptive step (default 0.9). ``dt``: a fixed step instead (s), checked
    against CFL <= 1 every step. ``t_end`` (s) or ``cycles`` of ``period`` (s); with ``tolerance`` (Pa) a
    periodic run stops as soon as the largest cycle-to-cycle change of probe pressure falls below it
    (``cycles`` is then the maximum). ``output_interval``: probe sampling (s, at most 1 ms).
    ``initial_pressure``: uniform initial lumen pressure (Pa); default: every vessel at its reference area.
    ``characteristic_passes``: 1 linearises the end conditions about t^n as Eq. 9.38 does; 2 (default)
    repeats them about the mean of t^n and that estimate (Eq. 9.25's mean value), second order in time.
    """

    cfl: float = 0.9
    dt: float | None = None
    t_end: float | None = None
    cycles: int | None = None
    period: float | None = None
    tolerance: float | None = None
    output_interval: float = 1e-3
    initial_pressure: float | None = None
    characteristic_passes: int = 2
