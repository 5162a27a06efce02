"""Nearly incompressible tube (penalty kappa, Eq. 7.22): a radial finite-element solution.

The thesis runs this problem in Abaqus with 10-20 axisymmetric CAX8RH elements (Secs. 6.2.3, 7.2.8).
Here the same problem is solved in 1D: the unknown is the deformed radius r(R) on quadratic
elements in the reference radius R (graded towards the lumen with ``bias`` = last/first element
size, 15 in Sec. 7.2.8), lambda_r = dr/dR, lambda_theta = r/R, lambda_z given (Eq. 7.9 without
the isochoric constraint). Equilibrium is the stationarity of the potential per unit reference length

    Pi(r) = 2 pi int_Ri^Ro W(lambda_r, lambda_theta, lambda_z) R dR - p pi lambda_z r_i^2,

solved by Newton's method with a backtracking line search on Pi. Two-point Gauss (reduced)
integration per element, as in CAX8R, avoids volumetric locking as kappa grows. The reduced axial
force is F_z = 2 pi int dW/dlambda_z R dR - p pi r_i^2 (Eq. 7.14 pulled back). The start is the
incompressible solution of :mod:`venosus.wall.tube` at the same pressure.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from venosus.errors import ConvergenceError, InputError
from venosus.wall.materials import Material
from venosus.wall.tube import TubeGeometry, inflate

_XG = np.array([-1.0, 1.0]) / np.sqrt(3.0)
_WG = np.array([1.0, 1.0])


@dataclass(frozen=True)
class FEResult:
    """Penalty FE solution at one pressure: nodal R, r, J at Gauss points, and the report."""

    p: float
    ri: float
    ro: float
    Fz: float
    R: np.ndarray
    r: np.ndarray
    J: np.ndarray
    converged: bool
    iterations: int
    residual: float  # relative residual norm |g| / (2 pi p lambda_z r_i + scale)


def mesh(geometry: TubeGeometry, n_elements: int = 20, bias: float = 15.0) -> np.ndarray:
    """Node radii (2 n + 1) of quadratic elements, sizes growing geometrically by ``bias`` outwards."""
    if n_elements < 1:
        raise InputError(f"FE mesh: n_elements = {n_elements}, expected >= 1")
    if not bias > 0:
        raise InputError(f"FE mesh: bias = {bias}, expected > 0")
    q = bias ** (1.0 / max(n_elements - 1, 1))
    h = q ** np.arange(n_elements)
    ends = geometry.Ri + geometry.H * np.concatenate([[0.0], np.cumsum(h) / np.sum(h)])
    nodes = np.empty(2 * n_elements + 1)
    nodes[0::2] = ends
    nodes[1::2] = 0.5 * (ends[:-1] + ends[1:])
    return nodes


def _shape(x):
    N = np.stack([0.5 * x * (x - 1.0), 1.0 - x * x, 0.5 * x * (x + 1.0)], -1)
    dN = np.stack([x - 0.5, -2.0 * x, x + 0.5], -1)
    return N, dN


class _Model:
    def __init__(self, material, nodes, lambda_z, p):
        self.m, self.lz, self.p = material, lambda_z, p
        ne = (len(nodes) - 1) // 2
        self.conn = np.stack([2 * np.arange(ne), 2 * np.arange(ne) + 1, 2 * np.arange(ne) + 2], -1)
        Xe = nodes[self.conn]  # (ne, 3)
        N, dN = _shape(_XG)  # (2, 3)
        self.N = N
        self.R = Xe @ N.T  # (ne, 2)
        jac = Xe @ dN.T
        self.dNdR = dN[None, :, :] / jac[..., None]  # (ne, 2, 3)
        self.w = 2.0 * np.pi * _WG * jac * self.R  # (ne, 2)
        self.n = len(nodes)

    def _stretch(self, r):
        re = r[self.conn]
        lr = np.einsum("egk,ek->eg", self.dNdR, re)
        lt = (re @ self.N.T) / self.R
        return lr, lt

    def _c(self, lr, lt):
        return np.stack([lr * lr, lt * lt, np.full_like(lr, self.lz ** 2)], -1)

    def energy(self, r):
        lr, lt = self._stretch(r)
        if np.any(lr <= 0) or np.any(lt <= 0):
            return np.inf
        W = self.m.energy_principal(self._c(lr, lt))
        return float(np.sum(self.w * W) - self.p * np.pi * self.lz * r[0] ** 2)

    def grad_hess(self, r):
        lr, lt = self._stretch(r)
        c = self._c(lr, lt)
        d1 = self.m.dW_principal(c)
        d2 = self.m.d2W_principal(c)
        lam = np.stack([lr, lt], -1)
        Wl = 2.0 * lam * d1[..., :2]  # dW/dlambda_r, dW/dlambda_t
        Wll = 4.0 * lam[..., :, None] * lam[..., None, :] * d2[..., :2, :2]
        Wll[..., 0, 0] += 2.0 * d1[..., 0]
        Wll[..., 1, 1] += 2.0 * d1[..., 1]
        B = np.stack([self.dNdR, np.broadcast_to(self.N / self.R[..., None], self.dNdR.shape)], -2)  # (e,g,2,3)
        ge = np.einsum("eg,egi,egik->ek", self.w, Wl, B)
        He = np.einsum("eg,egik,egij,egjl->ekl", self.w, B, Wll, B)
        g = np.zeros(self.n)
        H = np.zeros((self.n, self.n))
        np.add.at(g, self.conn, ge)
        np.add.at(H, (self.conn[:, :, None], self.conn[:, None, :]), He)
        g[0] -= 2.0 * np.pi * self.p * self.lz * r[0]
        H[0, 0] -= 2.0 * np.pi * self.p * self.lz
        return g, H

    def axial_force(self, r):
        lr, lt = self._stretch(r)
        dWdlz = 2.0 * self.lz * self.m.dW_principal(self._c(lr, lt))[..., 2]
        return float(np.sum(self.w * dWdlz) - self.p * np.pi * r[0] ** 2), lr * lt * self.lz


def solve_fe(material: Material, geometry: TubeGeometry, lambda_z: float, p: float, *,
             n_elements: int = 20, bias: float = 15.0, tol: float = 1e-10, maxiter: int = 50,
             r_start: np.ndarray | None = None) -> FEResult:
    """Penalty FE solution at lumen pressure p (Pa); ``material.kappa`` must be set."""
    if material.kappa is None:
        raise InputError("penalty FE tube: the material has no penalty kappa (use venosus.wall.tube "
                         "for the incompressible solution)")
    nodes = mesh(geometry, n_elements, bias)
    model = _Model(material, nodes, lambda_z, float(p))
    if r_start is None:
        ri0 = float(inflate(material.incompressible_limit(), geometry, lambda_z, [p]).ri[0])
        r = np.sqrt((nodes ** 2 - geometry.Ri ** 2) / lambda_z + ri0 ** 2)  # Eq. 7.7
    else:
        r = np.array(r_start, dtype=float)
    scale = 2.0 * np.pi * lambda_z * geometry.Ri * (abs(p) + material.kappa * 1e-6 + 1e-300)
    res = np.inf
    for it in range(1, maxiter + 1):
        g, H = model.grad_hess(r)
        res = float(np.linalg.norm(g) / scale)
        try:
            dr = np.linalg.solve(H, -g)
        except np.linalg.LinAlgError as exc:
            raise ConvergenceError(f"penalty FE tube: singular stiffness at iteration {it}",
                                   iterations=it, residual=res) from exc
        E0, t = model.energy(r), 1.0
        while model.energy(r + t * dr) > E0 + 1e-4 * t * float(g @ dr) and t > 1e-6:
            t *= 0.5
        r = r + t * dr
        if np.max(np.abs(t * dr)) < 1e-12 * geometry.Ri and res < 1e-6:
            break
        if res < tol and np.max(np.abs(t * dr)) < 1e-9 * geometry.Ri:
            break
    else:
        raise ConvergenceError(f"penalty FE tube: Newton did not converge in {maxiter} iterations "
                               f"(relative residual {res:.3g})", iterations=maxiter, residual=res)
    g, _ = model.grad_hess(r)
    res = float(np.linalg.norm(g) / scale)
    Fz, J = model.axial_force(r)
    return FEResult(p=float(p), ri=float(r[0]), ro=float(r[-1]), Fz=Fz, R=nodes, r=r, J=J,
                    converged=True, iterations=it, residual=res)


def inflate_fe(material: Material, geometry: TubeGeometry, lambda_z: float, pressures, **kw) -> list[FEResult]:
    """:func:`solve_fe` over a list of pressures, each started from the previous solution."""
    out: list[FEResult] = []
    for p in np.atleast_1d(np.asarray(pressures, dtype=float)):
        start = out[-1].r if out else None
        try:
            out.append(solve_fe(material, geometry, lambda_z, p, r_start=start, **kw))
        except ConvergenceError:
            if start is None:
                raise
            out.append(solve_fe(material, geometry, lambda_z, p, **kw))
    return out
