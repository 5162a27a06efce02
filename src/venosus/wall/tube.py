"""Incompressible thick-walled tube under inflation and extension: the semi-analytic solution.

Kinematics (Eqs. 6.4-6.5 / 7.7-7.8, with r_i^2 as in NOTES.md item 3, no opening angle, k = 1):
R^2 = R_i^2 + lambda_z (r^2 - r_i^2), lambda_theta = r/R, lambda_r = R/(r lambda_z).
Equilibrium (Eqs. 6.3 / 7.13) gives the lumen pressure and the reduced axial force (Eq. 7.14); by
parts, with sigma_rr(r_i) = -p and sigma_rr(r_o) = 0, the latter is
F_z = pi int (2 (s_zz - s_rr) - (s_tt - s_rr)) r dr, so both need only the stress differences of
the extra stress (the Lagrange multiplier cancels). The integrals are Gauss-Legendre quadratures in
r (exponentially convergent for these smooth integrands; ``nq`` points).

:func:`tube_state` is the forward map r_i -> (p, r_o, F_z), complex-safe (complex-step derivatives in
r_i and in material parameters work); :func:`inflate` is the inverse p -> r_i (safeguarded Newton,
vectorised over pressures, with convergence reporting); :func:`stress_profile` gives the through-wall
stresses and :func:`mean_stress_difference` the wall averages of Eqs. 6.6-6.7.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from venosus.errors import ConvergenceError, InputError
from venosus.wall.materials import Material

_H = 1e-30


@dataclass(frozen=True)
class TubeGeometry:
    """Unloaded tube: inner radius Ri and outer radius Ro (m)."""

    Ri: float
    Ro: float

    def __post_init__(self):
        # np.real: complex-step derivatives with respect to the geometry pass through here
        if not (np.isfinite(self.Ri) and np.real(self.Ri) > 0):
            raise InputError(f"tube geometry: Ri = {self.Ri!r} m, expected a positive radius")
        if not (np.isfinite(self.Ro) and np.real(self.Ro) > np.real(self.Ri)):
            raise InputError(f"tube geometry: Ro = {self.Ro!r} m, expected Ro > Ri = {self.Ri:g} m")

    @property
    def H(self) -> float:
        return self.Ro - self.Ri

    @property
    def wall_area(self) -> float:
        """Unloaded wall cross-section pi (Ro^2 - Ri^2) (A0 of Table 7.1)."""
        return float(np.pi * (self.Ro ** 2 - self.Ri ** 2))

    @classmethod
    def from_thickness(cls, Ri: float, H: float) -> TubeGeometry:
        return cls(Ri, Ri + H)

    @classmethod
    def from_ratio(cls, Ri: float, ri_over_h: float) -> TubeGeometry:
        """Thickness from a radius-to-thickness ratio Ri/H (7.0 IUV, 6.7 DV, Sec. 6.2.1)."""
        if not ri_over_h > 0:
            raise InputError(f"radius-to-thickness ratio Ri/H = {ri_over_h!r}, expected > 0")
        return cls(Ri, Ri + Ri / ri_over_h)

    @classmethod
    def from_wall_area(cls, Ri: float, A0: float) -> TubeGeometry:
        """Outer radius from the unloaded wall area A0 = pi (Ro^2 - Ri^2) (constraint of Eq. 7.32)."""
        if not np.real(A0) > 0:
            raise InputError(f"wall area A0 = {A0!r} m^2, expected > 0")
        return cls(Ri, np.sqrt(A0 / np.pi + Ri ** 2))


@dataclass(frozen=True)
class TubeState:
    """Forward solution for given inner radii: pressure (Pa), outer radius (m), reduced force (N)."""

    ri: np.ndarray
    p: np.ndarray
    ro: np.ndarray
    Fz: np.ndarray


@dataclass(frozen=True)
class InflationResult:
    """Inverse solution for given pressures, with the solver's convergence report."""

    p: np.ndarray
    ri: np.ndarray
    ro: np.ndarray
    Fz: np.ndarray
    converged: bool
    iterations: int
    residual: float  # max |p(ri) - p| in Pa


@lru_cache(maxsize=16)
def _gauss(nq: int):
    return np.polynomial.legendre.leggauss(nq)


def _incompressible(material: Material) -> Material:
    return material if material.kappa is None else material.incompressible_limit()


def _wall(material, geometry, lambda_z, ri, nq):
    """Quadrature points through the wall and the stress differences there."""
    x, w = _gauss(nq)
    ri = np.asarray(ri)[..., None]
    ro = np.sqrt((geometry.Ro ** 2 - geometry.Ri ** 2) / lambda_z + ri ** 2)
    half = 0.5 * (ro - ri)
    r = 0.5 * (ro + ri) + half * x
    R = np.sqrt(geometry.Ri ** 2 + lambda_z * (r * r - ri * ri))
    lt = r / R
    lr = R / (r * lambda_z)
    c = np.stack([lr * lr, lt * lt, np.broadcast_to(lambda_z * lambda_z + 0.0 * r, r.shape)], axis=-1)
    s = _incompressible(material).cauchy_principal(c)
    d_t = s[..., 1] - s[..., 0]
    d_z = s[..., 2] - s[..., 0]
    return ri[..., 0], ro[..., 0], r, w * half, d_t, d_z


def tube_state(material: Material, geometry: TubeGeometry, lambda_z: float, ri, nq: int = 24) -> TubeState:
    """Pressure (Eq. 7.13), outer radius (Eq. 7.7) and reduced axial force (Eq. 7.14) for inner radii ri."""
    ri, ro, r, wq, d_t, d_z = _wall(material, geometry, lambda_z, ri, nq)
    p = np.sum(wq * d_t / r, axis=-1)
    Fz = np.pi * np.sum(wq * (2.0 * d_z - d_t) * r, axis=-1)
    return TubeState(ri=ri, p=p, ro=ro, Fz=Fz)


def dp_dri(material: Material, geometry: TubeGeometry, lambda_z: float, ri, nq: int = 24):
    """dp/dr_i of the forward map, by complex step (exact to rounding)."""
    ri = np.asarray(ri, dtype=float)
    st = tube_state(material, geometry, lambda_z, ri + 1j * _H, nq)
    return np.imag(st.p) / _H


def mean_stress_difference(material: Material, geometry: TubeGeometry, lambda_z: float, ri, nq: int = 24):
    """Wall averages sigma_bar_tt - sigma_bar_rr = (1/h) int (s_tt - s_rr) dr (Eqs. 6.6-6.7, 6.25)."""
    ri, ro, r, wq, d_t, d_z = _wall(material, geometry, lambda_z, ri, nq)
    return np.sum(wq * d_t, axis=-1) / (ro - ri)


def stress_difference_at(material: Material, geometry: TubeGeometry, lambda_z: float, ri, r):
    """sigma_tt - sigma_rr at deformed radius r (same shape as ri), used by Eq. 6.26."""
    ri, r = np.broadcast_arrays(np.asarray(ri, dtype=float), np.asarray(r, dtype=float))
    R = np.sqrt(geometry.Ri ** 2 + lambda_z * (r * r - ri * ri))
    lt, lr = r / R, R / (r * lambda_z)
    c = np.stack([lr * lr, lt * lt, np.full_like(r, lambda_z ** 2)], axis=-1)
    s = _incompressible(material).cauchy_principal(c)
    return s[..., 1] - s[..., 0]


def inflate(material: Material, geometry: TubeGeometry, lambda_z: float, p, *, nq: int = 24,
            rtol: float = 1e-12, maxiter: int = 60, guess=None) -> InflationResult:
    """Inner radius for given lumen pressures p (Pa): the inverse of :func:`tube_state`.

    A bracket [lo, hi] with p(lo) <= p <= p(hi) is found by marching r_i up in steps of 15 %
    (or around ``guess``, e.g. the previous solution in a fit); then Newton steps with complex-step
    derivative, bisection where Newton leaves the bracket. With ``guess`` plain Newton steps are
    tried first and the bracketed solve is the fallback. Converged when every |delta ri| <
    rtol Ri; raises :class:`ConvergenceError` otherwise or when no bracket exists (e.g. a
    Neo-Hookean limit point below the pressure asked for).
    """
    if not (np.isfinite(lambda_z) and lambda_z > 0):
        raise InputError(f"axial stretch lambda_z = {lambda_z!r}, expected > 0")
    target = np.atleast_1d(np.asarray(p, dtype=float))
    shape = target.shape
    target = target.ravel()
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # checked explicitly below
        out = _inflate(material, geometry, lambda_z, target, shape, nq, rtol, maxiter, guess)
    if not (np.all(np.isfinite(out.ri)) and np.isfinite(out.residual)):
        raise ConvergenceError("tube inflation: the solution is not finite (parameters out of range?)",
                               iterations=out.iterations, residual=out.residual)
    return out


def _inflate(material, geometry, lambda_z, target, shape, nq, rtol, maxiter, guess):
    Ri = geometry.Ri

    def pressure(ri):
        return tube_state(material, geometry, lambda_z, ri, nq).p

    if guess is not None:  # warm start: plain Newton (forward-difference slope), bracketed fallback
        x = np.broadcast_to(np.asarray(guess, dtype=float).ravel(), target.shape).copy()
        for it in range(1, 16):
            st = tube_state(material, geometry, lambda_z, np.stack([x, x * (1.0 + 1e-7)]), nq)
            f = st.p[0] - target
            df = (st.p[1] - st.p[0]) / (x * 1e-7)
            if not (np.all(np.isfinite(f)) and np.all(df > 0)):
                break
            dx = np.clip(-f / df, -0.05 * x, 0.05 * x)
            x = x + dx
            if np.max(np.abs(dx)) < rtol * Ri:
                st = tube_state(material, geometry, lambda_z, x, nq)
                res = float(np.max(np.abs(st.p - target)))
                return InflationResult(p=target.reshape(shape), ri=x.reshape(shape), ro=st.ro.reshape(shape),
                                       Fz=st.Fz.reshape(shape), converged=True, iterations=it, residual=res)
        g = np.broadcast_to(np.asarray(guess, dtype=float).ravel(), target.shape)
        lo, hi, step = g / 1.01, g * 1.01, 1.01
    else:
        r0 = Ri / np.sqrt(lambda_z)
        lo, hi, step = np.full(target.shape, 0.5 * r0), np.full(target.shape, 0.5 * r0), 1.15
    lo, hi = lo.copy(), hi.copy()
    for _ in range(60):  # lower end: p(lo) <= target
        bad = pressure(lo) > target
        if not bad.any():
            break
        lo[bad] *= 0.7
    else:
        raise ConvergenceError("tube inflation: no lower bracket for the inner radius "
                               f"(pressure {target.min():g} Pa too low)", iterations=60)
    hi = np.maximum(hi, lo)
    p_hi = pressure(hi)
    for k in range(400):  # march the upper end: p(hi) >= target
        bad = p_hi < target
        if not bad.any():
            break
        p_new = pressure(np.where(bad, hi * step, hi))
        stuck = bad & (p_new <= p_hi) & (hi > 2.0 * Ri)
        if stuck.any():
            i = int(np.argmax(stuck))
            raise ConvergenceError(
                f"tube inflation: pressure {target[i]:g} Pa is beyond the model's maximum "
                f"(about {p_hi[i]:g} Pa near ri = {hi[i]:g} m; limit-point instability)", iterations=k)
        lo = np.where(bad, hi, lo)
        hi = np.where(bad, hi * step, hi)
        p_hi = np.where(bad, p_new, p_hi)
        step = min(step * 1.5, 1.15) if guess is not None else step
    else:
        raise ConvergenceError("tube inflation: no upper bracket for the inner radius", iterations=400)
    p_lo = pressure(lo)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = lo + (target - p_lo) * (hi - lo) / (p_hi - p_lo)  # false position start
    x = np.where(np.isfinite(x) & (x >= lo) & (x <= hi), x, 0.5 * (lo + hi))
    res = np.inf
    for it in range(1, maxiter + 1):
        st = tube_state(material, geometry, lambda_z, x + 1j * _H, nq)
        f = np.real(st.p) - target
        df = np.imag(st.p) / _H
        res = float(np.max(np.abs(f)))
        lo = np.where(f <= 0, x, lo)
        hi = np.where(f >= 0, x, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            xn = x - f / df
        bad = ~np.isfinite(xn) | (xn < lo) | (xn > hi) | (df <= 0)
        xn = np.where(bad, 0.5 * (lo + hi), xn)
        dx = np.max(np.abs(xn - x))
        x = xn
        if dx < rtol * Ri:
            break
    else:
        raise ConvergenceError(f"tube inflation: inner radius not converged after {maxiter} iterations "
                               f"(pressure residual {res:g} Pa)", iterations=maxiter, residual=res)
    st = tube_state(material, geometry, lambda_z, x, nq)
    res = float(np.max(np.abs(st.p - target)))
    return InflationResult(p=target.reshape(shape), ri=x.reshape(shape), ro=st.ro.reshape(shape),
                           Fz=st.Fz.reshape(shape), converged=True, iterations=it, residual=res)


@dataclass(frozen=True)
class StressProfile:
    """Through-wall Cauchy stresses (Pa) at reference radii R / deformed radii r (m)."""

    R: np.ndarray
    r: np.ndarray
    sigma_rr: np.ndarray
    sigma_tt: np.ndarray
    sigma_zz: np.ndarray
    p: float
    Fz: float


def stress_profile(material: Material, geometry: TubeGeometry, lambda_z: float, ri: float,
                   n: int = 41, nq: int = 12) -> StressProfile:
    """Stresses on n radii from r_i to r_o; sigma_rr(r) = -int_r^ro (s_tt - s_rr)/r dr (Eq. 6.2)."""
    ri = float(ri)
    ro = float(np.sqrt((geometry.Ro ** 2 - geometry.Ri ** 2) / lambda_z + ri ** 2))
    r = np.linspace(ri, ro, n)
    x, w = _gauss(nq)
    a, b = r[:-1, None], r[1:, None]
    rq = 0.5 * (a + b) + 0.5 * (b - a) * x
    seg = np.sum(0.5 * (b - a) * w * stress_difference_at(material, geometry, lambda_z,
                                                          np.full_like(rq, ri), rq) / rq, axis=-1)
    tail = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
    srr = -tail
    R = np.sqrt(geometry.Ri ** 2 + lambda_z * (r * r - ri * ri))
    lt, lr = r / R, R / (r * lambda_z)
    c = np.stack([lr * lr, lt * lt, np.full_like(r, lambda_z ** 2)], axis=-1)
    s = _incompressible(material).cauchy_principal(c)
    st = tube_state(material, geometry, lambda_z, ri)
    return StressProfile(R=R, r=r, sigma_rr=srr, sigma_tt=srr + s[:, 1] - s[:, 0],
                         sigma_zz=srr + s[:, 2] - s[:, 0], p=float(st.p), Fz=float(st.Fz))

