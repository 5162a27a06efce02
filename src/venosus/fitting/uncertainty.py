"""Global stage, parameter uncertainty and identifiability for the wall fits.

* :func:`sobol_starts`: scrambled Sobol start points in a box (log-uniform where asked) for
  multi-start local optimisation, so a fit does not stop in a poor local minimum;
* :func:`linearized`: standard errors and correlations from the Jacobian at the optimum
  (Gauss-Newton covariance s^2 (J^T J)^-1, in relative parameter scale);
* :func:`bootstrap`: nonparametric bootstrap over data points (resample rows, refit);
* :func:`assess`: combines both into a per-parameter verdict and identifiability warnings. A
  parameter is flagged "not determined by the data" when its relative standard error or the
  bootstrap coefficient of variation exceeds ``rel_limit`` (default 0.5), or when the bootstrap
  interval spans more than a factor 10, or when it sits on a bound.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from venosus.errors import ConvergenceError


@dataclass(frozen=True)
class ParameterUncertainty:
    name: str
    value: float
    std: float  # linearised standard error
    boot_std: float | None
    ci_low: float  # 95 % interval: bootstrap percentiles, else value -/+ 1.96 std
    ci_high: float
    at_bound: bool
    determined: bool

    def as_dict(self) -> dict:
        return {k: (v if not isinstance(v, np.floating) else float(v)) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class Uncertainty:
    params: tuple
    correlation: np.ndarray
    condition: float  # of the relative-scale J^T J
    n_boot: int
    warnings: tuple

    def as_dict(self) -> dict:
        return {"params": {p.name: p.as_dict() for p in self.params},
                "correlation": np.asarray(self.correlation).tolist(), "condition": float(self.condition),
                "n_boot": self.n_boot, "warnings": list(self.warnings)}


def sobol_starts(lb, ub, n: int, seed: int = 0, log: tuple[bool, ...] | None = None) -> np.ndarray:
    """n start points in the box [lb, ub]; coordinates with ``log`` True are log-uniform."""
    lb, ub = np.asarray(lb, float), np.asarray(ub, float)
    log = np.zeros(lb.size, bool) if log is None else np.asarray(log, bool)
    u = qmc.Sobol(lb.size, scramble=True, seed=seed).random(max(n, 1))
    lo = np.where(log, np.log(np.maximum(lb, 1e-300)), lb)
    hi = np.where(log, np.log(ub), ub)
    x = lo + u * (hi - lo)
    return np.where(log, np.exp(x), x)[:n]


def linearized(J: np.ndarray, residual: np.ndarray, x: np.ndarray, n_params: int | None = None):
    """Covariance of x from the residual Jacobian J at the optimum; returns (std, corr, cond)."""
    J = np.asarray(J, float)
    x = np.asarray(x, float)
    m, k = J.shape
    dof = max(m - k, 1)
    s2 = float(np.sum(np.asarray(residual) ** 2)) / dof
    scale = np.where(np.abs(x) > 0, np.abs(x), 1.0)
    Js = J * scale  # relative-scale Jacobian
    U, sv, Vt = np.linalg.svd(Js, full_matrices=False)
    cond = float((sv[0] / sv[-1]) ** 2) if sv[-1] > 0 else np.inf
    null = sv <= sv[0] * 1e-10
    inv = np.where(null, 0.0, 1.0 / np.where(null, 1.0, sv) ** 2)
    cov_rel = (Vt.T * inv) @ Vt
    # a parameter with a component in the null space of J is undetermined: infinite variance
    undetermined = np.any((np.abs(Vt[null]) > 1e-6), axis=0) if null.any() else np.zeros(k, bool)
    var = np.where(undetermined, np.inf, np.abs(np.diag(cov_rel)))
    std = np.sqrt(var * s2) * scale
    d = np.sqrt(np.abs(np.diag(cov_rel)))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov_rel / np.outer(d, d)
    return std, corr, cond


def bootstrap(refit: Callable[[np.ndarray], np.ndarray], n_points: int, n_boot: int, seed: int = 0,
              min_unique: int | None = None) -> tuple[np.ndarray, dict]:
    """Parameter samples (n_ok, k) from refits on resampled data indices, and their bookkeeping.

    ``refit(idx)`` returns the parameter vector fitted to points ``idx``. Resamples with fewer than
    ``min_unique`` distinct points are skipped and refits that raise :class:`ConvergenceError` are
    counted as failed; the returned dict says how many were requested, used, skipped and failed, so
    the result reports it rather than hiding it.
    """
    rng = np.random.default_rng(seed)
    out = []
    skipped = failed = 0
    for _ in range(n_boot):
        idx = np.sort(rng.integers(0, n_points, n_points))
        if min_unique and np.unique(idx).size < min_unique:
            skipped += 1
            continue
        try:
            out.append(np.asarray(refit(idx), float))
        except ConvergenceError:
            failed += 1
    stats = {"requested": int(n_boot), "used": len(out), "skipped_degenerate": skipped, "failed": failed}
    return np.array(out), stats


def assess(names, x, lb, ub, J, residual, samples: np.ndarray | None = None, rel_limit: float = 0.5):
    """Per-parameter uncertainty and identifiability warnings (see the module docstring)."""
    x = np.asarray(x, float)
    std, corr, cond = linearized(J, residual, x)
    lb, ub = np.asarray(lb, float), np.asarray(ub, float)
    span = np.where(np.isfinite(ub - lb), ub - lb, np.abs(x) + 1.0)
    at_bound = (np.abs(x - lb) <= 1e-6 * span) | (np.abs(ub - x) <= 1e-6 * span)
    out, warns = [], []
    n_boot = 0 if samples is None else int(len(samples))
    for i, name in enumerate(names):
        rel = std[i] / abs(x[i]) if x[i] != 0 else np.inf
        if n_boot >= 5:
            s = samples[:, i]
            lo, hi = np.percentile(s, [2.5, 97.5])
            bstd = float(np.std(s, ddof=1))
            brel = bstd / abs(x[i]) if x[i] != 0 else np.inf
            wide = lo > 0 and hi / lo > 10.0
        else:
            lo, hi = x[i] - 1.96 * std[i], x[i] + 1.96 * std[i]
            bstd, brel, wide = None, 0.0, False
        determined = bool(np.isfinite(rel) and rel <= rel_limit and brel <= rel_limit and not wide
                          and not at_bound[i])
        if not determined:
            why = []
            if at_bound[i]:
                why.append(f"at its bound {lb[i] if abs(x[i] - lb[i]) <= abs(ub[i] - x[i]) else ub[i]:g}")
            if not (np.isfinite(rel) and rel <= rel_limit):
                why.append(f"relative standard error {rel:.2g}")
            if n_boot >= 5 and (brel > rel_limit or wide):
                why.append(f"bootstrap 95% interval {lo:.3g}..{hi:.3g}")
            warns.append(f"parameter {name} = {x[i]:.4g} is not determined by the data ({'; '.join(why)})")
        out.append(ParameterUncertainty(name, float(x[i]), float(std[i]), bstd, float(lo), float(hi),
                                        bool(at_bound[i]), determined))
    k = len(names)
    for i in range(k):
        for j in range(i + 1, k):
            if np.isfinite(corr[i, j]) and abs(corr[i, j]) > 0.99:
                warns.append(f"parameters {names[i]} and {names[j]} are strongly correlated "
                             f"(r = {corr[i, j]:.3f}): the data determine a combination, not each")
    return Uncertainty(tuple(out), corr, cond, n_boot, tuple(warns))
