"""The implicit coupling of the 3D face flows to the lumped ends (Eqs. 8.17-8.18, Appendix).

Every lumped block gives, for one step, the face pressure at the new time level as ``P = a + b Q``
(:func:`venosus.lumped.linearise`), with ``a, b`` that may depend on the mean face pressure ``P*``
through ``Zc(P*)`` (Eq. 8.25). On the 3D side, within one linear solve, the outward face flows are
affine in the face pressures: ``Q = Q0 + G (P - P0)``, with ``G_ji`` the flow through face j of the
response to a unit pressure on face i. The coupled face pressures are the root of the interface
residual ``r(P) = P - (a(P) + b(P) Q(P))``; :func:`newton_update` takes one Newton step on it (the
derivative of ``a + b Q`` in ``P*`` by a finite difference of the cheap lumped side, with ``P* ~ P``),
:func:`solve` iterates it to a tolerance. No DOLFINx here: ``ends(Q, P3) -> {face: (a, b)}`` is the
callable the fluid solvers take (:meth:`venosus.threed.fluid.NavierStokes.step`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from venosus.errors import ConvergenceError

#: relative step of the finite difference in P* (of max |P|, at least 1 Pa); a choice
FD_STEP = 1e-4


def residual_scale(P: np.ndarray) -> float:
    """The pressure scale the interface residual is measured against (Pa; at least 1e-3 Pa)."""
    return max(float(np.max(np.abs(P))), 1e-3)


def _laws(ends: Callable, names: list, Q: np.ndarray, P3: dict, eps: float):
    """The face laws' ``a, b`` at flows ``Q`` and mean pressures ``P3``, and ``T' = d(a + b Q)/dP*`` by a
    forward difference of ``eps`` Pa (the lumped side is cheap)."""
    Qd = dict(zip(names, Q))
    coef = ends(Qd, P3)
    coef_e = ends(Qd, {k: v + eps for k, v in P3.items()})
    a, b = (np.array([coef[k][i] for k in names], dtype=float) for i in (0, 1))
    dT = np.array([(coef_e[k][0] + coef_e[k][1] * q) - (coef[k][0] + coef[k][1] * q)
                   for k, q in zip(names, Q)]) / eps
    return a, b, dT


def newton_update(ends: Callable, names: list, P: np.ndarray, Q: np.ndarray, G: np.ndarray,
                  P3: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One Newton step ``dP`` on ``r(P) = P - (a + b Q)`` for face flows ``Q`` (m^3/s) at pressures
    ``P`` (Pa) and the flow-pressure Jacobian ``G``; ``P3`` (the face mean pressures; default ``P``)
    is what the lumped side sees. Returns ``(dP, r)``."""
    P3 = dict(zip(names, P)) if P3 is None else P3
    a, b, dT = _laws(ends, names, Q, P3, FD_STEP * max(float(np.max(np.abs(P))), 1.0))
    r = P - (a + b * Q)
    J = np.eye(len(names)) - b[:, None] * G - np.diag(dT)
    return np.linalg.solve(J, -r), r


def solve(ends: Callable, names: list, P0: np.ndarray, Q0: np.ndarray, G: np.ndarray, *, rtol: float,
          max_iter: int = 20, where: str = "") -> tuple[np.ndarray, int, float]:
    """Face pressures ``P`` with ``r(P) = 0`` for ``Q(P) = Q0 + G (P - P0)``: Newton to
    ``max|r| / residual_scale(P) < rtol``. Returns ``(P, iterations, relative residual)``; raises
    :class:`ConvergenceError` after ``max_iter`` iterations."""
    P = np.array(P0, dtype=float)
    res = np.inf
    for it in range(1, max_iter + 1):
        Q = Q0 + G @ (P - P0)
        dP, r = newton_update(ends, names, P, Q, G)
        res = float(np.max(np.abs(r))) / residual_scale(P)
        if not np.isfinite(res):
            raise ConvergenceError(f"{where}lumped-end coupling: non-finite residual", iterations=it,
                                   residual=float("nan"))
        if res < rtol:
            return P, it, res
        P = P + dP
    raise ConvergenceError(f"{where}lumped-end coupling did not converge in {max_iter} Newton iterations "
                           f"(relative residual {res:.2e}, tol {rtol:.0e})", iterations=max_iter, residual=res)


def linearised(ends: Callable, names: list, P: np.ndarray, Q: np.ndarray,
               P3: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The face laws ``P = a~ + b~ Q`` with their dependence on the mean face pressures ``P*`` taken in.
    With ``T(P*) = a(P*) + b(P*) Q`` and ``P* - P`` held (as in :func:`newton_update`), the linearisation
    about the current iterate -- applied pressures ``P`` (Pa), flows ``Q`` (m^3/s), mean pressures
    ``P3`` (Pa) -- is ``P' = T(P3) + T' (P' - P)``: ``a~ = (a - T' P) / (1 - T')``, ``b~ = b / (1 - T')``,
    with ``a, b, T'`` at ``P3``. Exact for a law that does not depend on ``P*``; otherwise one Newton step
    of the interface residual, whose root it keeps (``P' = P`` there). Returns ``(a~, b~)``."""
    P, P3 = np.asarray(P, dtype=float), np.asarray(P3, dtype=float)
    a, b, dT = _laws(ends, names, Q, dict(zip(names, P3)), FD_STEP * max(float(np.max(np.abs(P3))), 1.0))
    return (a - dT * P) / (1.0 - dT), b / (1.0 - dT)
