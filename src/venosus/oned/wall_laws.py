"""Pressure-area laws p(A) of a 1D vessel wall (thesis Sec. 9.2.3).

Each law is a small frozen object with ``pressure(A, A0)``, ``dp_dA(A, A0)`` (the inverse of the
compliance C = dA/dp, Eq. 9.8) and ``wave_speed(A, A0, rho)`` (Bramwell-Hill, c^2 C = A/rho). ``A0`` is
the local reference area (the area at the law's reference pressure: zero for Laplace and tabulated
laws, ps for the exponential law), which varies along a tapered vessel.
The external pressure is added by the vessel, not the law: p = p_ext + law(A).

For the compiled kernels a law is *encoded* per node as an integer id and a row of parameters
(:meth:`encode`); :mod:`venosus.oned.kernels` evaluates the same formulas.

- :class:`Laplace`: p = beta (sqrt(A) - sqrt(A0)) (Eq. 9.9), beta from Eq. 9.10 or given.
- :class:`Exponential`: p = ps exp(b (A/As - 1)) (Eq. 7.3), As the local reference area.
- :class:`Tabulated`: a monotone table of (area, pressure), e.g. from the chapter 6/7 tube models
  (:mod:`venosus.wall.pressure_area`), or any callable p(A) sampled with :meth:`Tabulated.from_callable`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from venosus.errors import InputError
from venosus.units import MMHG

LAPLACE, EXPONENTIAL, TABULATED = 0, 1, 2
NPAR = 6  #: width of an encoded parameter row
TABLE_SAMPLES = 1025  #: uniform resampling of tabulated laws for the kernels


@dataclass(frozen=True)
class Laplace:
    """Laplace's law p = beta (sqrt(A) - sqrt(A0)) (Eq. 9.9).

    ``beta`` in Pa/m (a scalar, or ``None`` when it is derived per node from ``E`` and ``h0`` by
    Eq. 9.10: beta = sqrt(pi) h0 E / ((1 - nu^2) A0)); ``h0`` may be a callable of the local radius.
    """

    beta: float | None = None
    E: float | None = None
    h0: float | object | None = None
    nu: float = 0.5

    def beta_at(self, A0):
        A0 = np.asarray(A0, dtype=float)
        if self.beta is not None:
            return np.full_like(A0, self.beta)
        r0 = np.sqrt(A0 / np.pi)
        h0 = self.h0(r0) if callable(self.h0) else np.full_like(A0, self.h0)
        return math.sqrt(math.pi) * h0 * self.E / ((1.0 - self.nu ** 2) * A0)

    def pressure(self, A, A0):
        return self.beta_at(A0) * (np.sqrt(A) - np.sqrt(A0))

    def dp_dA(self, A, A0):
        return self.beta_at(A0) / (2.0 * np.sqrt(A))

    def area(self, p, A0):
        return (np.sqrt(A0) + np.asarray(p) / self.beta_at(A0)) ** 2

    def wave_speed(self, A, A0, rho):
        return np.sqrt(np.asarray(A) * self.dp_dA(A, A0) / rho)

    def encode(self, A0, p_ext):
        par = np.zeros((len(A0), NPAR))
        par[:, 0] = A0
        par[:, 1] = self.beta_at(A0)
        par[:, 2] = p_ext
        par[:, 3] = np.sqrt(A0)
        return LAPLACE, par, None


@dataclass(frozen=True)
class Exponential:
    """The exponential pressure-area law of Eq. 7.3: p = ps exp(b (A/As - 1)).

    ``ps`` is the pressure at the reference area As (5 mmHg in the thesis); on a vessel As is the
    vessel's reference area A0(z), so that the law scales along a taper. Unlike Laplace's law the
    transmural pressure at the reference area is ps, not zero (the law never reaches zero pressure).
    Compliance C = As / (b p) (Eq. 7.1 applied to Eq. 7.3).
    """

    b: float
    ps: float = 5.0 * MMHG

    def pressure(self, A, A0):
        return self.ps * np.exp(self.b * (np.asarray(A) / A0 - 1.0))

    def dp_dA(self, A, A0):
        return self.b / A0 * self.pressure(A, A0)

    def area(self, p, A0):
        return A0 * (1.0 + np.log(np.asarray(p) / self.ps) / self.b)

    def wave_speed(self, A, A0, rho):
        return np.sqrt(np.asarray(A) * self.dp_dA(A, A0) / rho)

    def encode(self, A0, p_ext):
        par = np.zeros((len(A0), NPAR))
        par[:, 0] = A0
        par[:, 1] = self.ps
        par[:, 2] = self.b
        par[:, 3] = p_ext
        return EXPONENTIAL, par, None


@dataclass(frozen=True)
class Tabulated:
    """A tabulated law: increasing lumen ``areas`` (m^2) and transmural ``pressures`` (Pa).

    The table is used in dimensionless form x = A/A_ref -> p, where A_ref is the table's area at zero
    pressure (interpolated), so that on a tapered vessel the law scales with the local reference area
    A0(z). Interpolation is monotone cubic Hermite (PCHIP), so the compliance is continuous; beyond the
    table the law continues linearly with the end slopes. ``source`` names where the table came from.
    """

    areas: tuple
    pressures: tuple
    source: str = "table"
    _x: np.ndarray = field(init=False, repr=False, compare=False)
    _p: np.ndarray = field(init=False, repr=False, compare=False)
    _dp: np.ndarray = field(init=False, repr=False, compare=False)

    @classmethod
    def from_table(cls, table) -> "Tabulated":
        """The law of a neutral A(p) table with ``area``, ``pressure`` and ``source`` attributes
        (:class:`venosus.wall.pressure_area.TabulatedLaw`)."""
        return cls(areas=tuple(float(a) for a in table.area), pressures=tuple(float(x) for x in table.pressure),
                   source=table.source)

    def __post_init__(self):
        from scipy.interpolate import PchipInterpolator

        A = np.asarray(self.areas, dtype=float)
        p = np.asarray(self.pressures, dtype=float)
        if A.ndim != 1 or A.shape != p.shape or len(A) < 3:
            raise InputError(f"{self.source}: a tabulated wall law needs >= 3 matching (area, pressure) "
                             f"points, got {A.shape} and {p.shape}")
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(p))) or np.any(A <= 0):
            raise InputError(f"{self.source}: tabulated areas must be finite and > 0")
        if np.any(np.diff(A) <= 0) or np.any(np.diff(p) <= 0):
            i = int(np.argmax((np.diff(A) <= 0) | (np.diff(p) <= 0))) + 1
            raise InputError(f"{self.source}: row {i}: area and pressure must both increase "
                             f"(got A={A[i]:g}, p={p[i]:g} after A={A[i-1]:g}, p={p[i-1]:g})")
        if not p[0] <= 0.0 <= p[-1]:
            raise InputError(f"{self.source}: the table must include zero transmural pressure "
                             f"(pressures span {p[0]:g}..{p[-1]:g} Pa)")
        area_of_p = PchipInterpolator(p, A)
        a_ref = float(area_of_p(0.0))
        law = PchipInterpolator(A / a_ref, p)
        x = np.linspace(A[0] / a_ref, A[-1] / a_ref, TABLE_SAMPLES)
        object.__setattr__(self, "_x", x)
        object.__setattr__(self, "_p", law(x))
        object.__setattr__(self, "_dp", law.derivative()(x))

    @classmethod
    def from_callable(cls, fn, A_min: float, A_max: float, samples: int = 257, source: str = "callable"):
        """Sample a callable transmural pressure ``fn(A)`` on [A_min, A_max]."""
        A = np.linspace(A_min, A_max, samples)
        return cls(areas=tuple(A), pressures=tuple(float(fn(a)) for a in A), source=source)

    def _eval(self, x):
        """Cubic Hermite evaluation on the uniform resampled grid (same formula as the kernel)."""
        x = np.asarray(x, dtype=float)
        h = self._x[1] - self._x[0]
        s = (x - self._x[0]) / h
        j = np.clip(np.floor(s).astype(int), 0, len(self._x) - 2)
        t = s - j
        p0, p1, d0, d1 = self._p[j], self._p[j + 1], self._dp[j] * h, self._dp[j + 1] * h
        t2, t3 = t * t, t * t * t
        val = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * d1
        der = ((6 * t2 - 6 * t) * p0 + (3 * t2 - 4 * t + 1) * d0 + (-6 * t2 + 6 * t) * p1
               + (3 * t2 - 2 * t) * d1) / h
        lo, hi = x < self._x[0], x > self._x[-1]
        val = np.where(lo, self._p[0] + self._dp[0] * (x - self._x[0]), val)
        val = np.where(hi, self._p[-1] + self._dp[-1] * (x - self._x[-1]), val)
        der = np.where(lo, self._dp[0], np.where(hi, self._dp[-1], der))
        return val, der

    def pressure(self, A, A0):
        return self._eval(np.asarray(A) / A0)[0]

    def dp_dA(self, A, A0):
        return self._eval(np.asarray(A) / A0)[1] / A0

    def wave_speed(self, A, A0, rho):
        return np.sqrt(np.asarray(A) * self.dp_dA(A, A0) / rho)

    def encode(self, A0, p_ext):
        par = np.zeros((len(A0), NPAR))
        par[:, 0] = A0
        par[:, 1] = p_ext
        par[:, 3] = len(self._x)
        par[:, 4] = self._x[0]
        par[:, 5] = self._x[1] - self._x[0]
        return TABULATED, par, np.stack([self._p, self._dp], axis=1)


WallLaw = Laplace | Exponential | Tabulated
