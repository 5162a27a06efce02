"""Chapter 7: fit of the fiber-dispersion model (Eqs. 7.16-7.25) to inflation-extension data.

Normalised errors (Eq. 7.29): eps_r^2 = sum (ri_exp - ri_mod)^2 / sum ri_exp^2 and
eps_dF^2 = sum (dF_exp - dF_mod)^2 / sum dF_exp^2 with dF = Fz - mean(Fz); objective
eps-hat^2 = omega eps_r^2 + (1 - omega) eps_dF^2 (Eq. 7.30), omega from 4th-order polynomial fits
of the data (Eq. 7.31). The model response is the incompressible tube (:mod:`venosus.wall.tube`)
at the measured pressures and lambda_z; beta (10 deg) and N (180) are fixed as in the thesis.

* :func:`fit_alg2` reproduces Alg. 2: alternate SLSQP on the geometry {c1, Ri, Ro} with the area
  constraint pi (Ro^2 - Ri^2) = A0 (Eq. 7.32; the constraint is eliminated, Ro = sqrt(A0/pi + Ri^2)) and on {c1, k1, k2, alpha >= 0} (Eq. 7.33) until the
  error changes by less than 1e-3 (relative).
* :func:`fit_direct` (beyond the thesis) minimises the same objective jointly over c1, k1, k2,
  alpha (and Ri with Ro from A0) by trust-region least squares with an exact Jacobian (implicit
  differentiation of the tube solution, complex-step partial derivatives), from several Sobol
  start points screened on the cheap forward model, keeping the best (global stage).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares, minimize

from venosus.errors import ConvergenceError, InputError
from venosus.fitting.data import InflationData
from venosus.fitting.result import FitResult
from venosus.fitting.uncertainty import assess, bootstrap, sobol_starts
from venosus.wall.materials import FiberDispersion, NeoHooke
from venosus.wall.tube import TubeGeometry, inflate, tube_state

_H = 1e-30
NAMES = ("c1", "k1", "k2", "alpha")
LB = np.array([1.0, 0.0, 0.0, 0.0])
UB = np.array([1e5, 1e6, 60.0, math.pi / 2])


def polynomial_omega(data: InflationData) -> tuple[float, float, float]:
    """omega (Eq. 7.31) from 4th-order polynomial fits of ri(p) and dF(p); returns (omega, eps_r2, eps_dF2)."""
    if data.Fz is None:
        return 1.0, 0.0, 0.0
    if data.n < 6:
        raise InputError(f"{data.source}: {data.n} points; the weight omega (Eq. 7.31) needs at least 6 "
                         "for its 4th-order polynomial fits")
    p = data.p / np.max(data.p)
    dF = data.Fz - np.mean(data.Fz)
    er = np.sum((data.ri - np.polyval(np.polyfit(p, data.ri, 4), p)) ** 2) / np.sum(data.ri ** 2)
    ef = np.sum((dF - np.polyval(np.polyfit(p, dF, 4), p)) ** 2) / np.sum(dF ** 2)
    if er + ef <= 0:
        return 0.5, float(er), float(ef)
    return float(ef / (er + ef)), float(er), float(ef)


class FiberProblem:
    """Residuals and Jacobian of Eq. 7.30 for parameters z = (c1, k1, k2, alpha[, Ri])."""

    def __init__(self, data: InflationData, lambda_z: float, geometry: TubeGeometry | None = None,
                 A0: float | None = None, beta: float = math.radians(10.0), N: int = 180,
                 omega: float | None = None):
        if geometry is None and A0 is None:
            raise InputError("fiber fit: give the geometry or the unloaded wall area A0")
        self.data, self.lz, self.geometry, self.A0, self.beta, self.N = data, lambda_z, geometry, A0, beta, N
        self.fit_Ri = geometry is None
        self.names = NAMES + (("Ri",) if self.fit_Ri else ())
        self.omega = polynomial_omega(data)[0] if omega is None else omega
        self.has_F = data.Fz is not None
        self.dF = data.Fz - np.mean(data.Fz) if self.has_F else None
        self.nr = np.sqrt(np.sum(data.ri ** 2))
        self.nf = np.sqrt(np.sum(self.dF ** 2)) if self.has_F else 1.0
        self._guess = None
        self._last = None

    def bounds(self, Ri_range=None):
        if not self.fit_Ri:
            return LB, UB
        r = Ri_range or (0.3 * float(np.min(self.data.ri)), 1.5 * float(np.max(self.data.ri)))
        return np.append(LB, r[0]), np.append(UB, r[1])

    def material(self, z):
        return FiberDispersion(c1=z[0], k1=z[1], k2=z[2], alpha=z[3], beta=self.beta, N=self.N)

    def geom(self, z):
        return TubeGeometry.from_wall_area(z[4], self.A0) if self.fit_Ri else self.geometry

    def simulate(self, z):
        """Model ri and Fz at the measured pressures (inverse tube solve, warm started, cached)."""
        key = tuple(float(v) for v in z)
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        try:
            sol = inflate(self.material(z), self.geom(z), self.lz, self.data.p, guess=self._guess)
        except ConvergenceError:
            sol = inflate(self.material(z), self.geom(z), self.lz, self.data.p)
        self._guess = sol.ri
        self._last = (key, (sol.ri, sol.Fz))
        return sol.ri, sol.Fz

    def _vec(self, ri, Fz):
        w = math.sqrt(self.omega)
        parts = [w * (ri - self.data.ri) / self.nr]
        if self.has_F:
            parts.append(math.sqrt(1.0 - self.omega) * ((Fz - np.mean(Fz)) - self.dF) / self.nf)
        return np.concatenate(parts)

    def residual(self, z):
        return self._vec(*self.simulate(z))

    def errors(self, z):
        ri, Fz = self.simulate(z)
        er2 = float(np.sum((ri - self.data.ri) ** 2) / self.nr ** 2)
        ef2 = float(np.sum(((Fz - np.mean(Fz)) - self.dF) ** 2) / self.nf ** 2) if self.has_F else 0.0
        return er2, ef2, self.omega * er2 + (1 - self.omega) * ef2

    def jacobian(self, z):
        """d residual / dz by the implicit function theorem on p(ri; z) = p_exp."""
        ri, _ = self.simulate(z)
        z = np.asarray(z, float)
        geom = self.geom(z)
        st = tube_state(self.material(z), geom, self.lz, ri + 1j * _H)
        p_ri, F_ri = np.imag(st.p) / _H, np.imag(st.Fz) / _H
        nh = tube_state(NeoHooke(c1=1.0), geom, self.lz, ri)  # p and Fz are linear in c1 and k1
        partial = {0: (nh.p, nh.Fz)}
        if z[1] > 1e-6 * max(z[0], 1.0):
            partial[1] = ((np.real(st.p) - z[0] * nh.p) / z[1], (np.real(st.Fz) - z[0] * nh.Fz) / z[1])
        cols_r, cols_f = [], []
        for k in range(z.size):
            if k in partial:
                dp, dF = partial[k]
            else:
                zk = z.astype(complex)
                zk[k] += 1j * _H
                sk = tube_state(self.material(zk), self.geom(zk), self.lz, ri)
                dp, dF = np.imag(sk.p) / _H, np.imag(sk.Fz) / _H
            dri = -dp / p_ri
            cols_r.append(dri)
            cols_f.append(dF + F_ri * dri)
        Jr = np.stack(cols_r, -1) * math.sqrt(self.omega) / self.nr
        if not self.has_F:
            return Jr
        Jf = np.stack(cols_f, -1)
        Jf = (Jf - Jf.mean(axis=0)) * math.sqrt(1.0 - self.omega) / self.nf
        return np.vstack([Jr, Jf])

    def screen(self, z):
        """Cheap forward surrogate for start screening: pressure and force misfit at measured ri."""
        with np.errstate(all="ignore"):
            return self._screen(z)

    def _screen(self, z):
        st = tube_state(self.material(z), self.geom(z), self.lz, self.data.ri, nq=12)
        e = np.sum((st.p - self.data.p) ** 2) / np.sum(self.data.p ** 2)
        if self.has_F:
            e += np.sum(((st.Fz - st.Fz.mean()) - self.dF) ** 2) / self.nf ** 2
        return float(e) if np.isfinite(e) else np.inf


def _result(prob: FiberProblem, z, method, iterations, samples=None, extra=None) -> FitResult:
    er2, ef2, obj = prob.errors(z)
    ri, Fz = prob.simulate(z)
    geom, mat = prob.geom(z), prob.material(z)
    p_at_ri = tube_state(mat, geom, prob.lz, prob.data.ri).p
    lb, ub = prob.bounds()
    res = prob.residual(z)
    unc = assess(prob.names, z, lb, ub, prob.jacobian(z), res, samples)
    resid = {"p_Pa": prob.data.p, "ri_m": prob.data.ri, "ri_model_m": ri, "ri_residual_m": ri - prob.data.ri,
             "p_residual_Pa": p_at_ri - prob.data.p}
    if prob.has_F:
        resid.update({"Fz_N": prob.data.Fz, "Fz_model_N": Fz,
                      "dFz_residual_N": (Fz - Fz.mean()) - prob.dF})
    info = {"eps_r": math.sqrt(er2), "eps_dF": math.sqrt(ef2), "omega": prob.omega,
            "one_minus_omega": 1.0 - prob.omega, **(extra or {})}
    return FitResult(material=FiberDispersion(c1=float(z[0]), k1=float(z[1]), k2=float(z[2]), alpha=float(z[3]),
                                              beta=prob.beta, N=prob.N),
                     geometry=geom, lambda_z=float(prob.lz), method=method, converged=True,
                     iterations=int(iterations), rms_pressure_Pa=float(np.sqrt(np.mean((p_at_ri - prob.data.p) ** 2))),
                     objective=float(obj), residuals=resid, info=info, uncertainty=unc)


def _local(prob: FiberProblem, z0, lb, ub, max_nfev=200):
    scale = np.maximum(np.abs(np.asarray(z0, float)), np.append([10.0, 10.0, 0.1, 0.01], [1e-4])[:len(z0)])
    return least_squares(prob.residual, np.clip(z0, lb, ub), jac=prob.jacobian, bounds=(lb, ub), x_scale=scale,
                         xtol=1e-10, ftol=1e-12, gtol=1e-10, max_nfev=max_nfev)


def fit_direct(data: InflationData, lambda_z: float, *, geometry: TubeGeometry | None = None,
               A0: float | None = None, beta: float = math.radians(10.0), N: int = 180, n_starts: int = 4,
               n_screen: int = 64, seed: int = 0, n_boot: int = 0, x0=None) -> FitResult:
    """Joint least-squares fit of c1, k1, k2, alpha (and Ri if A0 is given) with a global stage."""
    prob = FiberProblem(data, lambda_z, geometry, A0, beta, N)
    if data.n < len(prob.names):
        raise InputError(f"{data.source}: {data.n} data points for {len(prob.names)} parameters")
    lb, ub = prob.bounds()
    box_lo = np.array([10.0, 10.0, 0.1, 0.0] + ([lb[4]] if prob.fit_Ri else []))
    box_hi = np.array([5e3, 5e4, 20.0, math.radians(45.0)] + ([ub[4]] if prob.fit_Ri else []))
    cand = sobol_starts(box_lo, box_hi, n_screen, seed, log=(True, True, True, False) + ((False,) if prob.fit_Ri else ()))
    if prob.fit_Ri:  # Ri near the smallest measured radius is the natural guess
        cand[0, 4] = float(np.min(data.ri)) * math.sqrt(lambda_z)
    scores = np.array([prob.screen(z) for z in cand])
    starts = [cand[i] for i in np.argsort(scores)[:n_starts]]
    if x0 is not None:
        starts.insert(0, np.asarray(x0, float))
    best, nfev, minima = None, 0, []
    for z0 in starts:
        prob._guess = None
        try:
            sol = _local(prob, z0, lb, ub)
        except ConvergenceError:
            continue
        nfev += sol.nfev
        minima.append(float(2 * sol.cost))
        if sol.status > 0 and (best is None or sol.cost < best.cost):
            best = sol
    if best is None:
        raise ConvergenceError(f"fiber fit: no start converged ({len(starts)} tried)", iterations=nfev)
    samples = None
    if n_boot > 0:
        def refit(idx):
            sub = FiberProblem(data.subset(idx), lambda_z, geometry, A0, beta, N, omega=prob.omega)
            s = _local(sub, best.x, lb, ub, max_nfev=60)
            if s.status <= 0:
                raise ConvergenceError("bootstrap refit did not converge")
            return s.x
        samples, boot = bootstrap(refit, data.n, n_boot, seed, min_unique=len(prob.names) + 1)
    info = {"starts": len(starts), "local_minima": sorted(minima)}
    if n_boot > 0:
        info["bootstrap"] = boot
    return _result(prob, best.x, "direct", nfev, samples, info)


def fit_alg2(data: InflationData, lambda_z: float, A0: float, *, z0=None, beta: float = math.radians(10.0),
             N: int = 180, eps0: float = 1e-3, maxiter: int = 30) -> FitResult:
    """Alg. 2: two-step SLSQP (Eqs. 7.32, 7.33) in scaled variables (kPa, mm, rad) until the error
    eps = sqrt(eps-hat^2) changes by less than eps0 = 1e-3 between loops (as printed in Alg. 2)."""
    prob = FiberProblem(data, lambda_z, None, A0, beta, N)
    if data.n < 5:
        raise InputError(f"{data.source}: {data.n} data points for 5 parameters")
    Ri0 = float(np.min(data.ri)) * math.sqrt(lambda_z)
    c1, k1, k2, alpha = (400.0, 2000.0, 5.0, math.radians(5.0)) if z0 is None else z0[:4]
    Ri = Ri0 if z0 is None or len(z0) < 5 else z0[4]
    Ro = math.sqrt(A0 / math.pi + Ri ** 2)

    def obj(c1, k1, k2, alpha, Ri, Ro):
        if not 0 < Ri < Ro:
            return 10.0  # infeasible trial point of SLSQP (the constraint keeps the optimum feasible)
        prob.geometry, prob.fit_Ri = TubeGeometry(Ri, Ro), False
        try:
            return prob.errors([c1, k1, k2, alpha])[2]
        except ConvergenceError:
            return 10.0
        finally:
            prob.fit_Ri = True

    eps_old, n, total = None, 0, 0
    opts = {"ftol": 1e-12, "maxiter": 200}
    for n in range(1, maxiter + 1):
        # Eq. 7.32: geometry and c1 (scaled: kPa, mm); the area constraint pi (Ro^2 - Ri^2) = A0 is
        # eliminated exactly, Ro = sqrt(A0/pi + Ri^2) (SLSQP with the explicit equality constraint
        # stalls on infeasible trial points Ro < Ri)
        def ro_of(ri_mm):
            return math.sqrt(A0 * 1e6 / math.pi + ri_mm ** 2)

        r1 = minimize(lambda x: obj(x[0] * 1e3, k1, k2, alpha, x[1] * 1e-3, ro_of(x[1]) * 1e-3),
                      [c1 / 1e3, Ri * 1e3], method="SLSQP", bounds=[(1e-3, 100.0), (0.05, 20.0)], options=opts)
        if not r1.success:
            raise ConvergenceError(f"Alg. 2 step 1 (Eq. 7.32): {r1.message}", iterations=n, residual=float(r1.fun))
        r1x = [r1.x[0], r1.x[1], ro_of(r1.x[1])]
        c1, Ri, Ro = r1x[0] * 1e3, r1x[1] * 1e-3, r1x[2] * 1e-3
        # Eq. 7.33: material parameters, alpha >= 0
        r2 = minimize(lambda x: obj(x[0] * 1e3, x[1] * 1e3, x[2], x[3], Ri, Ro), [c1 / 1e3, k1 / 1e3, k2, alpha],
                      method="SLSQP", bounds=[(1e-3, 100.0), (0.0, 1e3), (0.0, 60.0), (0.0, math.pi / 2)], options=opts)
        if not r2.success:
            raise ConvergenceError(f"Alg. 2 step 2 (Eq. 7.33): {r2.message}", iterations=n, residual=float(r2.fun))
        c1, k1, k2, alpha = r2.x[0] * 1e3, r2.x[1] * 1e3, r2.x[2], r2.x[3]
        total += r1.nit + r2.nit
        eps = math.sqrt(max(float(r2.fun), 0.0))
        if eps_old is not None and abs(eps_old - eps) < eps0:
            break
        eps_old = eps
    else:
        raise ConvergenceError(f"Alg. 2: error still changing after {maxiter} loops", iterations=maxiter,
                               residual=eps_old)
    prob.geometry = None
    return _result(prob, np.array([c1, k1, k2, alpha, Ri]), "alg2", total, None, {"loops": n})
