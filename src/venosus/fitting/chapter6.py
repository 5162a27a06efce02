"""Chapter 6: fit of the isotropic exponential model (Eq. 6.8) to pressure-radius inflation data.

Objective (Eq. 6.17): eps^2 = sum_j (p_exp_j - p_mod_j)^2, p_mod from the measured deformation, with
a1 >= 100 Pa (Sec. 6.3), a2, a3 >= 0, lambda_z = 1 unless given.

* :func:`fit_direct` uses the exact equilibrium (Eq. 6.3 by quadrature) for p_mod. Because p_mod is
  linear in a1 and a2 for fixed a3, the global stage is a variable projection: for each a3 on a
  dense log grid the bounded linear problem in (a1, a2) is solved exactly (NNLS), the best a3 is
  refined, and the three parameters are then polished together (trust-region least squares with
  analytic Jacobian). No multi-start luck is involved: the a3 profile is searched everywhere.
* :func:`fit_alg1` reproduces Alg. 1: p_mod by the mean-value form Eq. 6.24 at positions r-hat,
  iterated against the exact through-wall solution (in place of the thesis' Abaqus runs):
  mean stress difference over the wall (Eqs. 6.6-6.7, 6.25), new r-hat from sigma(r-hat) =
  sigma-bar (Eq. 6.26), until |r-hat_k - r-hat_k-1| < eps (0.01 mm in the thesis). The through-wall
  solution is evaluated at the measured deformation (the thesis' FE was pressure driven; at the
  measured deformation Eq. 6.24 is a statement about the same state as Eq. 6.17).
  ``mean="log"`` replaces the thickness average by p_exact / ln(ro/ri), the average that makes
  Eq. 6.20 exact; its fixed point is then the direct fit. The thickness average of Eqs. 6.6-6.7,
  as printed, is the default; it is not the mean of Eq. 6.20, so Alg. 1 as printed converges to
  slightly different parameters (measured in the tests and docs/wall.md).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares, minimize_scalar, nnls

from venosus.errors import ConvergenceError, InputError
from venosus.fitting.data import InflationData
from venosus.units import MMHG
from venosus.fitting.result import FitResult
from venosus.fitting.uncertainty import assess, bootstrap
from venosus.wall.materials import IsoExp
from venosus.wall.tube import TubeGeometry, mean_stress_difference, stress_difference_at, tube_state

A3_MAX = 60.0
_GRID = np.concatenate([[0.0], np.geomspace(1e-3, A3_MAX, 90)])


def _exact_basis(geometry, lambda_z, ri, a3):
    """Pressure per unit a1 and per unit a2 (Eq. 6.3) at measured radii, for an array of a3."""
    a3 = np.asarray(a3, float)
    f1 = tube_state(IsoExp(a1=1.0, a2=0.0, a3=0.0), geometry, lambda_z, ri).p
    f2 = tube_state(IsoExp(a1=0.0, a2=1.0, a3=a3[..., None, None]), geometry, lambda_z, ri).p
    return np.broadcast_to(f1, f2.shape), f2


def _alg1_basis(geometry, lambda_z, ri, rhat, a3):
    """Eq. 6.24 per unit a1 / a2: stress difference at r-hat times ln(ro/ri)."""
    a3 = np.asarray(a3, float)
    ro = np.sqrt((geometry.Ro ** 2 - geometry.Ri ** 2) / lambda_z + ri ** 2)
    log = np.log(ro / ri)
    f1 = stress_difference_at(IsoExp(a1=1.0, a2=0.0, a3=0.0), geometry, lambda_z, ri, rhat) * log
    f2 = stress_difference_at(IsoExp(a1=0.0, a2=1.0, a3=a3[..., None]), geometry, lambda_z, ri, rhat) * log
    return np.broadcast_to(f1, f2.shape), f2


def _linear(f1, f2, p, a1_min):
    """min || a1 f1 + a2 f2 - p || with a1 >= a1_min, a2 >= 0 (NNLS after the shift)."""
    A = np.stack([f1, f2], -1)
    x, rnorm = nnls(A, p - a1_min * f1)
    return np.array([x[0] + a1_min, x[1]]), rnorm ** 2


def _varpro(basis, p, a1_min):
    """Global a3 profile then local refinement; returns (a1, a2, a3), sse."""
    F1, F2 = basis(_GRID)
    sse = np.array([_linear(F1[k], F2[k], p, a1_min)[1] for k in range(_GRID.size)])
    k = int(np.argmin(sse))
    lo, hi = _GRID[max(k - 1, 0)], _GRID[min(k + 1, _GRID.size - 1)]

    def prof(a3):
        f1, f2 = basis(np.array([a3]))
        return _linear(f1[0], f2[0], p, a1_min)[1]

    best_a3 = _GRID[k]
    if hi > lo:
        r = minimize_scalar(prof, bounds=(lo, hi), method="bounded", options={"xatol": 1e-10 * max(hi, 1.0)})
        if r.fun <= sse[k]:
            best_a3 = float(r.x)
    f1, f2 = basis(np.array([best_a3]))
    ab, s = _linear(f1[0], f2[0], p, a1_min)
    return np.array([ab[0], ab[1], best_a3]), s, sse


def _check(data: InflationData, n_params: int = 3):
    if data.n < n_params:
        raise InputError(f"{data.source}: {data.n} data points for {n_params} parameters "
                         f"(need at least {n_params})")


def _polish(geometry, lambda_z, ri, p, x0, a1_min):
    lb, ub = np.array([a1_min, 0.0, 0.0]), np.array([np.inf, np.inf, A3_MAX])

    def resid(x):
        return tube_state(IsoExp(a1=x[0], a2=x[1], a3=x[2]), geometry, lambda_z, ri).p - p

    def jac(x):
        f1, f2 = _exact_basis(geometry, lambda_z, ri, np.array([x[2]]))
        d3 = np.imag(tube_state(IsoExp(a1=x[0], a2=x[1], a3=x[2] + 1e-30j), geometry, lambda_z, ri).p) / 1e-30
        return np.stack([f1[0], f2[0], d3], -1)

    x0 = np.clip(x0, lb, ub)
    sol = least_squares(resid, x0, jac=jac, bounds=(lb, ub), x_scale=np.maximum(np.abs(x0), [1.0, 1.0, 0.1]),
                        xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=500)
    if sol.status <= 0:
        raise ConvergenceError(f"chapter 6 fit: least squares did not converge ({sol.message})",
                               iterations=sol.nfev, residual=float(np.sqrt(np.mean(sol.fun ** 2))))
    return sol


def fit_direct(data: InflationData, geometry: TubeGeometry, lambda_z: float = 1.0, *, a1_min: float = 100.0,
               n_boot: int = 0, seed: int = 0) -> FitResult:
    """Fit a1, a2, a3 to (p, ri) data on the exact equilibrium (Eq. 6.17 with Eq. 6.3)."""
    _check(data)
    ri, p = data.ri, data.p

    def fit(ri, p):
        x0, s0, _ = _varpro(lambda a3: _exact_basis(geometry, lambda_z, ri, a3), p, a1_min)
        sol = _polish(geometry, lambda_z, ri, p, x0, a1_min)
        return (sol.x, sol) if 2 * sol.cost <= s0 else (x0, sol)

    x, sol = fit(ri, p)
    res = tube_state(IsoExp(a1=x[0], a2=x[1], a3=x[2]), geometry, lambda_z, ri).p - p
    J = sol.jac
    samples, boot = None, None
    if n_boot > 0:
        samples, boot = bootstrap(lambda idx: fit(ri[idx], p[idx])[0], data.n, n_boot, seed, min_unique=4)
    unc = assess(("a1", "a2", "a3"), x, [a1_min, 0.0, 0.0], [np.inf, np.inf, A3_MAX], J, res, samples)
    return FitResult(material=IsoExp(a1=float(x[0]), a2=float(x[1]), a3=float(x[2])), geometry=geometry,
                     lambda_z=float(lambda_z), method="direct", converged=True, iterations=int(sol.nfev),
                     rms_pressure_Pa=float(np.sqrt(np.mean(res ** 2))), objective=float(np.sum(res ** 2)),
                     residuals={"p_Pa": p, "ri_m": ri, "p_residual_Pa": res},
                     info={"eps_mmHg": float(np.sqrt(np.sum(res ** 2)) / MMHG), "a1_min_Pa": a1_min,
                           **({"bootstrap": boot} if boot else {})},
                     uncertainty=unc)


def _rhat_from_mean(material, geometry, lambda_z, ri, mean):
    """Alg. 1 steps (2)-(4) at the measured deformation: wall-mean stress difference (Eqs. 6.6-6.7,
    6.25, or p_exact / ln(ro/ri) for ``mean="log"``) and r-hat with sigma(r-hat) = mean (Eq. 6.26)."""
    ro = np.sqrt((geometry.Ro ** 2 - geometry.Ri ** 2) / lambda_z + ri ** 2)
    if mean == "log":
        target = tube_state(material, geometry, lambda_z, ri).p / np.log(ro / ri)
    else:
        target = mean_stress_difference(material, geometry, lambda_z, ri)
    lo, hi = ri.copy(), ro.copy()
    s_lo = stress_difference_at(material, geometry, lambda_z, ri, lo) - target
    s_hi = stress_difference_at(material, geometry, lambda_z, ri, hi) - target
    if np.any(s_lo * s_hi > 0):
        i = int(np.argmax(s_lo * s_hi > 0))
        raise ConvergenceError(f"Alg. 1: no position in the wall where the stress difference equals its "
                               f"mean at ri = {ri[i]:g} m (Eq. 6.26)")
    for _ in range(80):  # bisection (80 halvings: to rounding)
        mid = 0.5 * (lo + hi)
        s = stress_difference_at(material, geometry, lambda_z, ri, mid) - target
        left = np.sign(s) == np.sign(s_lo)
        lo, s_lo = np.where(left, mid, lo), np.where(left, s, s_lo)
        hi = np.where(left, hi, mid)
    return 0.5 * (lo + hi)


def fit_alg1(data: InflationData, geometry: TubeGeometry, lambda_z: float = 1.0, *, a1_min: float = 100.0,
             eps: float = 1e-5, maxiter: int = 50, mean: str = "thickness") -> FitResult:
    """Alg. 1 of the thesis with the exact through-wall solution in place of the FE analysis."""
    if mean not in ("thickness", "log"):
        raise InputError(f"Alg. 1: mean '{mean}' is not one of thickness, log")
    _check(data)
    ri, p = data.ri, data.p
    ro = np.sqrt((geometry.Ro ** 2 - geometry.Ri ** 2) / lambda_z + ri ** 2)
    rhat = 0.5 * (ri + ro)
    history = []
    for k in range(1, maxiter + 1):
        x, sse, _ = _varpro(lambda a3: _alg1_basis(geometry, lambda_z, ri, rhat, a3), p, a1_min)  # (1.)
        mat = IsoExp(a1=float(x[0]), a2=float(x[1]), a3=float(x[2]))
        new = _rhat_from_mean(mat, geometry, lambda_z, ri, mean)  # (2.)-(4.)
        change = float(np.max(np.abs(new - rhat)))
        history.append(change)
        rhat = new
        if change < eps:
            break
    else:
        raise ConvergenceError(f"Alg. 1: r-hat not converged after {maxiter} iterations (last change "
                               f"{history[-1]:.3g} m > {eps:g} m)", iterations=maxiter, residual=history[-1])
    x, sse, _ = _varpro(lambda a3: _alg1_basis(geometry, lambda_z, ri, rhat, a3), p, a1_min)
    mat = IsoExp(a1=float(x[0]), a2=float(x[1]), a3=float(x[2]))
    res = tube_state(mat, geometry, lambda_z, ri).p - p
    return FitResult(material=mat, geometry=geometry, lambda_z=float(lambda_z), method=f"alg1-{mean}",
                     converged=True, iterations=k, rms_pressure_Pa=float(np.sqrt(np.mean(res ** 2))),
                     objective=float(sse), residuals={"p_Pa": p, "ri_m": ri, "p_residual_Pa": res},
                     info={"eps_mmHg": float(np.sqrt(np.sum(res ** 2)) / MMHG),
                           "eps_mean_value_mmHg": float(np.sqrt(sse) / MMHG), "rhat_changes_m": history,
                           "a1_min_Pa": a1_min})
