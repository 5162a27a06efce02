"""Pressure-area behaviour of a wall model: compliance, wave speed, exponential law, 1D wall law.

* compliance C = dA/dp (Eq. 7.1) with A = pi r_i^2; for the incompressible tube dp/dr_i is exact
  (complex step), so C = 2 pi r_i / (dp/dr_i); with a penalty kappa the FE solution of
  :mod:`venosus.wall.tube_fe` is used with central differences;
* Bramwell-Hill wave speed c = sqrt(A / (rho C)) (Eq. 7.2), rho = 1060 kg/m^3 (Sec. 8.2.2);
* the exponential law p = p_s exp(b (A/A_s - 1)) with p_s = 5 mmHg (Eq. 7.3), fitted by least
  squares in pressure (both b and A_s free);
* :func:`tabulated_law`: a table (area, pressure, compliance) that the 1D solver adapts
  (``venosus.oned.wall_laws.Tabulated.from_table``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from venosus.errors import ConvergenceError, InputError
from venosus.wall.materials import Material
from venosus.wall.tube import TubeGeometry, dp_dri, inflate

from venosus.units import MMHG
RHO_BLOOD = 1060.0  # kg/m^3, Sec. 8.2.2
P_STANDARD = 5.0 * MMHG  # p_s of Eq. 7.3


@dataclass(frozen=True)
class PressureArea:
    """Lumen area A (m^2), compliance C (m^2/Pa) and wave speed c (m/s) at pressures p (Pa)."""

    p: np.ndarray
    ri: np.ndarray
    A: np.ndarray
    C: np.ndarray
    c: np.ndarray
    rho: float


def pressure_area(material: Material, geometry: TubeGeometry, lambda_z: float, p, *,
                  rho: float = RHO_BLOOD) -> PressureArea:
    """A(p), C(p) (Eq. 7.1) and Bramwell-Hill c(p) (Eq. 7.2) of the tube model."""
    p = np.atleast_1d(np.asarray(p, dtype=float))
    if not rho > 0:
        raise InputError(f"fluid density rho = {rho!r} kg/m^3, expected > 0")
    if material.kappa is None:
        ri = inflate(material, geometry, lambda_z, p).ri
        C = 2.0 * np.pi * ri / dp_dri(material, geometry, lambda_z, ri)
    else:
        from venosus.wall.tube_fe import inflate_fe

        dp = 1e-4 * max(float(np.max(np.abs(p))), 1.0)
        ri = np.array([s.ri for s in inflate_fe(material, geometry, lambda_z, p)])
        r_up = np.array([s.ri for s in inflate_fe(material, geometry, lambda_z, p + dp)])
        r_dn = np.array([s.ri for s in inflate_fe(material, geometry, lambda_z, p - dp)])
        C = np.pi * (r_up ** 2 - r_dn ** 2) / (2.0 * dp)
    A = np.pi * ri ** 2
    if np.any(C <= 0):
        i = int(np.argmax(C <= 0))
        raise ConvergenceError(f"pressure-area: non-positive compliance {C[i]:g} m^2/Pa at p = {p[i]:g} Pa")
    return PressureArea(p=p, ri=ri, A=A, C=C, c=np.sqrt(A / (rho * C)), rho=float(rho))


def wave_speed(material: Material, geometry: TubeGeometry, lambda_z: float, p, *, rho: float = RHO_BLOOD):
    """Bramwell-Hill wave speed (m/s) at pressures p (Pa), Eq. 7.2."""
    return pressure_area(material, geometry, lambda_z, p, rho=rho).c


@dataclass(frozen=True)
class ExponentialLaw:
    """p = ps exp(b (A/As - 1)) (Eq. 7.3) and the fit report."""

    b: float
    As: float
    ps: float
    rms_Pa: float
    converged: bool
    iterations: int

    def pressure(self, A):
        return self.ps * np.exp(self.b * (np.asarray(A) / self.As - 1.0))

    def area(self, p):
        return self.As * (1.0 + np.log(np.asarray(p) / self.ps) / self.b)


def fit_exponential_law(p, A, *, ps: float = P_STANDARD) -> ExponentialLaw:
    """Least-squares fit of b and As in Eq. 7.3 to pressure-area points (residual in pressure)."""
    p = np.asarray(p, dtype=float)
    A = np.asarray(A, dtype=float)
    if p.shape != A.shape or p.size < 3:
        raise InputError(f"exponential law fit: need >= 3 matching (p, A) points, got {p.size} and {A.size}")
    pos = p > 0
    As0 = float(np.interp(ps, p, A)) if p.min() <= ps <= p.max() else float(np.median(A))
    y = np.log(p[pos] / ps)
    x = A[pos] / As0 - 1.0
    b0 = float(np.sum(x * y) / np.sum(x * x)) if np.sum(x * x) > 0 else 5.0
    b0 = b0 if b0 > 0 else 5.0

    def resid(z):
        return (ps * np.exp(z[0] * (A / (As0 * z[1]) - 1.0)) - p) / ps

    sol = least_squares(resid, [b0, 1.0], x_scale=[max(b0, 1.0), 1.0], xtol=1e-14, ftol=1e-14, gtol=1e-14)
    if not sol.success:
        raise ConvergenceError(f"exponential law fit failed: {sol.message}", iterations=sol.nfev,
                               residual=float(np.sqrt(np.mean(sol.fun ** 2)) * ps))
    rms = float(np.sqrt(np.mean(sol.fun ** 2)) * ps)
    return ExponentialLaw(b=float(sol.x[0]), As=float(As0 * sol.x[1]), ps=ps, rms_Pa=rms,
                          converged=True, iterations=int(sol.nfev))


@dataclass(frozen=True)
class TabulatedLaw:
    """A(p) table in a neutral form: increasing ``area`` (m^2) and ``pressure`` (Pa), the exact
    compliance dA/dp at the nodes, and ``source`` (where it came from). The 1D solver adapts it with
    :meth:`venosus.oned.wall_laws.Tabulated.from_table`."""

    area: np.ndarray
    pressure: np.ndarray
    compliance: np.ndarray
    source: str


def tabulated_law(model: Material, geometry: TubeGeometry, lambda_z: float,
                  p_range: tuple[float, float] = (0.0, 15.0 * MMHG), n: int = 65,
                  source: str | None = None) -> TabulatedLaw:
    """Tabulate the model's pressure-area law on p_range (Pa; must contain 0) for the 1D solver.

    The nodes are spaced uniformly in area (dense where the tube is compliant), so that the
    monotone cubic interpolation of the table reproduces the exact compliance; the returned
    ``compliance`` is the exact dA/dp at the nodes (Eq. 7.1).
    """
    p0, p1 = float(p_range[0]), float(p_range[1])
    if not (p0 <= 0.0 < p1):
        raise InputError(f"tabulated wall law: p_range = ({p0:g}, {p1:g}) Pa must contain 0 and increase")
    if n < 5:
        raise InputError(f"tabulated wall law: n = {n}, expected >= 5 table points")
    ends = pressure_area(model, geometry, lambda_z, [p0, p1])
    A_nodes = np.linspace(ends.A[0], ends.A[1], n)
    # invert A(p) at the area nodes: dense p sampling then Newton-free interpolation in p of A
    p_dense = np.linspace(p0, p1, 8 * n)
    dense = pressure_area(model, geometry, lambda_z, p_dense)
    p_nodes = np.interp(A_nodes, dense.A, p_dense)
    p_nodes[0], p_nodes[-1] = p0, p1
    if p0 < 0.0 < p1 and not np.any(p_nodes == 0.0):
        p_nodes = np.sort(np.append(p_nodes, 0.0))
    pa = pressure_area(model, geometry, lambda_z, p_nodes)
    return TabulatedLaw(area=pa.A, pressure=pa.p, compliance=pa.C,
                        source=source or f"venosus.wall {type(model).__name__}")
